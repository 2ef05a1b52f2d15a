"""Joint-trajectory splines: boundary conditions of each degree, continuity, the hold."""
import numpy as np
import pytest
from scara_control.core.trajectory import JointTrajectorySpline, TrajectoryError

START = (np.array([0.1, 0.2, -0.3, 0.05]), np.array([0.05, -0.2, 0.1, 0.0]),
         np.array([0.0, 0.5, -0.4, 0.0]))
TIMES = [1.0, 2.5, 4.0]
POS = np.array([[0.2, 0.5, -0.2, 0.1], [0.3, 0.1, 0.4, 0.15], [0.25, -0.3, 0.2, 0.1]])
VEL = np.array([[0.1, 0.0, 0.2, 0.02], [0.0, -0.3, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0]])
ACC = np.array([[0.0, 0.1, 0.0, 0.0], [0.2, 0.0, -0.1, 0.0], [0.0, 0.0, 0.0, 0.0]])


def central(spline, t, h=1e-6):
    (qp, qdp, _), (qm, qdm, _) = spline.sample(t + h), spline.sample(t - h)
    return (qp - qm) / (2 * h), (qdp - qdm) / (2 * h)


def test_quintic_meets_every_point_with_its_velocity_and_acceleration():
    spline = JointTrajectorySpline(TIMES, POS, VEL, ACC, start=START)
    assert spline.degree == 5
    for value, expected in zip(spline.sample(0.0), START):
        np.testing.assert_allclose(value, expected, atol=1e-12)
    for t, p, v, a in zip(TIMES, POS, VEL, ACC):
        for side in (t - 1e-9, t + 1e-9):  # both segments agree at the knot
            q, qd, qdd = spline.sample(side)
            np.testing.assert_allclose(q, p, atol=1e-8)
            np.testing.assert_allclose(qd, v, atol=1e-7)
            np.testing.assert_allclose(qdd, a, atol=1e-6)
    for t in (0.4, 1.7, 3.3):
        qd, qdd = central(spline, t)
        np.testing.assert_allclose(spline.sample(t)[1], qd, atol=1e-6)
        np.testing.assert_allclose(spline.sample(t)[2], qdd, atol=1e-5)


def test_cubic_meets_positions_and_velocities():
    spline = JointTrajectorySpline(TIMES, POS, VEL, start=START)
    assert spline.degree == 3
    for t, p, v in zip(TIMES, POS, VEL):
        q, qd, _ = spline.sample(t - 1e-9)
        np.testing.assert_allclose(q, p, atol=1e-8)
        np.testing.assert_allclose(qd, v, atol=1e-6)


def test_linear_with_positions_only():
    spline = JointTrajectorySpline(TIMES, POS, start=START)
    assert spline.degree == 1
    np.testing.assert_allclose(spline.sample(0.5)[0], (START[0] + POS[0]) / 2)
    np.testing.assert_allclose(spline.sample(0.5)[1], POS[0] - START[0])


def test_holds_the_last_point_at_rest():
    spline = JointTrajectorySpline(TIMES, POS, VEL, ACC, start=START)
    q, qd, qdd = spline.sample(100.0)
    np.testing.assert_array_equal(q, POS[-1])
    assert not qd.any() and not qdd.any()


def test_a_first_point_at_zero_replaces_the_start():
    spline = JointTrajectorySpline([0.0, 1.0], POS[:2], start=START)
    np.testing.assert_allclose(spline.sample(0.0)[0], POS[0])


@pytest.mark.parametrize('times', [[1.0, 1.0, 2.0], [2.0, 1.0, 3.0], [-1.0, 1.0, 2.0],
                                   [1.0, 2.0]])
def test_bad_times_are_refused(times):
    with pytest.raises(TrajectoryError):
        JointTrajectorySpline(times, POS, start=START)


def test_accelerations_need_velocities():
    with pytest.raises(TrajectoryError, match='without velocities'):
        JointTrajectorySpline(TIMES, POS, None, ACC, start=START)
