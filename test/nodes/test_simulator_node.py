"""joint_state_simulator over DDS: the published state obeys the commanded effort
(accelerations recovered from the positions), clamping, timeout, bad commands."""
import math
import time

import numpy as np
import pytest
from ros_support import stamp_of
from scara_kinematics.node_support import STREAM_QOS
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

pytestmark = pytest.mark.ros
G = 9.80665
M4 = 0.5  # kg, the quill
HOLD = -M4 * G  # N: the quill's weight, upwards (b4 grows downwards)


class Sim:
    def __init__(self, ros_client, start_node, capture):
        self.process = start_node('scara_dynamics', 'joint_state_simulator')
        node, _ = ros_client
        self.commands = node.create_publisher(Float64MultiArray, '/scara/effort_command',
                                              STREAM_QOS)
        self.rx = capture({'/scara/joint_states': JointState})
        self.rx.wait_for_publishers()
        deadline = time.monotonic() + 20.0
        while self.commands.get_subscription_count() == 0:
            assert time.monotonic() < deadline, 'simulator did not subscribe effort_command'
            time.sleep(0.05)
        self.rx.wait_for('/scara/joint_states', 10)

    def command(self, effort, seconds, rate=200.0):
        """Send ``effort`` at ``rate`` for ``seconds``; the states published meanwhile."""
        start = self.rx.count('/scara/joint_states')
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.commands.publish(Float64MultiArray(data=[float(v) for v in effort]))
            time.sleep(1.0 / rate)
        assert self.process.alive(), self.process.output()[-2000:]
        return [m for _, m in self.rx.messages('/scara/joint_states', start)]


@pytest.fixture(scope='module')
def sim(ros_client, start_node, capture):
    return Sim(ros_client, start_node, capture)


def test_states_are_complete_and_stamped_on_the_1_ms_grid(sim):
    states = sim.command([0.0, 0.0, 0.0, HOLD], 0.3)
    assert len(states) > 100
    for msg in states:
        assert msg.name == ['joint1', 'joint2', 'joint3', 'joint4']
        assert len(msg.position) == len(msg.velocity) == len(msg.effort) == 4
        assert stamp_of(msg) % 1_000_000 == 0
    steps = np.diff([stamp_of(m) for m in states])
    assert (steps % 1_000_000 == 0).all() and (steps > 0).all()


def test_the_quill_moves_as_the_net_force_says(sim):
    # hold it at its stop first, then pull 0.5 N more than its weight: b4'' = -0.5 / m4
    sim.command([0.0, 0.0, 0.0, HOLD], 0.3)
    states = sim.command([0.0, 0.0, 0.0, HOLD - 0.5], 0.25)[50:]  # settled on the command
    t = np.array([stamp_of(m) for m in states]) * 1e-9
    b4 = np.array([m.position[3] for m in states])
    moving = b4 < 0.2 - 1e-6
    t, b4 = t[moving], b4[moving]
    acceleration = np.polyfit(t - t[0], b4, 2)[0] * 2
    assert acceleration == pytest.approx(-0.5 / M4, rel=1e-3)
    np.testing.assert_allclose(states[-1].effort, [0.0, 0.0, 0.0, HOLD - 0.5], atol=1e-12)


def test_effort_is_clamped_to_the_limits(sim):
    states = sim.command([1e4, -1e4, 0.0, HOLD], 0.1)
    np.testing.assert_allclose(states[-1].effort, [200.0, -50.0, 0.0, HOLD], atol=1e-12)
    sim.command([0.0, 0.0, 0.0, HOLD], 0.1)


@pytest.mark.parametrize('bad', [[1.0, 2.0, 3.0], [0.0, math.nan, 0.0, 0.0],
                                 [0.0, 0.0, math.inf, 0.0], []])
def test_bad_commands_are_dropped_and_the_last_good_one_stays(sim, bad):
    sim.command([0.0, 0.0, 0.0, HOLD], 0.1)
    states = sim.command(bad, 0.05)
    assert states, 'no joint states while bad commands came'
    np.testing.assert_allclose(states[-1].effort, [0.0, 0.0, 0.0, HOLD], atol=1e-12)
    assert all(np.isfinite(m.position).all() and np.isfinite(m.velocity).all()
               for m in states)


def test_a_stale_command_counts_as_zero_effort(sim):
    sim.command([0.0, 0.0, 0.0, HOLD], 0.1)
    start = sim.rx.count('/scara/joint_states')
    time.sleep(0.4)  # command_timeout is 0.1 s
    states = [m for _, m in sim.rx.messages('/scara/joint_states', start)]
    assert states[-1].effort.tolist() == [0.0, 0.0, 0.0, 0.0]
    np.testing.assert_allclose(states[0].effort, [0.0, 0.0, 0.0, HOLD], atol=1e-12)
    assert states[-1].position[3] == pytest.approx(0.2)  # fallen onto its stop, held there
    assert states[-1].velocity[3] == 0.0
