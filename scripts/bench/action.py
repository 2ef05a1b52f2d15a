"""Benchmark group ``action``: follow_joint_trajectory on the running loop (container).

- goal acceptance: 100 goals sent one after the other (each preempts the one before),
  the time from send_goal to the accepted response (p50, p99);
- a three-point goal to SUCCESSFUL, with the final error per joint;
- the CPU the action server adds: the container's CPU over the same window with no
  goal (the reference tracked) and with a goal executing (feedback at 20 Hz).
"""
from __future__ import annotations

import signal
import time

import numpy as np
from loop import _cpu_seconds, _start

NAMES = ['joint1', 'joint2', 'joint3', 'joint4']
ACTION = '/scara/computed_torque_controller/follow_joint_trajectory'


def _spin_until(executor, done, timeout: float) -> None:
    deadline = time.monotonic() + timeout
    while not done():
        if time.monotonic() > deadline:
            raise TimeoutError('no answer from the action server')
        executor.spin_once(timeout_sec=0.001)


def _goal(points, tolerance: float = 0.0):
    from control_msgs.action import FollowJointTrajectory
    from control_msgs.msg import JointTolerance
    from scara_runtime.messages.stamps import set_stamp
    from trajectory_msgs.msg import JointTrajectoryPoint

    goal = FollowJointTrajectory.Goal()
    goal.trajectory.joint_names = NAMES
    for t, q in points:
        point = JointTrajectoryPoint(positions=[float(v) for v in q])
        set_stamp(point.time_from_start, int(t * 1e9))
        goal.trajectory.points.append(point)
    if tolerance:
        goal.goal_tolerance = [JointTolerance(name=n, position=tolerance) for n in NAMES]
        set_stamp(goal.goal_time_tolerance, 2 * 10 ** 9)
    return goal


def bench_action(window: float = 10.0) -> dict:
    import rclpy
    from control_msgs.action import FollowJointTrajectory
    from rclpy.action import ActionClient
    from rclpy.executors import SingleThreadedExecutor

    container = _start('scara_container', '--nodes', 'reference,simulator,controller')
    rclpy.init()
    node = rclpy.create_node('bench_action')
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    client = ActionClient(node, FollowJointTrajectory, ACTION)
    feedback = []
    try:
        _spin_until(executor, client.server_is_ready, 30.0)
        time.sleep(2.0)  # the loop settles
        q0 = np.array([0.08, 0.0, 0.0, 0.0])
        # the CPU with no goal, then with one executing over the same window
        before = _cpu_seconds(container.pid)
        time.sleep(window)
        idle = (_cpu_seconds(container.pid) - before) / window
        long_goal = _goal([(window + 2.0, q0 + [0.1, 0.5, -0.5, 0.05])])
        sent = client.send_goal_async(long_goal, feedback_callback=feedback.append)
        _spin_until(executor, sent.done, 10.0)
        before, start = _cpu_seconds(container.pid), time.monotonic()
        while time.monotonic() - start < window:
            executor.spin_once(timeout_sec=0.01)
        busy = (_cpu_seconds(container.pid) - before) / window
        feedback_hz = len(feedback) / (time.monotonic() - start + 1e-9)
        # acceptance latency, each goal preempting the one before
        latencies = []
        for k in range(100):
            goal = _goal([(1.0, q0 + [0.01 * (k % 5), 0.0, 0.0, 0.0])])
            start = time.perf_counter()
            sent = client.send_goal_async(goal)
            _spin_until(executor, sent.done, 10.0)
            latencies.append((time.perf_counter() - start) * 1e3)
            assert sent.result().accepted
        last = sent.result().get_result_async()
        _spin_until(executor, last.done, 20.0)
        # a three-point goal to SUCCESSFUL
        points = [(1.0, [0.12, 0.3, -0.2, 0.05]), (2.0, [0.2, 0.5, -0.5, 0.1]),
                  (3.0, [0.15, 0.2, 0.1, 0.06])]
        sent = client.send_goal_async(_goal(points, tolerance=1e-3))
        _spin_until(executor, sent.done, 10.0)
        done = sent.result().get_result_async()
        _spin_until(executor, done.done, 20.0)
        outcome = done.result()
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
        container.send_signal(signal.SIGTERM)
        container.wait(15)
    return {'accept_ms_p50': float(np.percentile(latencies, 50)),
            'accept_ms_p99': float(np.percentile(latencies, 99)),
            'cpu_no_goal': idle, 'cpu_with_goal': busy, 'feedback_hz': feedback_hz,
            'three_point_status': int(outcome.status),
            'three_point_code': int(outcome.result.error_code),
            'three_point_result': outcome.result.error_string}


def show(result: dict) -> None:
    print(f"goal accepted in p50 {result['accept_ms_p50']:.2f} ms, p99 "
          f"{result['accept_ms_p99']:.2f} ms (100 goals, each preempting the one before)")
    print(f"container CPU: {result['cpu_no_goal'] * 100:.0f} % with no goal, "
          f"{result['cpu_with_goal'] * 100:.0f} % with a goal executing (feedback "
          f"{result['feedback_hz']:.1f} Hz): the action adds "
          f"{(result['cpu_with_goal'] - result['cpu_no_goal']) * 100:.1f} % of a core")
    print(f"three-point goal: status {result['three_point_status']} (4 = SUCCEEDED), "
          f"error_code {result['three_point_code']}: {result['three_point_result']}")
