"""bag_recorder with ros2 bag record's options over DDS: split files (by size and on
~/split_bagfile) announced on /events/write_split and read back in order by rosbags and
by the suite's player's reader; --start-paused with ~/is_paused, ~/resume and ~/pause;
the topic selection (-e, -x, --exclude-topics, -a) and --node-name; bad options refused
in one line."""
import subprocess
import time

import numpy as np
import pytest
import yaml
from conftest import ROOT
from rosbag2_interfaces.msg import WriteSplitEvent
from rosbag2_interfaces.srv import IsPaused, Pause, SplitBagfile
from rosbags.rosbag2 import Reader
from scara_runtime.bag.reader import BagReader
from scara_runtime.qos import PUBLISH_QOS
from scara_runtime.services import call
from scara_testing.ros import NodeProcess, service_client
from sensor_msgs.msg import JointState
from test_recorder import TYPESTORE

pytestmark = pytest.mark.ros


def start(tmp_path, namespace, *arguments):
    recorder = NodeProcess('scara_runtime', 'bag_recorder', namespace=namespace,
                           params_file=None, log_dir=tmp_path, arguments=list(arguments))
    deadline = time.monotonic() + 30.0
    while 'recording ' not in recorder.output():
        assert recorder.alive() and time.monotonic() < deadline, recorder.output()
        time.sleep(0.05)
    return recorder


def publishers(ros_client, namespace, names):
    node, _ = ros_client
    made = {name: node.create_publisher(JointState, f'{namespace}/{name}', PUBLISH_QOS)
            for name in names}
    return made


def matched(publisher, recorder, timeout=20.0):
    deadline = time.monotonic() + timeout
    while publisher.get_subscription_count() == 0:
        assert time.monotonic() < deadline, recorder.output()
        time.sleep(0.05)
    time.sleep(0.3)  # and the recorder's reader matched this writer


def send(publisher, first, count, size=100):
    """``count`` joint states stamped ``first`` s on, of ``size`` random positions (zstd
    cannot shrink them: a file's size on disk is what was sent)."""
    rng = np.random.default_rng(first)
    msg = JointState(name=['joint1'])
    for k in range(first, first + count):
        msg.header.stamp.sec = k
        msg.position = rng.standard_normal(size).tolist()
        publisher.publish(msg)
        time.sleep(0.001)


def call_sh(*arguments):
    return subprocess.run([str(ROOT / 'scripts' / 'call.sh'), '--timeout', '30', *arguments],
                          capture_output=True, text=True, timeout=60)


def seconds(bag, topic):
    with Reader(bag) as reader:
        connections = [c for c in reader.connections if c.topic == topic]
        return [TYPESTORE.deserialize_cdr(raw, c.msgtype).header.stamp.sec
                for c, _, raw in reader.messages(connections)]


def test_split_files_are_announced_listed_and_read_back_in_order(ros_client, capture,
                                                                 tmp_path):
    _, executor = ros_client
    events = capture({'/events/write_split': WriteSplitEvent}, 'splits')
    bag = tmp_path / 'split'
    recorder = start(tmp_path, '/recsplit', str(bag), 'joint_states', '--max-bag-size',
                     '200000')
    events.wait_for_publishers()
    publisher = publishers(ros_client, '/recsplit', ['joint_states'])['joint_states']
    matched(publisher, recorder)
    send(publisher, 0, 1500)  # ~900 B each: 1.3 MB, files of 200 kB
    split = service_client(ros_client, SplitBagfile, '/recsplit/bag_recorder/split_bagfile')
    before = events.count('/events/write_split')
    call(executor, split, SplitBagfile.Request(), 10.0)
    events.wait_for('/events/write_split', before + 1)
    send(publisher, 1500, 100)
    time.sleep(0.5)
    assert recorder.stop() == 0, recorder.output()
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    files = info['relative_file_paths']
    assert len(files) >= 6 and files == [f'split_{k}.mcap' for k in range(len(files))]
    assert info['files'][-1]['message_count'] == 100  # after the split asked for
    said = [m for _, m in events.messages('/events/write_split')]
    assert [(m.closed_file, m.opened_file) for m in said] == [
        (str(bag / a), str(bag / b)) for a, b in zip(files, files[1:])]
    assert all(m.node_name == '/recsplit/bag_recorder' for m in said)
    assert seconds(bag, '/recsplit/joint_states') == list(range(1600))
    # the player reads the files as one bag, in order
    assert len(list(BagReader(bag).messages())) == 1600


def test_start_paused_writes_nothing_until_resumed(ros_client, tmp_path):
    _, executor = ros_client
    bag = tmp_path / 'paused'
    recorder = start(tmp_path, '/recpause', str(bag), 'joint_states', '--start-paused')
    publisher = publishers(ros_client, '/recpause', ['joint_states'])['joint_states']
    matched(publisher, recorder)
    name = '/recpause/bag_recorder'
    is_paused = service_client(ros_client, IsPaused, f'{name}/is_paused')
    assert call(executor, is_paused, IsPaused.Request(), 10.0).paused
    send(publisher, 0, 100)  # not written
    time.sleep(0.3)
    asked = call_sh('--namespace', '/recpause', 'recorder', 'is-paused')
    assert asked.returncode == 0 and 'paused: True' in asked.stdout, asked
    resumed = call_sh('--namespace', '/recpause', 'recorder', 'resume')
    assert resumed.returncode == 0, resumed
    assert not call(executor, is_paused, IsPaused.Request(), 10.0).paused
    send(publisher, 100, 100)  # written
    time.sleep(0.3)
    call(executor, service_client(ros_client, Pause, f'{name}/pause'), Pause.Request(), 10)
    send(publisher, 200, 100)  # not written
    time.sleep(0.3)
    assert recorder.stop() == 0, recorder.output()
    assert seconds(bag, '/recpause/joint_states') == list(range(100, 200))


def test_the_topics_are_selected_as_ros2_bag_record_selects_them(ros_client, tmp_path):
    names = ['joint_states', 'reference', 'effort_command', 'debug_a', '_hidden']
    made = publishers(ros_client, '/recsel', names)
    runs = {
        'regex': (['-e', '^/recsel/(joint|effort)', '-x', 'effort'], ['joint_states']),
        'exclude': (['-a', '--exclude-topics', '/recsel/reference', '-x', '^/(?!recsel)'],
                    ['debug_a', 'effort_command', 'joint_states']),
        'hidden': (['-e', '^/recsel/', '--include-hidden-topics', '-x', 'debug'],
                   ['_hidden', 'effort_command', 'joint_states', 'reference']),
    }
    recorders = {run: start(tmp_path, '/recsel', '-o', str(tmp_path / run), *options,
                            '--node-name', f'recorder_{run}')
                 for run, (options, _) in runs.items()}
    deadline = time.monotonic() + 20.0
    while any(p.get_subscription_count() < 2 for name, p in made.items()
              if name in ('joint_states', 'effort_command')):
        assert time.monotonic() < deadline
        time.sleep(0.05)
    time.sleep(1.0)  # every recorder's discovery (0.2 s) and its readers matched
    for k in range(50):
        for publisher in made.values():
            publisher.publish(JointState(name=['joint1'], position=[float(k)]))
        time.sleep(0.005)
    time.sleep(0.5)
    for run, (_, expected) in runs.items():
        assert recorders[run].stop() == 0, recorders[run].output()
        with Reader(tmp_path / run) as reader:
            topics = sorted(c.topic for c in reader.connections)
        assert topics == [f'/recsel/{n}' for n in expected], (run, topics)


@pytest.mark.parametrize('preset', ['fastwrite', 'zstd_small'])
def test_a_storage_preset_records_every_message_in_its_layout(ros_client, tmp_path, preset):
    from mcap.reader import make_reader

    bag = tmp_path / preset
    recorder = start(tmp_path, '/recpreset', str(bag), 'joint_states',
                     '--storage-preset-profile', preset, '--node-name', f'recorder_{preset}')
    publisher = publishers(ros_client, '/recpreset', ['joint_states'])['joint_states']
    matched(publisher, recorder)
    send(publisher, 0, 300)
    time.sleep(0.5)
    assert recorder.stop() == 0, recorder.output()
    assert seconds(bag, '/recpreset/joint_states') == list(range(300))
    with open(bag / f'{preset}_0.mcap', 'rb') as f:
        chunks = make_reader(f).get_summary().chunk_indexes
    # fastwrite: no chunks; zstd_small: one 4 MiB chunk holds the 300 (~0.3 MB)
    assert len(chunks) == (0 if preset == 'fastwrite' else 1)


@pytest.mark.parametrize('arguments, words', [
    (['--max-bag-size', '-1'], 'expected a number of bytes >= 0'),
    (['--max-bag-duration', 'soon'], "invalid float value: 'soon'"),
    (['-e', '(unclosed'], "regex '(unclosed'"),
    (['--node-name', '9lives'], 'expected a ROS node name'),
    (['--qos-profile-overrides-path', '/nonexistent.yaml'], 'No such file'),
    ([], 'expected an output directory'),
    (['--storage-preset-profile', 'tiny'], "invalid choice: 'tiny'"),
])
def test_a_bad_option_is_refused_in_one_line(tmp_path, arguments, words):
    output = [] if not arguments else [str(tmp_path / 'bag')]
    recorder = NodeProcess('scara_runtime', 'bag_recorder', params_file=None,
                           log_dir=tmp_path, arguments=output + arguments)
    assert recorder.process.wait(30) == 2
    out = recorder.output()
    assert words in out and 'Traceback' not in out, out
    assert not (tmp_path / 'bag').exists()
