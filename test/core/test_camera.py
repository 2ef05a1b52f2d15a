"""Where the viewer looks (scara_viz.core.camera; no ROS): the base turned so that up is
the world's z for any gravity, and a workspace grid that holds every arm's reach."""
import numpy as np
from conftest import CONFIG, ROOT
from scara_description.arms import arm_file
from scara_description.core.description import load_description
from scara_kinematics.core.model import kinematic_model
from scara_viz.core.camera import base_to_world, framing, workspace_points


def test_up_is_the_worlds_z():
    # the seed's +y0 up, by hand: Rx(pi/2) takes y0 to z and z0 to -y
    np.testing.assert_allclose(base_to_world([0.0, -9.80665, 0.0])[:3, :3],
                               [[1, 0, 0], [0, 0, -1], [0, 1, 0]], atol=1e-15)
    np.testing.assert_allclose(base_to_world([0.0, 0.0, -9.8]), np.eye(4))
    rng = np.random.default_rng(3)
    for g in [*rng.normal(size=(20, 3)), [0.0, 0.0, 9.8]]:
        turn = base_to_world(g)[:3, :3]
        np.testing.assert_allclose(turn @ turn.T, np.eye(3), atol=1e-12)
        np.testing.assert_allclose(turn @ (-np.asarray(g) / np.linalg.norm(g)), [0, 0, 1],
                                   atol=1e-12)


def test_the_cobras_workspace_holds_its_reach_and_is_framed():
    robot = load_description(str(CONFIG), arm_file('cobra600', ROOT / 'config' / 'arms'))
    model = kinematic_model(robot)
    points = workspace_points(model)
    # stretched at q = 0: the tool at (a1 + a2, 0, d1) = (0.6, 0, 0.387), the quill up
    assert np.min(np.linalg.norm(points - [0.6, 0.0, 0.387], axis=1)) < 1e-12
    reach = np.linalg.norm(points[:, :2], axis=1).max()
    assert abs(reach - 0.6) < 1e-12
    # and the quill's rod above the arm: with the quill up (q3 = 0) its top stands the
    # travel and a beam (0.21 + 0.05 m) above the tool, at 0.387 + 0.26 m
    assert abs(points[:, 2].max() - (0.387 + 0.26)) < 1e-12
    target, offset = framing(model, base_to_world(robot.gravity))
    assert np.linalg.norm(offset) > reach  # the camera stands off the whole reach
    assert np.all(np.abs(target[:2]) < 0.6)
