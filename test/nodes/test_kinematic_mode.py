"""The seed's Part 6 over DDS: in kinematic mode the simulator follows the reference
exactly and reports the effort that motion needs; it must equal the closed form's
tau = M qdd + C qd + g along the reference (the simulator computes it by rnea).
Every joint state is checked: the setpoint of its stamp, or a late one carried
forward, never anything else."""
import bisect
import time

import numpy as np
import pytest
from conftest import CONFIG
from scara_testing.ros import stamp_of
from scara_description.core.description import load_description
from scara_dynamics.core.closed_form import ClosedFormDynamics
from scara_interfaces.msg import JointSetpoint
from sensor_msgs.msg import JointState

pytestmark = pytest.mark.ros
ROBOT = load_description(str(CONFIG))
PERIOD_NS = 1_000_000  # both nodes at 1 kHz


def following(rx, timeout=20.0) -> int:
    """Index of the first joint state that moves (at rest, without setpoints, the
    simulator reports zero velocity)."""
    deadline = time.monotonic() + timeout
    seen = 0
    while time.monotonic() < deadline:
        states = rx.messages('/scara/joint_states', seen)
        for k, (_, m) in enumerate(states):
            if any(m.velocity):
                return seen + k
        seen += len(states)
        time.sleep(0.05)
    raise AssertionError(f'the simulator did not follow the reference in {timeout} s')


def test_reported_effort_is_the_inverse_dynamics_along_the_reference(start_node, capture):
    start_node('scara_dynamics', 'joint_state_simulator', '-p', 'mode:=kinematic')
    start_node('scara_control', 'reference_generator')
    rx = capture({'/scara/joint_states': JointState, '/scara/reference': JointSetpoint})
    rx.wait_for_publishers()
    rx.wait_for('/scara/joint_states', 10)
    start = following(rx)  # once the simulator has discovered the generator
    rx.wait_for('/scara/reference', 1)  # and the generator this capture (it writes to
    start = max(start, rx.count('/scara/joint_states'))  # matched readers only)
    rx.wait_for('/scara/joint_states', start + 1500, timeout=30)  # counted, not timed
    refs = sorted((stamp_of(m), m) for _, m in rx.messages('/scara/reference'))
    ref_stamps = [stamp for stamp, _ in refs]
    states = [m for _, m in rx.messages('/scara/joint_states', start)
              if ref_stamps[0] <= stamp_of(m) <= ref_stamps[-1]]
    assert len(states) > 1000
    model = ClosedFormDynamics(ROBOT)
    exact, unknown, worst = 0, 0, 0.0
    for state in states:
        found = followed(refs, ref_stamps, state)
        if found is None:
            unknown += 1
            continue
        qdd, dt = found
        exact += dt == 0.0
        # the effort that motion needs: tau(q, qd, qdd) along the setpoint followed
        tau = model.inverse_dynamics(np.array(state.position), np.array(state.velocity),
                                     qdd)
        worst = max(worst, float(np.max(np.abs(np.array(state.effort) - tau))))
    assert worst <= 1e-9
    assert unknown <= 0.1 * len(states), f'{unknown} of {len(states)} not checked'
    # most ticks have the setpoint of their own stamp in time (it is published two
    # periods ahead); under load some come late and are carried forward
    assert exact >= 0.5 * len(states), f'{exact} of {len(states)} on their own setpoint'
    # it moves: the sine swings theta2 by up to 1 rad
    assert np.ptp([s.position[1] for s in states]) > 0.1


def followed(refs, ref_stamps, state, timeout_ns=100_000_000):
    """(qdd, dt) of the setpoint this joint state follows: its own (dt = 0), or an
    earlier one carried forward by dt with q + qd dt + qdd dt^2 / 2 (a late setpoint),
    or none, at rest (qd = 0, dt = None: no setpoint for over command_timeout, 0.1 s).
    None when it follows none the capture holds and the capture has a gap there (it
    may lose messages under load); AssertionError when it is none of these."""
    stamp = stamp_of(state)
    lo = bisect.bisect_left(ref_stamps, stamp - timeout_ns)
    hi = bisect.bisect_right(ref_stamps, stamp)
    q, qd = np.array(state.position), np.array(state.velocity)
    for ref_stamp, ref in reversed(refs[lo:hi]):
        dt = (stamp - ref_stamp) * 1e-9
        p, v, a = (np.array(x) for x in (ref.position, ref.velocity, ref.acceleration))
        if (np.abs(p + v * dt + a * (0.5 * dt * dt) - q).max() <= 1e-12
                and np.abs(v + a * dt - qd).max() <= 1e-12):
            return a, dt
    if not qd.any():
        return np.zeros(4), None
    window = ref_stamps[lo:hi]
    complete = (len(window) == timeout_ns // PERIOD_NS + 1
                and all(b - a == PERIOD_NS for a, b in zip(window, window[1:])))
    assert not complete, f'joint state at {stamp} ns follows no setpoint: q = {q.tolist()}'
    return None
