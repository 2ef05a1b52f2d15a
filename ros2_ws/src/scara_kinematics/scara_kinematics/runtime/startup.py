"""Starting and stopping the suite's nodes: one process, one or several nodes, one executor.

``run`` is every executable's ``main``: init rclpy, build the node(s), spin until
SIGINT or SIGTERM, destroy the nodes and shut down. A node that cannot start (a
bad parameter) raises StartupError; the process then prints that one line and
exits 2.
"""
from __future__ import annotations

import os
import sys
from typing import Callable, Sequence

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node

EXECUTORS = ('single', 'stream', 'events')


class StartupError(RuntimeError):
    """A node cannot start (bad configuration); the message is one line for the user."""


def make_executor(kind: str):
    """``single`` (rclpy's SingleThreadedExecutor), ``stream`` (StreamExecutor: stream nodes)
    or ``events`` (rclpy.experimental.EventsExecutor; only for measurements, DESIGN §4).
    $SCARA_EXECUTOR overrides ``kind`` (for benchmarks)."""
    kind = os.environ.get('SCARA_EXECUTOR') or kind
    if kind == 'events':
        from rclpy.experimental import EventsExecutor
        return EventsExecutor()
    if kind == 'stream':
        from .stream_executor import StreamExecutor
        return StreamExecutor()
    if kind != 'single':
        raise StartupError(f'SCARA_EXECUTOR = {kind!r}: expected {" | ".join(EXECUTORS)}')
    return SingleThreadedExecutor()


def run(node_factories: Callable[[], Node] | Sequence[Callable[[], Node]], args=None,
        executor: str = 'stream', intra_process: bool = False) -> int:
    """Init rclpy, build the node (or the nodes, in order), spin them on one executor until
    SIGINT/SIGTERM, shut down cleanly. Returns the exit code: 0 on a clean stop, 2 on a
    start-up error.

    With ``intra_process`` the nodes' own topics are delivered among them directly
    (runtime.intra_process) and over DDS only to outside subscribers.
    """
    factories = [node_factories] if callable(node_factories) else list(node_factories)
    rclpy.init(args=args)
    nodes: list[Node] = []
    try:
        for factory in factories:
            nodes.append(factory())
        if intra_process:
            from .intra_process import connect
            wired = connect(nodes)
            nodes[0].get_logger().info(f'intra-process delivery of {", ".join(wired)}')
        spinner = make_executor(executor)
        for node in nodes:
            spinner.add_node(node)
        spinner.spin()
    except StartupError as error:
        print(f'[ERROR] {error}', file=sys.stderr)
        return 2
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        for node in nodes:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0
