"""Kinematics core against independent routes: Pinocchio, the DH product, differences."""
import math

import numpy as np
import pinocchio as pin
import pytest
from conftest import CONFIG
from hypothesis import given, settings
from hypothesis import strategies as st
from scara_description.core.description import load_description
from scara_description.core.rotations import arm_rotation, quaternion_to_rotation
from scara_kinematics.core import inverse as ik
from scara_kinematics.core.batch import forward_batch, inverse_batch, jacobian_batch
from scara_kinematics.core.dh import dh_chain
from scara_kinematics.core.forward import forward, frames
from scara_kinematics.core.jacobian import (condition_number, jacobian, jacobian_dot,
                                            jacobian_tool, manipulability, near_singular)
from scara_kinematics.core.model import kinematic_model
from scara_kinematics.core.pinocchio_model import build_pinocchio_model

ROBOT = load_description(str(CONFIG))
MODEL = kinematic_model(ROBOT)
PIN = build_pinocchio_model(ROBOT)
TOOL = PIN.getFrameId(ROBOT.tool_frame)
RNG_SEED = 20261212


def random_q(rng, n, wide=False):
    """Random configurations within the limits (wide: revolute joints over [-pi, pi])."""
    lower, upper = ROBOT.lower.copy(), ROBOT.upper.copy()
    if wide:
        lower[1:3], upper[1:3] = -math.pi, math.pi
    return rng.uniform(lower, upper, size=(n, 4))


def same_joints(a, b, atol=1e-9):
    """Equal as joint vectors, revolute joints modulo 2 pi."""
    return ik.joint_distance(MODEL, a, b) <= atol


def test_fk_matches_pinocchio_and_dh_product():
    data = PIN.createData()
    for q in random_q(np.random.default_rng(RNG_SEED), 300, wide=True):
        pose = forward(MODEL, q)
        pin.framesForwardKinematics(PIN, data, q)
        np.testing.assert_allclose(pose.position, data.oMf[TOOL].translation, atol=1e-12)
        np.testing.assert_allclose(pose.rotation, data.oMf[TOOL].rotation, atol=1e-12)
        chain = dh_chain(ROBOT, q)
        for k, frame in enumerate(frames(MODEL, q)):
            np.testing.assert_allclose(frame.position, chain[k][:3, 3], atol=1e-12)
            np.testing.assert_allclose(frame.rotation, chain[k][:3, :3], atol=1e-12)
            np.testing.assert_allclose(quaternion_to_rotation(*frame.quaternion),
                                       frame.rotation, atol=1e-12)
        assert pose.gamma == pytest.approx(q[1] + q[2], abs=1e-15)


def test_fk_design_sanity_figure():
    # DESIGN §1: q = (0.08, 0.3, 0.2, 0.05) -> p = (0.601530, -0.307700, 0.318064)
    pose = forward(MODEL, [0.08, 0.3, 0.2, 0.05])
    np.testing.assert_allclose(pose.position, [0.601530, -0.307700, 0.318064], atol=5e-7)
    # Q_EE = [[c23, -s23, 0], [0, 0, -1], [s23, c23, 0]]
    c, s = math.cos(0.5), math.sin(0.5)
    np.testing.assert_allclose(pose.rotation, [[c, -s, 0], [0, 0, -1], [s, c, 0]], atol=1e-15)


def test_seed_pz_slip_is_not_copied():
    # The seed writes P_z = b1 + 400 s2 + 250 cos(theta2 - theta3) (mm); it is
    # 0.25 sin(theta2 + theta3). At theta2 = 0.3, theta3 = 0.2 they differ by
    # 0.25 (cos 0.1 - sin 0.5) = 0.129.
    q = [0.08, 0.3, 0.2, 0.0]
    z = forward(MODEL, q).position[2]
    assert z == pytest.approx(0.08 + 0.4 * math.sin(0.3) + 0.25 * math.sin(0.5), abs=1e-15)
    assert abs(z - (0.08 + 0.4 * math.sin(0.3) + 0.25 * math.cos(0.3 - 0.2))) > 0.1


def test_ik_recovers_gamma_from_r31_not_r13():
    # The seed reads gamma from Q_EE13, which is always 0 for this arm; R31 = sin gamma.
    q = np.array([0.1, 0.7, 1.1, 0.05])
    pose = forward(MODEL, q)
    assert pose.rotation[0, 2] == 0.0
    result = ik.inverse(MODEL, pose.position, pose.rotation)
    assert result.success
    for solution in result.solutions:
        assert solution.positions[1] + solution.positions[2] == pytest.approx(1.8, abs=1e-12)
    # the seed's b1 line carried the same cos(theta2 - theta3) slip: b1 comes back exact
    assert any(same_joints(s.positions, q) for s in result.solutions)
    # joint 2 of the solution is the shoulder theta2 (the seed calls it theta1)
    assert result.chosen[1] == pytest.approx(0.7, abs=1e-12)


joint_values = st.tuples(
    st.floats(0.0, 0.5), st.floats(-math.pi, math.pi), st.floats(-math.pi, math.pi),
    st.floats(0.0, 0.2))


@settings(max_examples=400, deadline=None)
@given(joint_values)
def test_ik_round_trip_over_the_whole_range(values):
    q = np.array(values)
    pose = forward(MODEL, q)
    result = ik.inverse(MODEL, pose.position, pose.rotation, ignore_limits=True)
    assert result.success, result.message
    # IK(FK(q)) contains q. Near the branch point the two branches are merged when
    # 1 - |cos theta2| <= 1e-12 (IKTolerances.branch), i.e. |theta2| <= sqrt(2e-12) =
    # 1.414e-6: the one solution returned then differs from q by 2 |theta2| in theta2 and
    # theta3 and by 2 a2 |theta2| in b1, a joint distance of at most
    # 2 * 1.414e-6 * sqrt(2 + 0.4^2) = 4.2e-6 (hypothesis found theta2 = -6.5e-7).
    assert any(ik.joint_distance(MODEL, s.positions, q) < 4.3e-6 for s in result.solutions)
    for solution in result.solutions:  # FK(IK(p)) = p
        again = forward(MODEL, solution.positions)
        np.testing.assert_allclose(again.position, pose.position, atol=1e-12)
        np.testing.assert_allclose(again.rotation, pose.rotation, atol=1e-12)
        assert solution.within_limits == ROBOT.within_limits(solution.positions)


@pytest.mark.parametrize('theta3', [0.0, math.pi, -math.pi, 1e-9])
def test_ik_with_stretched_or_folded_elbow(theta3):
    # stretched (theta3 = 0) or folded (+-pi): FK(IK) still exact, q among the solutions.
    # The seed calls these singular; for this PRRP arm they are not: det Jr = a2 sin theta2
    # (jacobian.py), here 0.4 sin 0.4, and Jr has full rank.
    q = np.array([0.2, 0.4, theta3, 0.1])
    pose = forward(MODEL, q)
    result = ik.inverse(MODEL, pose.position, pose.rotation, ignore_limits=True)
    assert result.success
    assert any(same_joints(s.positions, q, 1e-7) for s in result.solutions)
    jr = jacobian(MODEL, q)[[0, 1, 2, 4], :]
    assert np.linalg.matrix_rank(jr) == 4
    assert abs(np.linalg.det(jr)) == pytest.approx(0.4 * math.sin(0.4), rel=1e-12)
    assert not near_singular(MODEL, q, 0.05)


@pytest.mark.parametrize('theta2', [0.0, math.pi, 1e-4])
def test_singular_where_sin_theta2_vanishes(theta2):
    # theta2 = 0: d x / d theta2 at fixed gamma is -a2 sin theta2 = 0, and the vx and wy
    # rows of Jr become proportional ([0, -L s_g, -L s_g, 0] and [0, -1, -1, 0]).
    q = np.array([0.2, theta2, 0.7, 0.1])
    jr = jacobian(MODEL, q)[[0, 1, 2, 4], :]
    assert abs(np.linalg.det(jr)) == pytest.approx(0.4 * abs(math.sin(theta2)), abs=1e-15)
    assert manipulability(MODEL, q) == pytest.approx(0.4 * abs(math.sin(theta2)), abs=1e-15)
    assert near_singular(MODEL, q, 0.05)


@pytest.mark.parametrize('theta2', [0.0, math.pi])
def test_branch_point_gives_one_solution(theta2):
    # |cos theta2| = 1: +acos and -acos coincide, one solution
    q = np.array([0.2, theta2, 0.3 - theta2, 0.1])
    pose = forward(MODEL, q)
    result = ik.inverse(MODEL, pose.position, pose.rotation, ignore_limits=True)
    assert result.success and len(result.solutions) == 1
    assert same_joints(result.solutions[0].positions, q)


def test_reach_boundary():
    gamma = 0.4
    rotation = arm_rotation(gamma)
    edge = 0.4 + 0.25 * math.cos(gamma)  # x - L cos gamma = a2 exactly
    inside = ik.inverse(MODEL, [edge, -0.3, 0.2], rotation, ignore_limits=True)
    assert inside.success and len(inside.solutions) == 1
    outside = ik.inverse(MODEL, [edge + 1e-3, -0.3, 0.2], rotation, ignore_limits=True)
    assert not outside.success and outside.reason == ik.UNREACHABLE
    assert outside.reach_excess == pytest.approx(1e-3, rel=1e-9)
    assert 'out of reach by 0.001 m' in outside.message


def test_orientation_outside_the_arm_family_is_refused():
    tilt = pin.exp3(np.array([0.0, 0.0, 0.01]))  # small roll about z0
    result = ik.inverse(MODEL, [0.5, -0.3, 0.3], tilt @ arm_rotation(0.2))
    assert not result.success and result.reason == ik.ORIENTATION
    # || (Rz(0.01) - I) R ||_F = || Rz(0.01) - I ||_F = 2 sqrt(2) sin(0.005)
    assert result.orientation_error == pytest.approx(2 * math.sqrt(2) * math.sin(0.005),
                                                     rel=1e-3)


def test_limits_and_seed_choice():
    q = np.array([0.05, 0.3, 0.6, 0.1])  # the other branch has b1 = 0.05 + 0.8 sin 0.3
    pose = forward(MODEL, q)
    result = ik.inverse(MODEL, pose.position, pose.rotation, seed=q)
    other = [s.positions for s in result.solutions if not same_joints(s.positions, q)][0]
    assert same_joints(result.chosen, q)
    assert same_joints(ik.inverse(MODEL, pose.position, pose.rotation, seed=other).chosen,
                       other)
    # seed distance modulo 2 pi: a seed 2 pi away on theta2 picks the same branch
    seed = q + np.array([0.0, 2 * math.pi, 0.0, 0.0])
    assert same_joints(ik.inverse(MODEL, pose.position, pose.rotation, seed=seed).chosen, q)
    # b4 = -0.2577 - y: y = -0.6 needs b4 = 0.3423 > 0.2, no solution within limits
    far = ik.inverse(MODEL, [pose.position[0], -0.6, pose.position[2]], pose.rotation)
    assert not far.success and far.reason == ik.LIMITS and 'joint4' in far.message
    assert all(not s.within_limits for s in far.solutions)
    loose = ik.inverse(MODEL, [pose.position[0], -0.6, pose.position[2]], pose.rotation,
                       ignore_limits=True)
    assert loose.success and loose.chosen[3] == pytest.approx(0.3423, abs=1e-12)


def _angular_velocity(q, dq, h=1e-6):
    """omega from the central difference of R: [omega]x = dR/dt R^T."""
    r_plus = forward(MODEL, q + h * dq).rotation
    r_minus = forward(MODEL, q - h * dq).rotation
    skew = (r_plus - r_minus) / (2 * h) @ forward(MODEL, q).rotation.T
    return np.array([skew[2, 1], skew[0, 2], skew[1, 0]])


def test_jacobian_against_differences_and_pinocchio():
    data = PIN.createData()
    rng = np.random.default_rng(RNG_SEED + 1)
    h = 1e-6
    for q in random_q(rng, 100, wide=True):
        j = jacobian(MODEL, q)
        for k in range(4):
            dq = np.eye(4)[k]
            dp = (forward(MODEL, q + h * dq).position
                  - forward(MODEL, q - h * dq).position) / (2 * h)
            np.testing.assert_allclose(j[:3, k], dp, atol=1e-8)
            np.testing.assert_allclose(j[3:, k], _angular_velocity(q, dq), atol=1e-8)
        pin.computeJointJacobians(PIN, data, q)
        pin.updateFramePlacements(PIN, data)
        aligned = pin.getFrameJacobian(PIN, data, TOOL, pin.LOCAL_WORLD_ALIGNED)
        local = pin.getFrameJacobian(PIN, data, TOOL, pin.LOCAL)
        np.testing.assert_allclose(j, aligned, atol=1e-12)
        np.testing.assert_allclose(jacobian_tool(MODEL, q), local, atol=1e-12)


def test_jacobian_dot_against_differences_of_j():
    rng = np.random.default_rng(RNG_SEED + 2)
    h = 1e-6
    for q in random_q(rng, 50, wide=True):
        qd = rng.uniform(-2, 2, size=4)
        expected = (jacobian(MODEL, q + h * qd) - jacobian(MODEL, q - h * qd)) / (2 * h)
        np.testing.assert_allclose(jacobian_dot(MODEL, q, qd), expected, atol=1e-8)


def test_manipulability_and_condition():
    rng = np.random.default_rng(RNG_SEED + 3)
    for q in random_q(rng, 50):
        jr = jacobian(MODEL, q)[[0, 1, 2, 4], :]
        yoshikawa = math.sqrt(max(np.linalg.det(jr @ jr.T), 0.0))
        assert manipulability(MODEL, q) == pytest.approx(yoshikawa, rel=1e-9, abs=1e-15)
        assert condition_number(MODEL, q) == pytest.approx(np.linalg.cond(jr), rel=1e-9)
    # by hand: a2 |sin theta2| = 0.4 sin(0.3)
    assert manipulability(MODEL, [0, 0.3, 0.2, 0]) == pytest.approx(0.4 * math.sin(0.3))
    assert condition_number(MODEL, [0, 0.0, 0.3, 0]) == math.inf
    assert not near_singular(MODEL, [0, 0.3, 0.2, 0], 0.05)


def test_batch_forms_equal_the_scalar_ones():
    rng = np.random.default_rng(RNG_SEED + 4)
    q = random_q(rng, 500, wide=True)
    given = q.copy()
    positions, gamma = forward_batch(MODEL, q)
    assert positions.shape == (500, 3) and gamma.shape == (500,)
    assert (q == given).all()  # it works in place, on its own copy
    jacobians = jacobian_batch(MODEL, q)
    solutions, reachable, within = inverse_batch(MODEL, positions, gamma)
    assert reachable.all()
    for i in range(len(q)):
        pose = forward(MODEL, q[i])
        np.testing.assert_allclose(positions[i], pose.position, atol=1e-15)
        assert gamma[i] == pytest.approx(pose.gamma, abs=1e-15)
        np.testing.assert_allclose(jacobians[i], jacobian(MODEL, q[i]), atol=1e-15)
        result = ik.inverse(MODEL, pose.position, pose.rotation, ignore_limits=True)
        for branch in range(2):
            assert any(same_joints(solutions[i, branch], s.positions)
                       for s in result.solutions)
            assert within[i, branch] == ROBOT.within_limits(solutions[i, branch])
    far, ok, _ = inverse_batch(MODEL, np.array([[2.0, -0.3, 0.1]]), np.array([0.0]))
    assert not ok[0] and np.isnan(far).all()
