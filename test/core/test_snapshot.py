"""Snapshot mode and the black box without ROS: the buffer holds exactly the last window
(by duration, by size), the latched topics in every snapshot; a window becomes a file of
its own, finished at once; the black box fires on a status that rises to its level, once."""
import time

import pytest
from mcap.reader import make_reader
from rosbags.rosbag2 import Reader
from scara_runtime.bag.mcap_writer import BagWriter, message_definition
from scara_runtime.bag.queued_writer import QueuedBagWriter
from scara_runtime.bag.snapshot import BlackBox, Capture, Fired, SnapshotBuffer
from test_mcap_bag import JOINT_STATE, QOS, READ_MSG, TYPESTORE, joint_state_cdr

MS = 1_000_000
T0 = 10 ** 18
LATCHED = [dict(QOS[0], durability='transient_local')]


def feed(buffer, count, size=10, topic='/a', start=T0):
    sent = [(topic, bytes(size), start + k * MS, start + k * MS, k) for k in range(count)]
    for item in sent:
        buffer.add(*item)
    return sent


def test_the_duration_bound_holds_exactly_the_last_seconds():
    buffer = SnapshotBuffer(max_duration_ns=1000 * MS)
    sent = feed(buffer, 5000)
    # the newest is at 4.999 s: the window is [3.999, 4.999], both ends held
    newest = sent[-1][2]
    assert buffer.window() == [m for m in sent if newest - m[2] <= 1000 * MS]
    assert len(buffer.window()) == 1001
    assert buffer.bytes == 1001 * 10


def test_the_size_bound_holds_the_longest_tail_that_fits():
    buffer = SnapshotBuffer(max_bytes=2500)
    sent = [('/a', bytes(3 + k % 7), T0 + k * MS, None, k) for k in range(2000)]
    for item in sent:
        buffer.add(*item)
    held = buffer.window()
    assert len(held) < len(sent)
    assert held == sent[len(sent) - len(held):]  # a tail, in order
    size = sum(len(m[1]) for m in held)
    assert size <= 2500 < size + len(sent[len(sent) - len(held) - 1][1])
    assert buffer.bytes == size


def test_both_bounds_the_first_reached_wins():
    buffer = SnapshotBuffer(max_bytes=100 * 10, max_duration_ns=1000 * MS)
    feed(buffer, 3000)
    assert len(buffer.window()) == 100  # the size binds first (100 of the 1001 in 1 s)


def test_a_latched_message_is_in_every_snapshot_at_the_windows_start():
    buffer = SnapshotBuffer(max_duration_ns=100 * MS)
    buffer.latch('/robot_description')
    buffer.add('/robot_description', b'urdf', T0 - 3600 * 10 ** 9, None, 1)
    sent = feed(buffer, 1000)
    window = buffer.window()
    assert window[0] == ('/robot_description', b'urdf', sent[-101][2],
                         T0 - 3600 * 10 ** 9, 1)  # log time moved, publish time its own
    assert window[1:] == sent[-101:]
    buffer.clear()
    assert buffer.window() == [('/robot_description', b'urdf', T0 - 3600 * 10 ** 9,
                                T0 - 3600 * 10 ** 9, 1)]
    assert buffer.window(since_ns=0)[0][0] == '/robot_description'


def test_a_buffer_needs_a_bound():
    with pytest.raises(ValueError, match='needs a bound'):
        SnapshotBuffer()


def test_the_black_box_fires_on_a_rise_once_and_again_after_a_fall():
    box = BlackBox(2, ignore={'recorder: recording'})
    assert box.observe([('controller: loop', 1, 'late')], 1) == []
    assert box.observe([('controller: loop', 2, 'lost'), ('recorder: recording', 2, 'x')],
                       2) == [Fired('controller: loop', 2, 'lost', 2)]
    assert box.observe([('controller: loop', 2, 'lost')], 3) == []  # still raised
    assert box.observe([('controller: loop', 3, 'stale')], 4) == []  # STALE: no level
    assert box.observe([('controller: loop', 0, 'ok')], 5) == []
    assert box.observe([('controller: loop', 2, 'lost again')], 6) == [
        Fired('controller: loop', 2, 'lost again', 6)]
    warn = BlackBox(1)
    assert [f.level for f in warn.observe([('a', 1, ''), ('b', 2, ''), ('c', 0, '')], 0)] == [
        1, 2]
    with pytest.raises(ValueError):
        BlackBox(0)


def test_a_capture_takes_the_seconds_after_until_due():
    capture = Capture(Fired('a', 2, '', 5 * MS), 5 * MS + 2 * MS, [('/a', b'', 4 * MS)])
    capture.add(('/a', b'', 6 * MS))
    assert not capture.due(6 * MS) and capture.due(7 * MS)
    assert len(capture.messages) == 2


def _bag(path, **options):
    bag = BagWriter(path, chunk_size=4096, **options)
    bag.add_topic('/a', JOINT_STATE, message_definition(JOINT_STATE, READ_MSG), QOS)
    bag.add_topic('/l', JOINT_STATE, message_definition(JOINT_STATE, READ_MSG), LATCHED)
    return bag


def _stamps(path) -> list[int]:
    with open(path, 'rb') as f:
        return [TYPESTORE.deserialize_cdr(m.data, JOINT_STATE).header.stamp.sec
                for _, _, m in make_reader(f).iter_messages(log_time_order=True)]


def test_each_window_is_a_finished_file_of_its_own_and_the_bag_reads_them_all(tmp_path):
    bag = QueuedBagWriter(_bag(tmp_path / 'snap'))
    written = []
    first = [('/a', joint_state_cdr(k), T0 + k * MS, None, k) for k in range(300)]
    second = [('/l', joint_state_cdr(1000), T0 + 500 * MS, None, 1)] + [
        ('/a', joint_state_cdr(k), T0 + k * MS, None, k) for k in range(500, 700)]
    bag.write_window(first, lambda path, n: written.append((path, n)))
    bag.write_window(second, lambda path, n: written.append((path, n)))
    deadline = time.monotonic() + 10
    while len(written) < 2:
        assert time.monotonic() < deadline
        time.sleep(0.01)
    assert written == [(str(tmp_path / 'snap' / 'snap_0.mcap'), 300),
                       (str(tmp_path / 'snap' / 'snap_1.mcap'), 201)]
    # finished while the recording goes on: a summary, readable by the library now
    assert _stamps(tmp_path / 'snap' / 'snap_0.mcap') == list(range(300))
    assert _stamps(tmp_path / 'snap' / 'snap_1.mcap') == [1000] + list(range(500, 700))
    info = bag.close()['rosbag2_bagfile_information']
    # the file begun after the last window and never written is not part of the bag
    assert info['relative_file_paths'] == ['snap_0.mcap', 'snap_1.mcap']
    assert not (tmp_path / 'snap' / 'snap_2.mcap').exists()
    assert info['message_count'] == 501
    with Reader(tmp_path / 'snap') as reader:
        assert reader.message_count == 501
        assert sum(1 for _ in reader.messages()) == 501


def test_a_bag_with_no_snapshot_is_one_empty_file(tmp_path):
    info = _bag(tmp_path / 'none').close()['rosbag2_bagfile_information']
    assert info['relative_file_paths'] == ['none_0.mcap'] and info['message_count'] == 0
