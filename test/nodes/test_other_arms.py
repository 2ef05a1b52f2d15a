"""The suite on arms other than the seed, over DDS (issue 35): for each preset of
config/arms (the Cobra 600, an RRPR in standard DH; the same arm in modified DH; a
lift-first PRRR), one scara_container hosts the reference, the simulator, the controller
(its closed_form model generated from the description), the kinematics server and the
state publisher, in lockstep on the simulator's clock. The loop tracks the preset's sine
within 1e-3 (judged on the simulator's joint states against the reference topic), the
services answer as a product of DH matrices (scara_testing.dh_product) and the IK
returns the joints it came from, call.sh asks with the arm's joints and tool,
robot_description is the arm's URDF, the viewer draws it, and a FollowJointTrajectory
goal (MoveIt's action) is followed to its end (identify.sh on another arm:
test_identify_other_arm.py)."""
import signal
import time

import numpy as np
import pytest
from conftest import CONFIG, ROOT
from scara_description.arms import arm_file
from scara_description.core.description import load_description
from scara_description.core.urdf import urdf_text
from scara_interfaces.msg import JointSetpoint
from scara_interfaces.srv import ComputeDynamics, ComputeFK, ComputeIK
from scara_runtime.services import call
from scara_testing.dh_product import dh_product
from scara_testing.ros import NodeProcess, service_client, stamp_of
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from tf2_msgs.msg import TFMessage

pytestmark = pytest.mark.ros
PRESETS = ('cobra600', 'cobra600_modified', 'lift_first_prrr')
LOCKSTEP = ('-p', 'use_sim_time:=true', '-p', 'clock.publish:=true', '-p', 'lockstep:=true')
TOPICS = {'/scara/joint_states': JointState, '/scara/reference': JointSetpoint}


class Arm:
    """The preset's suite in one container, and what the test hears of it."""

    def __init__(self, name, capture, log_dir):
        self.name = name
        self.preset = arm_file(name, ROOT / 'config' / 'arms')
        self.robot = load_description(str(CONFIG), self.preset)
        self.process = NodeProcess(
            'scara_bringup', 'scara_container', '--params-file', self.preset, *LOCKSTEP,
            log_dir=log_dir,
            arguments=('--nodes', 'reference,simulator,controller,kinematics,dynamics,state'))
        self.rx = capture({**TOPICS, '/scara/robot_description': String, '/tf': TFMessage,
                           '/tf_static': TFMessage}, f'arm_{name}',
                          latched=('/scara/robot_description', '/tf_static'))
        self.rx.wait_for_publishers()

    def settle(self, seconds):
        """Until ``seconds`` of simulated time have passed (1 ms a joint state)."""
        self.rx.wait_for('/scara/joint_states', self.rx.count('/scara/joint_states')
                         + int(seconds * 1000), timeout=30 + 10 * seconds)
        assert self.process.alive(), self.process.output()[-3000:]

    def close(self):
        code = self.process.stop(signal.SIGTERM)
        assert code == 0, f'exit {code}:\n{self.process.output()[-3000:]}'


@pytest.fixture(scope='module', params=PRESETS)
def arm(request, capture, tmp_path_factory):
    arm = Arm(request.param, capture, tmp_path_factory.mktemp(f'{request.param}-logs'))
    arm.settle(3.0)  # the transient of the start
    yield arm
    arm.close()


def test_the_loop_tracks_the_presets_sine_within_1e_3(arm):
    marks = {topic: arm.rx.count(topic) for topic in TOPICS}
    arm.settle(2.0)
    refs = {stamp_of(m): np.array(m.position)
            for _, m in arm.rx.messages('/scara/reference', marks['/scara/reference'])}
    states = [(stamp_of(m), np.array(m.position))
              for _, m in arm.rx.messages('/scara/joint_states', marks['/scara/joint_states'])]
    # lockstep: the state of tick n carries the stamp of the setpoint it answers
    errors = np.array([refs[stamp] - q for stamp, q in states if stamp in refs])
    assert len(errors) > 1000, f'{len(errors)} matched states of {len(states)}'
    rms = np.sqrt((errors ** 2).mean(axis=0))
    assert np.all(rms <= 1e-3), f'{arm.name}: RMS tracking error {rms}'
    moved = np.ptp([q for _, q in states], axis=0)
    assert np.all(moved > 0.01), f'{arm.name}: a joint stood still ({moved})'


def test_fk_and_ik_answer_for_the_arms_chain(arm, ros_client):
    executor = ros_client[1]
    fk = service_client(ros_client, ComputeFK, '/scara/compute_fk')
    ik = service_client(ros_client, ComputeIK, '/scara/compute_ik')
    robot = arm.robot
    rng = np.random.default_rng(35)
    for _ in range(10):
        q = rng.uniform(robot.lower, robot.upper)
        answer = call(executor, fk, ComputeFK.Request(positions=list(q)))
        assert answer.success, answer.message
        p, o = answer.pose.pose.position, answer.pose.pose.orientation
        product = dh_product(robot, q)
        np.testing.assert_allclose([p.x, p.y, p.z], product[:3, 3], atol=1e-12)
        request = ComputeIK.Request(seed_positions=list(q), ignore_limits=True)
        request.pose.position, request.pose.orientation = p, o
        solved = call(executor, ik, request)
        assert solved.success, solved.message
        wrapped = np.array(solved.positions) - q
        wrapped[robot.is_revolute] = np.remainder(wrapped[robot.is_revolute] + np.pi,
                                                  2 * np.pi) - np.pi
        np.testing.assert_allclose(wrapped, 0.0, atol=1e-7)
    # a point beyond the arm's reach is refused, saying so
    request = ComputeIK.Request()
    request.pose.position.x = 5.0
    request.pose.orientation = o
    refused = call(executor, ik, request)
    assert not refused.success and 'out of reach' in refused.message


def test_call_sh_asks_the_arms_ik_with_its_own_joints_and_tool(arm):
    """call.sh --arm: the tool angle becomes the arm's own orientation (a turn about its
    axis), and the joint count is the arm's: the IK answers with the joints of the pose."""
    import subprocess

    from scara_kinematics.core.forward import forward
    from scara_kinematics.core.model import kinematic_model

    q = (arm.robot.lower + arm.robot.upper) / 2 + 0.1
    tool = forward(kinematic_model(arm.robot), q)
    words = [f'{v:.17g}' for v in (*tool.position, tool.gamma)]
    result = subprocess.run(
        [str(ROOT / 'scripts' / 'call.sh'), '--arm', arm.name, 'ik', *words, '--seed',
         *[f'{v:.17g}' for v in q]], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stdout + result.stderr
    chosen = [line for line in result.stdout.splitlines() if line.startswith('chosen: ')]
    values = np.array(chosen[0].split('[')[1].rstrip(']').split(','), dtype=float)
    np.testing.assert_allclose(values, q, atol=1e-6)


def test_the_dynamics_server_answers_the_arms_model_with_each_backend(arm, ros_client):
    """compute_dynamics with the server's backend (closed_form: the arm's generated model),
    generated and pinocchio: the same tau, Pinocchio's RNEA of the arm computed here."""
    import pinocchio as pin
    from scara_kinematics.core.pinocchio_model import build_pinocchio_model

    executor = ros_client[1]
    client = service_client(ros_client, ComputeDynamics, '/scara/compute_dynamics')
    model = build_pinocchio_model(arm.robot)
    data = model.createData()
    rng = np.random.default_rng(37)
    for _ in range(5):
        q = rng.uniform(arm.robot.lower, arm.robot.upper)
        qd, qdd = rng.uniform(-1, 1, 4), rng.uniform(-3, 3, 4)
        expected = pin.rnea(model, data, q, qd, qdd)
        for backend in ('', 'generated', 'pinocchio'):
            answer = call(executor, client, ComputeDynamics.Request(
                positions=list(q), velocities=list(qd), accelerations=list(qdd),
                backend=backend))
            assert answer.success, answer.message
            np.testing.assert_allclose(answer.effort, expected, atol=1e-9, err_msg=backend)


def test_tf_chains_from_the_base_to_the_tool_as_the_dh_product(arm):
    """/tf (the joints, each tick) and /tf_static (the tool's fixed joint), chained from
    base_link to tool0 at a tick's stamp: the DH product at that tick's joint state."""
    from scara_description.core.rotations import quaternion_to_rotation

    def matrix(transform):
        t = np.eye(4)
        r, p = transform.rotation, transform.translation
        t[:3, :3] = quaternion_to_rotation(r.x, r.y, r.z, r.w)
        t[:3, 3] = p.x, p.y, p.z
        return t
    arm.rx.wait_for('/tf_static', 1)
    static = {t.child_frame_id: t for _, m in arm.rx.messages('/tf_static') for t in m.transforms}
    start = {topic: arm.rx.count(topic) for topic in ('/tf', '/scara/joint_states')}
    arm.settle(0.6)  # /tf at its publish_frequency, 20 Hz: a dozen messages
    states = {stamp_of(m): np.array(m.position)
              for _, m in arm.rx.messages('/scara/joint_states', start['/scara/joint_states'])}
    checked = 0
    for _, message in arm.rx.messages('/tf', start['/tf']):
        moving = {t.child_frame_id: t for t in message.transforms}
        stamp = stamp_of(message.transforms[0])
        if stamp not in states:
            continue
        chain, frame = np.eye(4), arm.robot.base_frame
        for child in ('link1', 'link2', 'link3', 'link4', arm.robot.tool_frame):
            link = moving.get(child) or static[child]
            assert link.header.frame_id == frame
            chain, frame = chain @ matrix(link.transform), child
        np.testing.assert_allclose(chain, dh_product(arm.robot, states[stamp]), atol=1e-9)
        checked += 1
    assert checked >= 8, f'{checked} /tf messages at a captured joint state'


def test_robot_description_is_the_arms_urdf(arm):
    arm.rx.wait_for('/scara/robot_description', 1)
    _, latched = arm.rx.messages('/scara/robot_description')[-1]
    assert latched.data == urdf_text(arm.robot)


def test_the_viewer_draws_the_arm(arm, capture, tmp_path):
    """The viewer loads the arm's URDF into its page and draws it from the joint states:
    'viewer: scene' OK on /diagnostics (the page itself in a browser is test_viewer's)."""
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus

    rx = capture({'/diagnostics': DiagnosticArray}, f'viewer_{arm.name}')
    viewer = NodeProcess('scara_viz', 'viewer', '--params-file', arm.preset, '-p',
                         'use_sim_time:=true', '-p', 'port:=7137', '-p',
                         'diagnostics.period:=0.5', log_dir=tmp_path)
    try:
        deadline = time.monotonic() + 60
        while True:
            levels = [s.level for _, a in rx.messages('/diagnostics') for s in a.status
                      if s.name == 'viewer: scene']
            if levels.count(DiagnosticStatus.OK) >= 2:
                break
            assert time.monotonic() < deadline and viewer.alive(), viewer.output()[-3000:]
            time.sleep(0.2)
    finally:
        assert viewer.stop() == 0, viewer.output()[-3000:]


def test_a_follow_joint_trajectory_goal_is_followed_to_its_end(arm):
    """MoveIt's action, through call.sh --arm (the goal names the arm's joints): it ends
    SUCCEEDED (exit 0) and the arm stands at the last point."""
    import subprocess

    robot = arm.robot
    final = np.clip(robot.initial_positions + np.array([0.1, 0.1, 0.02, 0.1]), robot.lower,
                    robot.upper)
    middle = (robot.initial_positions + final) / 2
    points = [word for t, q in ((1.0, middle), (2.0, final))
              for word in ('--point', f'{t:g}', *[f'{v:.17g}' for v in q])]
    run = subprocess.run([str(ROOT / 'scripts' / 'call.sh'), '--arm', arm.name, '--timeout',
                          '60', 'trajectory', *points], capture_output=True, text=True,
                         timeout=180)
    assert run.returncode == 0, run.stdout + run.stderr
    start = arm.rx.count('/scara/joint_states')
    arm.settle(0.2)
    q = np.array([m.position for _, m in arm.rx.messages('/scara/joint_states', start)])
    error = np.abs(q - final).max(axis=0)
    assert np.all(error <= 1e-3), f'{arm.name}: |q - final| = {error}'
