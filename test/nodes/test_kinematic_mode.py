"""The seed's Part 6 over DDS: in kinematic mode the simulator follows the reference
exactly and reports the effort that motion needs; it must equal the closed form's
tau = M qdd + C qd + g along the reference (the simulator computes it by rnea)."""
import numpy as np
import pytest
from conftest import CONFIG
from ros_support import stamp_of
from scara_dynamics.closed_form import ClosedFormDynamics
from scara_interfaces.msg import JointSetpoint
from scara_kinematics.description import load_description
from sensor_msgs.msg import JointState

pytestmark = pytest.mark.ros
ROBOT = load_description(str(CONFIG))


def test_reported_effort_is_the_inverse_dynamics_along_the_reference(start_node, capture):
    start_node('scara_dynamics', 'joint_state_simulator', '-p', 'mode:=kinematic')
    start_node('scara_dynamics', 'reference_generator')
    rx = capture({'/scara/joint_states': JointState, '/scara/reference': JointSetpoint})
    rx.wait_for_publishers()
    rx.wait_for('/scara/joint_states', 10)
    rx.wait_for('/scara/joint_states', 1500, timeout=30)  # counted, not timed: 1.5 s
    refs = {stamp_of(m): m for _, m in rx.messages('/scara/reference')}
    states = [m for _, m in rx.messages('/scara/joint_states') if stamp_of(m) in refs]
    assert len(states) > 500
    # each tick follows the setpoint of its stamp (one that came late is carried
    # forward instead: a few, at most)
    exact = [s for s in states
             if s.position.tolist() == refs[stamp_of(s)].position.tolist()
             and s.velocity.tolist() == refs[stamp_of(s)].velocity.tolist()]
    assert len(exact) >= 0.9 * len(states), f'{len(exact)} of {len(states)} exact'
    model = ClosedFormDynamics(ROBOT)
    worst = 0.0
    for state in exact:
        ref = refs[stamp_of(state)]
        tau = model.inverse_dynamics(np.array(ref.position), np.array(ref.velocity),
                                     np.array(ref.acceleration))
        worst = max(worst, float(np.max(np.abs(np.array(state.effort) - tau))))
    assert worst <= 1e-9
    # it moves: the sine swings theta2 by up to 1 rad
    assert np.ptp([s.position[1] for s in exact]) > 0.1
