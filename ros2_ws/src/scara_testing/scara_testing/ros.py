"""Real ROS 2 for the tests: executables started as processes, a client node over DDS.

No fake rclpy and no mocked middleware: every node test starts the installed
executables (found in the ament index, as ``ros2 run`` finds them) and talks to them over
Fast DDS. scripts/test.sh gives each run its own ROS_DOMAIN_ID on loopback. The tests load
it as a pytest plugin (test/conftest.py); the benches import it.
"""
from __future__ import annotations

import os
import pathlib
import signal
import subprocess
import time

import pytest
from ament_index_python.packages import (PackageNotFoundError, get_package_prefix,
                                         get_package_share_directory)
from scara_runtime.stop_signals import wait_or_abort

#: The suite's default parameter file, as installed (config/scara.yaml of the source tree).
CONFIG = pathlib.Path(get_package_share_directory('scara_description')) / 'config' / 'scara.yaml'
NAMESPACE = '/scara'


def executable(package: str, name: str) -> pathlib.Path:
    """Path of an installed console script (what `ros2 run package name` starts)."""
    try:
        path = pathlib.Path(get_package_prefix(package)) / 'lib' / package / name
    except PackageNotFoundError:
        raise AssertionError(f'package {package} not installed: run scripts/setup.sh') from None
    assert path.exists(), f'{path} not installed: run scripts/setup.sh'
    return path


class NodeProcess:
    """One executable started as its own process; stopped with SIGINT, exit code checked.
    ``env``: variables added to the test's environment for it."""

    def __init__(self, package: str, name: str, *ros_args: str, params_file=CONFIG,
                 namespace: str = NAMESPACE, log_dir: pathlib.Path | None = None,
                 arguments=(), env: dict | None = None):
        args = [str(executable(package, name)), *arguments, '--ros-args']
        if params_file is not None:  # first, so later --params-file override it
            args += ['--params-file', str(params_file)]
        if namespace:
            args += ['-r', f'__ns:={namespace}']
        args += list(ros_args)
        self.name = name
        stamp = time.monotonic_ns()
        self.log_path = (log_dir or pathlib.Path('/tmp')) / f'{name}-{stamp}.log'
        self._log = open(self.log_path, 'w+b')
        # faulthandler on: a process that does not stop is sent SIGABRT before SIGKILL, and
        # its log ends with every thread's Python stack (runtime.stop_signals)
        self.process = subprocess.Popen(args, stdout=self._log, stderr=subprocess.STDOUT,
                                        env={**os.environ, 'PYTHONFAULTHANDLER': '1',
                                             **(env or {})})

    def alive(self) -> bool:
        return self.process.poll() is None

    def output(self) -> str:
        if not self._log.closed:
            self._log.flush()
        return self.log_path.read_text(errors='replace')

    def stop(self, sig: int = signal.SIGINT, timeout: float = 10.0) -> int:
        """Send ``sig`` and wait; after ``timeout`` SIGABRT (the threads' stacks into the
        log), then SIGKILL. Returns the exit code."""
        if self.alive():
            self.process.send_signal(sig)
            wait_or_abort(self.process, timeout)
        self._log.close()
        return self.process.returncode


@pytest.fixture(scope='module')
def ros_client():
    """An rclpy context, node and executor in the test process, shut down after."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node(f'test_client_{os.getpid()}', context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    yield node, executor
    executor.shutdown()
    node.destroy_node()
    rclpy.shutdown(context=context)


def _answered(executor, send, deadline: float, what: str, forget=None):
    """The result of ``send()``'s future, sent again after 1 s without an answer (a
    response lost to the discovery race of service_client); ``forget(future)`` drops a
    lost one. ServiceTimeout naming ``what`` once ``deadline`` (monotonic) has passed."""
    from scara_runtime.services import ServiceTimeout

    while True:
        future = send()
        wait = min(time.monotonic() + 1.0, deadline)
        while not future.done() and time.monotonic() < wait:
            executor.spin_once(timeout_sec=0.02)
        if future.done():
            return future.result()
        if forget is not None:
            forget(future)
        if time.monotonic() >= deadline:
            raise ServiceTimeout(f'{what} answered nothing in time')


def service_client(ros_client, service_type, name: str, timeout: float = 20.0):
    """A client of ``name`` on the test node, returned once the service has answered it.

    Discovered is not enough: the server's rmw_fastrtps drops a response when it has not
    yet matched this client's response reader within the writer's max_blocking_time
    (100 ms; rclpy logs "failed to send response (timeout)"), and on a loaded machine
    discovery can take longer than that. So the type's default request, which every
    service the tests call answers or refuses without a side effect, is sent until an
    answer comes back (a lost one is given up after 1 s)."""
    from scara_runtime.services import wait_for_service

    node, executor = ros_client
    client = node.create_client(service_type, name)
    deadline = time.monotonic() + timeout
    wait_for_service(executor, client, timeout)
    _answered(executor, lambda: client.call_async(service_type.Request()), deadline,
              f'service {name}', client.remove_pending_request)
    return client


def action_client(ros_client, action_type, name: str, probe, timeout: float = 30.0):
    """An ActionClient of ``name`` on the test node, returned once the server has answered
    it on each of its three services: goal, result and cancel (the discovery race of
    service_client, three times). ``probe`` is a goal the server refuses or aborts at
    once, leaving the arm as it is; it is sent, its result asked for and its cancel
    requested, each again after 1 s without an answer."""
    from rclpy.action import ActionClient

    node, executor = ros_client
    client = ActionClient(node, action_type, name)
    deadline = time.monotonic() + timeout
    while not client.server_is_ready():
        assert time.monotonic() < deadline, f'no action server {name} after {timeout} s'
        executor.spin_once(timeout_sec=0.05)
    what = f'action {name}'
    handle = _answered(executor, lambda: client.send_goal_async(probe), deadline, what)
    if handle.accepted:
        _answered(executor, handle.get_result_async, deadline, what)
        _answered(executor, handle.cancel_goal_async, deadline, what)
    return client


@pytest.fixture(scope='module')
def start_node(tmp_path_factory):
    """Start installed executables; at teardown each must stop cleanly on SIGINT."""
    started: list[NodeProcess] = []
    log_dir = tmp_path_factory.mktemp('node-logs')

    def start(package: str, name: str, *ros_args: str, **kwargs) -> NodeProcess:
        node = NodeProcess(package, name, *ros_args, log_dir=log_dir, **kwargs)
        started.append(node)
        return node

    yield start
    failures = []
    for node in started:
        was_alive = node.alive()
        code = node.stop()
        if was_alive and code != 0:
            failures.append(f'{node.name} exited {code} on SIGINT:\n{node.output()[-6000:]}')
    assert not failures, '\n'.join(failures)


class Capture:
    """Raw subscriptions in their own context, spun by a StreamExecutor on a thread.

    Keeps (receive time ns, serialized bytes) per topic without deserializing, so
    the test process keeps up with 1 kHz streams; ``messages`` decodes on demand. The
    receive time is rmw's (the system clock's ns when the message came).
    The topics of ``latched`` are subscribed transient-local (a latched message published
    before this capture matched its publisher still comes). With ``source_time`` the time
    kept is the writer's: the DDS source timestamp, when it was published.
    """

    #: The least time between two wakes of the capture's executor (s).
    BATCH = 0.005

    def __init__(self, topics: dict, name: str = 'capture', latched=(), source_time=False):
        import threading

        import rclpy
        from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
        from scara_runtime.stream_executor import StreamExecutor

        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node(f'{name}_{os.getpid()}', context=self.context)
        self.types = dict(topics)
        self.raw = {topic: [] for topic in topics}
        for topic, msg_type in topics.items():
            store = self.raw[topic]
            stamp = 'source_timestamp' if source_time else 'received_timestamp'

            def keep(data, info, store=store, stamp=stamp):
                store.append((info[stamp], data))
            self.node.create_subscription(
                msg_type, topic, keep,
                QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                           durability=(DurabilityPolicy.TRANSIENT_LOCAL if topic in latched
                                       else DurabilityPolicy.VOLATILE)), raw=True)
        # woken at most every BATCH s (each wake takes every message that came): a 1 kHz
        # stream costs this process 1 / BATCH wakes a second, not a thousand; the times
        # kept are rmw's, so they do not depend on when the wake came
        executor = StreamExecutor(poll=0.05, batch=self.BATCH)
        executor.add_node(self.node)
        self.thread = threading.Thread(target=executor.spin, daemon=True)
        self.thread.start()

    def wait_for_publishers(self, timeout: float = 20.0) -> None:
        deadline = time.monotonic() + timeout
        for topic in self.types:
            while self.node.count_publishers(topic) == 0:
                assert time.monotonic() < deadline, f'no publisher of {topic} discovered'
                time.sleep(0.05)

    def count(self, topic: str) -> int:
        return len(self.raw[topic])

    def wait_for(self, topic: str, count: int, timeout: float = 20.0) -> None:
        deadline = time.monotonic() + timeout
        while len(self.raw[topic]) < count:
            assert time.monotonic() < deadline, (
                f'{topic}: {len(self.raw[topic])} of {count} messages after {timeout} s')
            time.sleep(0.01)

    def messages(self, topic: str, start: int = 0) -> list:
        """[(receive ns, message)] from index ``start``, deserialized."""
        from rclpy.serialization import deserialize_message

        msg_type = self.types[topic]
        return [(t, deserialize_message(data, msg_type)) for t, data in self.raw[topic][start:]]

    def close(self) -> None:
        import rclpy

        rclpy.shutdown(context=self.context)
        self.thread.join(5.0)
        self.node.destroy_node()


@pytest.fixture(scope='module')
def capture():
    """Capture(topics) factory; every capture is closed at the end of the module."""
    made: list[Capture] = []

    def make(topics: dict, name: str = 'capture', latched=()) -> Capture:
        made.append(Capture(topics, name, latched))
        return made[-1]

    yield make
    for item in made:
        item.close()


class DrivenClock:
    """The test as the ROS clock of nodes on ``use_sim_time``: it publishes /clock and
    moves it only when told, so what the nodes do is counted in simulated time, which a
    loaded machine slows but never skips.

    rclpy's time source subscribes /clock best effort with depth 1: a clock message may be
    lost, never queued. ``until`` therefore publishes the same instant again until what it
    waits for has happened; publishing an instant twice moves nothing.
    """

    def __init__(self, ros_client, start_ns: int = 0) -> None:
        from rosgraph_msgs.msg import Clock

        self.node, _ = ros_client
        self.msg_type = Clock
        self.publisher = self.node.create_publisher(Clock, '/clock', 10)
        self.now_ns = int(start_ns)

    def wait_for_subscribers(self, *nodes: str, timeout: float = 20.0) -> None:
        """Until each of ``nodes`` (full names, '/ns/name') subscribes /clock."""
        deadline = time.monotonic() + timeout
        while True:
            subscribed = {'/'.join((info.node_namespace.rstrip('/'), info.node_name))
                          for info in self.node.get_subscriptions_info_by_topic('/clock')}
            missing = sorted(set(nodes) - subscribed)
            if not missing:
                return
            assert time.monotonic() < deadline, (
                f'/clock: {", ".join(missing)} not subscribed after {timeout} s')
            time.sleep(0.05)

    def publish(self, stamp_ns: int) -> None:
        from scara_runtime.messages.stamps import set_stamp

        msg = self.msg_type()
        set_stamp(msg.clock, int(stamp_ns))
        self.publisher.publish(msg)
        self.now_ns = int(stamp_ns)

    def run(self, to_ns: int, step_ns: int, done, timeout: float = 20.0, what: str = '') -> None:
        """Move the clock to ``to_ns`` in steps of ``step_ns`` (a timer on ROS time fires
        once for a jump of many periods), then as ``until``."""
        t = self.now_ns
        while t + step_ns < to_ns:
            t += step_ns
            self.publish(t)
            time.sleep(0.002)
        self.until(to_ns, done, timeout, what)

    def until(self, stamp_ns: int, done, timeout: float = 20.0, what: str = '') -> None:
        """Set the clock to ``stamp_ns`` and publish it again every 20 ms until ``done()``."""
        deadline = time.monotonic() + timeout
        while True:
            self.publish(stamp_ns)
            settle = time.monotonic() + 0.02
            while time.monotonic() < settle:
                if done():
                    return
                time.sleep(0.002)
            assert time.monotonic() < deadline, (
                f'at {stamp_ns * 1e-9:.3f} s of simulated time, after {timeout} s: '
                f'{what or "not done"}')


def stamp_of(msg) -> int:
    """header.stamp in integer nanoseconds."""
    from scara_runtime.messages.stamps import stamp_ns

    return stamp_ns(msg.header.stamp)


def set_parameters(ros_client, node: str, values: dict, timeout: float = 20.0) -> list:
    """Set parameters of the running ``node`` (full name) through its SetParameters
    service, as ``ros2 param set`` does; returns one SetParametersResult per value."""
    from rcl_interfaces.srv import SetParameters
    from rclpy.parameter import Parameter
    from scara_runtime.services import call

    client = service_client(ros_client, SetParameters, f'{node}/set_parameters', timeout)
    request = SetParameters.Request(parameters=[
        Parameter(name, value=value).to_parameter_msg() for name, value in values.items()])
    _, executor = ros_client
    return list(call(executor, client, request, timeout).results)
