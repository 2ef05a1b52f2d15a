"""launch.sh --cell (issue 37), over DDS: the two-arm cell (the seed in /seed, the Cobra 600
in /cobra) in one container on one /clock, in lockstep, recorded by the container's
recorder.

- Both arms track their sine within 1e-3 (each arm's joint states against its reference,
  stamp by stamp, from the bag); the bag's /clock is one clock, a tick every 1 ms, and
  every joint state of both arms is stamped on it.
- /tf_static places each arm's base in the world as the cell file says; every /tf frame
  carries its arm's prefix; each arm's robot_description is its arm's URDF.
- A second run is bit for bit the first; record.sh --cell beside it records every arm.
- Isolation: in a run whose seed controller is its own process (the cell file's ``nodes``),
  the seed gets hostile messages on its topics, its reference is deactivated and then its
  controller is killed; the Cobra's joint states are bit for bit those of the run without
  a fault, and its RMS is unchanged.
- The black box (--black-box) keeps every arm's topics around one arm's fault.
- The recorded cell bag replays (play.sh): both arms' joint states come back.
- A bad cell file, and the options a cell cannot take, are refused in one line, exit 2.
"""
import math
import signal
import subprocess
import time

import numpy as np
import pytest
import yaml
from conftest import CONFIG, ROOT
from lifecycle_msgs.msg import Transition
from lifecycle_msgs.srv import ChangeState
from rosgraph_msgs.msg import Clock
from scara_description.arms import arm_file
from scara_description.core.description import load_description, rpy_matrix
from scara_description.core.rotations import quaternion_to_rotation
from scara_description.core.urdf import urdf_text
from scara_interfaces.msg import JointSetpoint
from scara_runtime.services import call
from scara_testing.lease import short_lease_profile
from scara_testing.ros import NodeProcess, service_client, stamp_of
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray, String
from tf2_msgs.msg import TFMessage

pytestmark = pytest.mark.ros
LAUNCH = ROOT / 'scripts' / 'launch.sh'
PLAY = ROOT / 'scripts' / 'play.sh'
CELL = ROOT / 'config' / 'cells' / 'two_arms.yaml'
ARMS = ('seed', 'cobra')
TYPES = {'/clock': Clock, '/tf': TFMessage, '/tf_static': TFMessage,
         **{f'/{a}/joint_states': JointState for a in ARMS},
         **{f'/{a}/reference': JointSetpoint for a in ARMS},
         **{f'/{a}/robot_description': String for a in ARMS}}
MS = 1_000_000


def clock_ns(msg) -> int:
    return msg.clock.sec * 1_000_000_000 + msg.clock.nanosec


def run_cell(bag, seconds, *options, cell=CELL):
    """launch.sh --cell, lockstep as fast as it goes, for ``seconds`` of simulated time,
    recorded to ``bag``; its output (it must exit 0)."""
    result = subprocess.run([str(LAUNCH), '--cell', str(cell), '--lockstep',
                             '--real-time-factor', 'max', '--duration', str(seconds),
                             '--record', str(bag), '--log-dir', str(bag) + '-logs', *options],
                            capture_output=True, text=True, timeout=180)
    assert result.returncode == 0, result.stdout + result.stderr
    return result.stdout


def seed_hosting(directory, nodes):
    """The two-arm cell with only ``nodes`` of the seed's in the container (the rest are
    the test's own processes)."""
    cell = yaml.safe_load(CELL.read_text())
    cell['cell']['arms'][0]['nodes'] = nodes
    path = directory / 'cell.yaml'
    path.write_text(yaml.safe_dump(cell))
    return path


def killed(launch) -> None:
    """A launch still running when its test failed: killed, not left behind."""
    if launch.poll() is None:
        launch.kill()
        launch.wait()


def read(bag) -> dict:
    """topic: [message] of the bag, in log order (deserialized)."""
    from mcap.reader import make_reader
    from rclpy.serialization import deserialize_message

    found = {topic: [] for topic in TYPES}
    for path in sorted(bag.glob('*.mcap')):
        with open(path, 'rb') as stream:
            for _, channel, message in make_reader(stream).iter_messages(topics=list(TYPES)):
                found[channel.topic].append(deserialize_message(message.data,
                                                                TYPES[channel.topic]))
    return found


def states(messages, until_ns=None) -> dict:
    """{stamp: (position, velocity, effort)} of joint states (up to ``until_ns``)."""
    return {stamp_of(m): (tuple(m.position), tuple(m.velocity), tuple(m.effort))
            for m in messages if until_ns is None or stamp_of(m) <= until_ns}


def rms(bag: dict, arm: str, start_ns: int) -> np.ndarray:
    """Each joint's RMS of reference - position, stamp by stamp (lockstep: each joint
    state's stamp is that of the setpoint it answers), from ``start_ns`` on."""
    refs = {stamp_of(m): np.array(m.position) for m in bag[f'/{arm}/reference']}
    errors = np.array([refs[stamp_of(m)] - np.array(m.position)
                       for m in bag[f'/{arm}/joint_states']
                       if stamp_of(m) >= start_ns and stamp_of(m) in refs])
    assert len(errors) > 1000, f'{arm}: only {len(errors)} states matched'
    return np.sqrt((errors ** 2).mean(axis=0))


@pytest.fixture(scope='module')
def first(tmp_path_factory):
    bag = tmp_path_factory.mktemp('cell') / 'first'
    output = run_cell(bag, 5)
    return bag, read(bag), output


def test_both_arms_track_their_sine_on_one_clock(first):
    _, bag, output = first
    assert 'cell' in output and 'one /clock, lockstep' in output, output
    for arm in ARMS:
        error = rms(bag, arm, 2_000 * MS)  # after the start's transient
        assert np.all(error <= 1e-3), f'{arm}: RMS {error}'
        moved = np.ptp([m.position for m in bag[f'/{arm}/joint_states']], axis=0)
        assert np.all(moved > 0.01), f'{arm}: a joint stood still ({moved})'
    ticks = [clock_ns(m) for m in bag['/clock']]
    assert ticks == sorted(set(ticks)) and len(ticks) >= 5000
    assert set(np.diff(ticks)) == {MS}  # one clock: every tick once, 1 ms apart
    for arm in ARMS:
        assert {stamp_of(m) for m in bag[f'/{arm}/joint_states']} <= set(ticks)


def test_one_tf_tree_with_each_arm_placed_and_prefixed(first):
    _, bag, _ = first
    cell = yaml.safe_load(CELL.read_text())['cell']
    static = {t.child_frame_id: t for m in bag['/tf_static'] for t in m.transforms}
    for entry in cell['arms']:
        base = static[f"{entry['name']}/base_link"]
        assert base.header.frame_id == 'world'
        p, r = base.transform.translation, base.transform.rotation
        np.testing.assert_allclose([p.x, p.y, p.z], entry['base']['xyz'], atol=1e-12)
        np.testing.assert_allclose(quaternion_to_rotation(r.x, r.y, r.z, r.w),
                                   rpy_matrix(*entry['base']['rpy']), atol=1e-12)
        robot = load_description(str(CONFIG), arm_file(entry['arm'], ROOT / 'config' / 'arms'))
        described = bag[f"/{entry['name']}/robot_description"]
        assert described and described[-1].data == urdf_text(robot)
    moving = [t for m in bag['/tf'] for t in m.transforms]
    assert moving
    for t in moving + list(static.values()):
        if t.header.frame_id != 'world':
            arm = t.header.frame_id.split('/')[0]
            assert arm in ARMS and t.child_frame_id.startswith(f'{arm}/'), (
                t.header.frame_id, t.child_frame_id)
    assert {'seed/link4', 'cobra/link4'} <= {t.child_frame_id for t in moving}


def test_a_second_run_is_bit_for_bit_the_first_and_record_sh_records_it(first, tmp_path):
    """The second run, at real time, is also recorded by record.sh --cell, beside it (on
    its clock)."""
    _, bag, _ = first
    recorder = subprocess.Popen([str(ROOT / 'scripts' / 'record.sh'), str(tmp_path / 'beside'),
                                 '--cell', str(CELL), '--use-sim-time'],
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    # the recorder up first (record.sh sets up and checks the cell before it starts), and
    # the run 4 s at real time (within the first's 5 s, whose states it is compared with):
    # as fast as it goes, 2 s were over 0.4 s after its topics appeared, before the
    # recorder had subscribed (lockstep waits for the controllers alone), and on one core
    # 2 s at real time passed before the recorder had discovered them; the pace is not
    # the first run's, and lockstep gives the same states anyway
    lines = []
    try:
        while not lines or 'recording ' not in lines[-1]:
            lines.append(recorder.stdout.readline())
            assert lines[-1], 'record.sh --cell ended: ' + ''.join(lines)
        run_cell(tmp_path / 'again', 4, '--real-time-factor', '1')
    finally:
        recorder.send_signal(signal.SIGINT)
        said = ''.join(lines) + recorder.communicate(timeout=60)[0]
    assert recorder.returncode == 0, said
    beside = read(tmp_path / 'beside')
    for topic in ('/seed/joint_states', '/cobra/joint_states', '/cobra/reference', '/tf',
                  '/tf_static', '/clock'):
        assert beside[topic], f'record.sh --cell did not record {topic}:\n{said}'
    again = read(tmp_path / 'again')
    for arm in ARMS:
        ours = states(again[f'/{arm}/joint_states'])
        theirs = states(bag[f'/{arm}/joint_states'], max(ours))
        assert len(ours) >= 2000 and ours == theirs, arm
    assert again['/clock']


def test_a_fault_in_one_arm_leaves_the_other_tracking_bit_for_bit(first, tmp_path, ros_client):
    """The seed's controller in its own process (the cell file's nodes); hostile
    messages on the seed's topics, its reference deactivated (its controller then waits
    5 s of wall time in lockstep before it answers without one), its controller killed
    (once its DDS lease is over, the cell waits 1 s more, then goes on without the
    seed)."""
    _, bag, _ = first
    path = seed_hosting(tmp_path, ['reference', 'simulator', 'state'])
    # its DDS participant announces a lease of 2 s (Fast DDS's default: 20 s), so that the
    # others see it gone 2 s after its SIGKILL
    lease = short_lease_profile(tmp_path / 'short_lease.xml', 2.0, 0.5)
    controller = NodeProcess('scara_control', 'computed_torque_controller',
                             '-p', 'use_sim_time:=true', '-p', 'lockstep:=true',
                             namespace='/seed', log_dir=tmp_path,
                             env={'FASTRTPS_DEFAULT_PROFILES_FILE': str(lease)})
    launch = subprocess.Popen(
        [str(LAUNCH), '--cell', str(path), '--lockstep', '--real-time-factor', 'max',
         '--duration', '7', '--record', str(tmp_path / 'faults'),
         '--log-dir', str(tmp_path / 'logs')], stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT, text=True)
    node, executor = ros_client
    try:
        hostile = {'/seed/effort_command': (Float64MultiArray, Float64MultiArray(data=[1e9])),
                   '/seed/joint_states': (JointState, JointState(name=['x'], position=[
                       math.nan])),
                   '/seed/reference': (JointSetpoint, JointSetpoint())}
        publishers = [(node.create_publisher(kind, topic, 10), msg)
                      for topic, (kind, msg) in hostile.items()]
        clock = []
        node.create_subscription(Clock, '/clock', lambda m: clock.append(clock_ns(m)), 10)

        def until(seconds, limit=60.0):
            deadline = time.monotonic() + limit
            while not clock or clock[-1] < seconds * 1e9:
                executor.spin_once(timeout_sec=0.05)
                assert time.monotonic() < deadline and launch.poll() is None, clock[-1:]
        until(0.5)
        deadline = time.monotonic() + 30.0  # each reaches its subscribers (CI once published
        while not all(p.get_subscription_count() for p, _ in publishers):  # before a match
            assert time.monotonic() < deadline, [p.topic_name for p, _ in publishers
                                                 if not p.get_subscription_count()]
            executor.spin_once(timeout_sec=0.05)
        time.sleep(0.2)  # (and the readers have matched the writers in turn)
        for _ in range(20):
            for publisher, msg in publishers:
                publisher.publish(msg)
        time.sleep(0.2)
        for publisher, _ in publishers:  # (a publisher of effort_command left would be
            node.destroy_publisher(publisher)  # a controller to wait for)
        until(1.0)
        change = service_client(ros_client, ChangeState,
                                '/seed/reference_generator/change_state')
        answer = call(executor, change, ChangeState.Request(
            transition=Transition(id=Transition.TRANSITION_DEACTIVATE)), timeout=30.0)
        assert answer.success
        until(2.5)
        controller.stop(signal.SIGKILL)
        output = launch.communicate(timeout=120)[0]
    finally:
        killed(launch)
        controller.stop(signal.SIGKILL)
    assert launch.returncode == 0, output
    faults = read(tmp_path / 'faults')
    cobra = states(faults['/cobra/joint_states'])
    assert max(cobra) >= 6_500 * MS
    overlap = states(bag['/cobra/joint_states'])
    assert {s: cobra[s] for s in overlap} == overlap  # every tick of the clean run, exactly
    np.testing.assert_array_equal(rms(faults, 'cobra', 2_000 * MS) <= 1e-3, True)
    log = (tmp_path / 'logs' / 'scara_container.log').read_text()
    assert 'the cell goes on without this arm' in log and 'dropped' in log, log[-3000:]


def test_the_black_box_of_a_cell_keeps_every_arm_around_one_arms_fault(tmp_path):
    """--black-box with --cell (and --nodes, which every arm takes): the seed's reference
    runs in its own process and is stopped at 2 s of simulated time; the seed's
    controller falls back to its safe output, its status goes to ERROR, and the black box
    writes the seconds around it, of both arms."""
    path = seed_hosting(tmp_path, ['simulator', 'controller'])
    reference = NodeProcess('scara_control', 'reference_generator', '-p',
                            'use_sim_time:=true', '-p', 'lockstep:=true', namespace='/seed',
                            log_dir=tmp_path)
    box = tmp_path / 'box'
    launch = subprocess.Popen(
        [str(LAUNCH), '--cell', str(path), '--lockstep', '--real-time-factor', 'max',
         '--nodes', 'reference,simulator,controller', '--black-box', '2', '--black-box-dir',
         str(box), '--duration', '8', '--log-dir', str(tmp_path / 'logs')],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        from scara_runtime.clock_reader import LatestClock
        clock = LatestClock('cell_box_clock')
        try:
            deadline = time.monotonic() + 90.0
            while clock.seconds() < 2.0:
                assert time.monotonic() < deadline and launch.poll() is None
                time.sleep(0.1)
        finally:
            clock.close()
        reference.stop(signal.SIGTERM)
        output = launch.communicate(timeout=120)[0]
    finally:
        killed(launch)
        reference.stop()
    assert launch.returncode == 0, output
    assert '[launch] black box: ' in output, output
    kept = read(next(p for p in [box, *box.iterdir()] if list(p.glob('*.mcap'))))
    for arm in ARMS:
        assert kept[f'/{arm}/joint_states'], f'the black box holds no {arm} joint state'
    stamps = [stamp_of(m) for m in kept['/cobra/joint_states']]
    assert max(stamps) - min(stamps) >= 1_500 * MS  # the seconds around the fault


def test_the_recorded_cell_replays(first, capture):
    bag_dir, bag, _ = first
    rx = capture({f'/{a}/joint_states': JointState for a in ARMS}, 'cell_replay')
    played = subprocess.run([str(PLAY), str(bag_dir), '--rate', '4',
                             '--wait-for-subscribers', '10', '--disable-keyboard-controls'],
                            capture_output=True, text=True, timeout=120)
    assert played.returncode == 0, played.stdout + played.stderr
    time.sleep(0.5)
    for arm in ARMS:
        heard = states(m for _, m in rx.messages(f'/{arm}/joint_states'))
        assert heard == states(bag[f'/{arm}/joint_states']), arm


@pytest.mark.parametrize('arms, options, words', [
    ([{'name': 'a', 'arm': 'epson'}], [], "--cell "),
    ([{'name': 'a'}, {'name': 'a'}], [], "arm 'a' named twice"),
    ([{'name': 'a', 'nodes': ['simulator', 'planner']}], [], "nodes = ['simulator', 'planner']"),
    ([{'name': 'a'}], ['--namespace', '/x'], 'not with --namespace'),
    ([{'name': 'a'}], ['--deployment', 'processes'], 'not with --deployment'),
])
def test_a_bad_cell_or_an_option_it_cannot_take_is_refused(tmp_path, arms, options, words):
    path = tmp_path / 'cell.yaml'
    path.write_text(yaml.safe_dump({'cell': {'arms': arms}}))
    result = subprocess.run([str(LAUNCH), '--cell', str(path), *options], capture_output=True,
                            text=True, timeout=120)
    assert result.returncode == 2, result.stdout + result.stderr
    assert words in result.stderr and len(result.stderr.strip().splitlines()) == 1, \
        result.stderr
