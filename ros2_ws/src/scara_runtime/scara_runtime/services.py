"""Services, both ends: a server that always answers, and a client that spins cheaply.

Server: ``serve`` creates a service whose callback, if it raises, still answers
(``success = false`` and the error in ``message``) and logs the traceback,
throttled; the client never waits for its own timeout.
Client: on this runtime the executor's spin-until-future-complete helper costs
~15 ms a call, while spinning ``spin_once`` until the future is done costs
~0.2 ms (DESIGN §4): ``call`` does the second.
"""
from __future__ import annotations

import time
import traceback
from typing import Callable

from rclpy.client import Client
from rclpy.executors import Executor
from rclpy.node import Node

from .throttled_log import ThrottledLog


def failure_response(srv_type, error: BaseException):
    """A fresh response of ``srv_type`` saying that the server failed, and how."""
    response = srv_type.Response()
    if hasattr(response, 'success'):
        response.success = False
    if hasattr(response, 'message'):
        response.message = f'internal error: {type(error).__name__}: {error}'
    return response


def serve(node: Node, srv_type, name: str, callback: Callable, stats=None):
    """``node.create_service`` with a callback that answers even when it raises; with
    ``stats`` (runtime.diagnostics.ServiceStats) each answer is counted and timed."""
    log = ThrottledLog(node.get_logger())
    service = None

    def answer(request, response):
        started = time.perf_counter()
        failed = False
        try:
            response = callback(request, response)
        except Exception as error:  # a bug: the client is told, the node lives on
            log.error('failed', f'{service.srv_name} failed:\n{traceback.format_exc()}')
            response = failure_response(srv_type, error)
            failed = True
        if stats is not None:
            stats.record(time.perf_counter() - started,
                         not failed and getattr(response, 'success', True) is False, failed)
        return response
    service = node.create_service(srv_type, name, answer)
    return service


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


class Deferred:
    """A service answer given later: a StreamExecutor service callback that returns one
    sends nothing now; ``answer(response)`` sends it once it is ready (a simulation step
    that takes several ticks). Until the executor has bound it, an answer is held."""

    def __init__(self) -> None:
        self._send = None
        self._held = None

    def bind(self, send) -> None:
        self._send = send
        if self._held is not None:
            send(self._held)

    def answer(self, response) -> None:
        if self._send is None:
            self._held = response
        else:
            self._send(response)
