"""The one place the suite reaches below rclpy's public API (for StreamExecutor).

rclpy's own executors work on its entities' C handles (``rclpy._rclpy_pybind11``, through
``rclpy.impl.implementation_singleton``): a wait set, takes, timer calls. The suite's
executor does the same, for a lower cost per message, and does it only through these
functions, so that a change in rclpy (Jazzy's 7.1 here) is met here and nowhere else.
``test_stream_executor_adapter`` checks each against rclpy on a live node.
"""
from __future__ import annotations

import contextlib
from typing import Any, Callable

from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.subscription import Subscription

#: Entity kinds of a wait set, in the order rclpy's WaitSet takes their counts.
KINDS = ('num_subscriptions', 'num_guard_conditions', 'num_timers', 'num_clients',
         'num_services', 'num_events')


def wait_set(counts: list[int], context) -> Any:
    """A wait set for ``counts`` (subscriptions, guard conditions, timers, clients,
    services, events) of ``context``."""
    return _rclpy.WaitSet(*counts, context.handle)


def waitable_counts(waitable) -> list[int]:
    """What a waitable (an action server, ...) adds to a wait set, in ``KINDS`` order."""
    counts = waitable.get_num_entities()
    return [getattr(counts, name) for name in KINDS]


def hold(stack: contextlib.ExitStack, context, entities, waitables) -> None:
    """Keep the handles of ``context``, ``entities`` (subscriptions, timers, services) and
    ``waitables`` alive (not destroyed under the wait) until ``stack`` closes."""
    stack.enter_context(context.handle)
    for entity in entities:
        stack.enter_context(entity.handle)
    for waitable in waitables:
        stack.enter_context(waitable)


def add_timer(waiting, timer) -> bool:
    """Add ``timer`` unless it is canceled (a canceled timer on a ROS clock would end every
    wait: stream_executor's docstring). Whether it was added."""
    if timer.handle.is_timer_canceled():
        return False
    waiting.add_timer(timer.handle)
    return True


def ready_in_order(waiting, kind: str) -> list:
    """The handles of ``kind`` ('subscription', 'timer', 'service') ready after a wait, in
    the order they were added to the wait set."""
    return waiting.get_ready_entities(kind)


def pointer(entity) -> int:
    """What ``ready_in_order`` gives for ``entity`` when it is ready."""
    return entity.handle.pointer


def adder(waiting, kind: str, entities) -> Callable[[], None]:
    """A function adding every one of ``entities`` (of ``kind``: 'subscription' or
    'service') to ``waiting``, their handles looked up once: what a wait set needs again
    before each wait, a hundred services a wake in a cell of four arms."""
    add = getattr(waiting, f'add_{kind}')
    handles = [entity.handle for entity in entities]

    def add_all() -> None:
        for handle in handles:
            add(handle)
    return add_all


def fire_timer(timer) -> bool:
    """Call a ready timer's rcl side (its next period starts); whether it was ready."""
    if not timer.handle.is_timer_ready():
        return False
    timer.handle.call_timer()
    return True


def take(subscription):
    """``subscription``'s take: ``take(msg_type, raw)`` -> (message or bytes, info) | None."""
    return subscription.handle.take_message


def wants_message_info(subscription) -> bool:
    """Whether its callback takes (message, message info), as rclpy decides it."""
    return subscription._callback_type is Subscription.CallbackType.WithMessageInfo


def take_request(service):
    """(request, header) of the next request to ``service``; (None, None) when none."""
    taken = service.handle.service_take_request(service.srv_type.Request)
    return (None, None) if taken is None else taken


def clock_reader(clock):
    """A function returning ``clock``'s time as an rclpy Time, without Clock.now()'s
    wrapping."""
    return clock.handle.get_now


def publish_raw(publisher):
    """``publisher``'s raw publish: ``publish_raw(bytes)``, the CDR as it stands."""
    return publisher.handle.publish_raw
