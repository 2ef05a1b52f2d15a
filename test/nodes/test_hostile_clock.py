"""Bad time over DDS: the controller and the reference generator on use_sim_time, with
the test as a hostile /clock publisher. A clock that jumps back clears the controller's
setpoints and watchdog (safe output, said once, then tracking again on fresh data) and
restarts the reference's schedule; a second /clock publisher and stamps from before the
clock's start crash nothing."""
import re
import time

import numpy as np
import pytest
from conftest import CONFIG
from rosgraph_msgs.msg import Clock
from scara_description.core.description import load_description
from scara_interfaces.msg import ControllerState, JointSetpoint
from scara_runtime.messages.stamps import set_stamp
from scara_runtime.qos import STREAM_QOS
from sensor_msgs.msg import JointState

pytestmark = pytest.mark.ros
ROBOT = load_description(str(CONFIG))
NAMES = list(ROBOT.joint_names)
S = 1_000_000_000
SIM = ('-p', 'use_sim_time:=true')


class HostileClock:
    """The test as the simulator: /clock, joint states and setpoints it stamps itself."""

    def __init__(self, ros_client, capture):
        self.node, _ = ros_client
        self.clock = self.node.create_publisher(Clock, '/clock', 10)
        self.states = self.node.create_publisher(JointState, '/hostile/joint_states',
                                                 STREAM_QOS)
        self.setpoints = self.node.create_publisher(JointSetpoint, '/hostile/reference',
                                                    STREAM_QOS)
        self.out = capture({'/hostile/controller_state': ControllerState})
        self.references = capture({'/reference_under_test/reference': JointSetpoint})
        self.out.wait_for_publishers()
        self.references.wait_for_publishers()
        deadline = time.monotonic() + 20.0
        while min(p.get_subscription_count() for p in (self.clock, self.states,
                                                       self.setpoints)) == 0:
            assert time.monotonic() < deadline, 'subscriptions not discovered'
            time.sleep(0.05)

    def at(self, stamp_ns: int) -> None:
        msg = Clock()
        set_stamp(msg.clock, stamp_ns)
        self.clock.publish(msg)
        self.now_ns = stamp_ns
        time.sleep(0.03)  # taken by every node before what follows

    def step(self, stamp_ns: int, setpoint: bool = True, wait: bool = True):
        """Clock, setpoint and joint state at ``stamp_ns``: the controller's answer (None
        without ``wait``)."""
        self.at(stamp_ns)
        q = list(map(float, ROBOT.initial_positions))
        if setpoint:
            msg = JointSetpoint(name=NAMES, position=q, velocity=[0.0] * 4,
                                acceleration=[0.0] * 4)
            set_stamp(msg.header.stamp, stamp_ns)
            self.setpoints.publish(msg)
            time.sleep(0.02)
        before = self.out.count('/hostile/controller_state')
        state = JointState(name=NAMES, position=q, velocity=[0.0] * 4)
        set_stamp(state.header.stamp, stamp_ns)
        self.states.publish(state)
        if not wait:
            return None
        self.out.wait_for('/hostile/controller_state', before + 1, timeout=10.0)
        return self.out.messages('/hostile/controller_state', before)[0][1]


@pytest.fixture(scope='module')
def hostile(ros_client, start_node, capture):
    controller = start_node('scara_control', 'computed_torque_controller', *SIM,
                            namespace='/hostile')
    reference = start_node('scara_control', 'reference_generator', *SIM,
                           namespace='/reference_under_test')
    clock = HostileClock(ros_client, capture)
    # discovery completes on each side in its own time (an answer can be lost while the
    # controller's side has not matched this capture yet, and the reference writes to DDS
    # only once its side has matched the capture): step the clock until the controller
    # answers tracking and a setpoint of the reference has come in
    deadline = time.monotonic() + 30.0
    for k in range(10_000):
        assert time.monotonic() < deadline, \
            'the controller never tracked on this clock, or the reference never was heard'
        clock.step(100 * S + k * 1_000_000, wait=False)
        time.sleep(0.05)
        answers = clock.out.messages('/hostile/controller_state')
        if (answers and answers[-1][1].mode == ControllerState.MODE_TRACKING
                and clock.references.count('/reference_under_test/reference')):
            break
    return clock, controller, reference


def test_a_clock_that_jumps_back_gives_the_safe_output_once_then_tracking(hostile):
    clock, controller, _ = hostile
    # a tick after the fixture's last: a step further on would leave the watchdog more
    # than its timeout of silence (0.1 s, simulated), and its safe output, published at
    # its next timer tick, could come after this step's count on a slow machine
    now = clock.now_ns + 1_000_000
    assert clock.step(now).mode == ControllerState.MODE_TRACKING
    clock.at(50 * S)  # 50 s back
    # the setpoints of the old time are gone: the first state of the new time (its
    # setpoint not in yet) is answered safe, as is any before a fresh setpoint
    first = clock.step(50 * S + 1_000_000, setpoint=False)
    assert first.mode == ControllerState.MODE_SAFE
    assert clock.step(50 * S + 2_000_000).mode == ControllerState.MODE_TRACKING
    log = controller.output()
    assert log.count(f'the clock jumped back by {(now - 50 * S) * 1e-9:.3f}') == 1, \
        log[-2000:]
    assert controller.alive()


def test_the_reference_restarts_its_schedule_where_the_clock_went_back(hostile):
    clock, _, reference = hostile
    topic = '/reference_under_test/reference'

    def seconds(start=0):
        return [m.header.stamp.sec for _, m in clock.references.messages(topic, start)]

    def until(condition, what):  # (delivery takes its time on a loaded machine)
        deadline = time.monotonic() + 10.0
        while not condition():
            assert time.monotonic() < deadline, f'{what}: {seconds()[-5:]}\n' + \
                reference.output()[-2000:]
            time.sleep(0.02)
    clock.at(200 * S)
    clock.at(200 * S + 50_000_000)
    until(lambda: 200 in seconds(), 'no setpoint at 200 s')
    marks = clock.references.count(topic)
    clock.at(20 * S)  # back by 180 s
    clock.at(20 * S + 30_000_000)
    # it ticks on the new time: its newest setpoints are stamped 20 s
    until(lambda: seconds(marks)[-1:] == [20], f'{seconds(marks)[-5:]}: not at 20 s')
    # the jump said is from the clock its schedule last ran at to the one it runs at now:
    # 200 or 200.05 s to 20 or 20.03 s (a loaded core took two /clock messages in one
    # wake: "179.970"), so 180 s give or take 0.05
    jumps = [float(x) for x in re.findall(r'jumped back by ([0-9.]+) s', reference.output())]
    assert any(abs(x - 180.0) <= 0.051 for x in jumps), reference.output()[-2000:]
    assert reference.alive()


def test_two_clocks_and_stamps_from_before_the_start_crash_nothing(hostile, ros_client):
    clock, controller, reference = hostile
    node, _ = ros_client
    other = node.create_publisher(Clock, '/clock', 10)  # a second simulator, say
    for k in range(40):
        msg = Clock()
        set_stamp(msg.clock, (300 if k % 2 else 5) * S + k * 1_000_000)
        (other if k % 2 else clock.clock).publish(msg)
        time.sleep(0.005)
    # a joint state stamped before the clock's start (the clock is at 300 s): old, so safe
    answer = clock.step(300 * S + 100_000_000, setpoint=True)
    state = JointState(name=NAMES, position=list(map(float, ROBOT.initial_positions)),
                       velocity=[0.0] * 4)
    before = clock.out.count('/hostile/controller_state')
    clock.states.publish(state)  # stamp 0: before any clock
    clock.out.wait_for('/hostile/controller_state', before + 1, timeout=10.0)
    old = clock.out.messages('/hostile/controller_state', before)[0][1]
    assert old.mode == ControllerState.MODE_SAFE
    assert answer.mode in (ControllerState.MODE_SAFE, ControllerState.MODE_TRACKING)
    assert np.isfinite(old.commanded_effort).all()
    assert controller.alive() and reference.alive()
    node.destroy_publisher(other)
