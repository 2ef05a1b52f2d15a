"""The bag writer core (no ROS): rosbag2's schema text, and bags that rosbags and the
mcap reader open and decode, with counts, QoS and recovery after a cut."""
import os

import numpy as np
import pytest
import yaml
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore
from scara_runtime.bag.mcap_writer import BagError, BagWriter, message_definition, recover, \
    share_msg_reader

READ_MSG = share_msg_reader(os.environ['AMENT_PREFIX_PATH'].split(':'))
TYPESTORE = get_typestore(Stores.ROS2_JAZZY)
QOS = [{'history': 'unknown', 'depth': 0, 'reliability': 'reliable', 'durability': 'volatile',
        'deadline': {'sec': 9223372036, 'nsec': 854775807},
        'lifespan': {'sec': 9223372036, 'nsec': 854775807}, 'liveliness': 'automatic',
        'liveliness_lease_duration': {'sec': 9223372036, 'nsec': 854775807},
        'avoid_ros_namespace_conventions': False}]
JOINT_STATE = 'sensor_msgs/msg/JointState'


def joint_state_cdr(k: int) -> bytes:
    """A JointState serialized by rosbags' own CDR serializer (independent of rclpy)."""
    types = TYPESTORE.types
    msg = types[JOINT_STATE](
        header=types['std_msgs/msg/Header'](
            stamp=types['builtin_interfaces/msg/Time'](sec=k, nanosec=7), frame_id=''),
        name=['joint1', 'joint2'], position=np.array([0.1 * k, 0.2]),
        velocity=np.array([], dtype=float), effort=np.array([], dtype=float))
    return bytes(TYPESTORE.serialize_cdr(msg, JOINT_STATE))


def test_definition_appends_every_dependency_once_in_rosbag2_format():
    text = message_definition(JOINT_STATE, READ_MSG)
    sections = text.split('=' * 80 + '\n')
    assert 'float64[] position' in sections[0]
    heads = [s.splitlines()[0] for s in sections[1:]]
    assert heads == ['MSG: std_msgs/Header', 'MSG: builtin_interfaces/Time']
    nested = message_definition('trajectory_msgs/msg/JointTrajectory', READ_MSG)
    heads = [s.splitlines()[0] for s in nested.split('=' * 80 + '\n')[1:]]
    assert sorted(heads) == sorted(['MSG: std_msgs/Header', 'MSG: builtin_interfaces/Time',
                                    'MSG: trajectory_msgs/JointTrajectoryPoint',
                                    'MSG: builtin_interfaces/Duration'])


def write_bag(path, count, close=True):
    bag = BagWriter(path, chunk_size=4096)
    bag.add_topic('/scara/joint_states', JOINT_STATE, message_definition(JOINT_STATE, READ_MSG),
                  QOS, 'RIHS01_' + 'ab' * 32)
    for k in range(count):
        bag.write('/scara/joint_states', joint_state_cdr(k), 10**18 + k * 10**6, sequence=k + 1)
    if close:
        bag.close()
    return bag


def test_rosbags_and_mcap_read_back_every_message(tmp_path):
    write_bag(tmp_path / 'bag', 500)
    with Reader(tmp_path / 'bag') as reader:
        (connection,) = reader.connections
        assert connection.msgcount == 500 and connection.msgtype == JOINT_STATE
        decoded = [TYPESTORE.deserialize_cdr(raw, JOINT_STATE)
                   for _, _, raw in reader.messages()]
    assert [m.header.stamp.sec for m in decoded] == list(range(500))
    with open(tmp_path / 'bag' / 'bag_0.mcap', 'rb') as stream:
        mcap = make_reader(stream, decoder_factories=[DecoderFactory()])
        assert mcap.get_header().profile == 'ros2'
        summary = mcap.get_summary()
        assert summary.statistics.message_count == 500
        assert [m.name for m in summary.metadata_indexes] == ['rosbag2']
        (channel,) = summary.channels.values()
        assert yaml.safe_load(channel.metadata['offered_qos_profiles']) == QOS
        values = [decoded.position[0] for _, _, _, decoded in mcap.iter_decoded_messages()]
    np.testing.assert_allclose(values, 0.1 * np.arange(500))
    info = yaml.safe_load((tmp_path / 'bag' / 'metadata.yaml').read_text())
    info = info['rosbag2_bagfile_information']
    assert info['storage_identifier'] == 'mcap' and info['message_count'] == 500
    assert info['duration']['nanoseconds'] == 499 * 10**6


def test_the_fast_message_path_writes_the_librarys_own_file(tmp_path):
    """BagWriter appends Message records itself (one struct pack); the mcap library's
    add_message, fed the same messages, must write the same file byte for byte: chunks,
    message indexes, statistics and summary. Three topics, sizes that cross many chunk
    boundaries, log times out of order (a late message), a sequence past 32 bits."""
    rng = np.random.default_rng(3)
    files = []
    for fast in (True, False):
        bag = BagWriter(tmp_path / f'bag_{fast}', chunk_size=4096, file_name='bag_0.mcap',
                        fast=fast)
        for k, topic in enumerate(('/a', '/b', '/c')):
            bag.add_topic(topic, JOINT_STATE, message_definition(JOINT_STATE, READ_MSG), QOS)
        rng = np.random.default_rng(3)
        for k in range(3000):
            topic = ('/a', '/b', '/c')[int(rng.integers(0, 3))]
            data = rng.bytes(int(rng.integers(0, 700)))
            log = 10**18 + k * 10**6 - (5 * 10**6 if k % 97 == 0 else 0)
            bag.write(topic, data, log, log - 1000, sequence=k + (2**32 if k == 7 else 0))
        bag.close()
        files.append((tmp_path / f'bag_{fast}' / 'bag_0.mcap').read_bytes())
    assert len(files[0]) > 20 * 4096  # many chunks
    assert files[0] == files[1]


def test_a_bag_is_never_overwritten(tmp_path):
    write_bag(tmp_path / 'bag', 3)
    with pytest.raises(BagError, match='exists'):
        BagWriter(tmp_path / 'bag')


def test_a_cut_bag_is_recovered_from_its_complete_chunks(tmp_path):
    bag = write_bag(tmp_path / 'bag', 2000, close=False)
    bag._stream.flush()  # as if killed now: chunks on disk, no summary, no footer
    os.fsync(bag._stream.fileno())
    cut = (tmp_path / 'bag' / 'bag_0.mcap').read_bytes()
    (tmp_path / 'bag' / 'bag_0.mcap').write_bytes(cut[:len(cut) - 100])  # torn tail
    metadata = recover(tmp_path / 'bag')['rosbag2_bagfile_information']
    kept = metadata['message_count']
    assert 1000 < kept < 2000  # all but the chunk being written
    with Reader(tmp_path / 'bag') as reader:
        stamps = [TYPESTORE.deserialize_cdr(raw, JOINT_STATE).header.stamp.sec
                  for _, _, raw in reader.messages()]
    assert stamps == list(range(kept))
