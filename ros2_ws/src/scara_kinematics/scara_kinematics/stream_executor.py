"""A lean executor for stream nodes: subscriptions and timers, one rcl wait set, no tasks.

rclpy's SingleThreadedExecutor rebuilds its entity lists, an ExitStack and a
wait set, and wraps every callback in a coroutine Task, on each spin: at
1 kHz that overhead is most of a node's CPU (DESIGN §4). EventsExecutor is
cheaper but never ran the callbacks of a node with several subscriptions here
and ignored SIGTERM. ``StreamExecutor`` keeps one wait set for the node's
subscriptions and timers, takes *every* message that is ready (in the order
the subscriptions were created, so a node can ask for its setpoints before
its states) and calls the callbacks directly.

Services are answered too (the parameter services every node has, so
parameters stay inspectable); clients, guard conditions and waitables (QoS
event handlers) are not waited on: nodes with clients use the SingleThreadedExecutor.
A callback that raises is logged (throttled) and the node goes on. SIGINT and
SIGTERM shut the context down (rclpy's handlers); the wait wakes within
``poll`` seconds and spin() returns.
"""
from __future__ import annotations

import contextlib
import traceback

from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node

#: Seconds between two repeats of one throttled warning (every node of the suite).
WARN_PERIOD = 2.0


class StreamExecutor:
    """Spins one node's subscriptions and timers until its context shuts down."""

    def __init__(self, poll: float = 0.1) -> None:
        self.poll_ns = int(poll * 1e9)
        self.node: Node | None = None

    def add_node(self, node: Node) -> None:
        if list(node.clients):
            raise ValueError(f'{node.get_name()}: StreamExecutor does not serve clients; '
                             'use the SingleThreadedExecutor')
        self.node = node

    def spin(self) -> None:
        node = self.node
        context = node.context
        subscriptions = list(node.subscriptions)
        timers = list(node.timers)
        services = list(node.services)
        with contextlib.ExitStack() as stack:
            stack.enter_context(context.handle)
            for entity in subscriptions + timers + services:
                stack.enter_context(entity.handle)
            wait_set = _rclpy.WaitSet(len(subscriptions), 0, len(timers), 0, len(services), 0,
                                      context.handle)
            while context.ok():
                wait_set.clear_entities()
                for sub in subscriptions:
                    wait_set.add_subscription(sub.handle)
                for timer in timers:
                    wait_set.add_timer(timer.handle)
                for service in services:
                    wait_set.add_service(service.handle)
                wait_set.wait(self.poll_ns)
                if not context.ok():
                    break
                ready = wait_set.get_ready_entities('subscription')
                for sub in subscriptions:
                    if sub.handle.pointer in ready:
                        self._drain(sub)
                ready = wait_set.get_ready_entities('timer')
                for timer in timers:
                    if timer.handle.pointer in ready and timer.handle.is_timer_ready():
                        timer.handle.call_timer()
                        self._call(timer.callback)
                ready = wait_set.get_ready_entities('service')
                for service in services:
                    if service.handle.pointer in ready:
                        self._answer(service)

    def _drain(self, sub) -> None:
        handle, msg_type, raw, callback = sub.handle, sub.msg_type, sub.raw, sub.callback
        context = self.node.context
        while context.ok():
            taken = handle.take_message(msg_type, raw)
            if taken is None:
                return
            self._call(callback, taken[0])

    def _answer(self, service) -> None:
        request, header = service.handle.service_take_request(service.srv_type.Request)
        if header is None:
            return
        try:
            response = service.callback(request, service.srv_type.Response())
        except Exception:
            self.node.get_logger().error(f'service callback failed:\n{traceback.format_exc()}',
                                         throttle_duration_sec=WARN_PERIOD)
            return
        service.send_response(response, header)

    def _call(self, callback, *args) -> None:
        try:
            callback(*args)
        except Exception:  # the node lives on; the bug is reported
            if not self.node.context.ok():
                return  # shutting down: a publish on the closed context fails, harmlessly
            self.node.get_logger().error(f'callback failed:\n{traceback.format_exc()}',
                                         throttle_duration_sec=WARN_PERIOD)

    def shutdown(self, timeout_sec: float | None = None) -> bool:
        return True
