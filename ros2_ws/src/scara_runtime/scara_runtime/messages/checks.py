"""Checks of values that come from outside (requests, messages, parameters): what is wrong
and why. No rclpy import here."""
from __future__ import annotations

import math
from typing import Any, Iterable

import numpy as np


class InputError(ValueError):
    """An input is malformed; the message says which and why."""


class NonFiniteInput(InputError):
    """An input holds NaN or inf (a sensor or a peer gone wrong, not a typo)."""


def joint_vector(values, what: str = 'positions', size: int = 4) -> np.ndarray:
    """``values`` as a finite float array of ``size``, or InputError naming ``what``."""
    if len(values) != size:
        raise InputError(f'{what}: expected {size} values in joint order '
                         f'[b1, theta2, theta3, b4], got {len(values)}')
    array = np.asarray(values, dtype=float)
    if not np.isfinite(array).all():
        k = int(np.flatnonzero(~np.isfinite(array))[0])
        raise InputError(f'{what}[{k}] = {array[k]}: not a finite number')
    return array


def unit_quaternion(x: float, y: float, z: float, w: float,
                    tolerance: float = 1e-6) -> tuple[float, float, float, float]:
    """A finite quaternion of norm 1 within ``tolerance``, renormalised; else InputError."""
    values = (x, y, z, w)
    if not all(math.isfinite(v) for v in values):
        raise InputError(f'orientation ({x}, {y}, {z}, {w}): not finite')
    norm = math.sqrt(x * x + y * y + z * z + w * w)
    if norm == 0.0:
        raise InputError('orientation (0, 0, 0, 0): the zero quaternion is no rotation')
    if abs(norm - 1.0) > tolerance:
        raise InputError(f'orientation ({x}, {y}, {z}, {w}): norm {norm:.9g} is not 1 '
                         f'(tolerance {tolerance:g}); normalise it')
    return (x / norm, y / norm, z / norm, w / norm)


def finite_vector3(x: float, y: float, z: float, what: str) -> np.ndarray:
    """A finite 3-vector, or InputError naming ``what``."""
    if not all(math.isfinite(v) for v in (x, y, z)):
        raise InputError(f'{what} ({x}, {y}, {z}): not finite')
    return np.array([x, y, z])


def float_array(name: str, value: Any, size: int = 4, minimum: float | None = None
                ) -> list[float]:
    """A parameter ``value`` as ``size`` finite floats (>= ``minimum``), or InputError
    naming ``name``."""
    if isinstance(value, (str, bytes)) or not isinstance(value, Iterable):
        raise InputError(f'{name} = {value!r}: expected an array of numbers')
    try:
        values = [float(v) for v in value]
    except (TypeError, ValueError):
        raise InputError(f'{name} = {list(value)!r}: expected numbers') from None
    if size and len(values) != size:
        raise InputError(f'{name} = {values}: expected {size} values in joint order')
    if not all(math.isfinite(v) for v in values):
        raise InputError(f'{name} = {values}: not all finite')
    if minimum is not None and any(v < minimum for v in values):
        raise InputError(f'{name} = {values}: every value must be >= {minimum:g}')
    return values


def bounded(name: str, value: Any, low: float, high: float) -> float:
    """A parameter ``value`` as a float in [low, high], or InputError naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InputError(f'{name} = {value!r}: expected a number')
    if not low <= value <= high:
        raise InputError(f'{name} = {value!r}: expected a value in [{low:g}, {high:g}]')
    return float(value)


def choice(name: str, value: Any, choices) -> str:
    """A parameter ``value`` that must be one of ``choices``, or InputError naming ``name``."""
    if value not in choices:
        raise InputError(f'{name} = {value!r}: expected {" | ".join(choices)}')
    return value
