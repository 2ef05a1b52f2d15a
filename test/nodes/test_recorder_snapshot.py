"""bag_recorder's snapshot mode and black box over DDS: --snapshot-mode writes nothing until
~/snapshot (call.sh recorder snapshot), then exactly the buffer's window, the latched
topic included; --snapshot-on ERROR writes the seconds before and after a status on
/diagnostics that reaches ERROR, once, and says which status fired and where the bag is."""
import time

import numpy as np
import pytest
import yaml
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rosbags.rosbag2 import Reader
from scara_runtime.qos import PUBLISH_QOS
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from test_recorder import TYPESTORE
from test_recorder_options import call_sh, matched, start

pytestmark = pytest.mark.ros
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
RATE_HZ = 200.0


def stream(publisher, first, seconds, also=None):
    """Joint states numbered first, first + 1, ... (position[0]) at RATE_HZ for ``seconds``;
    ``also(k)`` after each. Returns the next number."""
    msg = JointState(name=['joint1'])
    k, start_at = first, time.monotonic()
    while time.monotonic() - start_at < seconds:
        msg.position = [float(k)]
        publisher.publish(msg)
        if also is not None:
            also(k)
        k += 1
        time.sleep(1.0 / RATE_HZ)
    return k


def read(bag):
    """{topic: [(log time ns, message)]}; the message None when rosbags does not know its
    type here (the suite's own)"""
    found = {}
    with Reader(bag) as reader:
        for connection, log_time, raw in reader.messages():
            known = connection.msgtype in TYPESTORE.types
            found.setdefault(connection.topic, []).append(
                (log_time, TYPESTORE.deserialize_cdr(raw, connection.msgtype) if known
                 else None))
    return found


def test_a_snapshot_holds_exactly_the_buffers_window_and_the_latched_one(ros_client, tmp_path):
    node, _ = ros_client
    description = node.create_publisher(String, '/recsnap/robot_description', LATCHED)
    description.publish(String(data='<robot name="latched"/>'))
    bag = tmp_path / 'snap'
    recorder = start(tmp_path, '/recsnap', str(bag), 'counter', 'robot_description',
                     '--snapshot-mode', '--snapshot-duration', '1.0')
    counter = node.create_publisher(JointState, '/recsnap/counter', PUBLISH_QOS)
    matched(counter, recorder)
    sent = stream(counter, 0, 2.5)  # 2.5 s: more than the window
    time.sleep(0.3)  # every message taken before the call
    asked = call_sh('--namespace', '/recsnap', 'recorder', 'snapshot')
    assert asked.returncode == 0 and 'success: True' in asked.stdout, asked
    stream(counter, sent, 0.5)  # after the snapshot: in none
    assert recorder.stop() == 0, recorder.output()
    out = recorder.output()
    assert f'snapshot: {bag}/snap_0.mcap: ' in out, out
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert info['relative_file_paths'] == ['snap_0.mcap']
    found = read(bag)
    numbers = [int(m.position[0]) for _, m in found['/recsnap/counter']]
    times = [t for t, _ in found['/recsnap/counter']]
    # the window: every message of the last second before the call, none after it
    assert numbers[-1] == sent - 1 and np.all(np.diff(numbers) == 1), numbers
    assert 0.9e9 <= times[-1] - times[0] <= 1.0e9
    assert len(numbers) < sent  # the older ones were let go
    # the latched description, published before the recorder started, at the window's start
    [(latched_at, latched)] = found['/recsnap/robot_description']
    assert latched.data == '<robot name="latched"/>' and latched_at == times[0]


def test_the_black_box_writes_the_seconds_around_an_error_once(ros_client, tmp_path):
    node, _ = ros_client
    bag = tmp_path / 'box'
    recorder = start(tmp_path, '/recbb', str(bag), 'counter', '--snapshot-on', 'ERROR',
                     '--snapshot-duration', '1.0', '--snapshot-after', '0.5')
    counter = node.create_publisher(JointState, '/recbb/counter', PUBLISH_QOS)
    diagnostics = node.create_publisher(DiagnosticArray, '/diagnostics', 10)
    matched(counter, recorder)
    matched(diagnostics, recorder)
    level = [DiagnosticStatus.OK]
    fault_at = []

    def report(k):
        if k % 20 == 0:  # 10 Hz
            if level[0] == DiagnosticStatus.ERROR and not fault_at:
                fault_at.append(time.time_ns())
            diagnostics.publish(DiagnosticArray(status=[DiagnosticStatus(
                level=level[0], name='test: loop', hardware_id='/recbb',
                message='fault injected' if level[0] else 'fine')]))
    k = stream(counter, 0, 2.0, report)
    level[0] = DiagnosticStatus.ERROR  # reported ERROR for 1 s: it fires once
    stream(counter, k, 1.0, report)
    line = 'black box: test: loop [/recbb] (fault injected): '
    deadline = time.monotonic() + 10
    while line not in recorder.output():
        assert time.monotonic() < deadline, recorder.output()
        time.sleep(0.05)
    assert recorder.stop() == 0, recorder.output()
    out = recorder.output()
    assert 'black box: test: loop [/recbb] is ERROR: fault injected; writing the 1 s ' \
        'before and 0.5 s after' in out, out
    assert out.count(line) == 1 and f'{bag}/box_0.mcap' in out, out
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert info['relative_file_paths'] == ['box_0.mcap']
    found = read(bag)
    numbers = [int(m.position[0]) for _, m in found['/recbb/counter']]
    times = np.array([t for t, _ in found['/recbb/counter']])
    assert np.all(np.diff(numbers) == 1), numbers
    # 1 s before the first ERROR was taken and 0.5 s after (the publish instant of the
    # first ERROR is a few ms before its taking: the window's edges are within 0.1 s)
    before, after = (fault_at[0] - times[0]) * 1e-9, (times[-1] - fault_at[0]) * 1e-9
    assert 0.9 <= before <= 1.1 and 0.4 <= after <= 0.6, (before, after)
    # /diagnostics is in the bag, with the status that fired
    levels = [s.level for _, a in found['/diagnostics'] for s in a.status
              if s.name == 'test: loop']
    assert 0 in levels and 2 in levels  # OK, then ERROR (rosbags reads a byte as an int)


@pytest.mark.parametrize('arguments, words', [
    (['--snapshot-mode', '--max-cache-size', '0'], 'expected a bound'),
    (['--snapshot-on', 'FATAL'], "invalid choice: 'FATAL'"),
    (['--snapshot-duration', '-1'], 'expected a number of seconds >= 0'),
    (['--snapshot-mode', '--start-paused'], 'not with --start-paused'),
])
def test_a_bad_snapshot_option_is_refused_in_one_line(tmp_path, arguments, words):
    from scara_testing.ros import NodeProcess

    recorder = NodeProcess('scara_runtime', 'bag_recorder', params_file=None,
                           log_dir=tmp_path, arguments=[str(tmp_path / 'bag'), *arguments])
    assert recorder.process.wait(30) == 2
    out = recorder.output()
    assert words in out and 'Traceback' not in out, out
    assert not (tmp_path / 'bag').exists()
