"""One benchmark client process: N round trips of one service, latencies (ms) as JSON.

    python service_client.py SERVICE COUNT    (SERVICE: compute_fk | compute_ik |
                                compute_jacobian | compute_dynamics | trigger | all)
Waits for the service(s), warms up, then prints {"ms": {service: [...]}, "lost": {...}}.
"""
from __future__ import annotations

import json
import sys
import time

import rclpy
from rclpy.executors import SingleThreadedExecutor
from scara_runtime.services import ServiceTimeout, call, wait_for_service

Q = [0.08, 0.3, 0.2, 0.05]


def requests():
    """(type, service name, request) of every benchmarked service."""
    from geometry_msgs.msg import Pose
    from scara_interfaces.srv import ComputeDynamics, ComputeFK, ComputeIK, ComputeJacobian
    from std_srvs.srv import Trigger

    from scara_description.core.rotations import arm_quaternion

    pose = Pose()  # the tool pose at Q (DESIGN §1 sanity figures), gamma = 0.5
    pose.position.x, pose.position.y, pose.position.z = 0.601530, -0.307700, 0.318064
    (pose.orientation.x, pose.orientation.y, pose.orientation.z,
     pose.orientation.w) = arm_quaternion(0.5)
    return {
        'trigger': (Trigger, '/scara/bench_trigger', Trigger.Request()),
        'compute_fk': (ComputeFK, '/scara/compute_fk', ComputeFK.Request(positions=Q)),
        'compute_ik': (ComputeIK, '/scara/compute_ik', ComputeIK.Request(pose=pose)),
        'compute_jacobian': (ComputeJacobian, '/scara/compute_jacobian',
                             ComputeJacobian.Request(positions=Q)),
        'compute_dynamics': (ComputeDynamics, '/scara/compute_dynamics',
                             ComputeDynamics.Request(positions=Q, velocities=[0.1, 0.5, -0.3,
                                                                              0.05],
                                                     accelerations=[0.2, 1.0, -1.0, 0.1])),
    }


def main(argv: list[str]) -> int:
    """SERVICE or ``all`` (every service in turn, so they all see the same machine load)."""
    name, count = argv[0], int(argv[1])
    rclpy.init()
    node = rclpy.create_node(f'bench_client_{name}')
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    table = requests()
    names = list(table) if name == 'all' else [name]
    clients = {}
    for key in names:
        srv_type, srv_name, request = table[key]
        clients[key] = (node.create_client(srv_type, srv_name), request)
        wait_for_service(executor, clients[key][0], 60.0)
    for key, (client, request) in clients.items():
        warm = 0
        while warm < 100:  # the first answers can be lost while discovery completes
            try:
                response = call(executor, client, request, timeout=1.0)
                warm += 1
            except ServiceTimeout:
                pass
        assert response.success, response.message
    times = {key: [] for key in names}
    lost = {key: 0 for key in names}
    for _ in range(count):
        for key, (client, request) in clients.items():
            start = time.perf_counter()
            try:
                call(executor, client, request, timeout=2.0)
            except ServiceTimeout:
                lost[key] += 1
                continue
            times[key].append((time.perf_counter() - start) * 1e3)
    print(json.dumps({'ms': times, 'lost': lost}))
    node.destroy_node()
    rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
