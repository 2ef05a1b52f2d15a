"""Calling a ROS 2 service from a script or test with the cheap spin_once pattern.

On this runtime the executor's spin-until-future-complete helper costs ~15 ms a call,
while spinning ``spin_once`` until the future is done costs ~0.2 ms (DESIGN §4).
"""
from __future__ import annotations

import time

from rclpy.client import Client
from rclpy.executors import Executor


class ServiceTimeout(TimeoutError):
    """The service did not appear, or did not answer, within the deadline."""


def wait_for_service(executor: Executor, client: Client, timeout: float) -> None:
    """Spin until ``client``'s service is discovered, or raise ServiceTimeout."""
    deadline = time.monotonic() + timeout
    while not client.service_is_ready():
        if time.monotonic() > deadline:
            raise ServiceTimeout(f'service {client.srv_name} not available after {timeout} s')
        executor.spin_once(timeout_sec=0.05)


def call(executor: Executor, client: Client, request, timeout: float = 5.0):
    """Send ``request`` and spin ``spin_once`` until the answer, or ServiceTimeout."""
    future = client.call_async(request)
    deadline = time.monotonic() + timeout
    while not future.done():
        remaining = deadline - time.monotonic()
        if remaining <= 0.0:
            client.remove_pending_request(future)
            raise ServiceTimeout(f'service {client.srv_name} did not answer in {timeout} s')
        executor.spin_once(timeout_sec=min(remaining, 0.1))
    return future.result()
