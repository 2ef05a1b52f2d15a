"""One soak client: compute_ik as fast as it goes with random and malformed requests.

    python soak_client.py SECONDS SEED
Valid requests are the tool poses of random joint vectors within the limits (FK by
Pinocchio, a second route): each must succeed, and the solution chosen must have
that same pose (Pinocchio again). Malformed ones (NaN position, unnormalised
quaternion, rotation outside the arm's family, out of reach, bad seed length) must
fail with their error code and a message. An answer missing for 2 s is retried
(the same request, up to 3 times) and counted. Prints a JSON report.
"""
from __future__ import annotations

import json
import math
import sys
import time

import numpy as np
import pinocchio as pin
import rclpy
from rclpy.executors import SingleThreadedExecutor
from scara_description.core.description import load_description
from scara_interfaces.srv import ComputeIK
from scara_kinematics.core.pinocchio_model import build_pinocchio_model
from scara_runtime.services import ServiceTimeout, call, wait_for_service

from .ros import CONFIG

R = ComputeIK.Response


class Oracle:
    """Poses of joint vectors by Pinocchio."""

    def __init__(self):
        robot = load_description(CONFIG)
        self.robot = robot
        self.model = build_pinocchio_model(robot)
        self.data = self.model.createData()
        self.tool = self.model.getFrameId(robot.tool_frame)

    def pose(self, q):
        pin.framesForwardKinematics(self.model, self.data, np.asarray(q, dtype=float))
        placement = self.data.oMf[self.tool]
        return placement.translation.copy(), pin.Quaternion(placement.rotation)


def request_for(oracle: Oracle, rng, kind: str):
    """(request, expected error code) of one kind."""
    low, high = oracle.robot.lower, oracle.robot.upper
    q = rng.uniform(low + 1e-3, high - 1e-3)
    position, quaternion = oracle.pose(q)
    request = ComputeIK.Request()
    request.pose.position.x, request.pose.position.y, request.pose.position.z = \
        (float(v) for v in position)
    o = request.pose.orientation
    o.x, o.y, o.z, o.w = quaternion.x, quaternion.y, quaternion.z, quaternion.w
    if kind == 'valid':
        request.seed_positions = [float(v) for v in q]
        return request, R.SUCCESS
    if kind == 'nan':
        request.pose.position.y = math.nan
        return request, R.INVALID_GOAL_CONSTRAINTS
    if kind == 'unnormalised':  # |q| = 1.5
        o.x, o.y, o.z, o.w = 1.5 * o.x, 1.5 * o.y, 1.5 * o.z, 1.5 * o.w
        return request, R.INVALID_GOAL_CONSTRAINTS
    if kind == 'orientation':  # tool z axis tilted away from -y0
        o.x, o.y, o.z, o.w = 0.0, 0.0, math.sin(0.2), math.cos(0.2)
        return request, R.NO_IK_SOLUTION
    if kind == 'unreachable':
        request.pose.position.x = 2.0
        return request, R.NO_IK_SOLUTION
    if kind == 'bad_seed':
        request.seed_positions = [0.1, 0.2]
        return request, R.INVALID_ROBOT_STATE
    raise ValueError(kind)


KINDS = ['valid'] * 5 + ['nan', 'unnormalised', 'orientation', 'unreachable', 'bad_seed']


def main(argv: list[str]) -> int:
    seconds, seed = float(argv[0]), int(argv[1])
    rng = np.random.default_rng(seed)
    oracle = Oracle()
    rclpy.init()
    node = rclpy.create_node(f'soak_client_{seed}')
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    client = node.create_client(ComputeIK, '/scara/compute_ik')
    wait_for_service(executor, client, 60.0)
    report = {'calls': 0, 'valid': 0, 'malformed': 0, 'wrong': [], 'retried': 0,
              'unanswered': 0}
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        kind = KINDS[int(rng.integers(len(KINDS)))]
        request, expected = request_for(oracle, rng, kind)
        response = None
        for attempt in range(3):
            try:
                response = call(executor, client, request, timeout=2.0)
                break
            except ServiceTimeout:
                report['retried'] += 1
        report['calls'] += 1
        if response is None:
            report['unanswered'] += 1
            continue
        report['valid' if kind == 'valid' else 'malformed'] += 1
        problem = None
        if response.error_code != expected:
            problem = f'{kind}: error_code {response.error_code}, expected {expected}'
        elif kind == 'valid':
            if not response.success:
                problem = f'valid pose refused: {response.message}'
            else:
                position, quaternion = oracle.pose(response.positions)
                p = request.pose.position
                if np.abs(position - [p.x, p.y, p.z]).max() > 1e-9:
                    problem = f'solution {list(response.positions)} misses the pose'
        elif response.success or not response.message:
            problem = f'{kind}: success {response.success}, message {response.message!r}'
        if problem and len(report['wrong']) < 20:
            report['wrong'].append(problem)
        elif problem:
            report['wrong'].append('...')
    print(json.dumps(report))
    node.destroy_node()
    rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
