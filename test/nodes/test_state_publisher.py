"""state_publisher over DDS: /tf chained from base_link to tool0 is the FK of the joint state
it is stamped with; robot_description and /tf_static reach a subscriber that comes late."""
import math
import time

import numpy as np
import pytest
from conftest import CONFIG, ROOT
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from scara_testing.ros import set_parameters, stamp_of
from scara_description.core.description import load_description
from scara_description.core.rotations import quaternion_to_rotation
from scara_kinematics.core.forward import forward
from scara_kinematics.core.model import kinematic_model
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from tf2_msgs.msg import TFMessage

pytestmark = pytest.mark.ros
ROBOT = load_description(str(CONFIG))
MODEL = kinematic_model(ROBOT)
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)


def homogeneous(transform) -> np.ndarray:
    t, r = transform.translation, transform.rotation
    h = np.eye(4)
    h[:3, :3] = quaternion_to_rotation(r.x, r.y, r.z, r.w)
    h[:3, 3] = [t.x, t.y, t.z]
    return h


@pytest.fixture(scope='module')
def running(start_node, capture):
    started = time.monotonic()
    # on simulated time in lockstep: /tf's timer and the joint states it picks count the
    # simulation's ticks, which a loaded machine slows but never skips
    start_node('scara_bringup', 'scara_container', '-p', 'use_sim_time:=true', '-p',
               'clock.publish:=true', '-p', 'lockstep:=true',
               arguments=['--nodes', 'reference,simulator,controller,state'])
    rx = capture({'/tf': TFMessage, '/scara/joint_states': JointState}, 'tf')
    rx.wait_for_publishers(30.0)
    rx.wait_for('/tf', 5, 30.0)
    return rx, started


def test_tf_chained_to_the_tool_is_the_fk_of_its_joint_state(running):
    rx, _ = running
    start = rx.count('/tf')
    rx.wait_for('/tf', start + 20, 10.0)
    states = {stamp_of(m): m for _, m in rx.messages('/scara/joint_states')}
    checked = 0
    for _, msg in rx.messages('/tf', start):
        assert [(t.header.frame_id, t.child_frame_id) for t in msg.transforms] == [
            ('base_link', 'link1'), ('link1', 'link2'), ('link2', 'link3'), ('link3', 'link4')]
        stamps = {stamp_of(t) for t in msg.transforms}
        assert len(stamps) == 1  # all four stamped with one joint state's stamp
        state = states.get(stamps.pop())
        if state is None:  # that joint state is not in the capture (yet)
            continue
        chain = np.eye(4)
        for transform in msg.transforms:
            chain = chain @ homogeneous(transform.transform)
        pose = forward(MODEL, np.array(state.position))
        np.testing.assert_allclose(chain[:3, 3], pose.position, atol=1e-12)
        np.testing.assert_allclose(chain[:3, :3], pose.rotation, atol=1e-12)
        checked += 1
    assert checked >= 10


def test_tf_comes_at_the_publish_frequency(running):
    rx, _ = running
    start = rx.count('/tf')
    rx.wait_for('/tf', start + 41, 30.0)
    stamps = [stamp_of(m.transforms[0]) for _, m in rx.messages('/tf', start)]
    # 20 Hz of simulated time: the joint states it picks are 50 ms (50 ticks) apart
    assert np.median(np.diff(stamps)) * 1e-9 == pytest.approx(0.05, abs=1e-3)


def test_a_late_subscriber_gets_robot_description_and_tf_static(running, ros_client):
    import yourdfpy

    rx, started = running
    time.sleep(max(0.0, 5.0 - (time.monotonic() - started)))  # it comes 5 s late
    node, executor = ros_client
    got = {'robot_description': [], '/tf_static': []}
    node.create_subscription(String, '/scara/robot_description',
                             got['robot_description'].append, LATCHED)
    node.create_subscription(TFMessage, '/tf_static', got['/tf_static'].append, LATCHED)
    deadline = time.monotonic() + 20.0
    while not (got['robot_description'] and got['/tf_static']):
        assert time.monotonic() < deadline, {k: len(v) for k, v in got.items()}
        executor.spin_once(timeout_sec=0.05)
    text = got['robot_description'][0].data
    assert text == (ROOT / 'config' / 'scara.urdf').read_text()  # generated from the same yaml
    path = ROOT / 'log' / 'robot_description.urdf'
    path.parent.mkdir(exist_ok=True)
    path.write_text(text)
    urdf = yourdfpy.URDF.load(str(path), load_meshes=False)
    assert len(urdf.actuated_joint_names) == 4
    static, = got['/tf_static'][0].transforms
    assert (static.header.frame_id, static.child_frame_id) == ('link4', 'tool0')


def test_robot_description_is_a_read_only_parameter(running, ros_client):
    result, = set_parameters(ros_client, '/scara/state_publisher',
                             {'robot_description': '<robot/>'})
    assert not result.successful and 'read-only' in result.reason


def test_frame_prefix_names_every_frame(start_node, capture):
    start_node('scara_description', 'state_publisher', '-p', 'frame_prefix:=arm1/',
               namespace='/prefixed')
    node = start_node('scara_dynamics', 'joint_state_simulator', namespace='/prefixed')
    rx = capture({'/tf': TFMessage}, 'prefixed')
    deadline = time.monotonic() + 30.0
    while True:
        assert time.monotonic() < deadline and node.alive(), 'no prefixed /tf'
        frames = {t.header.frame_id for _, m in rx.messages('/tf') for t in m.transforms}
        if 'arm1/base_link' in frames:
            break
        time.sleep(0.1)
    assert {'arm1/base_link', 'arm1/link1', 'arm1/link2', 'arm1/link3'} <= frames


def test_the_base_is_placed_in_a_parent_frame_on_tf_static(start_node, capture):
    """base.parent_frame world, base.xyz, base.rpy (an arm of a cell): /tf_static holds
    world -> arm2/base_link with that origin and the rpy's quaternion, by hand for a yaw
    of pi/2: (0, 0, sin(pi/4), cos(pi/4)); the tool's fixed joint stays prefixed."""
    rx = capture({'/tf_static': TFMessage}, 'placed', latched=('/tf_static',))
    start_node('scara_description', 'state_publisher', '-p', 'frame_prefix:=arm2/', '-p',
               'base.parent_frame:=world', '-p', 'base.xyz:=[1.5, -0.25, 0.8]', '-p',
               'base.rpy:=[0.0, 0.0, 1.5707963267948966]', namespace='/placed')
    deadline = time.monotonic() + 30.0
    while True:  # the module's other state publishers latch their /tf_static too
        transforms = {t.child_frame_id: t for _, m in rx.messages('/tf_static')
                      for t in m.transforms}
        if 'arm2/base_link' in transforms:
            break
        assert time.monotonic() < deadline, sorted(transforms)
        time.sleep(0.1)
    base = transforms['arm2/base_link']
    assert base.header.frame_id == 'world'
    p, r = base.transform.translation, base.transform.rotation
    assert (p.x, p.y, p.z) == (1.5, -0.25, 0.8)
    np.testing.assert_allclose([r.x, r.y, r.z, r.w],
                               [0.0, 0.0, math.sin(math.pi / 4), math.cos(math.pi / 4)],
                               atol=1e-15)
    assert transforms['arm2/tool0'].header.frame_id == 'arm2/link4'
