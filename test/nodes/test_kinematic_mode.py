"""The seed's Part 6 over DDS: in kinematic mode the simulator follows the reference
exactly and reports the effort that motion needs; it must equal the closed form's
tau = M qdd + C qd + g along the reference (the simulator computes it by rnea).
Every joint state is checked: the setpoint of its stamp, or a late one carried
forward, never anything else.

On simulated time, paused and stepped: the simulator owns /clock and the test steps it
one tick at a time, each once the reference has published the setpoints of the tick's
clock (two periods ahead), so a loaded machine slows the run but does not change it."""
import bisect
import time

import numpy as np
import pytest
from conftest import CONFIG
from scara_testing.ros import service_client, stamp_of
from scara_description.core.description import load_description
from scara_dynamics.core.closed_form import ClosedFormDynamics
from scara_interfaces.msg import JointSetpoint
from scara_interfaces.srv import StepSimulation
from scara_runtime.messages.stamps import stamp_ns
from scara_runtime.services import call
from sensor_msgs.msg import JointState
from std_srvs.srv import SetBool

pytestmark = pytest.mark.ros
ROBOT = load_description(str(CONFIG))
PERIOD_NS = 1_000_000  # both nodes at 1 kHz
LEAD_NS = 2 * PERIOD_NS  # the reference's publish_ahead
STEPS = 1000
SIMULATOR = '/scara/joint_state_simulator'


def newest(rx, topic) -> int:
    count = rx.count(topic)
    return stamp_of(rx.messages(topic, count - 1)[0][1]) if count else -1


def test_reported_effort_is_the_inverse_dynamics_along_the_reference(
        start_node, capture, ros_client):
    _, executor = ros_client
    start_node('scara_dynamics', 'joint_state_simulator', '-p', 'mode:=kinematic',
               '-p', 'clock.publish:=true')
    start_node('scara_control', 'reference_generator', '-p', 'use_sim_time:=true')
    rx = capture({'/scara/joint_states': JointState, '/scara/reference': JointSetpoint})
    rx.wait_for_publishers()
    rx.wait_for('/scara/joint_states', 10)
    pause = service_client(ros_client, SetBool, f'{SIMULATOR}/set_pause')
    step = service_client(ros_client, StepSimulation, f'{SIMULATOR}/step_simulation')
    assert call(executor, pause, SetBool.Request(data=True), 10.0).success
    missed: list[int] = []

    def tick(wait: bool = True) -> None:
        """One tick, then until the reference has published for the clock it set."""
        answer = call(executor, step, StepSimulation.Request(steps=1), 10.0)
        assert answer.success, answer.message
        if not wait:
            time.sleep(0.01)
            return
        due = stamp_ns(answer.time) + LEAD_NS
        deadline = time.monotonic() + 2.0
        while newest(rx, '/scara/reference') < due:
            if time.monotonic() > deadline:
                # rclpy's time source takes /clock best effort, depth 1: the generator
                # may miss this tick's clock and publish for it never (a timer on ROS
                # time fires once for the jump of the next); go on, counted
                missed.append(due)
                return
            time.sleep(0.001)

    # at rest, without setpoints, the simulator reports zero velocity: step until it
    # follows (the generator has discovered it and this capture: it writes to matched
    # readers only)
    for _ in range(2000):
        tick(wait=rx.count('/scara/reference') > 0)
        last = rx.messages('/scara/joint_states', rx.count('/scara/joint_states') - 1)[0][1]
        if any(last.velocity):
            break
    else:
        raise AssertionError('the simulator did not follow the reference in 2000 ticks')
    start = rx.count('/scara/joint_states')
    for _ in range(STEPS):
        tick()
    rx.wait_for('/scara/joint_states', start + STEPS, timeout=10)
    assert len(missed) <= 0.01 * STEPS, f'no setpoint for {len(missed)} of {STEPS} ticks'
    refs = sorted((stamp_of(m), m) for _, m in rx.messages('/scara/reference'))
    ref_stamps = [stamp for stamp, _ in refs]
    states = [m for _, m in rx.messages('/scara/joint_states', start)]
    # each step published exactly one joint state, on the next stamp of the 1 ms grid
    assert np.all(np.diff([stamp_of(m) for m in states]) == PERIOD_NS)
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
    assert unknown <= 0.01 * len(states), f'{unknown} of {len(states)} not checked'
    # each tick's setpoint was published (two periods ahead) before the step: most ticks
    # have their own; one whose setpoint the simulator's reader had not yet taken in is
    # carried forward
    assert exact >= 0.9 * len(states), f'{exact} of {len(states)} on their own setpoint'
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
