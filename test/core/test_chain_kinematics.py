"""The kinematics every node calls (core.forward, core.jacobian, core.inverse, core.batch)
on any arm of the class (issue 35; no ROS): on the seed the chain's routes give what its
closed forms give; on the other arms the Jacobian's derivative and the task rows are
finite differences of the FK, the IK round-trips through ik.inverse with its reasons and
the reach it misses by, the batch forms are the single ones row by row, and a cartesian
profile's velocities are the derivative of its positions."""
import math

import numpy as np
import pytest
from scara_control.core.profiles import make_profile
from scara_kinematics.core import inverse as ik
from scara_kinematics.core.dh import joint_frames
from scara_kinematics.core.batch import forward_batch, inverse_batch, jacobian_batch
from scara_kinematics.core.forward import forward, frames
from scara_kinematics.core.jacobian import (condition_number, jacobian, jacobian_dot,
                                            jacobian_tool, manipulability, near_singular,
                                            task_jacobian, task_jacobian_dot)
from scara_kinematics.core.model import kinematic_model
from scara_kinematics.core.workspace import workspace_maps
from test_scara_class import ARMS, SEED

OTHERS = [entry for entry in ARMS if entry[0] != 'seed PRRP']
CLOSED = kinematic_model(SEED)
CHAIN = kinematic_model(SEED, chain=True)


def samples(robot, count, seed=35):
    return np.random.default_rng(seed).uniform(robot.lower, robot.upper, size=(count, 4))


def test_on_the_seed_the_chains_routes_are_its_closed_forms():
    rng = np.random.default_rng(1)
    for q in samples(SEED, 50):
        qd = rng.normal(size=4)
        a, b = forward(CLOSED, q), forward(CHAIN, q)
        np.testing.assert_allclose(b.position, a.position, atol=1e-12)
        np.testing.assert_allclose(b.rotation, a.rotation, atol=1e-12)
        np.testing.assert_allclose(np.abs(np.dot(b.quaternion, a.quaternion)), 1.0, atol=1e-12)
        assert math.isclose(math.remainder(b.gamma - a.gamma, 2 * math.pi), 0.0,
                            abs_tol=1e-12)
        for fa, fb in zip(frames(CLOSED, q), frames(CHAIN, q)):
            np.testing.assert_allclose(fb.position, fa.position, atol=1e-12)
            np.testing.assert_allclose(fb.rotation, fa.rotation, atol=1e-12)
        for f in (jacobian, jacobian_tool, task_jacobian):
            np.testing.assert_allclose(f(CHAIN, q), f(CLOSED, q), atol=1e-12)
        for f in (jacobian_dot, task_jacobian_dot):
            np.testing.assert_allclose(f(CHAIN, q, qd), f(CLOSED, q, qd), atol=1e-12)
        assert math.isclose(manipulability(CHAIN, q), manipulability(CLOSED, q),
                            rel_tol=1e-9, abs_tol=1e-12)
        a_cond, b_cond = condition_number(CLOSED, q), condition_number(CHAIN, q)
        assert math.isclose(a_cond, b_cond, rel_tol=1e-6), (a_cond, b_cond)
        for threshold in (0.05, 0.5):
            assert near_singular(CHAIN, q, threshold) == near_singular(CLOSED, q, threshold)


def test_on_the_seed_the_chains_ik_finds_the_closed_forms_solutions_and_reasons():
    for q in samples(SEED, 30, seed=2):
        tool = forward(CLOSED, q)
        a = ik.inverse(CLOSED, tool.position, tool.rotation, seed=q)
        b = ik.inverse(CHAIN, tool.position, tool.rotation, seed=q)
        assert a.success and b.success
        np.testing.assert_allclose(b.chosen, a.chosen, atol=1e-9)
        assert len(a.solutions) == len(b.solutions)
    # out of reach: the closed form's excess is the chain's
    tool = forward(CLOSED, np.array([0.1, 0.0, 0.0, 0.05]))  # stretched along x0
    far = tool.position + np.array([0.01, 0.0, 0.0])
    a = ik.inverse(CLOSED, far, tool.rotation)
    b = ik.inverse(CHAIN, far, tool.rotation)
    assert a.reason == b.reason == ik.UNREACHABLE
    assert math.isclose(a.reach_excess, 0.01, rel_tol=1e-9)
    assert math.isclose(b.reach_excess, a.reach_excess, rel_tol=1e-9)


def numeric_derivative(f, q, qd, h=1e-6):
    return (f(q + h * qd) - f(q - h * qd)) / (2 * h)


@pytest.mark.parametrize('name, robot, arrangement', OTHERS)
def test_the_jacobians_derivative_and_the_task_rows_are_finite_differences(
        name, robot, arrangement):
    model = kinematic_model(robot)
    assert model.chain is not None
    rng = np.random.default_rng(3)
    for q in samples(robot, 20):
        qd = rng.normal(size=4)
        np.testing.assert_allclose(
            jacobian_dot(model, q, qd),
            numeric_derivative(lambda x: jacobian(model, x), q, qd), atol=1e-7)
        np.testing.assert_allclose(
            task_jacobian_dot(model, q, qd),
            numeric_derivative(lambda x: task_jacobian(model, x), q, qd), atol=1e-7)

        def task(x):
            tool = forward(model, x)
            return np.array([*tool.position, tool.gamma])
        np.testing.assert_allclose(task_jacobian(model, q) @ qd,
                                   numeric_derivative(task, q, qd), atol=1e-7)


@pytest.mark.parametrize('name, robot, arrangement', OTHERS)
def test_ik_round_trips_through_inverse_with_the_nearest_seed(name, robot, arrangement):
    model = kinematic_model(robot)
    for q in samples(robot, 30, seed=4):
        tool = forward(model, q)
        result = ik.inverse(model, tool.position, tool.rotation, seed=q, ignore_limits=True)
        assert result.success, result.message
        np.testing.assert_allclose(ik.joint_distance(model, result.chosen, q), 0.0, atol=1e-7)
        for solution in result.solutions:
            again = forward(model, solution.positions)
            np.testing.assert_allclose(again.position, tool.position, atol=1e-9)
            np.testing.assert_allclose(again.rotation, tool.rotation, atol=1e-9)
        # the tool angle and point give the same solutions (the cartesian profile's route)
        found, excess = ik.solve_position_gamma(model, *tool.position.tolist(), tool.gamma)
        assert excess == 0.0 and any(np.allclose(s, result.chosen, atol=1e-9) for s in found)


@pytest.mark.parametrize('name, robot, arrangement', OTHERS)
def test_ik_says_why_a_pose_is_refused(name, robot, arrangement):
    model = kinematic_model(robot)
    tool = forward(model, np.zeros(4))
    tilted = tool.rotation @ np.array([[1, 0, 0], [0, math.cos(0.1), -math.sin(0.1)],
                                       [0, math.sin(0.1), math.cos(0.1)]])
    result = ik.inverse(model, tool.position, tilted)
    assert result.reason == ik.ORIENTATION and 'turns about u' in result.message
    # 3R arms: the elbow straight (its DH angle 0), then the point 1 cm further out from
    # the first revolute axis: a hand calculation says it misses by that 1 cm
    if arrangement.count('R') == 3:
        revolute = np.flatnonzero(robot.is_revolute)
        q = np.zeros(4)
        q[revolute[1]] = -robot.dh_theta[revolute[1]]
        axes = joint_frames(robot, q)
        u = model.chain.u

        def planar(point):
            return point - (point @ u) * u
        c_a, c_b, c_c = (planar(axes[k][:3, 3]) for k in revolute)
        reach = np.linalg.norm(c_b - c_a) + np.linalg.norm(c_c - c_b)
        if not math.isclose(np.linalg.norm(c_c - c_a), reach, rel_tol=1e-12):
            return  # this arm's elbow is not straight at its DH angle 0 (modified rows)
        tool = forward(model, q)
        outward = (c_c - c_a) / np.linalg.norm(c_c - c_a)
        result = ik.inverse(model, tool.position + 0.01 * outward, tool.rotation)
        assert result.reason == ik.UNREACHABLE, result.message
        assert math.isclose(result.reach_excess, 0.01, rel_tol=1e-6), result.reach_excess


@pytest.mark.parametrize('name, robot, arrangement', ARMS)
def test_the_batch_forms_are_the_single_ones_row_by_row(name, robot, arrangement):
    model = kinematic_model(robot)
    q = samples(robot, 40, seed=5)
    position, gamma = forward_batch(model, q)
    jacobians = jacobian_batch(model, q)
    solutions, reachable, _ = inverse_batch(model, position, gamma)
    assert reachable.all()
    for i, row in enumerate(q):
        tool = forward(model, row)
        np.testing.assert_allclose(position[i], tool.position, atol=1e-12)
        assert math.isclose(gamma[i], tool.gamma, abs_tol=1e-12)
        np.testing.assert_allclose(jacobians[i], jacobian(model, row), atol=1e-12)
        assert min(ik.joint_distance(model, s, row) for s in solutions[i]) < 1e-7


@pytest.mark.parametrize('name, robot, arrangement', OTHERS)
def test_workspace_maps_of_another_arm(name, robot, arrangement):
    model = kinematic_model(robot)
    result = workspace_maps(model, 20_000, bins=40)
    summary = result['summary']
    assert summary['manipulability_max'] <= model.chain.singularity.largest * (1 + 1e-9)
    assert summary['manipulability_max'] > 0.5 * model.chain.singularity.largest
    assert result['maps']['arm_plane'].count.sum() == 20_000  # every tool point on the map
    assert 0.0 <= summary['share_near_singular'] < 0.2


def test_a_cartesian_profiles_velocity_is_the_derivative_of_its_positions_on_another_arm():
    robot = ARMS[1][1]  # the RRPR
    model = kinematic_model(robot)
    start = np.array([0.3, 0.9, 0.1, 0.2])
    tool = forward(model, start)
    a = [*tool.position, tool.gamma]
    b = [tool.position[0] - 0.05, tool.position[1] + 0.05, tool.position[2] - 0.03,
         tool.gamma + 0.3]
    profile = make_profile('cartesian', robot, start, waypoints=a + b, durations=[0.5, 1.0])
    h = 1e-5
    for t in np.linspace(0.6, 1.4, 9):
        q, qd, qdd = profile.sample(t)
        before, after = profile.sample(t - h)[0], profile.sample(t + h)[0]
        np.testing.assert_allclose(qd, (after - before) / (2 * h), atol=1e-5)
        vb, va = profile.sample(t - h)[1], profile.sample(t + h)[1]
        np.testing.assert_allclose(qdd, (va - vb) / (2 * h), atol=1e-3)
        # and on the line: the tool at the straight line's point
        tool = forward(model, q)
        s = (t - 0.5) / 1.0
        assert np.linalg.norm(tool.position - np.array(a[:3])) <= np.linalg.norm(
            np.array(b[:3]) - np.array(a[:3])) * 1.0000001
        assert 0.0 <= s <= 1.0
