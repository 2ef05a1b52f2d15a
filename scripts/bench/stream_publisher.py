"""Publish JointState on each TOPIC at RATE Hz for SECONDS (stamp.sec = index); print the
count.

    python stream_publisher.py TOPIC[,TOPIC...] RATE SECONDS
Waits for a subscriber on every topic first, prints ``publishing`` as it starts;
deadlines are absolute, late ones are caught up.
"""
from __future__ import annotations

import json
import sys
import time

import rclpy
from scara_runtime.qos import PUBLISH_QOS
from sensor_msgs.msg import JointState


def main(argv: list[str]) -> int:
    topics, rate, seconds = argv[0].split(','), float(argv[1]), float(argv[2])
    rclpy.init()
    node = rclpy.create_node('bench_stream_publisher')
    publishers = [node.create_publisher(JointState, topic, PUBLISH_QOS) for topic in topics]
    deadline = time.monotonic() + 30.0
    while any(p.get_subscription_count() == 0 for p in publishers):
        if time.monotonic() > deadline:
            print('no subscriber', file=sys.stderr)
            return 1
        time.sleep(0.05)
    time.sleep(1.0)
    msg = JointState(name=['joint1', 'joint2', 'joint3', 'joint4'], position=[0.0] * 4,
                     velocity=[0.0] * 4, effort=[0.0] * 4)
    count = int(rate * seconds)
    print('publishing', flush=True)
    start = time.monotonic()
    for k in range(count):
        wait = start + k / rate - time.monotonic()
        if wait > 0:
            time.sleep(wait)
        msg.header.stamp.sec = k
        for publisher in publishers:
            publisher.publish(msg)
    elapsed = time.monotonic() - start
    time.sleep(1.0)
    print(json.dumps({'published': count * len(topics), 'seconds': elapsed}))
    node.destroy_node()
    rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
