"""/diagnostics (scara_runtime.diagnostics) from the servers, over DDS: one status per
service, named '<node>: <service>', with the namespace as hardware_id, counting each
request the test makes (good and refused) and timing the slowest; and the updater's
rules (an internal error is ERROR, a check that raises is ERROR and the node goes on)."""
import os
import time

import pytest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from scara_testing.ros import service_client
from scara_interfaces.srv import ComputeFK
from scara_runtime.diagnostics import ServiceStats

pytestmark = pytest.mark.ros
PERIOD = 0.2  # s: diagnostics.period of the server under test


def latest(rx, name: str):
    """The newest status named ``name`` and its values, and how many reports held it."""
    found = [s for _, array in rx.messages('/diagnostics') for s in array.status
             if s.name == name]
    assert found, f'no status {name!r} yet'
    return found[-1], {v.key: v.value for v in found[-1].values}, found


def test_the_servers_report_each_request_on_diagnostics(start_node, ros_client, capture):
    rx = capture({'/diagnostics': DiagnosticArray}, 'diagnostics')
    start_node('scara_kinematics', 'kinematics_server', '-p', f'diagnostics.period:={PERIOD}')
    client = service_client(ros_client, ComputeFK, '/scara/compute_fk')  # (its probes count)
    node, executor = ros_client
    deadline = time.monotonic() + 20
    while not any(s.name == 'kinematics_server: compute_fk'
                  for _, a in rx.messages('/diagnostics') for s in a.status):
        assert time.monotonic() < deadline, 'no /diagnostics from kinematics_server'
        time.sleep(0.1)
    time.sleep(2 * PERIOD)  # the probes' answers reported
    _, before, reports = latest(rx, 'kinematics_server: compute_fk')
    seen = len(reports)
    from scara_runtime.services import call
    for positions in ([0.08, 0.3, 0.2, 0.05], [0.1, 0.0, 0.0, 0.1], [0.0] * 4, [0.1, 0.2]):
        call(executor, client, ComputeFK.Request(positions=positions))
    time.sleep(3 * PERIOD)
    status, after, reports = latest(rx, 'kinematics_server: compute_fk')
    assert status.hardware_id == '/scara' and status.level == DiagnosticStatus.OK
    # three answered, one refused (two positions for four joints), all in the totals...
    assert int(after['requests']) - int(before['requests']) == 4, (before, after)
    assert int(after['refused']) - int(before['refused']) == 1
    assert int(after['internal errors']) == 0
    # ...and once each in the periods' counts since
    periods = [{v.key: v.value for v in s.values} for s in reports[seen:]]
    assert sum(int(p['requests in the period']) for p in periods) == 4
    assert max(float(p['slowest answer in the period (ms)']) for p in periods) > 0.0
    # the other services of the node report too, each under its own name
    names = {s.name for _, a in rx.messages('/diagnostics') for s in a.status}
    assert {'kinematics_server: compute_ik', 'kinematics_server: compute_jacobian'} <= names


def test_an_internal_error_is_an_error_and_the_period_restarts():
    stats = ServiceStats('compute_fk')
    stats.record(0.002, refused=False, failed=False)
    stats.record(0.010, refused=False, failed=True)
    level, message, values = stats.check()
    assert level == DiagnosticStatus.ERROR and '1 of 2 requests failed' in message
    assert values['slowest answer in the period (ms)'] == pytest.approx(10.0)
    level, message, values = stats.check()  # a new period: nothing in it, totals kept
    assert level == DiagnosticStatus.OK and values['requests in the period'] == 0
    assert values['requests'] == 2 and values['internal errors'] == 1


def test_a_check_that_raises_gives_an_error_status_and_the_rest_report(ros_client):
    from scara_runtime.diagnostics import OK, Diagnostics

    node, _ = ros_client
    diagnostics = Diagnostics(node)
    node.destroy_timer(diagnostics.timer)  # statuses() called here, not on a period
    diagnostics.add('broken', lambda: 1 / 0)
    diagnostics.add('fine', lambda: (OK, 'all well', {'rate (Hz)': 999.5, 'skipped': 0}))
    broken, fine = diagnostics.statuses()
    assert broken.level == DiagnosticStatus.ERROR and 'ZeroDivisionError' in broken.message
    assert fine.name == f'{node.get_name()}: fine' and fine.level == DiagnosticStatus.OK
    assert [(v.key, v.value) for v in fine.values] == [('rate (Hz)', '999.5'), ('skipped', '0')]


@pytest.mark.wall_clock  # the rate the machine keeps
def test_a_stream_reports_its_rate_and_a_stall_is_said(start_node, capture):
    """reference_generator at 1 kHz on the wall clock: 'rate' OK near 1000 Hz; stopped
    (SIGSTOP) for 0.5 s, the period that holds the stall says ERROR, with the ticks it
    skipped, and the next ones are OK again."""
    import signal

    rx = capture({'/diagnostics': DiagnosticArray}, 'diagnostics_rate')
    reference = start_node('scara_control', 'reference_generator', '-p',
                           'diagnostics.period:=1.0')
    name = 'reference_generator: rate'
    deadline = time.monotonic() + 20
    while sum(s.name == name for _, a in rx.messages('/diagnostics') for s in a.status) < 3:
        assert time.monotonic() < deadline, 'no rate status from reference_generator'
        time.sleep(0.1)
    # a period the machine itself stalled in is rightly ERROR (CI, 2026-12-18: "683.1 Hz
    # of 1000 Hz, 317 ticks skipped after a stall"): the test goes on from an OK one
    while (status := latest(rx, name)[0]).level != DiagnosticStatus.OK:
        assert time.monotonic() < deadline + 20, status.message
        time.sleep(0.1)
    status, values, reports = latest(rx, name)
    assert status.level == DiagnosticStatus.OK, status.message
    assert abs(float(values['rate (Hz)']) - 1000.0) < 50.0 and values['target rate (Hz)'] == '1000'
    seen = len(reports)
    reference.process.send_signal(signal.SIGSTOP)
    time.sleep(0.5)
    reference.process.send_signal(signal.SIGCONT)
    time.sleep(3.5)
    after = [(s, {v.key: v.value for v in s.values}) for s in latest(rx, name)[2][seen:]]
    stalled = [(s, v) for s, v in after if int(v['ticks skipped in the period']) > 0]
    assert stalled, [s.message for s, _ in after]
    # ~500 ticks skipped of the period's ~1000: far beyond 10 % short
    assert stalled[0][0].level == DiagnosticStatus.ERROR, stalled[0][0].message
    assert int(stalled[0][1]['ticks skipped in the period']) >= 300
    assert 'skipped after a stall' in stalled[0][0].message
    later = after[[s for s, _ in after].index(stalled[0][0]) + 1:]
    assert any(s.level == DiagnosticStatus.OK for s, _ in later), [s.message for s, _ in later]


def test_status_sh_prints_the_suites_health_and_its_exit_says_the_worst(start_node, tmp_path):
    import subprocess

    from conftest import ROOT

    status = [str(ROOT / 'scripts' / 'status.sh'), '--once', '--period', '1']
    # a domain where nothing runs (this module's other nodes report on the test's one)
    empty = {**os.environ, 'ROS_DOMAIN_ID': str((int(os.environ.get('ROS_DOMAIN_ID', '0'))
                                                 + 101) % 232)}
    quiet = subprocess.run(status, capture_output=True, text=True, timeout=60, env=empty)
    assert quiet.returncode == 3 and 'no /diagnostics heard' in quiet.stderr, quiet
    start_node('scara_dynamics', 'dynamics_server', '-p', 'diagnostics.period:=0.5')
    deadline = time.monotonic() + 30
    while True:  # (the server may still be starting: Pinocchio's import)
        run = subprocess.run(status, capture_output=True, text=True, timeout=60)
        if 'dynamics_server: compute_dynamics' in run.stdout or time.monotonic() > deadline:
            break
    line = next(x for x in run.stdout.splitlines() if 'dynamics_server: compute_dynamics' in x)
    assert line.startswith('OK') and 'no request in the period' in line
    # the exit says the worst of the screen (other nodes of this module may be on it)
    rows = run.stdout.splitlines()[1:]
    assert run.returncode == (0 if all(r.startswith('OK') for r in rows) else 1), run.stdout


def test_the_controllers_loop_report_counts_its_period():
    """ControllerHealth fed a real supervisor's steps: the RMS of the errors it tracked
    (numpy's, over the same errors), the safe time on the stamps, and the levels."""
    import numpy as np
    from conftest import CONFIG
    from scara_testing.offline_run import supervised_law
    from scara_control.nodes.controller_health import ControllerHealth
    from scara_description.core.description import load_description

    robot = load_description(str(CONFIG))
    sup = supervised_law(robot)
    clock = [0]
    health = ControllerHealth(robot.joint_names, lambda: clock[0])
    ms = 1_000_000
    rng = np.random.default_rng(3)
    errors = []
    q0 = np.array([0.1, 0.2, -0.2, 0.05])
    for k in range(100):  # 100 ms tracking, each state off the setpoint by a known error
        sup.add_setpoint(k * ms, q0, np.zeros(4), np.zeros(4))
        error = rng.normal(0.0, 1e-3, 4)
        errors.append(error)
        health.received_state()
        health.record(sup.on_state(k * ms, q0 - error, np.zeros(4), k * ms, k * ms), 20_000)
    clock[0] = 100 * ms
    level, message, values = health.check('reference')
    assert level == DiagnosticStatus.OK, message
    rms = np.sqrt(np.mean(np.square(errors), axis=0))
    for name, value in zip(robot.joint_names, rms):
        assert values[f'tracking RMS {name}'] == pytest.approx(value, rel=1e-9)
    assert values['answers'] == values['joint states received'] == 100
    assert values['execution time mean (us)'] == pytest.approx(20.0)
    # then, in a period from 100 to 300 ms, states from 210 to 290 ms with no setpoint
    # since 99 ms (older than the 0.1 s timeout): safe, each answer covering the time
    # since the one before: (210 - 99) + 80 * 1 = 191 ms
    for k in range(210, 291):
        health.received_state()
        health.record(sup.on_state(k * ms, q0, np.zeros(4), k * ms, k * ms), 20_000)
    clock[0] = 300 * ms
    level, message, values = health.check('reference')
    # (the reason is the last safe answer's)
    assert level == DiagnosticStatus.ERROR and 'setpoint is 191.0 ms old' in message, message
    assert values['safe output (s)'] == pytest.approx(0.191)
    assert values['answers'] == 81 and values['answers (total)'] == 181
    level, message, _ = health.check('reference')  # a period with no joint state
    assert level == DiagnosticStatus.WARN and 'no joint state' in message


def test_answers_from_old_joint_states_are_late_and_many_are_an_error():
    """ControllerHealth judges each answer's age against 2 periods, the period being the
    smallest interval between stamps (1 ms here): 150 of 1000 answers 3 ms old is
    beyond 10 %: ERROR; 50 is beyond 1 %: WARN; ages of 2 ms are not late: OK."""
    import numpy as np
    from conftest import CONFIG
    from scara_testing.offline_run import supervised_law
    from scara_control.nodes.controller_health import ControllerHealth
    from scara_description.core.description import load_description

    robot = load_description(str(CONFIG))
    sup = supervised_law(robot)
    ms, q = 1_000_000, np.array([0.1, 0.2, -0.2, 0.05])
    clock = [0]
    health = ControllerHealth(robot.joint_names, lambda: clock[0])
    k = 0
    for late, expected in ((150, DiagnosticStatus.ERROR), (50, DiagnosticStatus.WARN),
                           (0, DiagnosticStatus.OK)):
        for n in range(1000):
            sup.add_setpoint(k * ms, q, np.zeros(4), np.zeros(4))
            health.received_state()
            age = 3 * ms if n >= 1000 - late else 2 * ms  # (2 periods exactly: not late)
            health.record(sup.on_state(k * ms, q, np.zeros(4), k * ms, k * ms), 20_000, age)
            k += 1
        clock[0] = k * ms
        level, message, values = health.check('reference')
        assert level == expected, message
        assert values['answers late (state older than 2 periods)'] == late
        assert values['period (ms)'] == pytest.approx(1.0)
        assert values['oldest state answered (ms)'] == pytest.approx(3.0 if late else 2.0)
    assert 'cannot keep up' not in message


def test_the_controller_reports_its_loop_and_a_lost_reference_is_an_error(start_node, capture):
    """The loop in its own namespace, on simulated time in lockstep (its subject is what the
    status says, not how a loaded machine keeps a 1 kHz loop: a stall of the wall clock
    once made a period's tracking RMS 0.44): the controller's 'loop' status OK, every
    joint state answered, tracking the reference; the reference stopped, the output goes
    safe and the status says ERROR, with the reason, within 3 s."""
    rx = capture({'/diagnostics': DiagnosticArray}, 'diagnostics_loop')
    lockstep = ('-p', 'use_sim_time:=true', '-p', 'lockstep:=true')
    start_node('scara_dynamics', 'joint_state_simulator', *lockstep, '-p', 'clock.publish:=true',
               namespace='/health')
    reference = start_node('scara_control', 'reference_generator', *lockstep,
                           namespace='/health')
    start_node('scara_control', 'computed_torque_controller', *lockstep, '-p',
               'diagnostics.period:=0.5', namespace='/health')

    def reports():
        return [(s, {v.key: v.value for v in s.values}) for _, a in rx.messages('/diagnostics')
                for s in a.status if s.name == 'computed_torque_controller: loop'
                and s.hardware_id == '/health']

    def settled() -> bool:
        # a period of the running loop (the diagnostics' period is the steady clock's: a
        # slow machine answers fewer of the lockstep's ticks in it, never late ones)
        found = reports()
        return len(found) >= 6 and int(found[-1][1]['answers']) >= 100
    deadline = time.monotonic() + 30
    while not settled():
        assert time.monotonic() < deadline, [s.message for s, _ in reports()]
        time.sleep(0.1)
    status, values = reports()[-1]
    assert status.level == DiagnosticStatus.OK, status.message
    assert values['setpoint source'] == 'reference'
    # 0.5 s at 1 kHz, each answered or skipped as stale (a state in flight at the
    # period's edge aside)
    assert abs(int(values['answers']) + int(values['stale joint states skipped'])
               - int(values['joint states received'])) <= 2
    # (in lockstep the loop tracks the sine to ~2e-5, whatever the machine's load)
    assert all(0 < float(values[f'tracking RMS joint{k}']) < 1e-3 for k in range(1, 5)), \
        [(s.message, v) for s, v in reports()]
    assert 0 < float(values['execution time mean (us)']) <= float(
        values['execution time max (us)'])
    seen = len(reports())
    reference.stop()
    stopped = time.monotonic()

    def safe_errors():  # (not an ERROR for late answers, which a slow machine may say)
        return [s for s, _ in reports()[seen:] if s.level == DiagnosticStatus.ERROR
                and 'older than 2 periods' not in s.message]
    while not safe_errors():
        assert time.monotonic() < stopped + 3.0, [s.message for s, _ in reports()[seen:]]
        time.sleep(0.05)
    error = safe_errors()[0]
    assert 'safe output for' in error.message and 'setpoint is' in error.message, error.message
