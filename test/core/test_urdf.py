"""The generated URDF: not stale, and Pinocchio reads it into the same robot."""
import subprocess
import sys

import numpy as np
import pinocchio as pin
from conftest import CONFIG, ROOT
from scara_dynamics.core.pinocchio_dynamics import PinocchioDynamics
from scara_kinematics.core.description import load_description

URDF = ROOT / 'config' / 'scara.urdf'


def test_committed_urdf_is_not_stale():
    result = subprocess.run([sys.executable, 'scripts/generate_urdf.py', '--check'],
                            cwd=ROOT, capture_output=True, text=True)
    assert result.returncode == 0, result.stderr


def test_pinocchio_from_urdf_equals_pinocchio_from_description():
    robot = load_description(str(CONFIG))
    ours = PinocchioDynamics(robot)
    model = pin.buildModelFromUrdf(str(URDF))
    model.gravity.linear = np.array(robot.gravity)  # URDF carries no gravity
    data = model.createData()
    assert [model.names[i] for i in range(1, model.njoints)] == list(robot.joint_names)
    np.testing.assert_allclose(model.lowerPositionLimit, robot.lower)
    np.testing.assert_allclose(model.upperPositionLimit, robot.upper)
    np.testing.assert_allclose(model.effortLimit, robot.effort_limit)
    tool = model.getFrameId(robot.tool_frame)
    rng = np.random.default_rng(11)
    for _ in range(50):
        q = rng.uniform(robot.lower, robot.upper)
        qd, qdd = rng.uniform(-2, 2, 4), rng.uniform(-5, 5, 4)
        np.testing.assert_allclose(pin.rnea(model, data, q, qd, qdd),
                                   ours.inverse_dynamics(q, qd, qdd), atol=1e-10)
        m = pin.crba(model, data, q)
        np.testing.assert_allclose(np.triu(m) + np.triu(m, 1).T, ours.mass_matrix(q),
                                   atol=1e-10)
        pin.framesForwardKinematics(model, data, q)
        pin.framesForwardKinematics(ours.model, ours.data, q)
        np.testing.assert_allclose(data.oMf[tool].homogeneous,
                                   ours.data.oMf[ours.model.getFrameId(robot.tool_frame)]
                                   .homogeneous, atol=1e-12)
