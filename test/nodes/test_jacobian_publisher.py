"""Cross-process: the Jacobian publisher maps joints by name and drops malformed states."""
import math
import time

import numpy as np
import pytest
from conftest import CONFIG
from rclpy.qos import QoSProfile, ReliabilityPolicy
from scara_description.core.description import load_description
from scara_interfaces.msg import JacobianStamped
from scara_kinematics.core.jacobian import jacobian, jacobian_dot
from scara_kinematics.core.model import kinematic_model
from sensor_msgs.msg import JointState

pytestmark = pytest.mark.ros
MODEL = kinematic_model(load_description(str(CONFIG)))
QOS = QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE)


@pytest.fixture(scope='module')
def link(ros_client, start_node):
    node, executor = ros_client
    publisher_node = start_node('scara_kinematics', 'jacobian_publisher')
    received = []
    node.create_subscription(JacobianStamped, '/scara/jacobian', received.append, QOS)
    states = node.create_publisher(JointState, '/scara/joint_states', QOS)
    deadline = time.monotonic() + 20.0
    while states.get_subscription_count() == 0 or node.count_publishers('/scara/jacobian') == 0:
        assert time.monotonic() < deadline, 'jacobian_publisher not discovered'
        executor.spin_once(timeout_sec=0.05)
    # discovery completes on each side in its own time: repeat until a state is answered
    while not received:
        assert time.monotonic() < deadline, 'jacobian_publisher never answered'
        states.publish(_state(1, ['joint1', 'joint2', 'joint3', 'joint4'], [0.1, 0.2, 0.3, 0.0]))
        _collect(executor, received, 1, timeout=0.2)
    _collect(executor, received, 10 ** 6, timeout=0.3)  # the answers to earlier tries
    received.clear()
    return executor, states, received, publisher_node


def _state(sec, names, position, velocity=()):
    msg = JointState(name=list(names), position=list(position), velocity=list(velocity))
    msg.header.stamp.sec = sec
    return msg


def _collect(executor, received, count, timeout=5.0):
    deadline = time.monotonic() + timeout
    while len(received) < count and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.05)


def test_shuffled_names_are_mapped_by_name(link):
    executor, states, received, _ = link
    received.clear()
    q = np.array([0.1, 0.4, -0.9, 0.05])
    qd = np.array([0.2, -0.5, 0.7, 0.01])
    order = [2, 0, 3, 1]  # joint3, joint1, joint4, joint2
    names = [f'joint{k + 1}' for k in order]
    states.publish(_state(11, names, q[order], qd[order]))
    _collect(executor, received, 1)
    assert len(received) == 1
    out = received[0]
    assert out.header.stamp.sec == 11 and out.header.frame_id == 'base_link'
    assert out.joint_names == ['joint1', 'joint2', 'joint3', 'joint4']
    np.testing.assert_allclose(np.reshape(out.data, (6, 4)), jacobian(MODEL, q), atol=1e-15)
    np.testing.assert_allclose(np.reshape(out.data_dot, (6, 4)), jacobian_dot(MODEL, q, qd),
                               atol=1e-15)
    assert out.manipulability == pytest.approx(0.4 * math.sin(0.4), rel=1e-12)


def test_malformed_states_are_dropped_and_the_node_goes_on(link):
    executor, states, received, node = link
    received.clear()
    names = ['joint1', 'joint2', 'joint3', 'joint4']
    bad = [
        _state(21, names[:3], [0.1, 0.2, 0.3]),  # missing joint
        _state(22, names[:3] + ['elbow'], [0.1, 0.2, 0.3, 0.0]),  # unknown joint
        _state(23, names, [0.1, 0.2, 0.3]),  # wrong length
        _state(24, names, [0.1, float('nan'), 0.3, 0.0]),  # non-finite
        _state(25, names, [0.1, 0.2, 0.3, 0.0], [0.0, math.inf, 0.0, 0.0]),
        _state(26, names, [0.1, 0.2, 0.3, 0.0], [0.0, 0.0]),
    ]
    for msg in bad:
        states.publish(msg)
    states.publish(_state(30, names, [0.1, 0.0, 0.3, 0.0]))  # good, no velocities
    _collect(executor, received, 1)
    executor.spin_once(timeout_sec=0.3)
    assert [m.header.stamp.sec for m in received] == [30]
    assert list(received[0].data_dot) == []
    assert received[0].near_singular  # theta2 = 0: det Jr = a2 sin theta2 = 0
    assert node.alive()
    assert 'dropped' in node.output()


def test_diagnostics_count_the_states_in_dropped_and_answered(link, capture):
    """'jacobian_publisher: jacobian' on /diagnostics (each 1 s): 5 good states and 2
    malformed ones published here appear in its totals as 7 in, 2 dropped and 5
    Jacobians out (the Jacobians this test receives), and the period that held the drops
    says WARN with the reason."""
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus

    executor, states, received, _ = link
    rx = capture({'/diagnostics': DiagnosticArray}, 'jacobian_diagnostics')
    name = 'jacobian_publisher: jacobian'

    def reports():
        return [(s, {v.key: v.value for v in s.values}) for _, a in rx.messages('/diagnostics')
                for s in a.status if s.name == name]
    deadline = time.monotonic() + 20
    while len(reports()) < 2:
        assert time.monotonic() < deadline, 'no jacobian status on /diagnostics'
        time.sleep(0.1)
    _, before = reports()[-1]
    seen = len(reports())
    received.clear()
    names = ['joint1', 'joint2', 'joint3', 'joint4']
    for k in range(5):
        states.publish(_state(40 + k, names, [0.1, 0.2 * k, 0.3, 0.0]))
    states.publish(_state(46, names[:3], [0.1, 0.2, 0.3]))  # a joint missing
    states.publish(_state(47, names, [0.1, float('nan'), 0.3, 0.0]))
    _collect(executor, received, 5)
    while len(reports()) < seen + 3:  # the period of the states reported, and one more
        assert time.monotonic() < deadline + 10, 'the reports stopped'
        executor.spin_once(timeout_sec=0.1)
    status, after = reports()[-1]
    assert len(received) == 5
    assert status.hardware_id == '/scara'

    def delta(key):
        return int(after[key]) - int(before[key])
    assert (delta('joint states received'), delta('dropped'),
            delta('Jacobians published')) == (7, 2, 5)
    period = [(s, v) for s, v in reports()[seen:] if int(v['dropped in the period'])]
    assert period and period[0][0].level == DiagnosticStatus.WARN
    assert 'dropped: the last because' in period[0][0].message, period[0][0].message
    assert 0 < float(period[0][1]['time per answer mean (us)']) <= float(
        period[0][1]['time per answer max (us)'])
