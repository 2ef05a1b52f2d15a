"""scripts/launch.sh --replay BAG: the player instead of the simulation, with /clock from
the bag's time and the display nodes on it (use_sim_time). state_publisher derives /tf
from the replayed joint states when the bag has no /tf, and is not started when it has;
the launcher stops everything and exits 0 once the bag has been played. The bags are
written here by the suite's writer, with bytes from runtime.cdr (rmw's exact CDR)."""
import os
import signal
import subprocess
import time

import pytest
from conftest import ROOT
from geometry_msgs.msg import TransformStamped
from rosgraph_msgs.msg import Clock
from scara_runtime.bag.mcap_writer import BagWriter, message_definition, share_msg_reader
from scara_runtime.cdr import encoder
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from tf2_msgs.msg import TFMessage

pytestmark = pytest.mark.ros
LAUNCH = ROOT / 'scripts' / 'launch.sh'
MS = 1_000_000
T0 = 1_700_000_000 * 10**9  # the bags' first log time
STATES = 300  # joint states 10 ms apart: a 3 s bag
NAMES = ['joint1', 'joint2', 'joint3', 'joint4']
STREAM = [{'history': 'keep_last', 'depth': 100, 'reliability': 'reliable',
           'durability': 'volatile'}]
LATCHED = [{'history': 'keep_last', 'depth': 1, 'reliability': 'reliable',
            'durability': 'transient_local'}]


def state_bytes(k: int) -> bytes:
    msg = JointState(name=NAMES, position=[0.08, 0.3 + 0.001 * k, 0.2, 0.05],
                     velocity=[0.0, 0.1, 0.0, 0.0])
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(T0 + 10 * k * MS, 10**9)
    return encoder(JointState)(msg)


def tf_bytes(k: int) -> bytes:
    transform = TransformStamped(child_frame_id='recorded_link')
    transform.header.frame_id = 'world'
    transform.header.stamp.sec, transform.header.stamp.nanosec = divmod(T0 + 50 * k * MS,
                                                                        10**9)
    transform.transform.translation.x = 0.001 * k
    transform.transform.rotation.w = 1.0
    return encoder(TFMessage)(TFMessage(transforms=[transform]))


def write_bag(path, namespace: str, with_tf: bool):
    """``namespace``/joint_states at 100 Hz for 3 s and a latched robot_description; with
    ``with_tf``, /tf at 20 Hz of a frame of its own."""
    read = share_msg_reader(os.environ['AMENT_PREFIX_PATH'].split(':'))
    bag = BagWriter(path)
    topics = [(f'{namespace}/joint_states', 'sensor_msgs/msg/JointState', STREAM),
              (f'{namespace}/robot_description', 'std_msgs/msg/String', LATCHED)]
    if with_tf:
        topics.append(('/tf', 'tf2_msgs/msg/TFMessage', STREAM))
    for topic, type_name, offered in topics:
        bag.add_topic(topic, type_name, message_definition(type_name, read), offered, '')
    bag.write(f'{namespace}/robot_description', encoder(String)(String(data='<robot/>   ')),
              T0)
    for k in range(STATES):
        bag.write(f'{namespace}/joint_states', state_bytes(k), T0 + 10 * k * MS)
        if with_tf and k % 5 == 0:
            bag.write('/tf', tf_bytes(k // 5), T0 + 10 * k * MS)
    bag.close()
    return path


def replay(tmp_path, namespace, bag, *args, timeout=90):
    return subprocess.run([str(LAUNCH), '--replay', str(bag), '--namespace', namespace,
                           '--log-dir', str(tmp_path / 'logs'), *map(str, args)],
                          capture_output=True, text=True, timeout=timeout)


def stamp(header) -> int:
    return header.stamp.sec * 10**9 + header.stamp.nanosec


def looping(tmp_path, namespace, bag, done, *args, timeout=60.0, rx=None):
    """launch.sh --replay BAG --loop until ``done()`` (a capture in this busy test process
    can take a Fast DDS announcement period, 3 s, to find the player: the first round
    may be missed, a later one is judged), then SIGINT: it must stop cleanly."""
    process = subprocess.Popen([str(LAUNCH), '--replay', str(bag), '--loop', '--namespace',
                                namespace, '--log-dir', str(tmp_path / 'logs'),
                                *map(str, args)], stdout=subprocess.PIPE,
                               stderr=subprocess.STDOUT, text=True)
    deadline = time.monotonic() + timeout

    def rx_counts():
        return {topic: len(raw) for topic, raw in rx.raw.items()} if rx else ''
    try:
        while not done():
            assert process.poll() is None, process.communicate()[0]
            assert time.monotonic() < deadline, f'not seen in time: {rx_counts()}'
            time.sleep(0.2)
    finally:
        process.send_signal(signal.SIGINT)
        out, _ = process.communicate(timeout=60)
    assert process.returncode == 0, out
    return out


def test_a_bag_without_tf_gets_it_from_its_joint_states_on_its_time(tmp_path, capture):
    bag = write_bag(tmp_path / 'bag', '/replay_a', with_tf=False)
    rx = capture({'/tf': TFMessage, '/clock': Clock,
                  '/replay_a/robot_description': String}, 'replay_a',
                 latched=['/replay_a/robot_description'])

    def tf_stamps():
        return {stamp(t.header) for _, m in rx.messages('/tf') for t in m.transforms}
    out = looping(tmp_path, '/replay_a', bag, lambda: rx.count('/clock') > 40
                  and len(tf_stamps()) > 20 and rx.count('/replay_a/robot_description'),
                  '--rate', '2', rx=rx)
    assert '/tf from its joint states (state_publisher)' in out, out
    # /clock: the bag's time, within it, rising but where a round starts again
    clocks = [m.clock.sec * 10**9 + m.clock.nanosec for _, m in rx.messages('/clock')]
    assert all(T0 <= c <= T0 + STATES * 10 * MS for c in clocks)
    assert sum(b < a for a, b in zip(clocks, clocks[1:])) <= len(clocks) // 40
    # /tf from state_publisher on that time: each stamped with a replayed joint state's
    # stamp (one every 10 ms from T0), never the wall clock's
    replayed = {T0 + 10 * k * MS for k in range(STATES)}
    assert tf_stamps() <= replayed, sorted(tf_stamps() - replayed)[:3]
    # robot_description from state_publisher only: the bag's was left out (one source)
    descriptions = [m.data for _, m in rx.messages('/replay_a/robot_description')]
    assert descriptions and all('<robot' in d for d in descriptions)
    assert '<robot/>   ' not in descriptions


def test_a_bag_with_its_own_tf_is_played_as_it_is_and_state_publisher_stays_out(
        tmp_path, capture):
    bag = write_bag(tmp_path / 'bag', '/replay_b', with_tf=True)
    rx = capture({'/tf': TFMessage, '/replay_b/robot_description': String}, 'replay_b',
                 latched=['/replay_b/robot_description'])
    recorded = [tf_bytes(k) for k in range(STATES // 5)]

    def a_whole_round() -> bool:  # the bag's /tf, byte for byte, from its first on
        received = [data for _, data in rx.raw['/tf']]
        starts = [i for i, data in enumerate(received) if data == recorded[0]]
        return any(received[i:i + len(recorded)] == recorded for i in starts)
    out = looping(tmp_path, '/replay_b', bag, a_whole_round, '--rate', '2', rx=rx)
    assert 'its own /tf; no display node' in out, out
    assert 'started bag_player' in out and 'scara_container' not in out
    assert set(data for _, data in rx.raw['/tf']) <= set(recorded)  # only the bag's
    assert {m.data for _, m in rx.messages('/replay_b/robot_description')} == {'<robot/>   '}


@pytest.mark.parametrize('args, words', [
    (['--record', '/tmp/never'], '--replay plays a recorded run: not with --record'),
    (['--lockstep'], 'not with --lockstep'),
    (['--rate', '0'], '--rate 0: expected a positive number'),
])
def test_replay_refuses_what_simulates_or_records_in_one_line(tmp_path, args, words):
    bag = write_bag(tmp_path / 'bag', '/replay_c', with_tf=True)
    result = replay(tmp_path, '/replay_c', bag, *args)
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert result.returncode == 2 and len(lines) == 1 and words in lines[0], result.stderr


def test_replay_of_what_is_not_a_bag_and_rate_without_replay_get_one_line(tmp_path):
    result = replay(tmp_path, '/replay_d', tmp_path / 'absent')
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert result.returncode == 2 and len(lines) == 1 and '--replay' in lines[0], result.stderr
    result = subprocess.run([str(LAUNCH), '--rate', '2'], capture_output=True, text=True,
                            timeout=60)
    assert result.returncode == 2, result.stderr
    assert '--rate, --loop and --remap go with --replay BAG' in result.stderr


ARM_NAMES = ['lift', 'shoulder', 'elbow', 'quill']


def test_another_arms_bag_is_seen_through_remap_and_identified(tmp_path, capture):
    """A bag "from a real arm": its joint states on /arm/joint_states under names of its
    own (a closed loop run offline on the config's arm, so that what identification
    learns can be checked), and a parameter file naming those joints. The README's two
    commands: launch.sh --replay with --remap and --params-file shows it (state_publisher
    turns it into /tf on its time), identify.sh --namespace /arm --prior learns it."""
    import sys

    from conftest import CONFIG
    from scara_testing.offline_run import closed_loop
    from scara_control.core.profiles import checked_profile
    from scara_description.core.description import load_description

    prior = load_description(str(CONFIG))
    arm = tmp_path / 'arm.yaml'
    text = CONFIG.read_text()
    assert 'joint_names: [joint1, joint2, joint3, joint4]' in text
    arm.write_text(text.replace('joint_names: [joint1, joint2, joint3, joint4]',
                                f'joint_names: [{", ".join(ARM_NAMES)}]'))
    profile = checked_profile('excitation', prior, 1e-3, base_frequency=0.25)
    stamps, position, velocity, effort = closed_loop(prior, prior, profile, 9.0)
    read = share_msg_reader(os.environ['AMENT_PREFIX_PATH'].split(':'))
    bag = BagWriter(tmp_path / 'arm_bag')
    forever = {'sec': 9223372036, 'nsec': 854775807}  # every key: rosbags reads them all
    offered = [{**STREAM[0], 'deadline': forever, 'lifespan': forever,
                'liveliness': 'automatic', 'liveliness_lease_duration': forever,
                'avoid_ros_namespace_conventions': False}]
    bag.add_topic('/arm/joint_states', 'sensor_msgs/msg/JointState',
                  message_definition('sensor_msgs/msg/JointState', read), offered, '')
    encode = encoder(JointState)
    for k, t in enumerate(stamps):
        msg = JointState(name=ARM_NAMES, position=list(map(float, position[k])),
                         velocity=list(map(float, velocity[k])),
                         effort=list(map(float, effort[k])))
        msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(T0 + int(t), 10**9)
        bag.write('/arm/joint_states', encode(msg), T0 + int(t))
    bag.close()
    bag = tmp_path / 'arm_bag'

    rx = capture({'/tf': TFMessage}, 'replay_e')
    # rate 1: 9 s of playing, of which a capture found late still sees most
    result = replay(tmp_path, '/replay_e', bag, '--params-file', arm,
                    '--remap', '/arm/joint_states:=/replay_e/joint_states')
    assert result.returncode == 0, result.stdout + result.stderr
    assert 'the bag has been played: stopping' in result.stdout, result.stdout
    stamps_in_tf = {stamp(t.header) for _, m in rx.messages('/tf') for t in m.transforms}
    recorded = {T0 + int(s) for s in stamps}
    assert len(stamps_in_tf) >= 10 and stamps_in_tf <= recorded

    out = tmp_path / 'identified.yaml'
    run = subprocess.run([sys.executable, str(ROOT / 'scripts' / 'identify.py'), str(bag),
                          '--namespace', '/arm', '--prior', str(arm), '--out', str(out)],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    learned = load_description(str(out))
    assert list(learned.joint_names) == ARM_NAMES
    assert learned.mass.sum() == pytest.approx(prior.mass.sum(), rel=1e-4)
