"""Time-aligned setpoints: the buffer answers the setpoint at any stamp."""
import math

import numpy as np
from scara_kinematics.core.setpoints import SetpointBuffer

W = 2 * math.pi * 0.5
A = np.array([0.05, 0.5, 0.5, 0.02])


def sine(t):
    return A * (1 - math.cos(W * t)), A * W * math.sin(W * t), A * W * W * math.cos(W * t)


def filled(start_ns=10**12, count=100, period_ns=1_000_000):
    buffer = SetpointBuffer()
    for k in range(count):
        buffer.add(start_ns + k * period_ns, *sine(k * 1e-3))
    return buffer


def test_between_samples_the_setpoint_is_carried_to_the_stamp():
    buffer = filled()
    t = 0.0503  # 0.3 ms after the sample of 50 ms
    found, carried = buffer.at(10**12 + int(t * 1e9))
    assert abs(carried - 3e-4) < 1e-12
    exact = sine(t)
    # second-order Taylor over 0.3 ms: error ~ A W^3 dt^3 / 6, about 7e-12 rad
    np.testing.assert_allclose(found.position, exact[0], atol=1e-10)
    np.testing.assert_allclose(found.velocity, exact[1], atol=1e-7)


def test_an_exact_stamp_returns_that_sample():
    buffer = filled()
    found, carried = buffer.at(10**12 + 42 * 1_000_000)
    assert carried == 0.0
    np.testing.assert_array_equal(found.position, sine(0.042)[0])


def test_newer_than_all_is_carried_forward_and_older_than_all_back():
    buffer = filled(count=10)
    _, carried = buffer.at(10**12 + 29 * 1_000_000)
    assert abs(carried - 0.020) < 1e-12
    _, carried = buffer.at(10**12 - 5_000_000)
    assert abs(carried - 0.005) < 1e-12


def test_a_stamp_going_back_starts_a_new_stream():
    buffer = filled(count=10)
    buffer.add(5, *sine(0.0))
    assert len(buffer) == 1 and buffer.newest_stamp() == 5


def test_empty_buffer_has_no_setpoint():
    assert SetpointBuffer().at(0) is None
