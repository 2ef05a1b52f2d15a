"""Cross-process: the kinematics server's services over Fast DDS, against the core."""
import math

import numpy as np
import pytest
from conftest import CONFIG
from scara_description.core.description import load_description
from scara_interfaces.srv import ComputeFK, ComputeIK, ComputeJacobian
from scara_kinematics.core import inverse as ik
from scara_kinematics.core.forward import forward
from scara_kinematics.core.jacobian import jacobian
from scara_kinematics.core.model import kinematic_model
from scara_testing.ros import service_client
from scara_runtime.services import call

ROBOT = load_description(str(CONFIG))
MODEL = kinematic_model(ROBOT)

pytestmark = pytest.mark.ros


@pytest.fixture(scope='module')
def fk_client(ros_client, start_node):
    server = start_node('scara_kinematics', 'kinematics_server')
    client = service_client(ros_client, ComputeFK, '/scara/compute_fk')
    assert server.alive(), server.output()
    return ros_client[1], client, server


def test_fk_answer_from_another_process(fk_client):
    executor, client, _ = fk_client
    # DESIGN §1 sanity figure: q = (0.08, 0.3, 0.2, 0.05) -> p = (0.601530, -0.307700,
    # 0.318064), by hand: x = 0.4 cos 0.3 + 0.25 cos 0.5, y = -0.05 - 0.2577,
    # z = 0.08 + 0.4 sin 0.3 + 0.25 sin 0.5.
    response = call(executor, client, ComputeFK.Request(positions=[0.08, 0.3, 0.2, 0.05]))
    assert response.success, response.message
    p = response.pose.pose.position
    expected = (0.4 * math.cos(0.3) + 0.25 * math.cos(0.5), -0.3077,
                0.08 + 0.4 * math.sin(0.3) + 0.25 * math.sin(0.5))
    np.testing.assert_allclose([p.x, p.y, p.z], expected, atol=1e-12)
    np.testing.assert_allclose([p.x, p.y, p.z], [0.601530, -0.307700, 0.318064], atol=1e-6)
    assert response.pose.header.frame_id == 'base_link'
    assert len(response.frames) == 4
    assert response.tool_angle == pytest.approx(0.5, abs=1e-15)


def test_bad_request_is_answered_and_node_lives(fk_client):
    executor, client, server = fk_client
    for positions, why in (([0.1, 0.2], 'expected 4 values'),
                           ([0.1, float('nan'), 0.0, 0.0], 'not a finite number')):
        response = call(executor, client, ComputeFK.Request(positions=positions))
        assert not response.success and why in response.message
    assert server.alive()
    assert call(executor, client, ComputeFK.Request(positions=[0.0] * 4)).success


def _ik_request(position, quaternion, seed=(), ignore_limits=False):
    request = ComputeIK.Request(seed_positions=list(seed), ignore_limits=ignore_limits)
    request.pose.position.x, request.pose.position.y, request.pose.position.z = position
    o = request.pose.orientation
    o.x, o.y, o.z, o.w = quaternion
    return request


@pytest.fixture(scope='module')
def clients(fk_client, ros_client):
    ik_client = service_client(ros_client, ComputeIK, '/scara/compute_ik')
    jac_client = service_client(ros_client, ComputeJacobian, '/scara/compute_jacobian')
    return ros_client[1], ik_client, jac_client, fk_client[2]


def test_ik_answers_match_the_core(clients):
    executor, ik_client, _, _ = clients
    rng = np.random.default_rng(7)
    for _ in range(20):
        q = rng.uniform(ROBOT.lower, ROBOT.upper)
        pose = forward(MODEL, q)
        response = call(executor, ik_client, _ik_request(pose.position, pose.quaternion, q))
        assert response.success, response.message
        assert response.error_code == ComputeIK.Response.SUCCESS
        expected = ik.inverse(MODEL, pose.position, pose.rotation, seed=q)
        np.testing.assert_allclose(response.positions, expected.chosen, atol=1e-9)
        # the seed is one of the solutions, so the nearest one is q itself
        assert ik.joint_distance(MODEL, response.positions, q) < 1e-7
        assert len(response.solutions) == len(expected.solutions)


def test_jacobian_answer_matches_the_core(clients):
    executor, _, jac_client, _ = clients
    q = [0.08, 0.3, 0.2, 0.05]
    response = call(executor, jac_client, ComputeJacobian.Request(positions=q))
    assert response.success and (response.rows, response.cols) == (6, 4)
    np.testing.assert_allclose(np.reshape(response.data, (6, 4)), jacobian(MODEL, q),
                               atol=1e-15)
    # a2 |sin theta2| = 0.4 sin 0.3
    assert response.manipulability == pytest.approx(0.4 * math.sin(0.3), rel=1e-12)
    assert not response.near_singular


NAN = float('nan')
BAD_IK = [
    ((NAN, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0), (), 'not finite', -16),
    ((0.5, -0.3, 0.3), (0.0, 0.0, 0.0, 0.0), (), 'zero quaternion', -16),
    ((0.5, -0.3, 0.3), (0.0, 0.0, 0.0, 2.0), (), 'not 1', -16),
    ((0.5, -0.3, 0.3), (0.0, 0.0, 0.0, math.inf), (), 'not finite', -16),
    ((0.5, -0.3, 0.3), (0.0, 0.0, 0.0, 1.0), (), 'orientation is not reachable', -31),
    ((2.0, -0.3, 0.3), (0.5, 0.5, -0.5, 0.5), (), 'out of reach', -31),
    ((0.5, -0.3, 0.3), (0.5, 0.5, -0.5, 0.5), (0.1, 0.2), 'seed_positions', -17),
    ((0.5, -0.3, 0.3), (0.5, 0.5, -0.5, 0.5), (0.1, NAN, 0, 0), 'seed_positions', -17),
]


@pytest.mark.parametrize('position,quaternion,seed,why,code', BAD_IK,
                         ids=[b[3] for b in BAD_IK])
def test_bad_ik_requests_are_answered(clients, position, quaternion, seed, why, code):
    executor, ik_client, _, server = clients
    response = call(executor, ik_client, _ik_request(position, quaternion, seed))
    assert not response.success and why in response.message and response.error_code == code
    assert server.alive()


@pytest.mark.parametrize('positions', [[], [0.0] * 5, [0.0, 0.0, math.inf, 0.0]])
def test_bad_jacobian_requests_are_answered(clients, positions):
    executor, _, jac_client, server = clients
    response = call(executor, jac_client, ComputeJacobian.Request(positions=positions))
    assert not response.success and response.message
    assert server.alive()


def test_ik_tolerances_and_the_singularity_threshold_are_set_live(clients, ros_client):
    from scara_testing.ros import set_parameters

    executor, ik_client, jac_client, server = clients
    pose = forward(MODEL, np.array([0.1, 0.3, 0.2, 0.05]))
    scaled = tuple(1.0001 * v for v in pose.quaternion)  # norm 1.0001: off by 1e-4
    request = _ik_request(pose.position.tolist(), scaled)
    refused = call(executor, ik_client, request)
    assert not refused.success and 'tolerance 1e-06' in refused.message
    node = '/scara/kinematics_server'
    try:
        result, = set_parameters(ros_client, node, {'ik.quaternion_tolerance': 1e-3})
        assert result.successful, result.reason
        accepted = call(executor, ik_client, request)
        assert accepted.success, accepted.message
        # theta2 = 0.3: |sin 0.3| = 0.296 is near singular below a threshold of 0.5 only
        jac = ComputeJacobian.Request(positions=[0.1, 0.3, 0.2, 0.05])
        assert not call(executor, jac_client, jac).near_singular
        result, = set_parameters(ros_client, node, {'singularity_threshold': 0.5})
        assert result.successful, result.reason
        assert call(executor, jac_client, jac).near_singular
        result, = set_parameters(ros_client, node, {'singularity_threshold': 1.5})
        assert not result.successful  # outside the descriptor's range [0, 1]
    finally:
        set_parameters(ros_client, node, {'ik.quaternion_tolerance': 1e-6,
                                          'singularity_threshold': 0.05})
    assert server.alive()
