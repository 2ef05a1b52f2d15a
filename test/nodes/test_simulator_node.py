"""joint_state_simulator over DDS: the published state obeys the commanded effort
(accelerations recovered from the positions), clamping, timeout, bad commands, and
it stays the state at its stamp across a stall.

The physics and the timeouts are judged on simulated time, paused and stepped: the
simulator owns /clock and the test sends a command before each tick it steps, so a
stalled test never lets the commands go stale, and a silence is a number of ticks. The
patient simulator runs on the wall clock: its subjects are a stall of its own process
and bad commands among good ones."""
import math
import signal
import time

import numpy as np
import pytest
from scara_interfaces.srv import StepSimulation
from scara_runtime.messages.stamps import stamp_ns
from scara_runtime.qos import STREAM_QOS
from scara_runtime.services import call
from scara_testing.ros import service_client, stamp_of
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from std_srvs.srv import SetBool

pytestmark = pytest.mark.ros
G = 9.80665
M4 = 0.5  # kg, the quill
HOLD = -M4 * G  # N: the quill's weight, upwards (b4 grows downwards)
PERIOD_NS = 1_000_000
CLOCKED = ('-p', 'clock.publish:=true')


class Sim:
    """A simulator fed by the test: on the wall clock, or, ``stepped``, paused on its
    own simulated time and advanced one tick per command by ``step_simulation``."""

    def __init__(self, ros_client, start_node, capture, namespace='/scara', *ros_args,
                 stepped=False):
        self.process = start_node('scara_dynamics', 'joint_state_simulator',
                                  *(CLOCKED if stepped else ()), *ros_args,
                                  namespace=namespace)
        node, self.executor = ros_client
        self.topic = f'{namespace}/joint_states'
        self.commands = node.create_publisher(Float64MultiArray, f'{namespace}/effort_command',
                                              STREAM_QOS)
        self.rx = capture({self.topic: JointState})
        self.rx.wait_for_publishers()
        deadline = time.monotonic() + 20.0
        while self.commands.get_subscription_count() == 0:
            assert time.monotonic() < deadline, 'simulator did not subscribe effort_command'
            time.sleep(0.05)
        self.rx.wait_for(self.topic, 10)
        self.stepper = None
        if stepped:
            simulator = f'{namespace}/joint_state_simulator'
            pause = service_client(ros_client, SetBool, f'{simulator}/set_pause')
            self.stepper = service_client(ros_client, StepSimulation,
                                          f'{simulator}/step_simulation')
            assert call(self.executor, pause, SetBool.Request(data=True), 10.0).success

    def states(self, start: int) -> list:
        return [m for _, m in self.rx.messages(self.topic, start)]

    def step(self, ticks: int) -> int:
        """Advance the paused simulation by ``ticks``; the simulated time it reached."""
        answer = call(self.executor, self.stepper, StepSimulation.Request(steps=ticks), 30.0)
        assert answer.success, answer.message
        return stamp_ns(answer.time)

    def wait_for_stamp(self, stamp: int, timeout: float = 10.0) -> None:
        deadline = time.monotonic() + timeout
        while not self.rx.count(self.topic) or stamp_of(
                self.rx.messages(self.topic, self.rx.count(self.topic) - 1)[0][1]) < stamp:
            assert time.monotonic() < deadline, f'no joint state stamped {stamp} ns'
            time.sleep(0.002)

    def silence(self, ticks: int, chunk: int = 50) -> list:
        """``ticks`` ticks without a command (stepped), ``chunk`` at a time (a burst of
        thousands of best-effort states outruns a loaded reader): the joint states the
        capture holds of them, in stamp order."""
        start = self.rx.count(self.topic)
        for done in range(0, ticks, chunk):
            last = self.step(min(chunk, ticks - done))
            self.wait_for_stamp(last)
        first = last - (ticks - 1) * PERIOD_NS
        states = {stamp_of(m): m for m in self.states(start)}
        return [states[t] for t in sorted(states) if first <= t <= last]

    def command(self, effort, states: int, rate=200.0, timeout=20.0):
        """Send ``effort`` until ``states`` more joint states (1 ms each) have come; those
        states. Stepped: one command before each tick. On the wall clock: at ``rate``,
        counted, not timed (a stalled machine only slows it)."""
        start = self.rx.count(self.topic)
        message = Float64MultiArray(data=[float(v) for v in effort])
        if self.stepper is not None:
            for _ in range(states):
                self.commands.publish(message)
                reached = self.step(1)
            self.wait_for_stamp(reached)
        deadline = time.monotonic() + timeout
        while self.rx.count(self.topic) < start + states:
            assert time.monotonic() < deadline, f'{states} joint states not seen in {timeout} s'
            self.commands.publish(message)
            time.sleep(1.0 / rate)
        assert self.process.alive(), self.process.output()[-2000:]
        return self.states(start)


@pytest.fixture(scope='module')
def sim(ros_client, start_node, capture):
    return Sim(ros_client, start_node, capture, stepped=True)


def test_states_are_complete_and_stamped_on_the_1_ms_grid(sim):
    states = sim.command([0.0, 0.0, 0.0, HOLD], 300)
    for msg in states:
        assert msg.name == ['joint1', 'joint2', 'joint3', 'joint4']
        assert len(msg.position) == len(msg.velocity) == len(msg.effort) == 4
        assert stamp_of(msg) % 1_000_000 == 0
    # stepped: one joint state per tick, each on the next stamp of the 1 ms grid
    assert (np.diff([stamp_of(m) for m in states]) == PERIOD_NS).all()


def test_the_quill_moves_as_the_net_force_says(sim):
    # hold it at its stop first, then pull 0.5 N more than its weight: b4'' = -0.5 / m4
    sim.command([0.0, 0.0, 0.0, HOLD], 300)
    pull = HOLD - 0.5
    states = sim.command([0.0, 0.0, 0.0, pull], 250)[50:]  # settled on the command
    # The fit takes the longest run of states off the stop that applied the pull (each
    # state reports the effort applied): if this test's commands stall beyond the 0.1 s
    # command_timeout (a loaded CI machine, 2026-12-18: -1.38 m/s^2 fitted across the
    # hold brake's effort), the run after it is a parabola of the same acceleration.
    runs = [[]]
    for msg in states:
        if msg.effort[3] == pytest.approx(pull, abs=1e-12) and msg.position[3] < 0.2 - 1e-6:
            runs[-1].append(msg)
        elif runs[-1]:
            runs.append([])
    run = max(runs, key=len)
    assert len(run) >= 100, f'the pull was applied for runs of {[len(r) for r in runs]} ms'
    np.testing.assert_allclose(run[-1].effort, [0.0, 0.0, 0.0, pull], atol=1e-12)
    t = np.array([stamp_of(m) for m in run]) * 1e-9
    b4 = np.array([m.position[3] for m in run])
    acceleration = np.polyfit(t - t[0], b4, 2)[0] * 2
    assert acceleration == pytest.approx(-0.5 / M4, rel=1e-3)


def test_effort_is_clamped_to_the_limits(sim):
    states = sim.command([1e4, -1e4, 0.0, HOLD], 100)
    np.testing.assert_allclose(states[-1].effort, [200.0, -50.0, 0.0, HOLD], atol=1e-12)
    sim.command([0.0, 0.0, 0.0, HOLD], 100)


@pytest.fixture(scope='module')
def patient_sim(ros_client, start_node, capture):
    """A second simulator whose commands stay fresh for 2 s: a stall can be survived."""
    return Sim(ros_client, start_node, capture, '/scara_patient', '-p', 'command_timeout:=2.0')


@pytest.mark.parametrize('bad', [[1.0, 2.0, 3.0], [0.0, math.nan, 0.0, 0.0],
                                 [0.0, 0.0, math.inf, 0.0], []])
def test_bad_commands_are_dropped_and_the_last_good_one_stays(patient_sim, bad):
    # on the patient simulator: with the default 0.1 s timeout, a stall of the machine
    # while the bad commands go out lets the good one go stale (zero effort), rightly
    sim = patient_sim
    sim.command([0.0, 0.0, 0.0, HOLD], 100)
    states = sim.command(bad, 50)
    assert states, 'no joint states while bad commands came'
    np.testing.assert_allclose(states[-1].effort, [0.0, 0.0, 0.0, HOLD], atol=1e-12)
    assert all(np.isfinite(m.position).all() and np.isfinite(m.velocity).all()
               for m in states)
    assert 'effort_command dropped' in sim.process.output()  # refused, not just lost


def test_a_lost_command_stream_is_held_where_it_was_lost_and_said_once(sim):
    """command_timeout_action hold (the default): the arm (the earlier tests left it
    moving) is braked where the stream was lost and held there, gravity compensated:
    the quill does not drop. The stream's loss and return are each said once."""
    sim.command([0.0, 0.0, 0.0, HOLD], 100)
    said = len(sim.process.output())
    # 3 s without a command: lost after command_timeout (0.1 s, 100 ticks). The clamped
    # efforts of an earlier test left the arm swinging fast (no time passes between
    # stepped tests): the brake, at the effort limits, takes a second or two to catch it
    states = sim.silence(3000)
    assert len(states) >= 2900, len(states)  # (a reader on a loaded machine may lose some)
    held = [m for m in states if stamp_of(m) >= stamp_of(states[0]) + 2_700_000_000]
    assert len(held) >= 250
    q = np.array([m.position for m in held])
    assert np.abs(q - q[0]).max() <= 1e-6, 'the arm moved while held'
    assert 0.0 < q[0][3] < 0.2  # the quill between its stops: held up, not on one
    # at rest under the brake the effort is the quill's weight (b4 is vertical) and
    # nothing on the other joints (no gravity about vertical axes)
    np.testing.assert_allclose(held[-1].effort, [0.0, 0.0, 0.0, HOLD], atol=1e-6)
    sim.command([0.0, 0.0, 0.0, HOLD], 100)
    output = sim.process.output()[said:]
    assert output.count('effort_command stream lost') == 1, output[-2000:]
    assert output.count('effort_command stream back after') == 1, output[-2000:]


def test_with_zero_a_lost_stream_gives_zero_effort(ros_client, start_node, capture):
    sim = Sim(ros_client, start_node, capture, '/scara_zero', '-p',
              'command_timeout_action:=zero', stepped=True)
    sim.command([0.0, 0.0, 0.0, HOLD], 100)
    states = sim.silence(600)  # lost after 100 ticks: then the effort falls to zero
    assert stamp_of(states[-1]) - stamp_of(states[0]) == 599 * PERIOD_NS
    np.testing.assert_allclose(states[0].effort, [0.0, 0.0, 0.0, HOLD], atol=1e-12)
    assert states[-1].effort.tolist() == [0.0, 0.0, 0.0, 0.0]
    assert states[-1].position[3] == pytest.approx(0.2)  # fallen onto its stop, held there
    assert states[-1].velocity[3] == 0.0


def test_a_stalled_simulator_catches_up_with_the_physics_of_its_stamps(patient_sim):
    """SIGSTOP the process for 0.3 s (beyond the schedule's 100-period lag): its stamps
    jump ahead, and the state after the gap is still the state at its stamp."""
    sim = patient_sim
    sim.command([0.0, 0.0, 0.0, HOLD], 100)  # at rest on its stop, held
    pull = HOLD - 0.05  # 0.05 N up beyond the weight: b4'' = -0.05 / m4 = -0.1 m/s^2
    before = sim.command([0.0, 0.0, 0.0, pull], 100)
    sim.process.process.send_signal(signal.SIGSTOP)
    try:
        time.sleep(0.3)
    finally:
        sim.process.process.send_signal(signal.SIGCONT)
    after = sim.command([0.0, 0.0, 0.0, pull], 100)
    states = [m for m in before + after
              if m.effort[3] == pytest.approx(pull, abs=1e-12) and m.position[3] < 0.2 - 1e-6]
    stamps = np.array([stamp_of(m) for m in states])
    assert np.diff(stamps).max() >= 100_000_000, 'no stall seen in the stamps'
    t = (stamps - stamps[0]) * 1e-9
    b4 = np.array([m.position[3] for m in states])
    # one parabola b0 + v0 t + a t^2 / 2 through both sides of the gap, with a from
    # the net force; had the simulator not integrated the gap, the two sides would
    # sit 0.3 s apart in time and not on one parabola
    fit = np.polyfit(t, b4, 2)
    assert fit[0] * 2 == pytest.approx(-0.05 / M4, rel=1e-3)
    np.testing.assert_allclose(np.polyval(fit, t), b4, atol=1e-9)
