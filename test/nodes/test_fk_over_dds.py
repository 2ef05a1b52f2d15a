"""Cross-process: the kinematics server answers ComputeFK over Fast DDS."""
import math

import numpy as np
import pytest
from scara_interfaces.srv import ComputeFK
from scara_kinematics.service_call import call, wait_for_service

pytestmark = pytest.mark.ros


@pytest.fixture(scope='module')
def fk_client(ros_client, start_node):
    node, executor = ros_client
    server = start_node('scara_kinematics', 'kinematics_server')
    client = node.create_client(ComputeFK, '/scara/compute_fk')
    wait_for_service(executor, client, timeout=20.0)
    assert server.alive(), server.output()
    return executor, client, server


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
