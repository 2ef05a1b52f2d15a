"""Stamps (builtin_interfaces/Time, or anything with ``sec`` and ``nanosec``) and integer
nanoseconds: the suite's one conversion each way. No rclpy import here."""
from __future__ import annotations

NS_PER_S = 1_000_000_000


def stamp_ns(stamp) -> int:
    """A stamp as integer nanoseconds."""
    return stamp.sec * NS_PER_S + stamp.nanosec


def set_stamp(stamp, nanoseconds: int) -> None:
    """Write integer nanoseconds into a stamp in place."""
    stamp.sec, stamp.nanosec = divmod(int(nanoseconds), NS_PER_S)


def copy_stamp(target, source) -> None:
    """Copy one stamp into another in place (no new message object)."""
    target.sec, target.nanosec = source.sec, source.nanosec
