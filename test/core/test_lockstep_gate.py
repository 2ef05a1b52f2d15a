"""The controller's lockstep gate and backlog rule, on a clock the test drives (no ROS):
which joint state waits for its setpoint, how long, when it is answered without it; which
of the states waiting together are answered."""
import numpy as np
import pytest
from scara_control.core.backlog import fresh
from scara_control.core.lockstep_gate import SAY_AFTER_NS, START_WAIT_NS, LockstepGate

MS = 1_000_000
Q, QD = np.zeros(4), np.zeros(4)


class Clock:
    def __init__(self):
        self.ns = 0

    def __call__(self):
        return self.ns


@pytest.fixture
def gate():
    clock = Clock()
    return LockstepGate(clock), clock


def test_a_state_with_its_setpoint_is_answered_and_one_without_is_held(gate):
    gate, clock = gate
    assert gate.admit(0, Q, QD, has_setpoint=True)
    assert not gate.admit(MS, Q, QD, has_setpoint=False)
    assert gate.held.stamp_ns == MS and gate.held.since_ns == 0
    # the simulator publishes it again while it waits: the wait is the first one's
    clock.ns = 300 * MS
    assert not gate.admit(MS, Q, QD, has_setpoint=False)
    assert gate.held.since_ns == 0
    assert gate.release().stamp_ns == MS and gate.held is None


def test_while_a_reference_publisher_is_there_the_wait_lasts_the_start_wait(gate):
    gate, clock = gate
    gate.admit(MS, Q, QD, has_setpoint=False)
    clock.ns = SAY_AFTER_NS // 2
    assert gate.look(started=True, publishers=1, timeout_ns=100 * MS) is None
    clock.ns = SAY_AFTER_NS + 1  # past 1 s: said, still held
    said = gate.look(started=True, publishers=1, timeout_ns=100 * MS)
    assert said.release is None and said.key == 'lockstep-wait'
    assert 'waiting 1.0 s of wall time for the setpoint of t = 0.001 s' in said.message
    clock.ns = START_WAIT_NS + 1
    given_up = gate.look(started=True, publishers=1, timeout_ns=100 * MS)
    assert given_up.release.stamp_ns == MS and given_up.key == 'lockstep'
    assert gate.held is None


def test_with_no_reference_left_a_state_waits_the_watchdog_timeout_then_the_next_go_at_once(
        gate):
    gate, clock = gate
    gate.admit(MS, Q, QD, has_setpoint=False)
    clock.ns = 100 * MS  # exactly the timeout: not yet beyond it
    assert gate.look(started=True, publishers=0, timeout_ns=100 * MS) is None
    clock.ns = 100 * MS + 1
    decision = gate.look(started=True, publishers=0, timeout_ns=100 * MS)
    assert decision.release.stamp_ns == MS
    assert decision.message.startswith('lockstep: no setpoint for 100 ms of wall time')
    # until a setpoint comes again, the next states are answered without waiting
    assert gate.admit(2 * MS, Q, QD, has_setpoint=False)
    gate.setpoint_came()
    assert not gate.admit(3 * MS, Q, QD, has_setpoint=False)


def test_before_any_setpoint_no_publisher_is_not_yet_gone(gate):
    # a reference that has not started (never a setpoint) gets the start wait, not the timeout
    gate, clock = gate
    gate.admit(0, Q, QD, has_setpoint=False)
    clock.ns = 200 * MS
    assert gate.look(started=False, publishers=0, timeout_ns=100 * MS) is None


def test_forget_drops_the_held_state(gate):
    gate, _ = gate
    gate.admit(0, Q, QD, has_setpoint=False)
    gate.forget()
    assert gate.held is None and gate.look(True, 0, 1) is None


def test_the_backlog_rule_answers_the_states_within_stale_after_of_the_newest():
    # stamps 0, 1, ..., 9 ms waiting together, stale_after 5 ms: 9 - s <= 5 keeps 4 .. 9
    stamps = [k * MS for k in range(10)]
    assert fresh(stamps, 5 * MS) == [k >= 4 for k in range(10)]
    # order does not matter (the newest is the largest stamp), nor does a single state
    assert fresh([9 * MS, 0], 5 * MS) == [True, False]
    assert fresh([3 * MS], 0) == [True]
    assert fresh([], 5 * MS) == []
