"""Split bags (no ROS), as rosbag2 splits: NAME_0.mcap, NAME_1.mcap, ... by size, by
duration or when asked, every file finished on its own, all listed in metadata.yaml as
rosbag2 lists them; rosbags and the suite's player read them back as one bag, in order;
a split bag cut by SIGKILL is recovered."""
import os

import pytest
import yaml
from mcap.reader import make_reader
from rosbags.rosbag2 import Reader
from scara_runtime.bag.mcap_writer import BagError, BagWriter, message_definition, recover
from scara_runtime.bag.reader import BagReader
from test_mcap_bag import JOINT_STATE, QOS, READ_MSG, TYPESTORE, joint_state_cdr

MS = 1_000_000
T0 = 10 ** 18


def write(path, count, **options):
    splits = []
    bag = BagWriter(path, chunk_size=4096, on_split=lambda *files: splits.append(files),
                    **options)
    bag.add_topic('/a', JOINT_STATE, message_definition(JOINT_STATE, READ_MSG), QOS)
    for k in range(count):
        bag.write('/a', joint_state_cdr(k), T0 + k * MS)
    return bag, splits


def stamps(path) -> list[int]:
    with Reader(path) as reader:
        return [TYPESTORE.deserialize_cdr(raw, JOINT_STATE).header.stamp.sec
                for _, _, raw in reader.messages()]


def test_a_split_by_size_lists_every_file_and_reads_back_as_one_bag(tmp_path):
    bag, splits = write(tmp_path / 'run', 3000, max_file_bytes=40_000)
    info = bag.close()['rosbag2_bagfile_information']
    files = info['relative_file_paths']
    assert len(files) >= 3 and files == [f'run_{k}.mcap' for k in range(len(files))]
    assert [f['path'] for f in info['files']] == files
    assert sum(f['message_count'] for f in info['files']) == info['message_count'] == 3000
    # one split said per new file, with the full paths (WriteSplitEvent's)
    assert splits == [(str(tmp_path / 'run' / a), str(tmp_path / 'run' / b))
                      for a, b in zip(files, files[1:])]
    for k, entry in enumerate(info['files']):
        # each file finished on its own (summary, statistics), and split once it passed
        # its 40 kB on disk (the chunk that crossed it is its last)
        with open(tmp_path / 'run' / entry['path'], 'rb') as f:
            statistics = make_reader(f).get_summary().statistics
        assert statistics.message_count == entry['message_count']
        assert statistics.message_start_time == entry['starting_time']['nanoseconds_since_epoch']
        size = os.path.getsize(tmp_path / 'run' / entry['path'])
        if k < len(files) - 1:
            assert 40_000 <= size < 40_000 + 3 * 4096 + 8192, size
    on_disk = yaml.safe_load((tmp_path / 'run' / 'metadata.yaml').read_text())
    assert on_disk['rosbag2_bagfile_information'] == info
    assert stamps(tmp_path / 'run') == list(range(3000))  # rosbags, through metadata.yaml
    played = [t for t, _, _ in BagReader(tmp_path / 'run').messages()]  # the suite's player
    assert played == [T0 + k * MS for k in range(3000)]


def test_a_split_by_duration_starts_a_file_every_so_many_seconds_of_log_time(tmp_path):
    bag, _ = write(tmp_path / 'timed', 2500, max_file_duration_ns=1000 * MS)
    info = bag.close()['rosbag2_bagfile_information']
    # 2.5 s of messages 1 ms apart: files of 1 s each (the last, 0.5 s)
    assert [f['message_count'] for f in info['files']] == [1000, 1000, 500]
    assert [f['starting_time']['nanoseconds_since_epoch'] for f in info['files']] == [
        T0, T0 + 1000 * MS, T0 + 2000 * MS]
    assert [f['duration']['nanoseconds'] for f in info['files']] == [999 * MS, 999 * MS,
                                                                     499 * MS]
    assert stamps(tmp_path / 'timed') == list(range(2500))


def test_a_split_asked_for_and_a_cut_split_bag_recovered(tmp_path):
    bag, splits = write(tmp_path / 'asked', 100)
    assert bag.split() == splits[-1] and len(splits) == 1
    for k in range(100, 2100):
        bag.write('/a', joint_state_cdr(k), T0 + k * MS)
    # killed: the second file's chunks on disk, no summary; the first finished
    bag._stream.flush()
    cut = tmp_path / 'asked' / 'asked_1.mcap'
    cut.write_bytes(cut.read_bytes()[:-100])
    info = recover(tmp_path / 'asked')['rosbag2_bagfile_information']
    assert info['relative_file_paths'] == ['asked_0.mcap', 'asked_1.mcap']
    assert info['files'][0]['message_count'] == 100
    kept = info['message_count']
    assert 1000 < kept < 2100
    assert stamps(tmp_path / 'asked') == list(range(kept))


def test_a_negative_split_is_refused(tmp_path):
    with pytest.raises(BagError, match='expected 0'):
        BagWriter(tmp_path / 'bad', max_file_bytes=-1)
