"""The 1 kHz closed loop over DDS, in both deployments: simulator, reference generator
and controller as three processes, and simulator and controller hosted in one
scara_container (in-process delivery between them) with the reference generator
as its own process. Both run in lockstep on the simulator's clock (real time, as far
as the machine keeps up): a stall of the machine only slows the simulation, so these
tests judge the loop, not the machine (the wall-clock loop is scripts/bench.sh loop's,
and the watchdog on a stalled stream has test_controller_node.py). Tracking is judged
on the simulator's joint states against the reference topic (not on what the
controller says about itself), then the controller's report is checked against that."""
import signal
import time

import numpy as np
import pytest
from builtin_interfaces.msg import Duration
from conftest import CONFIG
from scara_testing.ros import NodeProcess, stamp_of
from scara_bringup.suite import PACKAGE_OF
from scara_control.core.control_law import ComputedTorqueLaw, critically_damped
from scara_control.core.profiles import make_profile
from scara_description.core.description import load_description
from scara_dynamics.core.backends import make_dynamics
from scara_dynamics.core.simulator import JointSimulator
from scara_interfaces.msg import ControllerState, JointSetpoint
from scara_runtime.qos import STREAM_QOS
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

pytestmark = pytest.mark.ros
ROBOT = load_description(str(CONFIG))
TOPICS = {'/scara/joint_states': JointState, '/scara/reference': JointSetpoint,
          '/scara/controller_state': ControllerState}
TRANSIENT = 1.0  # s: kp 400, kd 40 (critically damped, 20 rad/s): (1 + 20 t) e^(-20 t) < 1e-7
WINDOW = 2.0  # s of steady state judged
#: every node on the simulator's clock, in lockstep
LOCKSTEP = ('-p', 'use_sim_time:=true', '-p', 'clock.publish:=true', '-p', 'lockstep:=true')
HEAVY = [float(1.2 * m) for m in ROBOT.mass]  # the controller's model 20 % off


class Loop:
    """The loop's processes; each one must stop cleanly (exit 0) at the end."""

    def __init__(self, deployment, capture, log_dir):
        self.deployment = deployment
        self.log_dir = log_dir
        self.processes = []
        self.reference = self.start('reference_generator')
        if deployment == 'container':
            self.simulator = self.controller = self.start(
                'scara_container', '--nodes', 'simulator,controller')
        else:
            self.simulator = self.start('joint_state_simulator')
            self.controller = self.start('computed_torque_controller')
        self.rx = capture(TOPICS)
        self.rx.wait_for_publishers()

    def start(self, name, *args, params=()):
        extra = [a for p in params for a in ('--params-file', str(p))]
        process = NodeProcess(PACKAGE_OF[name], name, *extra, *LOCKSTEP, log_dir=self.log_dir,
                              arguments=args)
        self.processes.append(process)
        return process

    def stop(self, process):
        self.processes.remove(process)
        code = process.stop(signal.SIGTERM)
        assert code == 0, f'{process.name} exited {code}:\n{process.output()[-2000:]}'

    def restart_controller(self, params=()):
        """A new controller (in the container: a new container with the simulator)."""
        self.stop(self.controller)
        if self.deployment == 'container':
            self.simulator = self.controller = self.start(
                'scara_container', '--nodes', 'simulator,controller', params=params)
        else:
            self.controller = self.start('computed_torque_controller', params=params)

    def close(self):
        for process in list(self.processes):
            self.stop(process)

    def wait_for_tracking(self, timeout=20.0):
        """Until the controller answers in tracking mode (after a start or a restart) and
        the capture hears the reference stream: a restarted reference generator's writer
        matches the controller's reader and the capture's each in its own time (CI once
        judged a window the capture had heard only 0.8 s of references in)."""
        marks = self.marks()
        deadline = time.monotonic() + timeout
        while True:
            states = self.since(marks, '/scara/controller_state')
            heard = self.rx.count('/scara/reference') - marks['/scara/reference']
            if heard > 100 and len(states) > 100 and all(
                    m.mode == ControllerState.MODE_TRACKING for m in states[-100:]):
                return
            assert time.monotonic() < deadline, 'the controller never tracked'
            self.wait(0.1)

    def marks(self):
        return {topic: self.rx.count(topic) for topic in TOPICS}

    def wait(self, seconds):
        time.sleep(seconds)
        self.assert_alive()

    def settle(self, seconds):
        """Until ``seconds`` of simulated time have passed: counted in joint states (1 ms
        each), so a machine slower than real time only takes longer."""
        self.rx.wait_for('/scara/joint_states', self.rx.count('/scara/joint_states')
                         + int(seconds * 1000), timeout=20 + 10 * seconds)
        self.assert_alive()

    def assert_alive(self):
        for node in self.processes:
            assert node.alive(), f'{node.name} died:\n{node.output()[-2000:]}'

    def since(self, marks, topic):
        return [m for _, m in self.rx.messages(topic, marks[topic])]

    def tracking_error(self, marks):
        """(e = q_ref - q at each joint-state stamp, stamps, dense) with q_ref linearly
        interpolated in the captured reference stream; ``dense`` marks the states whose
        neighbouring references are at most 1.5 ms apart (interpolation error
        A w^2 dt^2 / 8 < 2e-6 there; the capture may miss messages under load)."""
        refs = self.since(marks, '/scara/reference')
        states = self.since(marks, '/scara/joint_states')
        base = stamp_of(refs[0])  # relative ns: exact in float64
        t_ref = np.array([stamp_of(m) - base for m in refs], dtype=float)
        q_ref = np.array([m.position for m in refs])
        t = np.array([stamp_of(m) - base for m in states], dtype=float)
        q = np.array([m.position for m in states])
        inside = (t >= t_ref[0]) & (t <= t_ref[-1])
        t, q = t[inside], q[inside]
        interpolated = np.column_stack([np.interp(t, t_ref, q_ref[:, k]) for k in range(4)])
        after = np.clip(np.searchsorted(t_ref, t), 1, len(t_ref) - 1)
        dense = (t_ref[after] - t_ref[after - 1]) <= 1.5e6
        return interpolated - q, t.astype(np.int64) + base, dense

    def steady_rms(self, seconds=WINDOW):
        """(RMS error, errors and the controller's reported errors at matching stamps)
        over a window of ``seconds`` of simulated time, in which the controller tracked
        at every step (lockstep: a stall of the machine cannot make it go safe)."""
        marks = self.marks()
        self.settle(seconds)
        error, stamps, dense = self.tracking_error(marks)
        assert len(error) > 0.5 * seconds * 1000, f'only {len(error)} joint states'
        answers = self.since(marks, '/scara/controller_state')
        safe = sum(m.mode != ControllerState.MODE_TRACKING for m in answers)
        assert not safe, f'{safe} safe-output steps in the window'
        reports = {stamp_of(m): m.error for m in answers
                   if m.mode == ControllerState.MODE_TRACKING}
        matched = [k for k, stamp in enumerate(stamps) if stamp in reports and dense[k]]
        assert len(matched) > 0.5 * len(stamps), 'controller states missing'
        reported = np.array([reports[stamps[k]] for k in matched])
        return np.sqrt(np.mean(error ** 2, axis=0)), error[matched], reported


@pytest.fixture(scope='module', params=['processes', 'container'])
def loop(request, capture, tmp_path_factory):
    loop = Loop(request.param, capture, tmp_path_factory.mktemp('loop-logs'))
    loop.wait_for_tracking()
    loop.settle(TRANSIENT)
    yield loop
    loop.close()


def test_tracks_the_default_sine_within_1e_3(loop):
    rms, error, reported = loop.steady_rms()
    assert np.all(rms <= 1e-3), f'RMS tracking error {rms} (rad, m)'
    # the controller reports, stamp by stamp, the error it is judged by: exactly where
    # it had the setpoint of the stamp (most steps), and in RMS within 10 % (where a
    # setpoint came late it carried the previous one forward)
    assert np.median(np.abs(reported - error).max(axis=1)) <= 1e-9
    np.testing.assert_allclose(np.sqrt(np.mean(reported ** 2, axis=0)),
                               np.sqrt(np.mean(error ** 2, axis=0)), rtol=0.1, atol=1e-6)


def _trajectory(points):
    msg = JointTrajectory(joint_names=list(ROBOT.joint_names))
    for t, q in points:
        point = JointTrajectoryPoint(positions=list(q), velocities=[0.0] * 4,
                                     accelerations=[0.0] * 4)
        point.time_from_start = Duration(sec=int(t), nanosec=int(round((t % 1) * 1e9)))
        msg.points.append(point)
    return msg


def test_a_three_point_trajectory_is_followed_to_its_end(loop, ros_client):
    node, _ = ros_client
    publisher = node.create_publisher(JointTrajectory, '/scara/trajectory', STREAM_QOS)
    deadline = time.monotonic() + 10.0
    while publisher.get_subscription_count() == 0:
        assert time.monotonic() < deadline
        time.sleep(0.05)
    time.sleep(0.5)
    final = [0.2, 0.4, -0.6, 0.1]
    publisher.publish(_trajectory([(1.0, [0.15, 0.2, -0.2, 0.05]),
                                   (2.0, [0.25, 0.6, -0.5, 0.12]), (3.0, final)]))
    loop.settle(3.5)
    marks = loop.marks()
    loop.settle(0.3)
    states = loop.since(marks, '/scara/joint_states')
    q = np.array([m.position for m in states])
    error = np.abs(q - final).max(axis=0)
    assert np.all(error <= 1e-3), f'|q - final| = {error} after the trajectory ended'
    reported = loop.since(marks, '/scara/controller_state')[-1]
    np.testing.assert_allclose(reported.reference, final, atol=1e-12)
    publisher.publish(JointTrajectory(joint_names=list(ROBOT.joint_names)))  # back to sine
    loop.settle(TRANSIENT)


def test_a_stalled_reference_slows_the_run_and_changes_nothing(loop):
    """The reference process stopped (SIGSTOP) for 0.5 s of wall time, five times the
    watchdog's 0.1 s, as a busy machine may stall it: in lockstep the controller waits
    for each stamp's setpoint while the reference is still on the graph, so every answer
    of the window is computed on the setpoint of its own stamp and none is safe."""
    marks = loop.marks()
    loop.settle(0.2)
    loop.reference.process.send_signal(signal.SIGSTOP)
    try:
        time.sleep(0.5)
    finally:
        loop.reference.process.send_signal(signal.SIGCONT)
    loop.settle(0.3)
    setpoints = {stamp_of(m): list(m.position) for m in loop.since(marks, '/scara/reference')}
    answers = loop.since(marks, '/scara/controller_state')
    assert not [m for m in answers if m.mode != ControllerState.MODE_TRACKING]
    # the reference the controller reports is the setpoint of its stamp, to the bit
    judged = [m for m in answers if stamp_of(m) in setpoints]
    assert len(judged) > 0.5 * len(answers) > 200, (len(judged), len(answers))
    wrong = [stamp_of(m) for m in judged if list(m.reference) != setpoints[stamp_of(m)]]
    assert not wrong, f'{len(wrong)} answers on another setpoint, first at {wrong[0]} ns'


def test_killing_the_reference_gives_the_safe_output_and_a_restart_tracks_again(loop):
    marks = loop.marks()
    loop.settle(0.2)
    loop.stop(loop.reference)
    loop.settle(0.5)
    refs = loop.since(marks, '/scara/reference')
    states = loop.since(marks, '/scara/controller_state')
    last_ref = stamp_of(refs[-1])
    after = [m for m in states if stamp_of(m) > last_ref]
    safe = [m for m in after if m.mode == ControllerState.MODE_SAFE]
    assert safe, 'the controller never went to its safe output'
    # the first safe step is the first joint state more than the timeout (0.1 s) after
    # the last setpoint: stamps are the simulator's, so this holds whatever the load (in
    # lockstep the controller waits 0.1 s of wall time for the next setpoint first)
    delay = (stamp_of(safe[0]) - last_ref) * 1e-9
    assert 0.1 <= delay <= 0.1 + 0.005, f'safe {delay * 1e3:.1f} ms after the last setpoint'
    assert all(m.mode == ControllerState.MODE_SAFE for m in after
               if stamp_of(m) > stamp_of(safe[0]))
    # gravity hold: effort g(q) at the measured q (reported as the reference in safe mode)
    gravity = make_dynamics(ROBOT).gravity(np.array(safe[-1].reference))
    np.testing.assert_allclose(safe[-1].commanded_effort, gravity, atol=1e-9)
    loop.reference = loop.start('reference_generator')
    loop.wait_for_tracking()
    loop.settle(TRANSIENT)
    rms = loop.steady_rms()[0]
    assert np.all(rms <= 1e-3), f'RMS after the restart {rms}'


def predicted_rms_with_heavy_model(seconds=TRANSIENT + WINDOW):
    """The same loop offline with the cores: true arm, controller model 20 % heavy."""
    heavy = ROBOT.replace(**{'links.mass': HEAVY})
    sim = JointSimulator(ROBOT)
    law = ComputedTorqueLaw(make_dynamics(heavy), *critically_damped(20.0), ROBOT.effort_limit)
    profile = make_profile('sine', ROBOT)
    errors = []
    for k in range(int(seconds * 1000)):
        q_ref, qd_ref, qdd_ref = profile.sample(k * 1e-3)
        if k * 1e-3 > TRANSIENT:
            errors.append(q_ref - sim.q)
        sim.set_effort(law.compute(sim.q, sim.qd, q_ref, qd_ref, qdd_ref).commanded)
        sim.step(1e-3)
    return np.sqrt(np.mean(np.square(errors), axis=0))


def test_with_the_model_20_percent_heavy_tracking_is_bounded_and_reported(loop, tmp_path):
    heavy = tmp_path / 'heavy.yaml'  # for the controller only, not the simulator
    heavy.write_text('/**/computed_torque_controller:\n  ros__parameters:\n'
                     f'    robot:\n      links:\n        mass: {HEAVY}\n')
    loop.restart_controller(params=[heavy])
    loop.wait_for_tracking()
    loop.settle(TRANSIENT)
    rms, error, reported = loop.steady_rms()
    predicted = predicted_rms_with_heavy_model()
    # model error shows (the quill: 20 % too much gravity compensation, ~4e-3 m) ...
    assert rms[3] > 1e-3
    # ... stays bounded, and is what the cores predict for this loop without delay (a
    # late effort, common across processes, adds some: up to twice that is accepted)
    assert np.abs(error).max() < 0.05
    assert np.all(rms >= 0.7 * predicted - 1e-4) and np.all(rms <= 2.0 * predicted + 1e-4), \
        f'RMS {rms}, cores predict {predicted}'
    np.testing.assert_allclose(np.sqrt(np.mean(reported ** 2, axis=0)),
                               np.sqrt(np.mean(error ** 2, axis=0)), rtol=0.1, atol=1e-6)


@pytest.mark.parametrize('args, words', [
    (['--nodes', 'simulator,teleporter'], 'each of'),
    (['--nodes', 'simulator,simulator'], 'at most once'),
    (['--frobnicate'], 'unrecognized arguments: --frobnicate'),
])
def test_the_container_refuses_bad_arguments(args, words, tmp_path):
    node = NodeProcess('scara_bringup', 'scara_container', log_dir=tmp_path, arguments=args)
    node.process.wait(30)
    assert node.process.returncode == 2 and words in node.output(), node.output()


def test_a_bad_parameter_stops_the_container_naming_it(tmp_path):
    node = NodeProcess('scara_bringup', 'scara_container', '-p', 'mode:=flying',
                       log_dir=tmp_path, arguments=['--nodes', 'simulator'])
    node.process.wait(30)
    assert node.process.returncode == 2 and "mode = 'flying'" in node.output(), node.output()
