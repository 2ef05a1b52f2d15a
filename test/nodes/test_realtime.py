"""realtime_priority over DDS: a loop node's process under SCHED_FIFO on the wall clock,
as the kernel sees each of its threads (/proc), and every case where it is not applied
said, with the node running on."""
import os
import signal
import subprocess
import time
import types

import pytest
from conftest import CONFIG, ROOT
from diagnostic_msgs.msg import DiagnosticArray
from scara_testing.ros import NAMESPACE, executable
from scara_interfaces.msg import JointSetpoint

pytestmark = [pytest.mark.ros, pytest.mark.wall_clock]  # SCHED_FIFO on the machine's clock
LAUNCH = ROOT / 'scripts' / 'launch.sh'


def said(node, text: str, timeout: float = 20.0) -> str:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if text in node.output():
            return node.output()
        assert node.alive(), node.output()
        time.sleep(0.1)
    raise AssertionError(f'never said {text!r}:\n{node.output()}')


def policies(pid: int) -> set:
    """(policy, priority) of every thread of the process, from the kernel."""
    found = set()
    for tid in os.listdir(f'/proc/{pid}/task'):
        try:
            found.add((os.sched_getscheduler(int(tid)),
                       os.sched_getparam(int(tid)).sched_priority))
        except ProcessLookupError:  # a thread that ended meanwhile
            pass
    return found


def publishes(capture, name: str) -> None:
    rx = capture({f'{NAMESPACE}/reference': JointSetpoint}, name)
    rx.wait_for_publishers()
    rx.wait_for(f'{NAMESPACE}/reference', 50)


def test_every_thread_of_the_process_runs_under_sched_fifo(start_node, capture):
    node = start_node('scara_control', 'reference_generator', '-p', 'realtime_priority:=7')
    said(node, 'SCHED_FIFO 7: the')
    publishes(capture, 'rt_reference')
    # the DDS threads made before the priority was set, and the executor's wait thread
    # started after it (inherited), alike
    threads = len(os.listdir(f'/proc/{node.process.pid}/task'))
    assert threads >= 3, threads
    assert policies(node.process.pid) == {(os.SCHED_FIFO, 7)}
    # and /diagnostics says it, in the node's lifecycle status
    rx = capture({'/diagnostics': DiagnosticArray}, 'rt_diagnostics')
    rx.wait_for('/diagnostics', 1, 10.0)
    deadline = time.monotonic() + 10.0
    while time.monotonic() < deadline:
        values = [{v.key: v.value for v in s.values} for _, a in rx.messages('/diagnostics')
                  for s in a.status if s.name == 'reference_generator: lifecycle']
        if values:
            break
        time.sleep(0.2)
    assert values and values[-1]['scheduling'] == 'SCHED_FIFO 7', values


def test_under_simulated_time_it_is_not_applied(start_node):
    """In lockstep the loop runs flat out: at real-time priority it would hold the cores
    (startup.apply_realtime says why it is not applied)."""
    node = start_node('scara_control', 'reference_generator', '-p', 'realtime_priority:=7',
                      '-p', 'use_sim_time:=true')
    said(node, 'realtime_priority 7 not applied: under use_sim_time')
    assert policies(node.process.pid) == {(os.SCHED_OTHER, 0)}


def test_a_priority_the_kernel_refuses_is_said_and_the_node_runs_on(tmp_path, capture):
    """Without CAP_SYS_NICE (dropped from root's bounding set; a user's rtprio limit set
    to 0) the kernel refuses SCHED_FIFO: a warning with the reason, the normal
    scheduler, and the setpoints go on."""
    # commands, not a preexec_fn: that is unsafe in a process with threads (DDS's, here)
    prefix = ['prlimit', '--rtprio=0:0']
    if os.geteuid() == 0:
        prefix += ['setpriv', '--bounding-set', '-sys_nice']
    log = open(tmp_path / 'reference.log', 'w+b')
    process = subprocess.Popen(
        [*prefix, str(executable('scara_control', 'reference_generator')), '--ros-args',
         '--params-file', str(CONFIG), '-r', f'__ns:={NAMESPACE}', '-p',
         'realtime_priority:=7'], stdout=log, stderr=subprocess.STDOUT)

    def output() -> str:
        log.flush()
        return (tmp_path / 'reference.log').read_text()
    node = types.SimpleNamespace(output=output, alive=lambda: process.poll() is None)
    try:
        out = said(node, 'realtime_priority: SCHED_FIFO 7 refused: not permitted')
        assert 'ulimit -r' in out and 'running on the normal scheduler' in out, out
        publishes(capture, 'refused_reference')
        assert policies(process.pid) == {(os.SCHED_OTHER, 0)}
    finally:
        process.send_signal(signal.SIGINT)
        assert process.wait(15) == 0, node.output()
        log.close()


def test_a_priority_out_of_range_is_refused_at_start():
    result = subprocess.run(
        [str(executable('scara_control', 'reference_generator')), '--ros-args',
         '--params-file', str(CONFIG), '-r', f'__ns:={NAMESPACE}', '-p',
         'realtime_priority:=100'], capture_output=True, text=True, timeout=60)
    assert result.returncode == 2, result.stdout + result.stderr
    assert 'realtime_priority' in result.stderr and 'out of range' in result.stderr, \
        result.stderr


def test_launch_gives_it_to_the_managed_nodes_and_refuses_it_where_it_cannot_apply():
    import yaml
    result = subprocess.run([str(LAUNCH), '--realtime-priority', '7', '--print-params'],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    params = {name: document['ros__parameters']
              for name, document in yaml.safe_load(result.stdout).items()}
    managed = {name for name, values in params.items() if 'realtime_priority' in values}
    assert managed == {f'{NAMESPACE}/{n}' for n in (
        'joint_state_simulator', 'reference_generator', 'computed_torque_controller',
        'state_publisher')}, sorted(params)
    assert {params[n]['realtime_priority'] for n in managed} == {7}
    for bad, why in ((['--realtime-priority', '7', '--lockstep'], 'for the wall clock'),
                     (['--realtime-priority', '7', '--sim-time'], 'for the wall clock'),
                     (['--realtime-priority', '0'], '1..99')):
        result = subprocess.run([str(LAUNCH), *bad], capture_output=True, text=True,
                                timeout=60)
        assert result.returncode == 2 and why in result.stderr, (bad, result.stderr)
