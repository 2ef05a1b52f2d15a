"""The tree /tf publishes: its transforms, chained from base_link to tool0, are the closed-form
FK; rpy quaternions equal URDF's rotation Rz(yaw) Ry(pitch) Rx(roll)."""
import numpy as np
from conftest import CONFIG
from scara_description.core.description import load_description, rpy_matrix
from scara_description.core.robot_tree import joint_transform, tree_joints
from scara_description.core.rotations import quaternion_to_rotation, rpy_quaternion
from scara_kinematics.core.forward import forward, frames
from scara_kinematics.core.model import kinematic_model

ROBOT = load_description(str(CONFIG))
MODEL = kinematic_model(ROBOT)


def homogeneous(translation, quaternion) -> np.ndarray:
    t = np.eye(4)
    t[:3, :3] = quaternion_to_rotation(*quaternion)
    t[:3, 3] = translation
    return t


def test_rpy_quaternions_are_urdfs_rotations():
    rng = np.random.default_rng(3)
    for _ in range(100):
        rpy = rng.uniform(-np.pi, np.pi, 3)
        np.testing.assert_allclose(quaternion_to_rotation(*rpy_quaternion(*rpy)),
                                   rpy_matrix(*rpy), atol=1e-14)


def test_the_chain_of_transforms_is_the_forward_kinematics():
    joints = tree_joints(ROBOT)
    names = [(j.parent, j.child, j.kind) for j in joints]
    assert names == [('base_link', 'link1', 'prismatic'), ('link1', 'link2', 'revolute'),
                     ('link2', 'link3', 'revolute'), ('link3', 'link4', 'prismatic'),
                     ('link4', 'tool0', 'fixed')]
    rng = np.random.default_rng(8)
    for _ in range(100):
        q = rng.uniform(ROBOT.lower, ROBOT.upper)
        chain = np.eye(4)
        links = {}
        for joint in joints:
            value = 0.0 if joint.index is None else q[joint.index]
            chain = chain @ homogeneous(*joint_transform(joint, value))
            links[joint.child] = chain
        pose = forward(MODEL, q)
        np.testing.assert_allclose(links['tool0'][:3, 3], pose.position, atol=1e-12)
        np.testing.assert_allclose(links['tool0'][:3, :3], pose.rotation, atol=1e-12)
        # and link k+1 carries DH frame k at its next joint's origin: frames 1..3
        for k, frame in enumerate(frames(MODEL, q)[:3]):
            origin = homogeneous(*joint_transform(joints[k + 1], 0.0))
            placed = links[f'link{k + 1}'] @ origin
            np.testing.assert_allclose(placed[:3, 3], frame.position, atol=1e-12)
            np.testing.assert_allclose(placed[:3, :3], frame.rotation, atol=1e-12)


def test_another_arms_tree_chains_to_its_dh_frames():
    """Modified and standard DH arms of the class: /tf's chain from base_link is the DH
    product at every link (link k carries DH frame k where dh_frame_on_link puts it)."""
    from scara_description.core.robot_tree import dh_frame_on_link
    from scara_kinematics.core.dh import dh_chain
    from test_scara_class import ARMS

    for name, robot, _ in ARMS[1:]:
        joints = tree_joints(robot)
        rng = np.random.default_rng(9)
        for _ in range(30):
            q = rng.uniform(robot.lower, robot.upper)
            chain, links = np.eye(4), {}
            for joint in joints:
                value = 0.0 if joint.index is None else q[joint.index]
                chain = chain @ homogeneous(*joint_transform(joint, value))
                links[joint.child] = chain
            product = dh_chain(robot, q)
            for k in range(4):
                np.testing.assert_allclose(links[f'link{k + 1}'] @ dh_frame_on_link(robot, k),
                                           product[k], atol=1e-12, err_msg=name)
            np.testing.assert_allclose(links[robot.tool_frame], product[-1], atol=1e-12,
                                       err_msg=name)
