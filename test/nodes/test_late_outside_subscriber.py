"""The in-process rule (issue 37's fifth part; runtime.intra_process): in a container, a
topic that only hosted nodes subscribe to is handed over in-process and not written to
DDS; an outside subscriber that appears later gets the stream from then on. Here the
loop's container runs alone for a while (nobody outside hears joint_states or
effort_command), then a subscriber outside comes: from its first message on it hears
every tick of both, in order, while the hosted controller kept answering in-process. Its
controller_state, which nobody heard before (so it was not even built), comes from then on
too, a tick each, its commanded effort the effort_command of the same tick."""
import time

import numpy as np
import pytest
from scara_testing.ros import NodeProcess, stamp_of
from rosgraph_msgs.msg import Clock
from scara_interfaces.msg import ControllerState
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

pytestmark = pytest.mark.ros
# lockstep: the simulator's ticks wait for the hosted controller, so every tick is there to
# be heard, whatever the machine's speed; at half real time, so that a stall of this test's
# process must last 0.2 s before its reader falls past the publishers' history of 100
# messages (PUBLISH_QOS: a loaded CI run at real time once lost 104 ticks so)
LOCKSTEP = ('-p', 'use_sim_time:=true', '-p', 'clock.publish:=true', '-p', 'lockstep:=true',
            '-p', 'clock.real_time_factor:=0.5')


def test_a_subscriber_outside_that_comes_later_hears_every_tick_from_then_on(
        capture, tmp_path):
    container = NodeProcess('scara_bringup', 'scara_container', *LOCKSTEP,
                            namespace='/late', log_dir=tmp_path,
                            arguments=('--nodes', 'reference,simulator,controller'))
    try:
        # the loop runs with nobody outside (all of it in-process) for 3 s of its clock,
        # however slowly a loaded machine runs it (/clock, heard here, is another topic)
        clock = capture({'/clock': Clock}, 'late_clock')
        deadline = time.monotonic() + 60.0
        while not (latest := clock.messages('/clock', max(0, clock.count('/clock') - 1))) \
                or latest[-1][1].clock.sec < 3:
            assert time.monotonic() < deadline and container.alive(), \
                container.output()[-3000:]
            time.sleep(0.1)
        rx = capture({'/late/joint_states': JointState,
                      '/late/effort_command': Float64MultiArray,
                      '/late/controller_state': ControllerState}, 'late_outside')
        # each of the two readers matches the container's writer in its own time: count
        # from when both have heard 100 ticks
        rx.wait_for('/late/joint_states', 100, timeout=60.0)
        rx.wait_for('/late/effort_command', 100, timeout=60.0)
        marks = {topic: rx.count(topic) for topic in ('/late/joint_states',
                                                      '/late/effort_command')}
        rx.wait_for('/late/joint_states', marks['/late/joint_states'] + 1500, timeout=60.0)
        rx.wait_for('/late/effort_command', marks['/late/effort_command'] + 1500,
                    timeout=60.0)
        assert container.alive(), container.output()[-3000:]
    finally:
        assert container.stop() == 0, container.output()[-3000:]
    stamps = np.array([stamp_of(m) for _, m in rx.messages('/late/joint_states')])
    # from then on, every 1 ms tick of the simulated clock, in order: past the first few,
    # which the reliable match may still be completing for (a tick of a one-core run's
    # first ten was once missed)
    steps = np.diff(stamps[10:])
    assert np.all(steps == 1_000_000), f'gaps: {np.unique(steps)}'
    assert stamps[0] > 2_000_000_000, 'the stream was heard from its start, not late'
    # the efforts the controller answered in-process reach it too, one a tick: as many
    # since the marks as joint states, but for the few in flight when the marks were read
    states = len(stamps) - marks['/late/joint_states']
    efforts = rx.count('/late/effort_command') - marks['/late/effort_command']
    assert abs(efforts - states) <= 5, f'{efforts} efforts for {states} joint states'
    # the controller_state of every tick from its first few on, as the efforts
    answers = [m for _, m in rx.messages('/late/controller_state')]
    answered = np.array([stamp_of(m) for m in answers])
    assert answered[0] > 2_000_000_000
    assert np.all(np.diff(answered[10:]) == 1_000_000), f'gaps: {np.unique(np.diff(answered))}'
    # and each one's commanded effort is, to the bit, one that effort_command carried (it
    # has no stamp to pair them by): the state was built from the tick's own step
    commands = {tuple(m.data) for _, m in rx.messages('/late/effort_command')}
    tracking = [m for m in answers if m.mode == ControllerState.MODE_TRACKING]
    assert len(tracking) > 1000, 'the controller was tracking: its states say so'
    assert all(tuple(m.commanded_effort) in commands for m in tracking[10:-10])
