"""Reference profiles: consistent derivatives (finite differences), waypoints, limits, IK."""
import math

import numpy as np
import pytest
from conftest import CONFIG
from scara_control.core.profiles import ProfileError, check_profile, make_profile
from scara_description.core.description import load_description
from scara_kinematics.core.forward import forward
from scara_kinematics.core.model import kinematic_model

ROBOT = load_description(str(CONFIG))
Q0 = ROBOT.initial_positions


def assert_consistent(profile, times, h=1e-6, atol=1e-6):
    """qd and qdd equal central differences of q and qd."""
    for t in times:
        _, qd, qdd = profile.sample(t)
        q_plus, qd_plus, _ = profile.sample(t + h)
        q_minus, qd_minus, _ = profile.sample(t - h)
        np.testing.assert_allclose(qd, (q_plus - q_minus) / (2 * h), atol=atol)
        np.testing.assert_allclose(qdd, (qd_plus - qd_minus) / (2 * h), atol=atol)


def test_sine_is_the_seed_test():
    profile = make_profile('sine', ROBOT)
    q, qd, qdd = profile.sample(0.0)
    np.testing.assert_array_equal(q, Q0)  # starts at rest at q0 ...
    np.testing.assert_array_equal(qd, np.zeros(4))
    # ... with qdd(0) = A (2 pi f)^2 and the full swing 2A at half the period (1 s)
    w = 2 * math.pi * 0.5
    np.testing.assert_allclose(qdd, np.array([0.05, 0.5, 0.5, 0.02]) * w * w)
    np.testing.assert_allclose(profile.sample(1.0)[0], Q0 + 2 * np.array([0.05, 0.5, 0.5, 0.02]))
    assert_consistent(profile, np.linspace(0.01, 2.0, 13))
    check_profile(profile, ROBOT, 1e-3)


def test_quintic_rests_at_each_waypoint():
    points = [[0.2, 0.5, -0.5, 0.1], [0.3, -1.0, 1.0, 0.05]]
    profile = make_profile('quintic', ROBOT, waypoints=sum(points, []), durations=[1.0, 2.0])
    for t, point in ((1.0, points[0]), (3.0, points[1]), (10.0, points[1])):
        q, qd, qdd = profile.sample(t)
        np.testing.assert_allclose(q, point, atol=1e-12)
        np.testing.assert_allclose(qd, np.zeros(4), atol=1e-12)
        np.testing.assert_allclose(qdd, np.zeros(4), atol=1e-12)
    # the quintic's peak speed is 15/8 of the mean: at mid-segment
    np.testing.assert_allclose(profile.sample(0.5)[1], 15 / 8 * (np.array(points[0]) - Q0))
    assert_consistent(profile, [0.1, 0.7, 1.3, 2.9])
    check_profile(profile, ROBOT, 1e-3)


def test_cartesian_follows_the_tool_path_with_a_continuous_branch():
    model = kinematic_model(ROBOT)
    q0 = np.array([0.1, 0.6, -0.9, 0.05])
    start = forward(model, q0)
    targets = [[0.45, -0.35, 0.40, -0.1], [0.35, -0.30, 0.60, 0.4]]
    profile = make_profile('cartesian', ROBOT, q0, waypoints=sum(targets, []),
                           durations=[1.5, 1.5])
    check_profile(profile, ROBOT, 1e-3)
    previous = q0
    for t in np.linspace(0.0, 3.0, 301):
        q, qd, qdd = profile.sample(t)
        assert np.max(np.abs(q - previous)) < 0.05  # no branch jump between samples
        previous = q
    pose = forward(model, profile.sample(1.5)[0])  # the first waypoint is reached
    np.testing.assert_allclose([*pose.position, pose.gamma], targets[0], atol=1e-12)
    np.testing.assert_allclose(forward(model, profile.sample(0.0)[0]).position,
                               start.position, atol=1e-12)
    assert profile.sample(0.7)[0][1] > 0  # theta2 keeps the sign it started with
    profile.restart()
    assert_consistent(profile, [0.3, 0.9, 2.2], atol=1e-5)


def test_hold_stays_put():
    q, qd, qdd = make_profile('hold', ROBOT).sample(12.0)
    np.testing.assert_array_equal(q, Q0)
    assert not qd.any() and not qdd.any()


@pytest.mark.parametrize('name, options, words', [
    ('sine', dict(amplitude=[-0.1, 0.5, 0.5, 0.02]), 'limits of joint1'),  # b1 to -0.12
    ('sine', dict(frequency=2.0), 'velocity limit of joint2'),  # 0.5 * 4 pi = 6.3 > 3
    ('sine', dict(frequency=-1.0), 'sine.frequency'),
    ('sine', dict(amplitude=[0.1, 0.1]), 'sine.amplitude'),
    ('quintic', dict(waypoints=[0.2, 0.0, 0.0, 0.3], durations=[10.0]), 'limits of joint4'),
    ('quintic', dict(waypoints=[0.4, 0.0, 0.0, 0.0], durations=[0.2]), 'velocity limit'),
    ('quintic', dict(waypoints=[0.2, 0.0, 0.0], durations=[1.0]), '4 values per waypoint'),
    ('quintic', dict(waypoints=[0.2, 0.0, 0.0, 0.1], durations=[]), 'durations'),
    ('quintic', dict(waypoints=[0.2, 0.0, 0.0, 0.1], durations=[0.0]), 'positive'),
    ('cartesian', dict(waypoints=[0.45, -0.35, 0.4, 0.0, 0.9, -0.3, 0.3, 0.0],
                       durations=[1.0, 1.0]), 'velocity limit'),  # speeds blow up first
    ('cartesian', dict(waypoints=[0.9, -0.3, 0.3, 0.0], durations=[1.0]), 'out of reach'),
    ('cartesian', dict(waypoints=[0.45, -0.35, 0.4, 0.0], durations=[1.0, 1.0]), 'durations'),
    ('spiral', {}, 'expected one of'),
])
def test_bad_profiles_are_refused_with_the_reason(name, options, words):
    q0 = [0.1, 0.6, -0.9, 0.05] if name == 'cartesian' else None
    with pytest.raises(ProfileError, match=words):
        check_profile(make_profile(name, ROBOT, q0, **options), ROBOT, 1e-3)


def test_a_tool_point_out_of_reach_is_named():
    with pytest.raises(ProfileError, match=r'out of reach by 0\.25 m'):  # |0.9 - 0.25| - 0.4
        make_profile('cartesian', ROBOT, [0.1, 0.6, -0.9, 0.05],
                     waypoints=[0.9, -0.3, 0.3, 0.0], durations=[1.0])


def test_cartesian_starts_from_the_stretched_arm_and_draws_straight_lines():
    model = kinematic_model(ROBOT)
    a, b = [0.45, -0.35, 0.40, -0.1], [0.35, -0.30, 0.60, 0.4]
    profile = make_profile('cartesian', ROBOT, waypoints=a + b, durations=[2.0, 2.0])
    check_profile(profile, ROBOT, 1e-3)  # from q0 = (0.08, 0, 0, 0): sin theta2 = 0
    for u in (0.25, 0.5, 0.75):  # between the waypoints the tool is on the line a-b
        pose = forward(model, profile.sample(2.0 + 2.0 * u)[0])
        s = (pose.position[0] - a[0]) / (b[0] - a[0])
        np.testing.assert_allclose([*pose.position, pose.gamma],
                                   np.add(a, s * np.subtract(b, a)), atol=1e-12)
