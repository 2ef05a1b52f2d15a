"""follow_joint_trajectory over DDS, with rclpy's ActionClient, against the running
computed-torque controller (simulator, reference and controller in one container, as
scripts/launch.sh runs them, in lockstep on the simulator's clock: a stall of the
machine only slows the simulation): goal checks and their result codes, execution
with feedback, path and goal tolerances, cancel, preemption."""
import math
import pathlib
import signal
import subprocess
import time

import numpy as np
import pytest
from builtin_interfaces.msg import Duration
from control_msgs.action import FollowJointTrajectory
from control_msgs.msg import JointComponentTolerance, JointTolerance
from conftest import CONFIG
from scara_bringup.suite import PACKAGE_OF
from scara_interfaces.msg import ControllerState
from scara_testing.ros import action_client, stamp_of
from scara_description.core.description import load_description
from scara_runtime.messages.stamps import set_stamp
from scara_runtime.qos import STREAM_QOS
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import (JointTrajectory, JointTrajectoryPoint, MultiDOFJointTrajectory,
                                 MultiDOFJointTrajectoryPoint)

pytestmark = pytest.mark.ros
ROBOT = load_description(str(CONFIG))
NAMES = list(ROBOT.joint_names)
Result = FollowJointTrajectory.Result
ABORTED, CANCELED, SUCCEEDED = 6, 5, 4  # action_msgs/GoalStatus
ACTION = '/scara/computed_torque_controller/follow_joint_trajectory'


def spin_until(executor, done, timeout: float, what: str) -> None:
    deadline = time.monotonic() + timeout
    while not done():
        assert time.monotonic() < deadline, f'{what} after {timeout} s'
        executor.spin_once(timeout_sec=0.02)


class Arm:
    """The action client, and the joint states the simulator publishes."""

    def __init__(self, ros_client, capture):
        self.node, self.executor = ros_client
        self.client = action_client(ros_client, FollowJointTrajectory, ACTION, PROBE)
        self.states = capture({'/scara/joint_states': JointState,
                               '/scara/controller_state': ControllerState}, 'fjt')
        self.states.wait_for('/scara/joint_states', 100)
        self.trajectories = self.node.create_publisher(JointTrajectory, '/scara/trajectory',
                                                       STREAM_QOS)

    def settle(self, seconds: float) -> None:
        """Until ``seconds`` of simulated time have passed (counted in 1 ms joint states)."""
        self.states.wait_for('/scara/joint_states', self.states.count('/scara/joint_states')
                             + int(seconds * 1000), timeout=30.0 + 10 * seconds)

    def latest(self) -> JointState:
        count = self.states.count('/scara/joint_states')
        return self.states.messages('/scara/joint_states', count - 1)[-1][1]

    def latest_from(self, stamp: int, timeout: float = 30.0) -> JointState:
        """The newest joint state once the capture holds one stamped ``stamp`` (simulated
        ns) or later: on a loaded machine the capture may lag the action's answers."""
        deadline = time.monotonic() + timeout
        while stamp_of(latest := self.latest()) < stamp:
            assert time.monotonic() < deadline, (stamp, stamp_of(latest))
            time.sleep(0.02)
        return latest

    def send(self, goal, feedback=None):
        future = self.client.send_goal_async(goal, feedback_callback=feedback)
        spin_until(self.executor, future.done, 10.0, 'no goal response')
        handle = future.result()
        assert handle.accepted
        return handle

    def result(self, handle, timeout: float = 20.0):
        future = handle.get_result_async()
        spin_until(self.executor, future.done, timeout, 'no result')
        return future.result()

    def run(self, goal, timeout: float = 20.0):
        return self.result(self.send(goal), timeout)


@pytest.fixture(scope='module')
def arm(ros_client, start_node, capture):
    start_node('scara_bringup', 'scara_container', '-p', 'use_sim_time:=true',
               '-p', 'clock.publish:=true', '-p', 'lockstep:=true',
               arguments=['--nodes', 'reference,simulator,controller'])
    return Arm(ros_client, capture)


def point(t: float, q, qd=None) -> JointTrajectoryPoint:
    msg = JointTrajectoryPoint(positions=[float(v) for v in q])
    if qd is not None:
        msg.velocities = [float(v) for v in qd]
    msg.time_from_start = Duration(sec=int(t), nanosec=int(round((t % 1) * 1e9)))
    return msg


def goal_of(points, names=NAMES, **fields) -> FollowJointTrajectory.Goal:
    goal = FollowJointTrajectory.Goal(**fields)
    goal.trajectory.joint_names = list(names)
    goal.trajectory.points = list(points)
    return goal


# aborted at once (INVALID_GOAL: not finite), the arm untouched: action_client's probe
PROBE = goal_of([point(1.0, [0.1, math.nan, 0.0, 0.05])])


def tolerances(position: float):
    return [JointTolerance(name=n, position=position) for n in NAMES]


WAYPOINTS = [(1.0, [0.12, 0.3, -0.2, 0.05]), (2.0, [0.2, 0.5, -0.5, 0.1]),
             (3.0, [0.15, 0.2, 0.1, 0.06])]


def test_a_three_point_goal_succeeds_with_feedback(arm):
    feedback = []
    goal = goal_of([point(t, q) for t, q in WAYPOINTS], goal_tolerance=tolerances(1e-3),
                   goal_time_tolerance=Duration(sec=2))
    result = arm.result(arm.send(goal, lambda msg: feedback.append(msg.feedback)))
    assert result.status == SUCCEEDED, result.result.error_string
    assert result.result.error_code == Result.SUCCESSFUL
    assert 'reached: final position error' in result.result.error_string
    # the goal tolerance held when it succeeded: the arm is at the last point, and stays
    # (judged 0.2 s after the last feedback, sent at 20 Hz until the goal ended: the
    # capture once lagged the result, its newest state still on the way there)
    assert feedback
    ended = max(stamp_of(f) for f in feedback) + 200_000_000
    np.testing.assert_allclose(arm.latest_from(ended).position, WAYPOINTS[-1][1], atol=1e-3)
    # feedback at 20 Hz of the joint states' time over the 3 s (action_monitor_rate: one a
    # 50 ms, on the 1 ms grid of their stamps, however fast the machine ran the lockstep
    # loop), each with error = desired - actual
    assert len(feedback) >= 3.0 / 0.05 - 1, len(feedback)
    steps = np.diff([stamp_of(f) for f in feedback])
    assert np.all(steps == 50_000_000), np.unique(steps)
    for msg in feedback:
        assert list(msg.joint_names) == NAMES
        np.testing.assert_allclose(msg.error.positions, np.subtract(msg.desired.positions,
                                                                    msg.actual.positions),
                                   atol=1e-12)


def test_the_actions_hidden_topics_are_recorded_when_asked_and_read_back(arm, tmp_path):
    """bag_recorder --include-hidden-topics records the action's feedback: its type,
    control_msgs/action/FollowJointTrajectory_FeedbackMessage, has no .msg file; its
    schema is built from the .action file. A second reader, rosbags, parses that schema
    and decodes every recorded feedback to the values rclpy's own type support reads
    from the same bytes."""
    from rclpy.serialization import deserialize_message
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import Stores, get_typestore, get_types_from_msg
    from scara_testing.ros import NodeProcess

    bag = tmp_path / 'bag'
    recorder = NodeProcess('scara_runtime', 'bag_recorder', params_file=None,
                           log_dir=tmp_path, arguments=[str(bag), '--include-hidden-topics'])
    topic = f'{ACTION}/_action/feedback'
    try:
        deadline = time.monotonic() + 20.0
        while f'recording {topic}' not in recorder.output():
            assert time.monotonic() < deadline, recorder.output()
            time.sleep(0.1)
        goal = goal_of([point(t, q) for t, q in WAYPOINTS[:1]],
                       goal_time_tolerance=Duration(sec=2))
        # The recorder's subscription is made, but the server may not have matched it
        # yet: a first goal lets it, and the second goal's feedback is counted.
        assert arm.run(goal).status == SUCCEEDED
        handle = arm.send(goal)
        assert arm.result(handle).status == SUCCEEDED
    finally:
        assert recorder.stop() == 0, recorder.output()
    store = get_typestore(Stores.EMPTY)
    with Reader(bag) as reader:
        [connection] = [c for c in reader.connections if c.topic == topic]
        assert connection.msgtype == 'control_msgs/action/FollowJointTrajectory_FeedbackMessage'
        store.register(get_types_from_msg(connection.msgdef.data, connection.msgtype))
        raws = [raw for _, _, raw in reader.messages([connection])]
    second = bytes(handle.goal_id.uuid)
    counted = [raw for raw in raws if bytes(deserialize_message(
        raw, FollowJointTrajectory.Impl.FeedbackMessage).goal_id.uuid) == second]
    assert len(counted) >= 15, len(counted)  # 20 Hz over the second 1 s goal
    for raw in raws:
        theirs = store.deserialize_cdr(raw, connection.msgtype)
        ours = deserialize_message(raw, FollowJointTrajectory.Impl.FeedbackMessage)
        assert bytes(theirs.goal_id.uuid) == bytes(ours.goal_id.uuid)
        assert list(theirs.feedback.joint_names) == list(ours.feedback.joint_names) == NAMES
        for field in ('desired', 'actual', 'error'):
            assert list(getattr(theirs.feedback, field).positions) == list(
                getattr(ours.feedback, field).positions)


def _shifted(names):
    return goal_of([point(1.0, [0.1, 0.2, 0.0, 0.05])], names=names)


@pytest.mark.parametrize('goal, code, words', [
    (_shifted(['joint1', 'joint2', 'joint3', 'elbow']), Result.INVALID_JOINTS,
     "unknown ['elbow']"),
    (goal_of([point(1.0, [0.1, 0.2, 0.0])], names=NAMES[:3]), Result.INVALID_JOINTS,
     "missing ['joint4']"),
    (_shifted(['joint1', 'joint2', 'joint2', 'joint4']), Result.INVALID_JOINTS,
     "['joint2'] appear more than once"),
    (goal_of([]), Result.INVALID_GOAL, 'no points'),
    (goal_of([point(1.0, [0.1, 0.2, 0.0, 0.05]), point(1.0, [0.1, 0.3, 0.0, 0.05])]),
     Result.INVALID_GOAL, 'increase strictly'),
    (goal_of([point(1.0, [0.1, 0.2, 0.0])]), Result.INVALID_GOAL,
     'points[0].positions has 3 values for 4 joints'),
    (goal_of([point(1.0, [0.1, math.nan, 0.0, 0.05])]), Result.INVALID_GOAL, 'is not finite'),
    (goal_of([point(1.0, [0.1, 0.2, 0.0, 0.3])]), Result.INVALID_GOAL,
     'points[0] joint4 = 0.3 outside the limits [0, 0.2]'),
    (goal_of([point(1.0, [0.1, 0.2, 0.0, 0.05], [0.0, 3.5, 0.0, 0.0])]), Result.INVALID_GOAL,
     'joint2 velocity 3.5 beyond the limit 3'),
    (goal_of([point(1.0, [0.1, 0.2, 0.0, 0.05])],
             multi_dof_trajectory=MultiDOFJointTrajectory(
                 joint_names=['base'], points=[MultiDOFJointTrajectoryPoint()])),
     Result.INVALID_GOAL, 'no multi-DOF joints'),
    (goal_of([point(1.0, [0.1, 0.2, 0.0, 0.05])],
             component_path_tolerance=[JointComponentTolerance(joint_name='joint1')]),
     Result.INVALID_GOAL, 'component_path_tolerance'),
    (goal_of([point(1.0, [0.1, 0.2, 0.0, 0.05])], path_tolerance=[
        JointTolerance(name='wrist', position=0.1)]), Result.INVALID_JOINTS,
     "path_tolerance names unknown joint 'wrist'"),
])
def test_a_bad_goal_is_aborted_with_its_code_and_reason(arm, goal, code, words):
    result = arm.run(goal)
    assert result.status == ABORTED
    assert result.result.error_code == code, result.result.error_string
    assert words in result.result.error_string, result.result.error_string


def test_an_old_header_stamp_is_refused(arm):
    goal = goal_of([point(1.0, [0.1, 0.2, 0.0, 0.05])])
    # 5 s ago on the arm's clock (simulated: the joint states' stamps, from 0)
    while stamp_of(arm.latest()) < 6_000_000_000:
        arm.settle(0.5)
    set_stamp(goal.trajectory.header.stamp, stamp_of(arm.latest()) - 5_000_000_000)
    result = arm.run(goal)
    assert result.status == ABORTED
    assert result.result.error_code == Result.OLD_HEADER_TIMESTAMP
    assert 's in the past (tolerance 0.5 s' in result.result.error_string


def _held(arm, seconds: float = 1.0):
    """Joint states over ``seconds``, as an (n, 4) array of positions and velocities."""
    start = arm.states.count('/scara/joint_states')
    arm.states.wait_for('/scara/joint_states', start + int(seconds * 1000), timeout=30.0)
    msgs = [m for _, m in arm.states.messages('/scara/joint_states', start)]
    return np.array([m.position for m in msgs]), np.array([m.velocity for m in msgs])


def test_a_path_tolerance_violation_aborts_and_the_arm_holds(arm):
    # 0.4 rad of theta2 in 0.2 s with a linear spline: the first period's error exceeds
    # 1e-6 at once
    start = np.array(arm.latest().position)
    target = start + [0.0, 0.4, 0.0, 0.0]
    result = arm.run(goal_of([point(0.2, target)], path_tolerance=tolerances(1e-6)))
    assert result.status == ABORTED
    assert result.result.error_code == Result.PATH_TOLERANCE_VIOLATED
    assert 'position error' in result.result.error_string
    assert 'beyond the path tolerance 1e-06' in result.result.error_string
    arm.settle(0.5)  # it comes to rest where it was
    q, qd = _held(arm)
    assert np.abs(qd[-100:]).max() < 1e-3
    assert np.ptp(q[-100:], axis=0).max() < 1e-3


def test_the_path_tolerance_parameter_applies_to_the_next_goal(arm, ros_client):
    from scara_testing.ros import set_parameters

    controller = '/scara/computed_torque_controller'
    result, = set_parameters(ros_client, controller, {'constraints.joint2.trajectory': 1e-6})
    assert result.successful, result.reason
    try:
        start = np.array(arm.latest().position)
        result = arm.run(goal_of([point(0.2, start + [0.0, 0.4, 0.0, 0.0])]))  # no tolerances
        assert result.result.error_code == Result.PATH_TOLERANCE_VIOLATED
        assert result.result.error_string.startswith('joint2 position error')
    finally:
        set_parameters(ros_client, controller, {'constraints.joint2.trajectory': 0.0})
    arm.settle(0.5)


def test_a_goal_tolerance_missed_after_goal_time_aborts(arm):
    q = np.array(arm.latest().position) + [0.05, 0.2, -0.2, 0.02]
    goal = goal_of([point(0.5, q)], goal_tolerance=tolerances(1e-12),
                   goal_time_tolerance=Duration(nanosec=200_000_000))
    result = arm.run(goal)
    assert result.status == ABORTED
    assert result.result.error_code == Result.GOAL_TOLERANCE_VIOLATED
    assert 'after the end (goal_time_tolerance 0.2 s)' in result.result.error_string


def test_a_cancelled_goal_holds_where_it_was_cancelled(arm):
    start = np.array(arm.latest().position)
    goal = goal_of([point(4.0, start + [0.2, 1.0, -1.0, 0.1])])
    handle = arm.send(goal)
    arm.settle(1.5)  # moving at about 0.25 rad/s on theta2 by now
    before = arm.states.count('/scara/joint_states')
    cancel = handle.cancel_goal_async()
    spin_until(arm.executor, cancel.done, 10.0, 'no cancel response')
    result = arm.result(handle)
    assert result.status == CANCELED
    assert result.result.error_code == Result.SUCCESSFUL
    assert 'canceled' in result.result.error_string
    arm.settle(0.5)
    q, qd = _held(arm)
    assert np.abs(qd[-100:]).max() < 1e-3  # at rest
    # the position it holds is a joint state measured while the cancel was under way
    states = arm.states.messages('/scara/controller_state',
                                 arm.states.count('/scara/controller_state') - 1)
    hold = np.array(states[-1][1].reference)
    during = [np.array(m.position)
              for _, m in arm.states.messages('/scara/joint_states', before - 50)]
    assert min(np.abs(p - hold).max() for p in during) < 1e-12
    assert np.abs(q[-100:] - hold).max() < 1e-3  # and it stays within 1e-3 of it


def test_a_new_goal_preempts_the_active_one(arm):
    start = np.array(arm.latest().position)
    first = arm.send(goal_of([point(4.0, start + [0.1, 0.5, 0.5, 0.05])]))
    arm.settle(0.3)
    second = arm.send(goal_of([point(1.0, start)], goal_tolerance=tolerances(1e-3),
                              goal_time_tolerance=Duration(sec=2)))
    result = arm.result(first)
    assert result.status == ABORTED and 'preempted by a new goal' in result.result.error_string
    result = arm.result(second)
    assert result.status == SUCCEEDED, result.result.error_string


def test_a_trajectory_message_preempts_the_active_goal(arm):
    start = np.array(arm.latest().position)
    handle = arm.send(goal_of([point(4.0, start + [0.1, 0.5, 0.5, 0.05])]))
    arm.settle(0.3)
    message = JointTrajectory(joint_names=NAMES, points=[point(1.0, start)])
    arm.trajectories.publish(message)
    result = arm.result(handle)
    assert result.status == ABORTED
    assert 'preempted by a trajectory message' in result.result.error_string
    # the message's trajectory then runs: back at the start after its 1 s
    arm.settle(1.5)
    np.testing.assert_allclose(arm.latest().position, start, atol=1e-3)
    assert stamp_of(arm.latest()) > 0


def test_the_processes_deployment_serves_the_action_too(ros_client, start_node):
    # the controller in a process of its own, on the suite's executor as in the container;
    # in lockstep on the simulator's /clock, as the container above (a loaded machine's
    # stall of one process only slows the simulation)
    nodes = []
    for name in ('reference_generator', 'joint_state_simulator', 'computed_torque_controller'):
        clocked = ('-p', 'clock.publish:=true', '-p', 'lockstep:=true') \
            if name == 'joint_state_simulator' else ()
        nodes.append(start_node(PACKAGE_OF[name], name, '-p', 'use_sim_time:=true', *clocked,
                                namespace='/fjt_processes'))
    node, executor = ros_client
    client = action_client(ros_client, FollowJointTrajectory,
                           '/fjt_processes/computed_torque_controller/follow_joint_trajectory',
                           PROBE)
    # one point: what this deployment adds is the action's way over DDS, not the path
    goal = goal_of([point(t, q) for t, q in WAYPOINTS[:1]], goal_tolerance=tolerances(1e-3),
                   goal_time_tolerance=Duration(sec=2))
    sent = client.send_goal_async(goal)
    spin_until(executor, sent.done, 10.0, 'no goal response')
    result = sent.result().get_result_async()
    # (lockstep over DDS, three processes a tick, on a loaded machine: up to twenty times
    # slower than real time, 48 s of wall time for a 2 s goal in a run of the suite)
    spin_until(executor, result.done, 90.0, 'no result')
    assert result.result().status == SUCCEEDED, result.result().result.error_string
    # stopped now, not at the module's end: three processes in lockstep over DDS are most of
    # a core, which the module's last tests do not need
    for node in nodes:
        assert node.stop() == 0, node.output()[-6000:]


CALL = [str(p) for p in (pathlib.Path(__file__).resolve().parents[2] / 'scripts' / 'call.sh',)]


def test_call_sh_sends_a_goal_prints_feedback_and_exits_on_its_result(arm):
    start = np.array(arm.latest().position)
    waypoint = start + [0.02, 0.1, -0.1, 0.01]
    result = subprocess.run(
        [*CALL, 'trajectory', '--point', '1.0', *map(str, waypoint), '--goal-tolerance',
         '1e-3', '--goal-time', '2'], capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stdout + result.stderr
    # 20 Hz over the 1 s goal; the first ones can go out before call.sh's feedback
    # subscription is matched (discovery on a loaded machine): a few are enough
    assert result.stdout.count('feedback: desired') >= 3
    assert 'status: SUCCEEDED' in result.stdout and 'error_code: 0 (SUCCESSFUL)' in (
        result.stdout)
    bad = subprocess.run([*CALL, 'trajectory', '--point', '1.0', '0.1', '0', '0', '0.3'],
                         capture_output=True, text=True, timeout=60)
    assert bad.returncode == 1 and 'error_code: -1 (INVALID_GOAL)' in bad.stdout, bad.stdout


def test_ctrl_c_in_call_sh_cancels_the_goal(arm):
    start = np.array(arm.latest().position)
    process = subprocess.Popen(
        [*CALL, 'trajectory', '--point', '5.0', *map(str, start + [0.1, 0.5, 0.5, 0.05])],
        stdout=subprocess.PIPE, text=True)
    assert 'feedback' in process.stdout.readline()  # the goal is executing
    process.send_signal(signal.SIGINT)
    out = process.communicate(timeout=30)[0]
    assert process.returncode == 1
    assert 'Ctrl-C: cancelling the goal' in out and 'status: CANCELED' in out, out
