"""bag_recorder over DDS: 1 kHz for 30 s with nothing lost, bags finished by SIGINT and
SIGTERM, and a SIGKILLed bag recovered; all read by rosbags and by the mcap reader."""
import copy
import signal
import time

import pytest
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from scara_testing.ros import NodeProcess
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore
from scara_runtime.qos import PUBLISH_QOS
from sensor_msgs.msg import JointState

pytestmark = pytest.mark.ros
TYPESTORE = get_typestore(Stores.ROS2_JAZZY)


def record(ros_client, tmp_path, namespace, count, rate=1000.0, stop=signal.SIGINT,
           topics=()):
    """Start a recorder, publish ``count`` joint states at ``rate`` on two topics, stop it."""
    node, _ = ros_client
    # the writers keep 1 s (the suite's own keep 0.1 s, PUBLISH_QOS): on one core the
    # recorder once fell more than 0.1 s behind in 30 s, and the writer's history dropped
    # a message it had not yet sent (the CI run of 0cbf5d2: 1 of 60 000)
    qos = copy.copy(PUBLISH_QOS)
    qos.depth = 1000
    publishers = [node.create_publisher(JointState, f'{namespace}/{name}', qos)
                  for name in ('joint_states', 'other')]
    bag = tmp_path / namespace.strip('/')
    recorder = NodeProcess('scara_runtime', 'bag_recorder', namespace=namespace,
                           params_file=None, log_dir=tmp_path,
                           arguments=[str(bag), *topics])
    deadline = time.monotonic() + 20.0
    wanted = publishers if not topics else publishers[:1]
    while any(p.get_subscription_count() == 0 for p in wanted):
        assert time.monotonic() < deadline, 'recorder never subscribed:\n' + recorder.output()
        time.sleep(0.05)
    time.sleep(0.5)
    msg = JointState(name=['joint1'], position=[0.0])
    start = time.monotonic()
    for k in range(count):
        wait = start + k / rate - time.monotonic()
        if wait > 0:
            time.sleep(wait)
        msg.header.stamp.sec, msg.position[0] = k, 0.001 * k
        for publisher in publishers:
            publisher.publish(msg)
    time.sleep(1.0)
    if stop == signal.SIGKILL:
        recorder.process.kill()
        recorder.process.wait()
        return bag, recorder
    assert recorder.stop(stop) == 0, recorder.output()
    return bag, recorder


def read_stamps(bag, topic):
    with Reader(bag) as reader:
        connections = [c for c in reader.connections if c.topic == topic]
        return [TYPESTORE.deserialize_cdr(raw, c.msgtype).header.stamp.sec
                for c, _, raw in reader.messages(connections)]


def mcap_stamps(bag, topic):
    (path,) = bag.glob('*.mcap')
    with open(path, 'rb') as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        return [decoded.header.stamp.sec for _, channel, _, decoded in
                reader.iter_decoded_messages(topics=[topic])]


@pytest.mark.wall_clock  # 1 kHz of the machine's clock, every message kept
def test_1_khz_for_30_s_nothing_lost(ros_client, tmp_path):
    bag, recorder = record(ros_client, tmp_path, '/rec30', 30_000)
    for topic in ('/rec30/joint_states', '/rec30/other'):
        assert read_stamps(bag, topic) == list(range(30_000))
        assert mcap_stamps(bag, topic) == list(range(30_000))
    assert 'bag_recorder] ' in recorder.output() and '60000 messages' in recorder.output()


def test_sigterm_finishes_the_bag_and_explicit_topics_are_all_it_takes(ros_client, tmp_path):
    bag, _ = record(ros_client, tmp_path, '/recterm', 2000, stop=signal.SIGTERM,
                    topics=['joint_states'])
    assert read_stamps(bag, '/recterm/joint_states') == list(range(2000))
    with Reader(bag) as reader:
        assert [c.topic for c in reader.connections] == ['/recterm/joint_states']


def test_a_killed_recording_is_recovered(ros_client, tmp_path):
    bag, _ = record(ros_client, tmp_path, '/reckill', 6000, stop=signal.SIGKILL)
    fixer = NodeProcess('scara_runtime', 'bag_recorder', params_file=None, namespace='',
                        log_dir=tmp_path, arguments=['--recover', str(bag)])
    assert fixer.process.wait(60) == 0, fixer.output()
    stamps = read_stamps(bag, '/reckill/joint_states')
    assert len(stamps) > 1000 and stamps == list(range(len(stamps)))
    assert mcap_stamps(bag, '/reckill/joint_states') == stamps


@pytest.mark.parametrize('empty', [False, True])
def test_an_existing_directory_is_refused_as_rosbag2_refuses_it(tmp_path, empty):
    (tmp_path / 'there').mkdir()
    if not empty:
        (tmp_path / 'there' / 'x').write_text('x')
    recorder = NodeProcess('scara_runtime', 'bag_recorder', params_file=None,
                           log_dir=tmp_path, arguments=[str(tmp_path / 'there')])
    assert recorder.process.wait(30) == 2
    assert f'{tmp_path / "there"}: exists' in recorder.output(), recorder.output()
    assert sorted(p.name for p in (tmp_path / 'there').iterdir()) == ([] if empty else ['x'])


@pytest.mark.parametrize('hidden', [False, True])
def test_hidden_topics_only_when_asked_and_what_cannot_be_recorded_is_named_once(
        ros_client, tmp_path, hidden):
    """Beside a controller (its follow_joint_trajectory action has the hidden topics
    _action/status and _action/feedback): left out by default, as ros2 bag record does;
    with --include-hidden-topics the status is recorded. The feedback's type comes from
    control_msgs' .action file (test_follow_joint_trajectory reads such a bag back):
    with that package's prefix taken out of AMENT_PREFIX_PATH it cannot be recorded,
    and it is named once over 3 s of discovery polls (every 0.2 s), not each time."""
    import os
    namespace = f'/hidden_{int(hidden)}'
    controller = NodeProcess('scara_control', 'computed_torque_controller',
                             namespace=namespace, log_dir=tmp_path)
    bag = tmp_path / 'bag'
    prefixes = [p for p in os.environ['AMENT_PREFIX_PATH'].split(':')
                if not p.rstrip('/').endswith('/control_msgs')]
    recorder = NodeProcess('scara_runtime', 'bag_recorder', namespace=namespace,
                           params_file=None, log_dir=tmp_path,
                           arguments=[str(bag)] + (['--include-hidden-topics'] if hidden else []),
                           env={'AMENT_PREFIX_PATH': ':'.join(prefixes)})
    try:
        deadline = time.monotonic() + 20.0
        while f'recording {namespace}/controller_state' not in recorder.output():
            assert time.monotonic() < deadline, recorder.output()
            time.sleep(0.1)
        time.sleep(3.0)
    finally:
        assert recorder.stop() == 0, recorder.output()
        controller.stop()
    out = recorder.output()
    status = f'{namespace}/computed_torque_controller/follow_joint_trajectory/_action/status'
    feedback = status.replace('/status', '/feedback')
    with Reader(bag) as reader:
        topics = {c.topic for c in reader.connections}
    assert (status in topics) == hidden, (topics, out)
    assert f'{namespace}/controller_state' in topics and feedback not in topics
    assert out.count(f'{feedback} not recorded: no definition of control_msgs/action/'
                     'FollowJointTrajectory') == (1 if hidden else 0), out


@pytest.mark.wall_clock  # a stall of 1 s against 1 kHz of the clock
def test_messages_dropped_on_the_way_are_counted_on_diagnostics(ros_client, tmp_path):
    """A best-effort writer of 8 kB messages at 1 kHz, read by a recorder stopped
    (SIGSTOP) for 1 s: what the transport's buffers cannot hold is lost, and never
    reaches the bag. The recorder's
    'recording' status counts them from the sequence numbers; the bag, read back,
    says how many are missing: the two must agree exactly."""
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from scara_testing.ros import Capture

    node, _ = ros_client
    rx = Capture({'/diagnostics': DiagnosticArray}, 'recorder_diagnostics')
    publisher = node.create_publisher(JointState, '/recdrop/joint_states', QoSProfile(
        depth=10, reliability=ReliabilityPolicy.BEST_EFFORT))
    bag = tmp_path / 'recdrop'
    recorder = NodeProcess('scara_runtime', 'bag_recorder', '-p', 'diagnostics.period:=0.2',
                           namespace='/recdrop', params_file=None, log_dir=tmp_path,
                           arguments=[str(bag)])
    try:
        def reports():
            return [{v.key: v.value for v in s.values} | {'level': s.level}
                    for _, a in rx.messages('/diagnostics') for s in a.status
                    if s.name == 'bag_recorder: recording' and s.hardware_id == '/recdrop']
        # the recorder has our topic, and the capture hears its reports: its /diagnostics
        # (volatile) matched before the stop, which would hold the match up past the WARN
        # report (CI once heard none of the reports before it, and so missed it)
        deadline = time.monotonic() + 20.0
        while publisher.get_subscription_count() == 0 or not reports():
            assert time.monotonic() < deadline, recorder.output()
            time.sleep(0.05)
        time.sleep(0.5)
        msg = JointState(name=['joint1'], position=[0.0] * 1000)
        count = 3000
        start = time.monotonic()
        for k in range(count):
            if k == 1000:
                recorder.process.send_signal(signal.SIGSTOP)
            if k == 2000:
                recorder.process.send_signal(signal.SIGCONT)
            wait = start + k / 1000.0 - time.monotonic()
            if wait > 0:
                time.sleep(wait)
            msg.header.stamp.sec = k
            publisher.publish(msg)
        time.sleep(1.0)
        # the report of the period the gap was seen in, and one after every drop was
        # counted (waited for: a loaded machine's recorder or capture may be late)
        deadline = time.monotonic() + 15.0
        while True:
            seen = reports()
            if (any(r['level'] == DiagnosticStatus.WARN for r in seen)
                    and seen[-1]['dropped in the period'] == '0'):
                break
            assert time.monotonic() < deadline, (len(seen), seen[-3:])
            time.sleep(0.2)
        dropped = int(seen[-1]['dropped'])
        assert recorder.stop() == 0, recorder.output()
        out = recorder.output()
    finally:
        recorder.stop()
        rx.close()
        node.destroy_publisher(publisher)
    stamps = read_stamps(bag, '/recdrop/joint_states')
    assert stamps == sorted(set(stamps)) and stamps[0] == 0 and stamps[-1] == count - 1
    assert dropped > 100 and dropped == count - len(stamps), (dropped, len(stamps))
    # and its last lines say so, by topic
    assert f'[bag_recorder] {bag}: {dropped} messages dropped on the way while it recorded ' \
        f'(/recdrop/joint_states {dropped}: a loaded machine or link)' in out, out


def test_topics_are_found_while_simulated_time_stands_still(ros_client, tmp_path):
    """On use_sim_time with no /clock at all, the ROS clock stands at 0: the recorder
    still finds a topic that appears (it looks at the graph on the steady clock; on the
    ROS clock it never looked) and records it, stamped with that simulated time, 0, as
    ros2 bag record --use-sim-time does."""
    node, executor = ros_client
    namespace = '/standstill'
    bag = tmp_path / 'bag'
    recorder = NodeProcess('scara_runtime', 'bag_recorder', '-p', 'use_sim_time:=true',
                           namespace=namespace, params_file=None, log_dir=tmp_path,
                           arguments=[str(bag)])
    publisher = node.create_publisher(JointState, f'{namespace}/joint_states', PUBLISH_QOS)
    try:
        time.sleep(2.0)  # the recorder is up, and the topic appears after it
        deadline = time.monotonic() + 20.0
        sent = 0
        while f'recording {namespace}/joint_states' not in recorder.output():
            assert time.monotonic() < deadline, recorder.output()
            publisher.publish(JointState(name=['joint1'], position=[0.0]))
            time.sleep(0.1)
        time.sleep(0.5)  # its subscription matched
        for k in range(20):
            publisher.publish(JointState(name=['joint1'], position=[float(k)]))
            sent += 1
            time.sleep(0.01)
        time.sleep(1.0)
    finally:
        assert recorder.stop() == 0, recorder.output()
        node.destroy_publisher(publisher)
    with open(next(bag.glob('*.mcap')), 'rb') as f:
        recorded = [(m.log_time, m.data) for s, c, m in make_reader(f).iter_messages(
            topics=[f'{namespace}/joint_states'])]
    assert len(recorded) >= sent, (len(recorded), sent)
    assert {log_time for log_time, _ in recorded} == {0}


def test_each_recorded_topic_is_said_with_the_nodes_that_offer_it(start_node, tmp_path):
    """Hosted in the container (in-process) and over DDS alike, each topic's line names
    the nodes that publish it, never rmw's _NODE_NAME_UNKNOWN_."""
    bag = tmp_path / 'named'
    container = start_node('scara_bringup', 'scara_container', namespace='/named',
                           arguments=['--nodes', 'reference,simulator,controller',
                                      '--record', str(bag)])
    expected = {'/named/joint_states': '/named/joint_state_simulator',
                '/named/reference': '/named/reference_generator',
                '/named/effort_command': '/named/computed_torque_controller',
                '/named/controller_state': '/named/computed_torque_controller'}
    deadline = time.monotonic() + 30.0
    while not all(f'recording {t} ' in container.output() for t in expected):
        assert time.monotonic() < deadline and container.alive(), container.output()[-3000:]
        time.sleep(0.1)
    lines = [x for x in container.output().splitlines() if 'bag_recorder]: recording /' in x]
    assert lines and not any('UNKNOWN' in x for x in lines), lines
    for topic, publisher in expected.items():
        line, = [x for x in lines if f'recording {topic} ' in x]
        assert f'offered by {publisher} ' in line, line
    assert container.stop() == 0


def test_a_stop_in_the_middle_of_the_start_up_leaves_a_finished_bag(tmp_path):
    """SIGTERM the moment the bag is on the disk (metadata.yaml written), while the
    recorder is still starting (here it has not yet said what it records): exit 0 and a
    finished, readable, empty bag. (A loaded run of launch.sh --duration 2 once stopped its
    recorder there: the bag was its 53-byte header, refused as "File end magic is
    invalid".) Polled every millisecond; on a machine fast enough to be past the start-up
    by then the stop is an ordinary one, and the bag must be finished all the same."""
    for attempt in range(3):
        bag = tmp_path / f'early{attempt}'
        recorder = NodeProcess('scara_runtime', 'bag_recorder', namespace='/early',
                               params_file=None, log_dir=tmp_path, arguments=[str(bag)])
        deadline = time.monotonic() + 30.0
        while not (bag / 'metadata.yaml').exists():
            assert time.monotonic() < deadline and recorder.alive(), recorder.output()
            time.sleep(0.001)
        assert recorder.stop(signal.SIGTERM) == 0, recorder.output()
        with Reader(bag) as reader:  # the MCAP's summary and end magic are there
            assert reader.message_count == 0
        assert not (bag / '.reserve').exists()
