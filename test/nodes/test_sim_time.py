"""The simulator as the ROS clock, over DDS: /clock on the tick grid from the origin,
pause and step (exactly N joint states, answered with the time), lockstep (one tick per
answer, waiting, never dropping the arm; tick 0 waiting for the recorder it is told of).
Two lockstep runs of the whole suite: test_lockstep_runs.py (its own module: /clock is
global, and these simulators publish it).
"""
import os
import pathlib
import time

import numpy as np
import pytest
from scara_testing.ros import service_client, stamp_of
from rosgraph_msgs.msg import Clock
from scara_interfaces.srv import StepSimulation
from scara_runtime.messages.stamps import stamp_ns
from scara_runtime.qos import STREAM_QOS
from scara_runtime.services import call
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from std_srvs.srv import SetBool

pytestmark = pytest.mark.ros
PERIOD = 1_000_000  # ns: rate_hz 1000
HOLD = [0.0, 0.0, 0.0, -0.5 * 9.80665]  # N: the quill's weight held, the rest at rest


def cpu_seconds(pid: int) -> float:
    """utime + stime of a process (s), from /proc."""
    fields = pathlib.Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


@pytest.fixture(scope='module')
def clocked(ros_client, start_node, capture):
    """A simulator that owns the clock (real time), paused and stepped by the tests."""
    process = start_node('scara_dynamics', 'joint_state_simulator', '-p', 'clock.publish:=true',
                         namespace='/simclock')
    rx = capture({'/simclock/joint_states': JointState, '/clock': Clock})
    rx.wait_for_publishers()
    rx.wait_for('/simclock/joint_states', 50)
    pause = service_client(ros_client, SetBool, '/simclock/joint_state_simulator/set_pause')
    step = service_client(ros_client, StepSimulation,
                          '/simclock/joint_state_simulator/step_simulation')
    return rx, pause, step, process


def test_clock_ticks_from_the_origin_and_stamps_every_joint_state(clocked):
    rx, _, _, _ = clocked
    rx.wait_for('/simclock/joint_states', 300)
    states = [stamp_of(m) for _, m in rx.messages('/simclock/joint_states')]
    clocks = {stamp_ns(m.clock) for _, m in rx.messages('/clock')}
    # simulated time: multiples of 1 ms counted from 0, not the wall clock (1.8e18 ns now)
    assert all(s % PERIOD == 0 for s in states) and max(states) < 3600 * 10 ** 9, states[:5]
    # every tick, in order, past the first ten heard, which the reliable match may still be
    # completing for (a loaded run once missed two of them: 3.011 and 3.012 s)
    assert np.all(np.diff(states[10:]) == PERIOD), 'a gap or a repeat in the simulated stamps'
    # each joint state's time was on /clock (published before it, in the same tick), from
    # when this capture's /clock subscription had matched (discovery: after joint_states')
    assert len(clocks) > 100 and {s for s in states[:-1] if s >= min(clocks)} <= clocks


def test_a_step_of_n_publishes_exactly_n_states_and_answers_with_the_time(ros_client,
                                                                          clocked):
    rx, pause, step, process = clocked
    node, executor = ros_client
    refused = call(executor, step, StepSimulation.Request(steps=5), 10.0)
    assert not refused.success and 'pause it first' in refused.message, refused.message
    assert call(executor, pause, SetBool.Request(data=True), 10.0).success
    time.sleep(0.3)  # anything published before the pause has come by now
    before = rx.count('/simclock/joint_states')
    used = cpu_seconds(process.process.pid)
    time.sleep(1.0)
    assert rx.count('/simclock/joint_states') == before, 'states published while paused'
    # time stands still and so does the simulator: no spin waiting for it (a spinning
    # thread takes the whole second; the parameter services' 50 ms polls take ~1 %)
    assert cpu_seconds(process.process.pid) - used < 0.2
    last = stamp_of(rx.messages('/simclock/joint_states', before - 1)[0][1])
    for steps in (1, 25):
        answer = call(executor, step, StepSimulation.Request(steps=steps), 10.0)
        assert answer.success, answer.message
        assert stamp_ns(answer.time) == last + steps * PERIOD
        time.sleep(0.3)
        new = [stamp_of(m) for _, m in rx.messages('/simclock/joint_states', before)]
        assert new == [last + (k + 1) * PERIOD for k in range(steps)]
        before, last = before + steps, new[-1]
    zero = call(executor, step, StepSimulation.Request(steps=0), 10.0)
    assert not zero.success and 'at least 1' in zero.message
    assert call(executor, pause, SetBool.Request(data=False), 10.0).success
    rx.wait_for('/simclock/joint_states', before + 50)


def test_lockstep_runs_one_tick_per_answer_and_waits_for_a_missing_one(ros_client,
                                                                       start_node, capture):
    node, _ = ros_client
    # command_timeout 30 s: an answer the middleware delivers more than command_timeout
    # (0.1 s by default) later than the fastest is refused as a cut link's backlog
    # (core.command_age), and this test answers each tick once: a stall of a busy machine
    # would leave the simulation waiting (a controller answers the repeated joint state)
    sim = start_node('scara_dynamics', 'joint_state_simulator', '-p', 'clock.publish:=true',
                     '-p', 'lockstep:=true', '-p', 'lockstep_timeout:=0.2',
                     '-p', 'command_timeout:=30.0',
                     '-p', 'clock.real_time_factor:=0.0', namespace='/lockstep')
    rx = capture({'/lockstep/joint_states': JointState})
    rx.wait_for_publishers()
    time.sleep(0.5)  # nobody answers yet: not even tick 0 (no controller is there)
    assert rx.count('/lockstep/joint_states') == 0
    answers = node.create_publisher(Float64MultiArray, '/lockstep/effort_command', STREAM_QOS)
    rx.wait_for('/lockstep/joint_states', 1)  # a controller appeared: tick 0

    def ticks() -> list:  # the distinct stamps: a wait of lockstep_timeout repeats one
        stamps = [stamp_of(m) for _, m in rx.messages('/lockstep/joint_states')]
        return sorted(set(stamps))

    for k in range(1, 30):  # each answer lets exactly one more tick through
        time.sleep(0.02)
        assert len(ticks()) == k, 'a tick ran without its answer'
        answers.publish(Float64MultiArray(data=HOLD))
        deadline = time.monotonic() + 20.0
        while len(ticks()) < k + 1:
            assert time.monotonic() < deadline, f'tick {k} never came:\n{sim.output()}'
            time.sleep(0.005)
    before = rx.count('/lockstep/joint_states')
    time.sleep(0.6)  # no answer: the simulation waits (at "as fast as it goes"), warning
    assert ticks() == [k * PERIOD for k in range(30)]
    # and each warning publishes the waiting joint state again (for a new controller)
    repeated = [stamp_of(m) for _, m in rx.messages('/lockstep/joint_states', before)]
    assert repeated and set(repeated) == {29 * PERIOD}
    states = [m for _, m in rx.messages('/lockstep/joint_states')]
    # held by its weight's worth of effort, the quill has not fallen while it waited
    assert abs(states[-1].position[3] - states[0].position[3]) < 1e-9
    assert 'lockstep: waiting' in sim.output() and 'effort_command answering' in sim.output()


def test_lockstep_tick_0_waits_for_the_recorder_it_is_told_of(ros_client, start_node,
                                                              capture, tmp_path):
    """lockstep_recorder: with a controller there (this test: it takes joint_states and
    publishes effort_command) tick 0 still waits, saying for which recorder and topics,
    until that recorder records the loop's four topics; its bag then begins at tick 0."""
    from scara_interfaces.msg import ControllerState, JointSetpoint
    from scara_testing.ros import NodeProcess

    node, _ = ros_client
    ns = '/waitrec'
    sim = start_node('scara_dynamics', 'joint_state_simulator', '-p', 'clock.publish:=true',
                     '-p', 'lockstep:=true', '-p', 'lockstep_timeout:=0.2',
                     '-p', 'command_timeout:=30.0', '-p', 'clock.real_time_factor:=0.0',
                     '-p', 'lockstep_recorder:=bag_recorder', namespace=ns)
    rx = capture({f'{ns}/joint_states': JointState}, 'waitrec')
    answers = node.create_publisher(Float64MultiArray, f'{ns}/effort_command', STREAM_QOS)
    others = [node.create_publisher(JointSetpoint, f'{ns}/reference', STREAM_QOS),
              node.create_publisher(ControllerState, f'{ns}/controller_state', STREAM_QOS)]
    rx.wait_for_publishers()
    deadline = time.monotonic() + 20.0
    while 'lockstep: waiting' not in sim.output() or 'to record' not in sim.output():
        assert time.monotonic() < deadline, sim.output()
        time.sleep(0.05)
    assert rx.count(f'{ns}/joint_states') == 0  # a controller is there: tick 0 waits still
    line = next(x for x in sim.output().splitlines() if 'to record' in x)
    assert f'{ns}/bag_recorder to record {ns}/joint_states, {ns}/reference, ' \
        f'{ns}/effort_command, {ns}/controller_state' in line, line
    bag = tmp_path / 'fromzero'
    recorder = NodeProcess('scara_runtime', 'bag_recorder', namespace=ns, params_file=None,
                           log_dir=tmp_path, arguments=[str(bag)])
    try:
        rx.wait_for(f'{ns}/joint_states', 1, timeout=30)  # recorded: tick 0
        for k in range(1, 20):  # and a few more, one answer a tick
            answers.publish(Float64MultiArray(data=HOLD))
            rx.wait_for(f'{ns}/joint_states', k + 1, timeout=20)
        time.sleep(0.3)
    finally:
        assert recorder.stop() == 0, recorder.output()
        for publisher in (answers, *others):
            node.destroy_publisher(publisher)
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_JAZZY)
    with Reader(bag) as reader:
        wanted = [c for c in reader.connections if c.topic == f'{ns}/joint_states']
        stamps = sorted({stamp_ns(store.deserialize_cdr(raw, c.msgtype).header.stamp)
                         for c, _, raw in reader.messages(wanted)})
    assert stamps[:20] == [k * PERIOD for k in range(20)], stamps[:5]


@pytest.mark.parametrize('args, words', [
    (['-p', 'clock.publish:=true', '-p', 'lockstep_recorder:=bag_recorder'],
     'needs lockstep true'),
    (['-p', 'clock.publish:=true', '-p', 'lockstep:=true', '-p', 'lockstep_recorder:=9 x'],
     'expected a node name'),
])
def test_a_recorder_to_wait_for_without_lockstep_or_named_wrong_is_refused(tmp_path, args,
                                                                           words):
    from scara_testing.ros import NodeProcess

    sim = NodeProcess('scara_dynamics', 'joint_state_simulator', *args, namespace='/badrec',
                      log_dir=tmp_path)
    assert sim.process.wait(30) == 2
    assert words in sim.output() and 'lockstep_recorder' in sim.output(), sim.output()
