"""Cross-process: the dynamics server over Fast DDS, against the core; bad inputs refused."""
import math

import numpy as np
import pytest
from conftest import CONFIG
from scara_description.core.description import load_description
from scara_dynamics.core.pinocchio_dynamics import PinocchioDynamics
from scara_interfaces.srv import ComputeDynamics
from scara_testing.ros import service_client
from scara_runtime.services import call

pytestmark = pytest.mark.ros
PIN = PinocchioDynamics(load_description(str(CONFIG)))


@pytest.fixture(scope='module')
def dynamics(ros_client, start_node):
    server = start_node('scara_dynamics', 'dynamics_server')
    client = service_client(ros_client, ComputeDynamics, '/scara/compute_dynamics')
    return ros_client[1], client, server


def _request(q, qd, qdd, backend=''):
    return ComputeDynamics.Request(positions=list(q), velocities=list(qd),
                                   accelerations=list(qdd), backend=backend)


@pytest.mark.parametrize('backend', ['', 'closed_form', 'generated', 'pinocchio'])
def test_answers_match_pinocchio(dynamics, backend):
    executor, client, _ = dynamics
    rng = np.random.default_rng(3)
    for _ in range(10):
        q = rng.uniform([0, -2.9, -2.9, 0], [0.5, 2.9, 2.9, 0.2])
        qd, qdd = rng.uniform(-2, 2, 4), rng.uniform(-5, 5, 4)
        response = call(executor, client, _request(q, qd, qdd, backend))
        assert response.success, response.message
        np.testing.assert_allclose(response.effort, PIN.inverse_dynamics(q, qd, qdd),
                                   rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(np.reshape(response.mass_matrix, (4, 4)),
                                   PIN.mass_matrix(q), rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(response.coriolis, PIN.coriolis(q, qd), atol=1e-9)
        np.testing.assert_allclose(response.gravity, PIN.gravity(q), atol=1e-12)


BAD = [
    (([0.1, 0.2], [0] * 4, [0] * 4, ''), 'positions: expected 4'),
    (([0.1] * 4, [0] * 5, [0] * 4, ''), 'velocities: expected 4'),
    (([0.1] * 4, [0] * 4, [0, math.nan, 0, 0], ''), 'accelerations[1] = nan'),
    (([0.1, math.inf, 0, 0], [0] * 4, [0] * 4, ''), 'not a finite number'),
    (([0.1] * 4, [0] * 4, [0] * 4, 'mujoco'), "backend 'mujoco': unknown"),
]


@pytest.mark.parametrize('args,why', BAD, ids=[b[1] for b in BAD])
def test_bad_requests_are_refused(dynamics, args, why):
    executor, client, server = dynamics
    response = call(executor, client, _request(*args))
    assert not response.success and why in response.message, response.message
    assert server.alive()
