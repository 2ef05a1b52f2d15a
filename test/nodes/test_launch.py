"""scripts/launch.sh: the suite starts, answers, records; SIGINT/SIGTERM stop all of it
(exit 0, no process left behind); a dying node is named and the rest stopped (exit 1).
And the ROS 2 launch file names executables and parameters that exist."""
import os
import pathlib
import re
import signal
import subprocess
import time

import numpy as np
import pytest
import yaml
from conftest import INSTALL, ROOT
from rosbags.rosbag2 import Reader
from scara_interfaces.srv import ComputeFK
from scara_testing import throttle
from scara_testing.ros import service_client

pytestmark = pytest.mark.ros
LAUNCH = ROOT / 'scripts' / 'launch.sh'


class Launch:
    def __init__(self, tmp_path, *args):
        self.log = open(tmp_path / 'launch.out', 'w+')
        self.process = subprocess.Popen([str(LAUNCH), '--log-dir', str(tmp_path / 'logs'),
                                         *args], stdout=self.log, stderr=subprocess.STDOUT)

    def output(self):
        self.log.flush()
        self.log.seek(0)
        return self.log.read()

    def pids(self, count, timeout=60.0):
        deadline = time.monotonic() + timeout
        while True:
            found = {name: int(pid) for name, pid in
                     re.findall(r'started (\S+) \(pid (\d+)\)', self.output())}
            if len(found) >= count:
                return found
            assert time.monotonic() < deadline, self.output()
            time.sleep(0.1)

    def wait(self, timeout=60.0):
        return self.process.wait(timeout)


@pytest.fixture
def start_launch(tmp_path):
    """Start scripts/launch.sh; a launcher a failed test left running is stopped (SIGTERM:
    it stops its nodes), so no suite outlives its test."""
    started = []

    def start(*args) -> Launch:
        started.append(Launch(tmp_path, *args))
        return started[-1]
    yield start
    for launch in started:
        if launch.process.poll() is None:
            launch.process.send_signal(signal.SIGTERM)
            try:
                launch.process.wait(30)
            except subprocess.TimeoutExpired:
                launch.process.kill()
                launch.process.wait()


def gone(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    with open(f'/proc/{pid}/stat') as stat:  # a zombie not reaped yet counts as gone
        return stat.read().rsplit(')', 1)[1].split()[0] == 'Z'


@pytest.mark.parametrize('sig, deployment', [(signal.SIGINT, 'container'),
                                             (signal.SIGTERM, 'container'),
                                             (signal.SIGTERM, 'processes')])
def test_the_suite_answers_records_and_stops_on_a_signal(
        ros_client, tmp_path, start_launch, sig, deployment):
    bag = tmp_path / 'bag'
    launch = start_launch('--record', str(bag), '--deployment', deployment)
    # the container hosts the recorder; processes: the recorder and the seven nodes
    pids = launch.pids(1 if deployment == 'container' else 8)
    assert ('bag_recorder' in pids) == (deployment == 'processes'), pids
    client = service_client(ros_client, ComputeFK, '/scara/compute_fk', timeout=60.0)
    node, executor = ros_client
    future = client.call_async(ComputeFK.Request(positions=[0.08, 0.3, 0.2, 0.05]))
    deadline = time.monotonic() + 10.0
    while not future.done() and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.05)
    assert future.result().success
    node.destroy_client(client)
    # eight processes start slower than the servers answer: wait for the loop itself, the
    # controller's answers too (one run under the whole suite's load recorded 103 efforts
    # in the window: its controller had only just come up)
    from sensor_msgs.msg import JointState
    from std_msgs.msg import Float64MultiArray
    states, efforts = [], []
    subs = [node.create_subscription(JointState, '/scara/joint_states', states.append, 10),
            node.create_subscription(Float64MultiArray, '/scara/effort_command',
                                     efforts.append, 10)]
    deadline = time.monotonic() + 60.0
    while min(len(states), len(efforts)) < 1000 and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.05)
    for sub in subs:
        node.destroy_subscription(sub)
    assert min(len(states), len(efforts)) >= 1000, launch.output()
    time.sleep(2.0)
    launch.process.send_signal(sig)
    assert launch.wait() == 0, launch.output()
    assert all(gone(pid) for pid in pids.values()), pids
    out = launch.output()
    assert 'bag written to' in out and 'all stopped' in out
    with Reader(bag) as reader:
        topics = {c.topic: c.msgcount for c in reader.connections}
    for topic in ('/scara/joint_states', '/scara/reference', '/scara/effort_command',
                  '/scara/controller_state', '/scara/jacobian'):
        assert topics.get(topic, 0) > 500, topics


def test_a_dying_node_is_named_and_the_rest_stopped(start_launch):
    launch = start_launch('--deployment', 'processes')
    pids = launch.pids(6)
    time.sleep(3.0)
    os.kill(pids['reference_generator'], signal.SIGKILL)
    assert launch.wait() == 1
    out = launch.output()
    assert 'reference_generator died (exit -9)' in out, out
    assert all(gone(pid) for pid in pids.values())


def test_duration_ends_the_run_cleanly(tmp_path, start_launch):
    launch = start_launch('--duration', '3', '--mode', 'kinematic', '--profile', 'quintic')
    assert launch.wait() == 0, launch.output()
    log = (tmp_path / 'logs' / 'scara_container.log').read_text()
    assert 'kinematic simulator' in log and 'quintic reference' in log


@pytest.mark.parametrize('args, words', [
    (['--mode', 'flying'], "invalid choice: 'flying'"),
    (['--duration', '-1'], '--duration -1.0: expected a positive'),
    (['--params-file', '/nonexistent.yaml'], 'no such file'),
    (['--namespace', 'scara'], 'expected an absolute name'),
    (['--nodes', 'simulator,teleport'], '--nodes simulator,teleport: unknown teleport'),
    (['--nodes', 'state,state'], 'at most once'),
    (['--record', '{tmp}'], 'exists (a bag is never written into an existing directory'),
    (['--black-box', '0'], '--black-box 0: expected the seconds before a fault'),
    (['--black-box-dir', '{tmp}/box'], '--black-box-dir: only with --black-box'),
    (['--black-box', '--black-box-dir', '{tmp}'], '--black-box-dir {tmp}: exists'),
])
def test_bad_arguments_are_refused(tmp_path, args, words):
    args = [a.replace('{tmp}', str(tmp_path)) for a in args]
    words = words.replace('{tmp}', str(tmp_path))
    result = subprocess.run([str(LAUNCH), *args], capture_output=True, text=True, timeout=120)
    assert result.returncode == 2 and words in result.stderr, result.stderr


@pytest.mark.parametrize('deployment', ['container', 'processes'])
def test_a_subset_starts_alone_and_says_once_what_it_waits_for(start_launch, deployment):
    """--nodes controller,kinematics: the controller has no simulator and no reference
    anywhere (a namespace of its own): it lives, and its one line names both topics; the
    kinematics server needs nothing and says nothing."""
    launch = start_launch('--nodes', 'controller,kinematics', '--namespace', '/scara_alone',
                          '--deployment', deployment, '--duration', '8')
    assert launch.wait(90) == 0, launch.output()
    out = launch.output()
    assert '(here: controller,kinematics)' in out, out
    assert len(launch.pids(1)) == (1 if deployment == 'container' else 2), out
    lines = [x for x in out.splitlines() if 'waiting for' in x]
    assert lines == ['[launch] scara_alone.computed_torque_controller: waiting for '
                     '/scara_alone/joint_states, /scara_alone/reference: no publisher on the '
                     'graph yet (start the node that publishes it, on this host or another '
                     'on the same ROS_DOMAIN_ID)'], out


def test_print_params_shows_the_subset():
    result = subprocess.run([str(LAUNCH), '--nodes', 'state,simulator', '--print-params'],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    document = yaml.safe_load(result.stdout)
    assert sorted(document) == ['/scara/joint_state_simulator', '/scara/state_publisher']


def test_the_launch_file_names_what_exists():
    path = ROOT / 'ros2_ws/src/scara_bringup/launch/scara.launch.py'
    source = path.read_text()
    # one node table: the launch file, scripts/launch.py and the container all read SUITE
    from scara_bringup.suite import SUITE
    imports_suite = re.compile(r'^from scara_bringup\.suite import [^\n]*\bSUITE\b', re.M)
    assert imports_suite.search(source)
    assert imports_suite.search((ROOT / 'scripts/launch.py').read_text())
    for node in SUITE:
        assert (INSTALL / node.package / 'lib' / node.package / node.executable).exists()
        # the executable's entry point is the module that holds the node class
        module = node.target.split(':')[0]
        setup = (ROOT / 'ros2_ws/src' / node.package / 'setup.py').read_text()
        assert f"'{node.executable} = {module}:main'" in setup, node
        assert node.node_class().__module__ == module
    assert (INSTALL / 'scara_bringup/lib/scara_bringup/scara_container').exists()
    # the parameters it overrides are in the schemas the nodes declare from
    # (test_parameter_declarations: each node declares its schema)
    from scara_control.core.parameters import REFERENCE
    from scara_dynamics.core.parameters import SIMULATOR
    source = path.read_text()
    for parameter, schema in (('mode', SIMULATOR), ('profile', REFERENCE),
                              ('clock.publish', SIMULATOR), ('lockstep', SIMULATOR)):
        assert f"'{parameter}': " in source
        assert schema[parameter].name == parameter
    for argument in ('params_file', 'arm', 'default_params', 'namespace', 'mode', 'profile',
                     'record',
                     'deployment', 'use_sim_time', 'lockstep', 'autostart', 'realtime_priority'):
        assert f"DeclareLaunchArgument('{argument}'" in source
    # its choices of profile and mode are the schemas' (every profile, excitation too)
    assert "choices=list(REFERENCE['profile'].choices)" in source
    assert "choices=list(SIMULATOR['mode'].choices)" in source
    # its files are layered as launch.sh layers them, by the same function
    assert 'layered_parameter_files(' in source
    assert (INSTALL / 'scara_bringup/share/scara_bringup/launch/scara.launch.py').exists()
    assert (INSTALL / 'scara_description/share/scara_description/config/scara.yaml').exists()
    # arm:=NAME: the presets installed beside it, found by the function launch.sh uses
    from scara_description.arms import arm_file
    installed = INSTALL / 'scara_description/share/scara_description/config/arms'
    assert pathlib.Path(arm_file('cobra600', installed)).exists()
    assert 'arm_file(arm, ' in source


def throttled_run(start_launch, process: str, said: tuple, *args: str) -> str:
    """The launcher's output of a run of the loop whose ``process`` is held to 3 % of one CPU
    once it tracks (a cgroup quota: the test makes its own overrun, whatever the machine's
    speed; the 1 kHz loop needs several times that), until the launcher has ``said`` each
    of its lines (or 60 s: the held process gets its 3 % only when a core is free, and
    beside another test file its reports came later than 10 s; in a CI run of a fresh clone
    the reference's had not come in 30 s), then let go, so that it
    stops as any run does."""
    launch = start_launch('--nodes', 'simulator,reference,controller', '--duration', '120',
                          *args)
    deadline = time.monotonic() + 60
    started = rf'started {process} \(pid (\d+)\), log (\S+)'
    while not (found := re.search(started, launch.output())) or 'tracking (' not in \
            pathlib.Path(found[2]).read_text(errors='replace'):
        assert launch.process.poll() is None and time.monotonic() < deadline, launch.output()
        time.sleep(0.05)
    with throttle.Throttle(0.03) as held:
        held.add(int(found[1]))
        until = time.monotonic() + 60
        while not all(s in launch.output() for s in said) and time.monotonic() < until:
            time.sleep(0.1)
        time.sleep(1.0)  # (a second line, were there one, would come now)
    launch.process.send_signal(signal.SIGINT)
    assert launch.wait(60) == 0, launch.output()
    return launch.output()


NO_THROTTLE = throttle.available()


@pytest.mark.skipif(NO_THROTTLE is not None, reason=str(NO_THROTTLE))
def test_a_loop_the_machine_cannot_keep_is_said_in_one_line(start_launch):
    """The container held to 3 % of a CPU: the simulator's and the reference's rate statuses
    go ERROR, and after two reports (2 s) the launcher says so once per stream, with the
    rate, the load and what to do."""
    output = throttled_run(start_launch, 'scara_container',
                           ('reference_generator ticks at', 'joint_state_simulator ticks at'))
    lines = [x for x in output.splitlines() if 'the loop cannot keep its rate' in x]
    streams = [x.split('rate: ')[1].split(' ticks')[0] for x in lines]
    assert sorted(streams) == ['joint_state_simulator', 'reference_generator'], output
    for line in lines:
        assert 'of 1000 Hz' in line and 'load' in line and '--lockstep' in line, line
        # well under the 900 Hz (10 % short) of an ERROR
        assert int(line.split(' ticks at ')[1].split(' Hz')[0]) < 900, line


@pytest.mark.skipif(NO_THROTTLE is not None, reason=str(NO_THROTTLE))
def test_a_controller_that_cannot_keep_up_is_said_in_one_line(start_launch, tmp_path):
    """The processes deployment, the controller alone held to 3 % of a CPU: the joint states
    come at 1 kHz and its answers from states older than 2 periods (2 ms) pass 10 %, its
    loop status says ERROR, and the launcher says so once, with the ways out."""
    # the loop at 250 Hz: on one core of a slow machine three processes at 1 kHz do not
    # keep their rate even unheld (the simulator's 896 Hz was said first, and the held
    # controller's answers went safe); at 250 Hz they do, and the controller held to 3 %
    # still answers late
    rate = tmp_path / 'rate.yaml'
    rate.write_text('/**:\n  ros__parameters:\n    rate_hz: 250.0\n')
    output = throttled_run(start_launch, 'computed_torque_controller',
                           ('the loop cannot keep up',), '--deployment', 'processes',
                           '--params-file', str(rate))
    late = [x for x in output.splitlines() if 'the loop cannot keep up' in x]
    assert len(late) == 1, output
    assert 'computed_torque_controller answered' in late[0] and 'older than 2 periods' in \
        late[0] and '--lockstep' in late[0] and 'load' in late[0], late[0]
    assert '--realtime-priority' in late[0], late[0]
    assert 'the loop cannot keep its rate' not in output  # the streams are not held


@pytest.mark.parametrize('deployment', ['container', 'processes'])
def test_the_black_box_keeps_the_seconds_around_a_lost_reference(
        capture, start_launch, tmp_path, deployment):
    """launch.sh --black-box 2, in lockstep (no late answer raises an ERROR first): the
    reference deactivated, the controller's output goes safe and its loop status says
    ERROR; the black box's bag holds the 2 s before that status and the 2 s after, the
    loop going on through both, the reference's last setpoints before it."""
    from rosgraph_msgs.msg import Clock
    from test_recorder_options import call_sh
    from test_recorder_snapshot import TYPESTORE

    def read_mcap(path):
        """{topic: [(log time ns, message)]} of one file (the suite's own types: None)"""
        from mcap.reader import make_reader
        found = {}
        with open(path, 'rb') as stream:
            for schema, channel, message in make_reader(stream).iter_messages(
                    log_time_order=True):
                known = schema.name in TYPESTORE.types
                found.setdefault(channel.topic, []).append((message.log_time, (
                    TYPESTORE.deserialize_cdr(message.data, schema.name) if known else None)))
        return found

    box = tmp_path / 'box'
    launch = start_launch('--lockstep', '--black-box', '2', '--black-box-dir', str(box),
                          '--deployment', deployment)
    clock = capture({'/clock': Clock}, f'box_clock_{deployment}')
    # 5 s simulated: the window before is full (the black box discovers its topics within a
    # second of the start, on one loaded core too)
    clock.wait_for('/clock', 5000, timeout=90)
    asked = call_sh('lifecycle', 'reference_generator', 'deactivate')
    assert asked.returncode == 0, asked
    written = '[launch] black box: computed_torque_controller: loop [/scara] ('
    deadline = time.monotonic() + 60
    while written not in launch.output():
        assert time.monotonic() < deadline and launch.process.poll() is None, launch.output()
        time.sleep(0.1)
    launch.process.send_signal(signal.SIGINT)
    assert launch.wait() == 0, launch.output()
    out = launch.output()
    assert f'[launch] black box: a status at ERROR on /diagnostics writes the 2 s before it ' \
        f'and the 2 s after to {box}' in out, out
    assert '[launch] black box: computed_torque_controller: loop [/scara] is ERROR: safe ' \
        'output' in out, out
    # the window of the controller's fault, in the file the launcher names: on a loaded
    # machine another status may go ERROR first and have a window (and a file) of its own
    # (once, standalone: the reference's rate, its ticks behind its /clock at a check)
    windows = re.findall(rf'\[launch\] black box: .*?: {re.escape(str(box))}/(box_\d+\.mcap): '
                         r'\d+ messages', out)
    info = yaml.safe_load((box / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert info['relative_file_paths'] == windows, (windows, out)
    ours = re.search(rf'\[launch\] black box: computed_torque_controller: loop \[/scara\] '
                     rf'\(.*?\): {re.escape(str(box))}/(box_\d+\.mcap): \d+ messages', out)
    found = read_mcap(box / ours.group(1))
    # the instant it fired: the first ERROR of the controller's loop status (simulated)
    fired = min(t for t, a in found['/diagnostics'] for s in a.status
                if s.name == 'computed_torque_controller: loop' and s.level == 2)
    states = [t for t, _ in found['/scara/joint_states']]
    # (log times on the recorder's ROS clock: standalone, it takes /clock and the states
    # over DDS, a few ms apart)
    before, after = (fired - states[0]) * 1e-9, (states[-1] - fired) * 1e-9
    assert 1.9 <= before <= 2.0 and 2.0 <= after <= 2.2, (deployment, before, after)
    stamps = [m.header.stamp.sec * 10**9 + m.header.stamp.nanosec
              for _, m in found['/scara/joint_states']]
    # every tick of the window, the loop on (a tick whose answer the simulator waited for,
    # the reference deactivated, is published again while it waits), but for those the
    # recorder counted as dropped on the way: standalone, it takes them over DDS, where a
    # recorder starved on a loaded machine can lose some (never in-process, the container)
    ticks = np.unique(stamps)
    assert np.all(np.diff(stamps) >= 0), deployment
    missing = [(int(a), int(b)) for a, b in zip(ticks, ticks[1:]) if b - a != 1_000_000]
    lost = sum((b - a) // 1_000_000 - 1 for a, b in missing)
    logs = ''.join(p.read_text() for p in (tmp_path / 'logs').glob('*.log'))
    said = re.search(rf'\[bag_recorder\] {re.escape(str(box))}: \d+ messages dropped on the '
                     r'way while it recorded \(.*?/scara/joint_states (\d+)', logs)
    dropped = int(said.group(1)) if said else 0
    assert lost <= dropped and (deployment == 'processes' or not dropped), \
        (deployment, missing, dropped)
    setpoints = [t for t, _ in found['/scara/reference']]
    assert states[0] <= setpoints[-1] < fired  # the reference stopped before it fired
    assert len(found['/scara/effort_command']) >= 3900  # answered throughout (safe after)


@pytest.mark.parametrize('dh, words', [
    # joint 3's axis tilted 0.3 rad off joint 2's: outside the SCARA class. By hand, z2 at
    # q = 0 is Rx(pi/2 + 0.3) z = (0, -cos 0.3, -sin 0.3), joint 2's axis z1 = (0, -1, 0)
    ({'alpha': [1.5707963267948966, 0.3, 0.0, 0.0]},
     "joint 3 (joint3): its axis (0, -0.955336, -0.29552) is not parallel to joint 2's "
     '(0, -1, 0)'),
    # the rail turned along u: two lifts, no planar rail
    ({'alpha': [0.0, 0.0, 0.0, 0.0]}, '2 prismatic joints run along the revolute axis'),
])
def test_an_arm_outside_the_scara_class_is_refused_in_one_line_before_the_suite_runs(
        tmp_path, dh, words):
    arm = tmp_path / 'arm.yaml'
    arm.write_text(yaml.safe_dump({'/**': {'ros__parameters': {'robot': {'dh': dh}}}}))
    result = subprocess.run([str(LAUNCH), '--params-file', str(arm), '--log-dir',
                             str(tmp_path / 'logs'), '--duration', '20'],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 2, result.stdout + result.stderr
    assert words in result.stderr and 'Traceback' not in result.stdout + result.stderr, \
        result.stderr
    assert len(result.stderr.strip().splitlines()) == 1, result.stderr
