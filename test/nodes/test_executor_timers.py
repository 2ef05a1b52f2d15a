"""The StreamExecutor's timers on the ROS clock, with real rclpy (in this process): a
canceled timer does not wake the wait each time the clock is set (rcl wakes a wait on a
timer whose next call the clock has passed, and a canceled timer is never called: under
/clock at 1 kHz that was a wake per tick finding nothing to do), and a timer reset
afterwards runs on the ROS clock again."""
import threading
import time

import pytest
import rclpy
from builtin_interfaces.msg import Time
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock
from scara_runtime.stream_executor import PARAMETER_POLL_NS, StreamExecutor

pytestmark = pytest.mark.ros
PERIOD_S = 0.01  # the timer's period, in ROS time
STEP_NS = 1_000_000  # the clock's step: 1 ms, as a 1 kHz simulator sets it


@pytest.fixture
def node():
    context = rclpy.Context()
    rclpy.init(context=context)
    made = rclpy.create_node('timer_probe', context=context, parameter_overrides=[
        Parameter('use_sim_time', Parameter.Type.BOOL, True)])
    yield made
    rclpy.shutdown(context=context)
    made.destroy_node()


def test_a_canceled_timer_does_not_wake_the_executor_and_a_reset_one_runs(node):
    calls = []
    timer = node.create_timer(PERIOD_S, lambda: calls.append(time.monotonic()))
    timer.cancel()
    source = node._time_source  # the clock set here, as the simulator sets its own
    source.detach_node()
    executor = StreamExecutor(poll=0.5)
    executor.add_node(node)
    wakes = []
    handle = executor._handle

    def counted(*args) -> None:
        wakes.append(time.monotonic())
        handle(*args)
    executor._handle = counted
    threading.Thread(target=executor.spin, daemon=True).start()
    ns = 0

    def advance(steps: int) -> None:  # simulated time, one 1 ms step at a time
        nonlocal ns
        for _ in range(steps):
            ns += STEP_NS
            source.clock_callback(Clock(clock=Time(sec=ns // 10**9, nanosec=ns % 10**9)))
            time.sleep(0.0002)

    advance(1)
    time.sleep(0.3)  # the wait sets are built and waiting
    before = len(wakes)
    started = time.monotonic()
    advance(1000)  # 1 s of ROS time: the canceled timer is due 100 times over
    elapsed = time.monotonic() - started
    # the wait's own timeouts alone: one each 50 ms, when the parameter services join
    # it (with the timer waited on: one a step, ~1 000, each wait ending when entered)
    timeouts = elapsed / (PARAMETER_POLL_NS * 1e-9)
    assert len(wakes) - before <= timeouts + 3, f'{len(wakes) - before} wakes in {elapsed} s'
    assert calls == []
    timer.reset()
    time.sleep(0.3)  # the wait thread's next wake (within 50 ms) takes the reset timer in
    advance(1000)
    time.sleep(0.2)
    # every 10 ms of ROS time for 1 s: 100 calls (a wake may serve two periods at once:
    # rcl calls a late timer once)
    assert 50 <= len(calls) <= 101, len(calls)
