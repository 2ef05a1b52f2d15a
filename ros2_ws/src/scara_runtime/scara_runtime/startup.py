"""Starting and stopping the suite's nodes: one process, one or several nodes, one executor.

``run`` is every executable's ``main``: init rclpy, build the node(s), spin until
SIGINT or SIGTERM (runtime.stop_signals: a stop noted, no KeyboardInterrupt, and a
watchdog for a shutdown that hangs), destroy the nodes and shut down. Whatever stops a start (a
parameter file missing, unreadable or malformed, a bad ROS argument, a bad
parameter: StartupError) is said in one line on stderr, naming the file and line
where the value came from, and the process exits 2: no traceback.
"""
from __future__ import annotations

import os
import sys
from typing import Callable, Sequence

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node
from rclpy.utilities import remove_ros_args

from . import stop_signals
from .middleware import use_suite_profile
from .parameter_files import (ParameterFileError, check_readable, params_file_arguments,
                              rcl_error_line, where_set)

EXECUTORS = ('single', 'stream', 'batched', 'events')
#: The batched executor's least interval between wakes (s): 10 messages a topic at 1 kHz.
BATCH = 0.01


class StartupError(RuntimeError):
    """A node cannot start (bad configuration); the message is one line for the user.

    ``parameter`` and ``node`` (its full name), when known, let ``run`` say which
    parameter file and line gave the bad value.
    """

    def __init__(self, message: str, parameter: str | None = None,
                 node: str | None = None) -> None:
        super().__init__(message)
        self.parameter = parameter
        self.node = node


def report(argv: Sequence[str], text: str) -> int:
    """Say why the program cannot start, in one line on stderr; the exit code, 2."""
    program = os.path.basename(argv[0]) if argv else 'scara'
    print(f'[ERROR] {program}: {text}', file=sys.stderr, flush=True)
    return 2


def _located(error: StartupError, files: Sequence[str]) -> str:
    """The error's line, led by ``FILE:LINE`` of the parameter file that set its value."""
    where = (where_set(files, error.node, error.parameter)
             if error.parameter and error.node else None)
    return f'{where}: {error}' if where else str(error)


def plain_arguments(argv: Sequence[str]) -> list[str]:
    """``argv`` without its ROS arguments (rclpy's remove_ros_args, which parses them all,
    parameter files included); StartupError in one line when they are bad."""
    for path in params_file_arguments(argv):
        try:
            check_readable(path)
        except ParameterFileError as error:
            raise StartupError(str(error)) from None
    try:
        return remove_ros_args(list(argv))
    except _rclpy.UnknownROSArgsError as error:  # e.g. --help after --ros-args
        unknown = ' '.join(str(error).strip("[]").replace("'", '').split(', '))
        raise StartupError(f'unknown ROS argument {unknown}: after --ros-args come only ROS '
                           'arguments (-p NAME:=VALUE, -r FROM:=TO, --params-file FILE, '
                           '--log-level LEVEL)') from None
    except _rclpy.RCLError as error:
        raise StartupError(rcl_error_line(error)) from None


def make_executor(kind: str):
    """``single`` (rclpy's SingleThreadedExecutor), ``stream`` (StreamExecutor: stream nodes),
    ``batched`` (a StreamExecutor that wakes at most every BATCH s: the recorder)
    or ``events`` (rclpy.experimental.EventsExecutor; only for measurements, DESIGN §4).
    $SCARA_EXECUTOR overrides ``kind`` (for benchmarks)."""
    kind = os.environ.get('SCARA_EXECUTOR') or kind
    if kind == 'events':
        from rclpy.experimental import EventsExecutor
        return EventsExecutor()
    if kind in ('stream', 'batched'):
        from .stream_executor import StreamExecutor
        return StreamExecutor(batch=BATCH if kind == 'batched' else 0.0)
    if kind != 'single':
        raise StartupError(f'SCARA_EXECUTOR = {kind!r}: expected {" | ".join(EXECUTORS)}')
    return SingleThreadedExecutor()


def run(node_factories: Callable[[], Node] | Sequence[Callable[[], Node]], args=None,
        executor: str = 'stream', intra_process: bool = False,
        joined: Callable[[list[Node]], None] | None = None) -> int:
    """Init rclpy, build the node (or the nodes, in order), spin them on one executor until
    SIGINT/SIGTERM, shut down cleanly. Returns the exit code: 0 on a clean stop, 2 on a
    start-up error, or the highest ``exit_code`` a node sets (the recorder's 1: a bag that
    does not hold everything).

    ``joined(nodes)``, when given, ties the nodes together once they are all built, before
    any is activated (the container's cell: one clock for its simulators).

    With ``intra_process`` the nodes' own topics are delivered among them directly
    (runtime.intra_process) and over DDS only to outside subscribers. Either way a
    volatile publisher writes to DDS only when a subscriber is matched, and writes the
    bytes of runtime.cdr (cheaper than rclpy's conversion of the message object).
    """
    factories = [node_factories] if callable(node_factories) else list(node_factories)
    argv = list(sys.argv if args is None else args)
    files = params_file_arguments(argv)
    use_suite_profile()  # before rclpy.init creates the DDS participant
    stop_signals.install()  # before rclpy.init, whose handlers chain to it
    try:
        plain_arguments(argv)  # every ROS argument and parameter file, checked by rcl
        rclpy.init(args=argv)
    except StartupError as error:
        return report(argv, str(error))
    except _rclpy.RCLError as error:
        return report(argv, rcl_error_line(error))
    if stop_signals.asked():  # before rclpy's handlers were there to shut the context down
        rclpy.try_shutdown()
        return 0
    nodes: list[Node] = []
    try:
        from .clock_setter import lean_time_sources
        from .intra_process import connect
        from .lifecycle import hold_autostart, release_autostart
        hold_autostart()  # a node activates once its process is wired (lifecycle)
        try:
            for factory in factories:
                nodes.append(factory())
            if joined is not None:
                joined(nodes)
            if intra_process:
                wired = connect(nodes)
                nodes[0].get_logger().info(f'intra-process delivery of {", ".join(wired)}')
            else:  # each volatile publisher writes runtime.cdr's bytes, only when matched
                connect(nodes, wire=False)
            lean_time_sources(nodes)  # the /clock subscriptions left (runtime.clock_setter)
        except BaseException:
            release_autostart(start=False)  # a node failed: none of them starts
            raise
        release_autostart()
        apply_realtime(nodes)
        spinner = make_executor(executor)
        if intra_process and hasattr(spinner, 'after_ticks'):
            from .intra_process import deliver_after_ticks
            spinner.after_ticks.append(deliver_after_ticks())
        for node in nodes:
            spinner.add_node(node)
        spinner.spin()
    except StartupError as error:
        return report(argv, _located(error, files))
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except Exception:
        if rclpy.ok():
            raise
        # a SIGINT/SIGTERM while the nodes were being built: rcl refuses what comes next
        # ("context is invalid"); that is a clean stop, not a crash
    finally:
        for node in nodes:
            node.destroy_node()
        rclpy.try_shutdown()
        stop_signals.stopped()
    return max((getattr(node, 'exit_code', 0) for node in nodes), default=0)


def apply_realtime(nodes: Sequence[Node]) -> None:
    """SCHED_FIFO for the process at the highest ``realtime_priority`` its nodes ask
    (runtime.lifecycle declares it), on the wall clock only: in lockstep the loop runs
    flat out, and at real-time priority it spent twice the CPU a tick (measured on the
    processes deployment, 2026-12-18) while holding the cores from every other process.
    Refused by the kernel: a warning, and the nodes run on the normal scheduler."""
    from .realtime import RealtimeError, set_fifo
    from .stream_executor import uses_sim_time
    asked = [n for n in nodes if getattr(n, 'realtime_priority', 0) > 0]
    if not asked:
        return
    node = max(asked, key=lambda n: n.realtime_priority)
    priority, log = node.realtime_priority, node.get_logger()
    if any(uses_sim_time(n) for n in asked):
        log.info(f'realtime_priority {priority} not applied: under use_sim_time the loop '
                 'waits for its answers instead (lockstep), and needs no real-time priority')
        return
    try:
        threads = set_fifo(priority)
    except RealtimeError as error:
        log.warning(f'realtime_priority: {error}; running on the normal scheduler')
        return
    log.info(f'SCHED_FIFO {priority}: the {threads} threads of this process run at '
             'real-time priority (realtime_priority)')


def parameters_of(node_factories: Sequence[Callable[[], Node]], args: Sequence[str]
                  ) -> dict[str, dict]:
    """``{node full name: {parameter: value}}``: what each node ends up with from ``args``
    (parameter files, overrides, its own defaults), by building the nodes without
    spinning them. StartupError (one line) when one cannot start."""
    argv = list(args)
    files = params_file_arguments(argv)
    plain_arguments(argv)
    argv += ['--ros-args', '--log-level', 'warn']  # the nodes' start-up lines are not asked for
    context = rclpy.Context()
    try:
        rclpy.init(args=argv, context=context)
    except _rclpy.RCLError as error:
        raise StartupError(rcl_error_line(error)) from None
    found = {}
    try:
        for factory in node_factories:
            try:
                node = factory(context=context)
            except StartupError as error:
                raise StartupError(_located(error, files)) from None
            names = node.list_parameters([], 0).names
            found[node.get_fully_qualified_name()] = {
                p.name: _plain(p.value) for p in node.get_parameters(sorted(names))}
            node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)
    return found


def _plain(value):
    """A parameter value as YAML writes it (arrays as lists; an unset optional one: null)."""
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    return list(value)
