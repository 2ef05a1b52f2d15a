"""The managed nodes (scara_runtime.lifecycle) over DDS: every transition a state does not
allow is refused and the node lives on; an inactive node publishes nothing (the
controller holds the arm instead); an activated controller starts from where the arm is;
a failed transition is said and ends in unconfigured; call.sh lifecycle and launch.sh
--no-autostart. The allowed transitions are the ROS 2 managed-node design's table
(design.ros2.org/articles/node_lifecycle.html), written out here, not asked of rcl."""
import subprocess
import time

import numpy as np
import pinocchio as pin
import pytest
from conftest import ROOT
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from lifecycle_msgs.msg import Transition, TransitionEvent
from lifecycle_msgs.srv import ChangeState, GetState
from scara_testing.ros import DrivenClock, service_client, stamp_of
from rosgraph_msgs.msg import Clock
from scara_description.core.description import load_description
from scara_interfaces.msg import ControllerState, JointSetpoint
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from std_srvs.srv import SetBool
from trajectory_msgs.msg import JointTrajectoryPoint

pytestmark = pytest.mark.ros
NS = '/scara'
#: The design's primary states and the transitions each allows (by label).
ALLOWED = {'unconfigured': {'configure', 'shutdown'},
           'inactive': {'cleanup', 'activate', 'shutdown'},
           'active': {'deactivate', 'shutdown'},
           'finalized': set()}
LABELS = ('configure', 'cleanup', 'activate', 'deactivate', 'shutdown')
#: ChangeState by id, as `ros2 lifecycle set` sends it (a shutdown has one id per state).
IDS = {'configure': Transition.TRANSITION_CONFIGURE, 'cleanup': Transition.TRANSITION_CLEANUP,
       'activate': Transition.TRANSITION_ACTIVATE,
       'deactivate': Transition.TRANSITION_DEACTIVATE}
UNMANAGED = ('-p', 'autostart:=false')
#: simulated time in lockstep (the simulator also publishes /clock: clock.publish)
LOCKSTEP = ('-p', 'use_sim_time:=true', '-p', 'lockstep:=true')


@pytest.fixture
def nodes(start_node):
    """start_node, the processes stopped (each cleanly) at the end of the test: the next
    test's nodes have the same names."""
    started = []

    def start(*args):
        started.append(start_node(*args))
        return started[-1]
    yield start
    for node in started:
        assert node.stop() == 0, node.output()[-2000:]


class Lifecycle:
    """ChangeState and GetState of one node, from the test's client."""

    def __init__(self, ros_client, node: str) -> None:
        self.ros_client = ros_client
        self.change_client = service_client(ros_client, ChangeState, f'{node}/change_state')
        self.get_client = service_client(ros_client, GetState, f'{node}/get_state')

    def _call(self, client, request):
        from scara_runtime.services import call
        return call(self.ros_client[1], client, request, 10.0)

    def change(self, label: str = '', ident: int = 0) -> bool:
        request = ChangeState.Request()
        request.transition.label, request.transition.id = label, ident
        return self._call(self.change_client, request).success

    def state(self) -> str:
        return self._call(self.get_client, GetState.Request()).current_state.label


def statuses(rx, name: str) -> list:
    return [s for _, a in rx.messages('/diagnostics') for s in a.status if s.name == name]


def wait_until(condition, timeout: float, what: str) -> None:
    deadline = time.monotonic() + timeout
    while not condition():
        assert time.monotonic() < deadline, what
        time.sleep(0.05)


def test_each_transition_a_state_does_not_allow_is_refused_and_the_node_lives_on(
        nodes, ros_client, capture):
    name = f'{NS}/reference_generator'
    rx = capture({f'{NS}/reference': JointSetpoint, '/diagnostics': DiagnosticArray,
                  f'{name}/transition_event': TransitionEvent}, 'refusals')
    # on simulated time, the test's /clock: what it publishes is judged by the ticks the
    # test lets pass (its /diagnostics run on the steady clock)
    node = nodes('scara_control', 'reference_generator', *UNMANAGED, '-p', 'use_sim_time:=true',
                 '-p', 'diagnostics.period:=0.2')
    clock = DrivenClock(ros_client, start_ns=1_000_000_000)
    clock.wait_for_subscribers(name)
    managed = Lifecycle(ros_client, name)  # (its probe, id 0 with no label, is refused)
    # rcl's transition_event publisher matched with the capture before the first event
    # (volatile: an event before the match is not received)
    deadline = time.monotonic() + 20
    while rx.node.count_publishers(f'{name}/transition_event') == 0:
        assert time.monotonic() < deadline, 'no transition_event publisher'
        time.sleep(0.05)
    time.sleep(1.0)  # (and the writer with the reader: its side of discovery)
    state = managed.state()
    assert state == 'unconfigured'
    for goal in ('configure', 'activate', 'shutdown'):
        # every label and id the state does not allow, and two that do not exist
        for label in LABELS:
            if label not in ALLOWED[state]:
                assert not managed.change(label=label), (state, label)
        for label, ident in IDS.items():
            if label not in ALLOWED[state]:
                assert not managed.change(ident=ident), (state, ident)
        assert not managed.change(label='jump') and not managed.change(ident=99)
        assert managed.state() == state and node.alive()
        if state != 'active':  # an inactive reference publishes nothing, 0.2 s on
            clock.publish(clock.now_ns + 200_000_000)
            time.sleep(0.3)
            assert rx.count(f'{NS}/reference') == 0, state
        assert managed.change(label=goal), (state, goal)
        state = {'configure': 'inactive', 'activate': 'active', 'shutdown': 'finalized'}[goal]
        assert managed.state() == state
        if state == 'active':  # 0.2 s on: 200 setpoints (190: a loss), on the grid from now
            active_at = clock.now_ns
            clock.until(active_at + 200_000_000,
                        lambda: rx.count(f'{NS}/reference') >= 190, what='no setpoints')
            assert stamp_of(rx.messages(f'{NS}/reference')[0][1]) >= active_at
            wait_until(lambda: any(s.level == DiagnosticStatus.OK and s.message == 'active'
                                   for s in statuses(rx, 'reference_generator: lifecycle')),
                       10, 'no lifecycle status OK, active')
    for label in LABELS:  # finalized: nothing is allowed
        assert not managed.change(label=label)
    for ident in (*IDS.values(), Transition.TRANSITION_UNCONFIGURED_SHUTDOWN):
        assert not managed.change(ident=ident)
    assert managed.state() == 'finalized' and node.alive()
    wait_until(lambda: statuses(rx, 'reference_generator: lifecycle')[-1].level ==
               DiagnosticStatus.ERROR, 10, 'finalized is not ERROR on /diagnostics')

    def refused() -> int:  # in the last report (one made during the refusals counts fewer)
        last = statuses(rx, 'reference_generator: lifecycle')[-1]
        return int({v.key: v.value for v in last.values}['refused transitions'])
    # refused: unconfigured 3 labels + 2 ids + 2 unknown, inactive 2 + 1 + 2,
    # active 3 + 3 + 2, finalized 5 + 5; and the probes of service_client (id 0), >= 1
    wait_until(lambda: refused() >= 28, 10, 'refusals not counted on /diagnostics')
    # rcl's transition events: the three transitions asked for, and only those
    goals = [m.goal_state.label for _, m in rx.messages(f'{name}/transition_event')]
    assert goals == ['configuring', 'inactive', 'activating', 'active', 'shuttingdown',
                     'finalized'], goals
    assert 'refused: not allowed from unconfigured (allowed: configure, shutdown)' in \
        node.output()


def gravity(q) -> np.ndarray:
    """g(q), Pinocchio's rnea at rest (the controller's law is the closed form). Only the
    quill carries gravity here: about [0, 0, 0, 0.5 kg * 9.81 m/s^2]."""
    from scara_kinematics.core.pinocchio_model import build_pinocchio_model

    model = build_pinocchio_model(load_description(ROOT / 'config' / 'scara.yaml'))
    data = model.createData()
    return np.array(pin.rnea(model, data, np.array(q), np.zeros(4), np.zeros(4)))


def test_the_inactive_controller_holds_and_an_activated_one_starts_from_where_the_arm_is(
        nodes, ros_client, capture):
    """On simulated time in lockstep (each tick waits for the controller's answer), so that
    every wait below is a number of ticks, whatever the machine's speed: the watchdog,
    which counts simulated time, then never sees a stall."""
    from control_msgs.action import FollowJointTrajectory

    rx = capture({f'{NS}/joint_states': JointState, f'{NS}/effort_command': Float64MultiArray,
                  f'{NS}/controller_state': ControllerState}, 'holding')
    # the arm starts with its quill down (0.15 m), off the sine's path (b4 within [0, 0.04]):
    # activated, the controller holds it there until a trajectory comes
    nodes('scara_dynamics', 'joint_state_simulator', *LOCKSTEP, '-p', 'clock.publish:=true',
          '-p', 'robot.initial_positions:=[0.08, 0.0, 0.0, 0.15]')
    nodes('scara_control', 'reference_generator', *LOCKSTEP)
    controller = nodes('scara_control', 'computed_torque_controller', *LOCKSTEP, *UNMANAGED)
    managed = Lifecycle(ros_client, f'{NS}/computed_torque_controller')

    def ticks(count: int) -> None:
        """Wait until the controller has answered ``count`` more joint states."""
        rx.wait_for(f'{NS}/controller_state', rx.count(f'{NS}/controller_state') + count, 60)

    rx.wait_for(f'{NS}/joint_states', 1)
    time.sleep(0.5)
    # unconfigured: it answers nothing, so the simulation stands at its tick 0
    assert rx.count(f'{NS}/effort_command') == 0
    assert {stamp_of(m) for _, m in rx.messages(f'{NS}/joint_states')} == {0}

    # inactive: the first position it sees is held, at rest, gravity compensated
    assert managed.change('configure')
    ticks(1500)
    states = [m for _, m in rx.messages(f'{NS}/controller_state')]
    # every answer is the hold's (in lockstep no state is ever late for the watchdog)
    holding = [m for m in states if m.mode == ControllerState.MODE_TRACKING]
    assert len(holding) == len(states) >= 1500
    held = np.array(holding[0].reference)
    assert all(np.array_equal(m.reference, held) for m in holding)
    assert all(list(m.reference_velocity) == [0.0] * 4 for m in holding)
    q = np.array(rx.messages(f'{NS}/joint_states')[-1][1].position)
    assert np.abs(q - held).max() < 1e-3
    assert np.abs(np.array(states[-1].commanded_effort) - gravity(q)).max() < 0.05

    # goals are refused while inactive (the probe of action_client too)
    from rclpy.action import ActionClient
    client = ActionClient(ros_client[0], FollowJointTrajectory,
                          f'{NS}/computed_torque_controller/follow_joint_trajectory')
    wait_until(client.server_is_ready, 20, 'no action server')
    goal = FollowJointTrajectory.Goal()
    goal.trajectory.joint_names = ['joint1', 'joint2', 'joint3', 'joint4']
    goal.trajectory.points = [JointTrajectoryPoint(positions=[0.1, 0.1, 0.1, 0.05])]
    goal.trajectory.points[0].time_from_start.sec = 1
    future = client.send_goal_async(goal)
    deadline = time.monotonic() + 10
    while not future.done() and time.monotonic() < deadline:
        ros_client[1].spin_once(timeout_sec=0.05)
    assert future.done() and not future.result().accepted

    # active: the arm is far from the sine reference (its quill down): the same position is
    # held, with no effort step
    before = rx.count(f'{NS}/controller_state')
    assert managed.change('activate')
    ticks(1000)
    states = [m for _, m in rx.messages(f'{NS}/controller_state', before - 20)]
    # (where the arm is now: where it was first seen, give or take its settling)
    assert np.abs(np.array(states[-1].reference) - held).max() < 1e-3
    changes = [k for k in range(1, len(states))  # one at most: at the activation
               if not np.array_equal(states[k].reference, states[k - 1].reference)]
    assert len(changes) <= 1, [(k, list(states[k].reference)) for k in changes]
    assert all(m.mode == ControllerState.MODE_TRACKING for m in states)
    assert np.abs(np.diff([m.commanded_effort for m in states], axis=0)).max() < 0.05

    # a trajectory ends the hold (it starts from the held position); an empty one then
    # hands over to the reference
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from trajectory_msgs.msg import JointTrajectory
    trajectory = ros_client[0].create_publisher(
        JointTrajectory, f'{NS}/trajectory',
        QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
    wait_until(lambda: trajectory.get_subscription_count() > 0, 20, 'no trajectory subscriber')
    target = [0.08, 0.0, 0.0, 0.02]
    point = JointTrajectoryPoint(positions=target)
    point.time_from_start.sec = 1
    trajectory.publish(JointTrajectory(joint_names=goal.trajectory.joint_names, points=[point]))
    ticks(2000)
    assert np.abs(rx.messages(f'{NS}/joint_states')[-1][1].position - np.array(target)).max() \
        < 2e-3
    trajectory.publish(JointTrajectory(joint_names=goal.trajectory.joint_names))
    ticks(1500)
    assert np.abs(rx.messages(f'{NS}/controller_state')[-1][1].error).max() < 1e-2

    # deactivated while the arm follows the sine: it holds where it was, at rest
    assert managed.change('deactivate')
    ticks(1500)
    last = [m for _, m in rx.messages(f'{NS}/controller_state')][-300:]
    held = np.array(last[0].reference)
    assert all(np.array_equal(m.reference, held) for m in last)
    state = rx.messages(f'{NS}/joint_states')[-1][1]
    assert np.abs(np.array(state.position) - held).max() < 2e-3
    assert np.abs(np.array(state.velocity)).max() < 1e-3

    # activated again: held until the sine (periodic, and that position on its path)
    # comes within activation.tolerance of it, then tracked
    before = rx.count(f'{NS}/controller_state')
    assert managed.change('activate')
    wait_until(lambda: 'within activation.tolerance: tracking it' in controller.output(), 60,
               'the reference was never reached')
    ticks(1000)
    states = [m for _, m in rx.messages(f'{NS}/controller_state', before - 20)]
    efforts = np.array([m.commanded_effort for m in states])
    released = next(k for k, m in enumerate(states) if not np.array_equal(m.reference, held))
    # held on through the activation, with no effort step (the 20 states before it are
    # held; the sine may come within the tolerance at once, and the capture's count may
    # lag the activation: the first state after it can be the release)
    assert released >= 20
    assert np.abs(np.diff(efforts[:released], axis=0)).max() < 0.05
    tolerance = np.array([0.005, 0.01, 0.01, 0.005])  # activation.tolerance's default
    assert np.all(np.abs(np.array(states[released].reference) - held) <= tolerance)
    assert np.abs(states[-1].error).max() < 1e-2  # tracking the sine

    # cleaned up: unconfigured again, it answers nothing, and the simulation waits
    assert managed.change('deactivate') and managed.change('cleanup')
    assert managed.state() == 'unconfigured'
    time.sleep(0.3)
    count = rx.count(f'{NS}/effort_command')
    time.sleep(0.5)
    assert rx.count(f'{NS}/effort_command') == count
    assert controller.alive()


def test_the_inactive_simulator_is_paused_and_goes_on_where_it_stopped(
        nodes, ros_client, capture):
    name = f'{NS}/joint_state_simulator'
    rx = capture({f'{NS}/joint_states': JointState, '/clock': Clock}, 'paused')
    nodes('scara_dynamics', 'joint_state_simulator', *UNMANAGED, '-p', 'clock.publish:=true')
    managed = Lifecycle(ros_client, name)
    pause = service_client(ros_client, SetBool, f'{name}/set_pause')
    from scara_runtime.services import call
    answer = call(ros_client[1], pause, SetBool.Request(data=True), 10.0)
    assert not answer.success and 'unconfigured' in answer.message
    assert managed.change('configure')
    answer = call(ros_client[1], pause, SetBool.Request(data=False), 10.0)
    assert not answer.success and 'inactive' in answer.message
    time.sleep(0.5)
    assert rx.count(f'{NS}/joint_states') == 0 and rx.count('/clock') == 0
    assert managed.change('activate')
    rx.wait_for(f'{NS}/joint_states', 300)
    assert managed.change('deactivate')
    time.sleep(0.3)
    stopped = rx.count(f'{NS}/joint_states')
    clocks = rx.count('/clock')
    time.sleep(0.7)
    assert rx.count(f'{NS}/joint_states') == stopped and rx.count('/clock') == clocks
    assert managed.change('activate')
    rx.wait_for(f'{NS}/joint_states', stopped + 100)
    states = [m for _, m in rx.messages(f'{NS}/joint_states')]
    stamps = np.array([stamp_of(m) for m in states])
    # simulated time from its origin, one period a tick, none lost to the pause: the
    # states before and after it are one stream (rate_hz 1000: 1 ms)
    # (a state the capture itself missed, on a loaded machine, shows as a 2 ms step
    # elsewhere; across the pause there is none)
    steps = np.diff(stamps)
    assert steps[stopped - 1] == 1_000_000, steps[stopped - 3:stopped + 2]
    assert np.all(steps % 1_000_000 == 0) and np.mean(steps == 1_000_000) > 0.99
    step = np.abs(np.diff([m.position for m in states], axis=0)).max(axis=1)
    # one tick's motion across the pause, as any other tick's
    assert step[stopped - 1] <= 2 * step[stopped - 10: stopped - 2].max() + 1e-9


def test_a_failed_transition_is_said_and_ends_unconfigured(ros_client, capfd):
    """A node whose configure raises: rclpy alone would say nothing; here the reason is
    logged, rcl goes through ErrorProcessing to unconfigured. A TransitionRefused in
    activate is a FAILURE: the node stays inactive, saying why."""
    from scara_runtime.lifecycle import ManagedNode, TransitionRefused

    class Flaky(ManagedNode):
        def __init__(self, **options):
            super().__init__('flaky_node', **options)
            self.configures = 0

        def configure_node(self):
            self.configures += 1
            if self.configures == 1:
                raise ValueError('the arm is not there yet')

        def activate_node(self):
            raise TransitionRefused('no joint states yet')

    node, executor = ros_client
    flaky = Flaky(context=node.context, parameter_overrides=[])
    executor.add_node(flaky)
    try:
        managed = Lifecycle(ros_client, '/flaky_node')
        assert not managed.change('configure')
        assert managed.state() == 'unconfigured'
        assert managed.change('configure') and managed.state() == 'inactive'
        assert not managed.change('activate')
        assert managed.state() == 'inactive'
        said = capfd.readouterr().err
        assert "configure failed: ValueError('the arm is not there yet')" in said
        assert 'error processing after unconfigured: back to unconfigured' in said
        assert 'activate refused: no joint states yet; still inactive' in said
    finally:
        executor.remove_node(flaky)
        flaky.destroy_node()


def test_launch_no_autostart_waits_for_call_sh_lifecycle(tmp_path, capture):
    """launch.sh --no-autostart: every managed node unconfigured, no joint state on the
    graph; scripts/call.sh lifecycle reads and changes them (a refusal exits 1)."""
    rx = capture({f'{NS}/joint_states': JointState}, 'unmanaged')
    log = open(tmp_path / 'launch.out', 'w+')
    launch = subprocess.Popen([str(ROOT / 'scripts' / 'launch.sh'), '--no-autostart',
                               '--log-dir', str(tmp_path / 'logs')], stdout=log,
                              stderr=subprocess.STDOUT)
    call = ROOT / 'scripts' / 'call.sh'

    def lifecycle(*args):
        return subprocess.run([str(call), '--timeout', '30', 'lifecycle', *args],
                              capture_output=True, text=True, timeout=60)
    try:
        for node in ('joint_state_simulator', 'reference_generator',
                     'computed_torque_controller', 'state_publisher'):
            done = lifecycle(node)
            assert done.returncode == 0 and 'state: unconfigured (id 1)' in done.stdout, done
        refused = lifecycle('joint_state_simulator', 'activate')
        assert refused.returncode == 1 and 'activate: refused' in refused.stdout
        assert rx.count(f'{NS}/joint_states') == 0
        done = lifecycle('/scara/joint_state_simulator', 'configure')
        assert done.returncode == 0 and 'state: inactive (id 2)' in done.stdout, done
        done = lifecycle('joint_state_simulator', 'activate')
        assert done.returncode == 0 and 'state: active (id 3)' in done.stdout, done
        rx.wait_for(f'{NS}/joint_states', 100)
        bad = lifecycle('no such node!')
        assert bad.returncode == 2 and 'expected a node name' in bad.stderr
    finally:
        launch.terminate()
        assert launch.wait(60) == 0
        log.seek(0)
        assert '--no-autostart: the simulator, reference, controller' in log.read()
