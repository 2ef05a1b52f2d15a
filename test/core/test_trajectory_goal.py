"""FollowJointTrajectory goals without ROS: the checks and their codes, tolerance
overrides (0 keeps, -1 erases), and the monitor's path, goal and goal-time judgement."""
import math

import numpy as np
import pytest
from conftest import CONFIG
from scara_control.core.trajectory_goal import (GOAL_TOLERANCE_VIOLATED, INVALID_GOAL,
                                                INVALID_JOINTS, OLD_HEADER_TIMESTAMP,
                                                PATH_TOLERANCE_VIOLATED, SUCCESSFUL, GoalError,
                                                GoalMonitor, JointPoint, Tolerances, check_goal)
from scara_description.core.description import load_description

ROBOT = load_description(str(CONFIG))
NAMES = list(ROBOT.joint_names)
NOW = 1_700_000_000 * 10 ** 9
S = 10 ** 9


def points(*rows):
    return [JointPoint(t, q, qd, ()) for t, q, qd in rows]


def test_a_good_goal_comes_back_in_joint_order():
    # the message names the joints in another order: positions follow the names
    times, read = check_goal(ROBOT, ['joint4', 'joint1', 'joint3', 'joint2'],
                             points((0.5, [0.01, 0.1, 0.3, 0.2], ()),
                                    (1.0, [0.02, 0.2, 0.4, 0.3], [0.0, 0.1, 0.2, 0.3])),
                             0, NOW, 0.5)
    np.testing.assert_array_equal(times, [0.5, 1.0])
    np.testing.assert_array_equal(read[0][0], [0.1, 0.2, 0.3, 0.01])
    assert read[0][1] is None and read[0][2] is None
    np.testing.assert_array_equal(read[1][1], [0.1, 0.3, 0.2, 0.0])


@pytest.mark.parametrize('names, rows, stamp, code, words', [
    (['joint1', 'joint2', 'joint3'], [(1.0, [0, 0, 0], ())], 0, INVALID_JOINTS, 'missing'),
    (NAMES[:3] + ['x'], [(1.0, [0, 0, 0, 0], ())], 0, INVALID_JOINTS, "unknown ['x']"),
    (NAMES[:3] + ['joint1'], [(1.0, [0, 0, 0, 0], ())], 0, INVALID_JOINTS, 'more than once'),
    (NAMES, [], 0, INVALID_GOAL, 'no points'),
    (NAMES, [(1.0, [0, 0, 0, 0], ()), (0.5, [0, 0, 0, 0], ())], 0, INVALID_GOAL,
     'increase strictly'),
    (NAMES, [(-0.1, [0, 0, 0, 0], ())], 0, INVALID_GOAL, 'start at >= 0 s'),
    (NAMES, [(1.0, [0, 0, 0, 0], [0, 0])], 0, INVALID_GOAL, 'velocities has 2 values'),
    (NAMES, [(1.0, [0, math.inf, 0, 0], ())], 0, INVALID_GOAL, 'is not finite'),
    (NAMES, [(1.0, [-0.01, 0, 0, 0], ())], 0, INVALID_GOAL, 'joint1 = -0.01 outside'),
    (NAMES, [(1.0, [0, 0, 0, 0], [0, 0, -4.5, 0])], 0, INVALID_GOAL,
     'joint3 velocity -4.5 beyond the limit 4'),
    (NAMES, [(1.0, [0, 0, 0, 0], ())], NOW - 2 * S, OLD_HEADER_TIMESTAMP, '2.000 s in the past'),
])
def test_every_bad_goal_has_its_code(names, rows, stamp, code, words):
    with pytest.raises(GoalError) as error:
        check_goal(ROBOT, names, points(*rows), stamp, NOW, 0.5)
    assert error.value.code == code and words in str(error.value)


def test_a_stamp_within_the_tolerance_and_multi_dof_parts():
    check_goal(ROBOT, NAMES, points((1.0, [0, 0, 0, 0], ())), NOW - S // 4, NOW, 0.5)  # 0.25 s
    for flags in ({'multi_dof': True}, {'component_tolerances': True}):
        with pytest.raises(GoalError, match='no multi-DOF joints') as error:
            check_goal(ROBOT, NAMES, points((1.0, [0, 0, 0, 0], ())), 0, NOW, 0.5, **flags)
        assert error.value.code == INVALID_GOAL


def test_a_goals_tolerances_keep_erase_or_set_the_defaults():
    base = Tolerances(np.full((4, 3), 0.1), np.full((4, 3), 0.2), 0.5, 0.01)
    new = base.override(NAMES, [('joint2', 0.0, -1.0, 0.3)], [('joint4', 0.05, 0.0, 0.0)], 0.0)
    np.testing.assert_array_equal(new.path[1], [0.1, 0.0, 0.3])  # kept, erased, set
    np.testing.assert_array_equal(new.path[0], [0.1, 0.1, 0.1])
    np.testing.assert_array_equal(new.goal[3], [0.05, 0.2, 0.2])
    assert new.goal_time == 0.5 and base.override(NAMES, [], [], 2.0).goal_time == 2.0
    with pytest.raises(GoalError, match="unknown joint 'wrist'"):
        base.override(NAMES, [('wrist', 0.1, 0, 0)], [], 0.0)
    with pytest.raises(GoalError, match='is not a tolerance'):
        base.override(NAMES, [('joint1', -0.5, 0, 0)], [], 0.0)


Q = np.array([0.1, 0.2, 0.3, 0.05])
ZERO = np.zeros(4)


def test_the_path_tolerance_is_judged_before_the_end():
    path = np.zeros((4, 3))
    path[2, 0] = 1e-3  # joint3 position
    monitor = GoalMonitor(NAMES, Tolerances(path, np.zeros((4, 3)), 0.5, 0.0), NOW, 1.0)
    assert monitor.check(NOW + S // 2, Q, ZERO, Q + [0, 0, 9e-4, 0], ZERO) is None
    outcome = monitor.check(NOW + S // 2, Q, ZERO, Q + [0, 0, 2e-3, 0], ZERO)
    assert outcome.code == PATH_TOLERANCE_VIOLATED
    assert outcome.message == ('joint3 position error 0.002 beyond the path tolerance 0.001')


def test_the_goal_succeeds_within_its_tolerance_or_aborts_after_goal_time():
    goal = np.zeros((4, 3))
    goal[:, 0] = 1e-3
    monitor = GoalMonitor(NAMES, Tolerances(np.zeros((4, 3)), goal, 0.5, 0.01), NOW, 1.0)
    off = Q + [0, 2e-3, 0, 0]
    assert monitor.check(NOW + S + S // 10, Q, ZERO, off, ZERO) is None  # 0.1 s late: waits
    assert monitor.check(NOW + S, Q, [0, 0.02, 0, 0], Q, ZERO) is None  # there, still moving
    late = monitor.check(NOW + S + 6 * S // 10, Q, ZERO, off, ZERO)  # 0.6 s > 0.5 s
    assert late.code == GOAL_TOLERANCE_VIOLATED
    assert 'joint2 position error 0.002 beyond the goal tolerance 0.001' in late.message
    assert 'goal_time_tolerance 0.5 s' in late.message
    done = monitor.check(NOW + S, Q, ZERO, Q + [0, 5e-4, 0, 0], ZERO)
    assert done.succeeded and done.code == SUCCESSFUL
    assert 'joint2 0.0005' in done.message
