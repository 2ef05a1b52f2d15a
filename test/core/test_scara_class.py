"""Any SCARA, its description and chain (issue 35, its first part; no ROS): which arms are
in the class (every revolute axis parallel to one axis u, each prismatic joint a lift
along u or a rail across it) and which are refused, naming the joint and why; standard
and modified DH; the chain's FK and geometric Jacobian of every arm against a second
route written here (the product of the DH matrices as the convention defines them),
against Pinocchio and against a finite difference."""
import math

import numpy as np
import pinocchio as pin
import pytest
from conftest import CONFIG
from scara_description.core.description import (ConfigError, from_parameters,
                                                load_description)
from scara_kinematics.core.dh import chain_jacobian, dh_chain
from scara_kinematics.core.jacobian import jacobian
from scara_kinematics.core.model import kinematic_model
from scara_kinematics.core.pinocchio_model import build_pinocchio_model
from scara_testing.dh_product import dh_product

SEED = load_description(str(CONFIG))
PI = math.pi


def arm(types, a, d, alpha, theta, convention='standard', **more):
    """A description of another arm: the seed's inertias and limits, this chain."""
    params = SEED.to_parameters()
    params.update({'robot.joint_types': list(types), 'robot.dh.a': a, 'robot.dh.d': d,
                   'robot.dh.alpha': alpha, 'robot.dh.theta': theta,
                   'robot.dh.convention': convention,
                   'robot.limits.lower': [-2.0 if t == 'revolute' else 0.0 for t in types],
                   'robot.limits.upper': [2.0 if t == 'revolute' else 0.3 for t in types],
                   'robot.initial_positions': [0.0] * 4, **more})
    return from_parameters(params)


#: (name, arm, its arrangement: R revolute, L lift, P rail)
ARMS = [
    ('seed PRRP', SEED, 'PRRL'),
    # an RRPR of the Cobra 600's shape, standard DH: the quill along -u (alpha 2 = pi)
    ('RRPR standard', arm(['revolute', 'revolute', 'prismatic', 'revolute'],
                          [0.325, 0.275, 0.0, 0.0], [0.387, 0.0, 0.0, 0.0],
                          [0.0, PI, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0]), 'RRLR'),
    # the same shape in modified DH (row k: a_{k-1}, alpha_{k-1}, d_k, theta_k)
    ('RRPR modified', arm(['revolute', 'revolute', 'prismatic', 'revolute'],
                          [0.0, 0.325, 0.275, 0.0], [0.387, 0.0, 0.05, 0.1],
                          [0.0, 0.0, PI, 0.0], [0.1, -0.2, 0.0, 0.3], 'modified'), 'RRLR'),
    # a lift-first PRRR desktop arm
    ('lift-first PRRR', arm(['prismatic', 'revolute', 'revolute', 'revolute'],
                            [0.0, 0.2, 0.15, 0.05], [0.1, 0.02, 0.0, -0.03],
                            [0.0, 0.0, 0.0, 0.0], [0.0, 0.4, 0.0, 0.0]), 'LRRR'),
]


def pinocchio_twin(robot):
    """(model, data, the tool frame's id) of the robot's Pinocchio twin."""
    model = build_pinocchio_model(robot)
    return model, model.createData(), model.getFrameId(robot.tool_frame)


def random_q(robot, rng):
    return rng.uniform(robot.lower, robot.upper)


@pytest.mark.parametrize('name, robot, arrangement', ARMS, ids=[a[0] for a in ARMS])
def test_an_arm_of_the_class_is_placed_in_it(name, robot, arrangement):
    from scara_description.core.scara_class import classify

    place = classify(robot.joint_types, robot.dh_convention, robot.dh_a, robot.dh_d,
                     robot.dh_alpha, robot.dh_theta)
    assert place.arrangement == arrangement


@pytest.mark.parametrize('name, robot, arrangement', ARMS, ids=[a[0] for a in ARMS])
def test_fk_is_the_product_of_the_dh_matrices_and_pinocchios(name, robot, arrangement):
    model, data, tool = pinocchio_twin(robot)
    rng = np.random.default_rng(35)
    for _ in range(100):
        q = random_q(robot, rng)
        chain = dh_chain(robot, q)
        np.testing.assert_allclose(chain[-1], dh_product(robot, q), atol=1e-12)
        pin.framesForwardKinematics(model, data, q)
        np.testing.assert_allclose(data.oMf[tool].homogeneous, chain[-1], atol=1e-12)
        for k in range(4):
            frame = data.oMf[model.getFrameId(f'frame{k + 1}')]
            np.testing.assert_allclose(frame.homogeneous, chain[k], atol=1e-12)


@pytest.mark.parametrize('name, robot, arrangement', ARMS, ids=[a[0] for a in ARMS])
def test_the_chain_jacobian_is_pinocchios_and_a_finite_difference(name, robot, arrangement):
    model, data, tool = pinocchio_twin(robot)
    rng = np.random.default_rng(36)
    h = 1e-6
    for _ in range(50):
        q = random_q(robot, rng)
        j = chain_jacobian(robot, q)
        pin.computeJointJacobians(model, data, q)
        pin.framesForwardKinematics(model, data, q)
        np.testing.assert_allclose(
            j, pin.getFrameJacobian(model, data, tool, pin.LOCAL_WORLD_ALIGNED), atol=1e-12)
        for k in range(4):  # column k: the tool's velocity for a unit rate of joint k
            step = np.zeros(4)
            step[k] = h
            ahead, behind = dh_chain(robot, q + step)[-1], dh_chain(robot, q - step)[-1]
            np.testing.assert_allclose((ahead[:3, 3] - behind[:3, 3]) / (2 * h), j[:3, k],
                                       atol=1e-8)
            spin = (ahead[:3, :3] - behind[:3, :3]) / (2 * h) @ dh_chain(robot, q)[-1][:3, :3].T
            np.testing.assert_allclose([spin[2, 1], spin[0, 2], spin[1, 0]], j[3:, k],
                                       atol=1e-8)


def test_the_seeds_chain_jacobian_is_its_closed_form():
    model = kinematic_model(SEED)
    for q in np.random.default_rng(37).uniform(SEED.lower, SEED.upper, size=(100, 4)):
        np.testing.assert_allclose(chain_jacobian(SEED, q), jacobian(model, q), atol=1e-12)


def refused(words, **changes):
    params = SEED.to_parameters()
    params.update(changes)
    with pytest.raises(ConfigError) as error:
        from_parameters(params)
    assert words in str(error.value), str(error.value)
    assert '\n' not in str(error.value)
    return str(error.value)


def test_an_arm_outside_the_class_is_refused_naming_the_joint_and_why():
    # joint 3's axis tilted off joint 2's (alpha 2 = 0.3 rad)
    line = refused("joint 3 (joint3): its axis", **{'robot.dh.alpha': [PI / 2, 0.3, 0.0, 0.0]})
    assert "is not parallel to joint 2's" in line
    # a prismatic joint at 45 deg to u
    refused('joint 4 (joint4): a prismatic axis', **{
        'robot.dh.alpha': [PI / 2, 0.0, PI / 4, 0.0]})
    refused('at 45 deg to the revolute axis', **{
        'robot.dh.alpha': [PI / 2, 0.0, PI / 4, 0.0]})
    # no lift: both prismatic joints across u (a planar arm, no height)
    refused('0 prismatic joints run along the revolute axis', **{
        'robot.dh.alpha': [PI / 2, 0.0, PI / 2, 0.0]})
    # two lifts: the rail turned along u
    refused('2 prismatic joints run along', **{'robot.dh.alpha': [0.0, 0.0, 0.0, 0.0]})
    # one revolute joint
    refused('a SCARA has two revolute joints at least', **{
        'robot.joint_types': ['prismatic', 'revolute', 'prismatic', 'prismatic']})
    refused("robot.dh.convention = 'craig': expected one of standard, modified",
            **{'robot.dh.convention': 'craig'})


def test_every_arm_of_the_class_is_accepted_and_only_the_seeds_shape_takes_its_closed_forms():
    for name, robot, _ in ARMS:
        again = from_parameters(robot.to_parameters())
        assert again.seed_shaped == (name == 'seed PRRP'), name
        assert (kinematic_model(again).chain is None) == again.seed_shaped, name


def robot_u(robot):
    from scara_description.core.scara_class import classify

    return np.array(classify(robot.joint_types, robot.dh_convention, robot.dh_a, robot.dh_d,
                             robot.dh_alpha, robot.dh_theta).u)


def wrapped(q, robot):
    out = np.array(q, dtype=float)
    out[robot.is_revolute] = np.remainder(out[robot.is_revolute] + PI, 2 * PI) - PI
    return out


def same(a, b, robot):
    diff = wrapped(np.asarray(a) - np.asarray(b), robot)
    return np.max(np.abs(diff)) <= 1e-8


@pytest.mark.parametrize('name, robot, arrangement', ARMS, ids=[a[0] for a in ARMS])
def test_ik_round_trips_on_every_branch(name, robot, arrangement):
    from scara_kinematics.core.scara_ik import inverse_all, planar_chain

    chain = planar_chain(robot)
    rng = np.random.default_rng(38)
    pairs = 0
    for _ in range(300):
        q = random_q(robot, rng)
        target = dh_chain(robot, q)[-1]
        found = inverse_all(robot, target, chain)
        # q among them; every one lands on the target (the FK, not the solver's word)
        assert any(same(s, q, robot) for s in found), (q, found)
        assert 1 <= len(found) <= 2
        for solution in found:
            np.testing.assert_allclose(dh_chain(robot, solution)[-1], target, atol=1e-9)
        pairs += len(found) == 2
        if len(found) == 2:  # the other branch is another configuration
            assert not same(found[0], found[1], robot)
    assert pairs >= 290  # two branches away from the branch points


def test_the_seeds_generic_ik_finds_the_closed_forms_solutions():
    from scara_kinematics.core import inverse as ik
    from scara_kinematics.core.scara_ik import inverse_all

    model = kinematic_model(SEED)
    for q in np.random.default_rng(39).uniform(SEED.lower, SEED.upper, size=(200, 4)):
        target = dh_chain(SEED, q)[-1]
        closed = ik.inverse(model, target[:3, 3], target[:3, :3], ignore_limits=True)
        generic = inverse_all(SEED, target)
        assert len(generic) == len(closed.solutions)
        for solution in closed.solutions:
            assert any(same(solution.positions, g, SEED) for g in generic)


def test_at_a_branch_point_the_two_branches_are_one():
    from scara_kinematics.core.scara_ik import inverse_all

    # the seed: sin theta2 = 0 (upper arm along x0), where det Jr = a2 sin theta2 = 0
    q = np.array([0.2, 0.0, 0.7, 0.1])
    assert [np.round(s, 9).tolist() for s in inverse_all(SEED, dh_chain(SEED, q)[-1])] == \
        [np.round(q, 9).tolist()]
    # the 3R arms: the elbow straight, the first revolute axis, the second and the third
    # in a line seen along u (found here by turning the elbow until the three axes'
    # points are collinear at q = 0 for the others)
    from scara_kinematics.core.dh import joint_frames
    for _, robot, arrangement in ARMS[1:]:
        a, b, c = [k for k, r in enumerate(arrangement) if r == 'R']
        u = robot_u(robot)

        def spread(t, a=a, b=b, c=c, robot=robot, u=u):
            q = np.zeros(4)
            q[b] = t
            frames = joint_frames(robot, q)
            pa, pb, pc = (frames[k][:3, 3] - (frames[k][:3, 3] @ u) * u for k in (a, b, c))
            return float(np.cross(pb - pa, pc - pb) @ u)
        ts = np.linspace(-PI, PI, 721)
        values = [spread(t) for t in ts]
        k = next(i for i in range(720) if values[i] * values[i + 1] < 0 and math.cos(ts[i]) > 0
                 or values[i] == 0)
        lo, hi = ts[k], ts[k + 1]
        for _ in range(80):  # bisection to the straight elbow
            mid = (lo + hi) / 2
            lo, hi = (mid, hi) if spread(lo) * spread(mid) > 0 else (lo, mid)
        q = np.zeros(4)
        q[b] = (lo + hi) / 2
        q[arrangement.index('L')] = 0.1
        q[a], q[c] = 0.3, -0.2
        # it is singular there: the planar rows of the Jacobian lose their rank
        j = chain_jacobian(robot, q)
        planar = np.vstack([j[:3] - np.outer(u, u @ j[:3]), (u @ j[3:])[None]])
        assert np.linalg.matrix_rank(planar, tol=1e-7) < 3  # (x, y, turn about u)
        found = inverse_all(robot, dh_chain(robot, q)[-1])
        assert len(found) == 1 and same(found[0], q, robot), (arrangement, found)


def test_a_pose_out_of_reach_has_no_solution():
    from scara_kinematics.core.scara_ik import inverse_all

    for _, robot, _ in ARMS:
        target = dh_chain(robot, np.zeros(4))[-1].copy()
        target[:3, 3] += 10.0 * np.cross(np.array([0.3, 0.5, 0.7]), target[:3, 2])  # far out
        assert inverse_all(robot, target) == []
        tilted = dh_chain(robot, np.zeros(4))[-1].copy()
        c, s = math.cos(0.2), math.sin(0.2)
        axis = next(v for v in np.eye(3) if abs(v @ tilted[:3, 2]) < 0.9)
        tilt = np.eye(3) * c + s * np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]],
                                             [-axis[1], axis[0], 0]]) + (1 - c) * np.outer(
            axis, axis)
        tilted[:3, :3] = tilt @ tilted[:3, :3]  # a turn about an axis that is not u
        assert inverse_all(robot, tilted) == []


def test_the_singularity_measures_are_the_seeds_closed_forms_there():
    from scara_kinematics.core import jacobian as closed
    from scara_kinematics.core.singularity import SingularityMeasures

    measures = SingularityMeasures(SEED)
    model = kinematic_model(SEED)
    assert measures.largest == pytest.approx(SEED.dh_a[1], rel=1e-12)  # a2, at theta2 = 90
    for q in np.random.default_rng(40).uniform(SEED.lower, SEED.upper, size=(200, 4)):
        assert measures.manipulability(q) == pytest.approx(closed.manipulability(model, q),
                                                           rel=1e-9, abs=1e-15)
        assert measures.condition_number(q) == pytest.approx(
            closed.condition_number(model, q), rel=1e-7)
        for threshold in (0.05, 0.3):
            assert measures.near_singular(q, threshold) == closed.near_singular(
                model, q, threshold)


@pytest.mark.parametrize('name, robot, arrangement', ARMS[1:], ids=[a[0] for a in ARMS[1:]])
def test_a_3r_arms_determinant_is_l1_l2_sin_elbow(name, robot, arrangement):
    """By hand, the planar 3R with a lift: |det Jr| = l1 l2 |sin(elbow)|, l1 and l2 the
    distances between the revolute axes seen along u, the elbow the turn of the second
    link from the line of the first; largest l1 l2, and the branch point is singular."""
    from scara_kinematics.core.dh import joint_frames
    from scara_kinematics.core.singularity import SingularityMeasures

    measures = SingularityMeasures(robot)
    u = robot_u(robot)
    a, b, c = [k for k, r in enumerate(arrangement) if r == 'R']
    for q in np.random.default_rng(41).uniform(robot.lower, robot.upper, size=(100, 4)):
        frames = joint_frames(robot, q)
        pa, pb, pc = (frames[k][:3, 3] - (frames[k][:3, 3] @ u) * u for k in (a, b, c))
        first, second = pb - pa, pc - pb
        l1, l2 = np.linalg.norm(first), np.linalg.norm(second)
        sine = np.cross(first, second) @ u / (l1 * l2)
        assert measures.manipulability(q) == pytest.approx(l1 * l2 * abs(sine), abs=1e-12)
    assert measures.largest == pytest.approx(l1 * l2, rel=1e-3)  # (a 5-degree grid)
