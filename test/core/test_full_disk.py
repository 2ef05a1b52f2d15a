"""The bag writer on a full disk (no ROS): a 1 MB tmpfs fills, the writer says so once,
writes no more, and the bag it finishes is readable by the mcap library and by rosbags,
its metadata.yaml true to the file, with the count of what it does not hold.

A tmpfs needs root (CI runs as root); without it this module is skipped, saying why."""
import os

import numpy as np
import pytest
import yaml
from mcap.reader import make_reader
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore
from test_mcap_bag import QOS
from scara_testing.disk import tmpfs
from scara_runtime.bag.mcap_writer import RESERVE_NAME, BagError, BagWriter, \
    message_definition, share_msg_reader

pytestmark = pytest.mark.skipif(os.geteuid() != 0,
                                reason='a small tmpfs needs root (CI runs as root)')
TYPESTORE = get_typestore(Stores.ROS2_JAZZY)
JOINT_STATE = 'sensor_msgs/msg/JointState'


@pytest.fixture
def disk(tmp_path):
    """A tmpfs of 1 MB (1024 KiB) mounted for the test."""
    with tmpfs(tmp_path / 'disk') as mount:
        yield mount


def state_cdr(k: int, rng) -> bytes:
    """A JointState of 100 random positions (800 bytes zstd cannot shrink), stamped k s."""
    types = TYPESTORE.types
    msg = types[JOINT_STATE](
        header=types['std_msgs/msg/Header'](
            stamp=types['builtin_interfaces/msg/Time'](sec=k, nanosec=0), frame_id=''),
        name=[], position=rng.standard_normal(100), velocity=np.array([], dtype=float),
        effort=np.array([], dtype=float))
    return bytes(TYPESTORE.serialize_cdr(msg, JOINT_STATE))


def test_a_full_disk_is_said_once_and_the_bag_is_finished_true_to_its_file(disk):
    lines = []
    bag = BagWriter(disk / 'bag', chunk_size=64 * 1024, on_full=lines.append)
    read_msg = share_msg_reader(os.environ['AMENT_PREFIX_PATH'].split(':'))
    bag.add_topic('/scara/joint_states', JOINT_STATE,
                  message_definition(JOINT_STATE, read_msg), QOS)
    rng = np.random.default_rng(7)
    sent = []
    for k in range(3000):  # 3000 x ~850 B: 2.5 MB for a 1 MB disk
        data = state_cdr(k, rng)
        sent.append(data)
        bag.write('/scara/joint_states', data, (k + 1) * 1_000_000)
    assert len(lines) == 1, lines
    assert str(disk / 'bag' / 'bag_0.mcap') in lines[0] and 'no space left' in lines[0]
    assert 'free of 1.0 MB' in lines[0], lines[0]
    metadata = bag.close()['rosbag2_bagfile_information']
    assert bag.broken is None, bag.broken
    written = metadata['message_count']
    assert 300 < written < 3000 and bag.unwritten == 3000 - written
    assert metadata['custom_data']['scara.messages_not_written'] == str(3000 - written)
    assert not (disk / 'bag' / RESERVE_NAME).exists()
    # the file: finished (summary and footer: the seeking reader's statistics), holding
    # the first `written` messages exactly
    with open(disk / 'bag' / 'bag_0.mcap', 'rb') as f:
        reader = make_reader(f)
        assert reader.get_summary().statistics.message_count == written
        data = [m.data for _, _, m in reader.iter_messages()]
    assert data == sent[:written]
    # metadata.yaml on disk says the same, and rosbags opens the bag through it
    on_disk = yaml.safe_load((disk / 'bag' / 'metadata.yaml').read_text())
    assert on_disk['rosbag2_bagfile_information']['message_count'] == written
    with Reader(disk / 'bag') as reader:
        assert reader.message_count == written
        assert sum(1 for _ in reader.messages()) == written


def test_a_disk_without_room_to_finish_a_bag_is_refused_before_anything(tmp_path):
    with tmpfs(tmp_path / 'tiny', 'size=256k') as mount:
        with pytest.raises(BagError, match=r'are needed to finish a bag there'):
            BagWriter(mount / 'bag')  # its reserve: twice 256 KB chunks and 64 KB
        assert not list((mount / 'bag').glob('*.mcap'))
