"""The bag written behind a bounded queue (no ROS): a writer slowed on purpose (it waits on
an event the test holds) never holds up ``write``; what the queue has no room for is
dropped, counted per topic, said, and in the bag's metadata; what it took is written in
order once the writer goes on."""
import threading

import pytest
import yaml
from mcap.reader import make_reader
from scara_runtime.bag.mcap_writer import BagWriter, message_definition
from scara_runtime.bag.queued_writer import QueuedBagWriter
from test_mcap_bag import JOINT_STATE, QOS, READ_MSG, joint_state_cdr


class SlowDisk(BagWriter):
    """A BagWriter whose every write first waits for ``go`` (a disk that stalls)."""

    def __init__(self, directory) -> None:
        super().__init__(directory)
        self.go = threading.Event()
        self.entered = threading.Event()

    def write(self, *args, **kwargs) -> None:
        self.entered.set()
        assert self.go.wait(30), 'the test never let the writer go on'
        super().write(*args, **kwargs)


def test_a_stalled_writer_never_holds_up_write_and_its_drops_are_counted(tmp_path):
    disk = SlowDisk(tmp_path / 'bag')
    said = []
    size = len(joint_state_cdr(0))
    bag = QueuedBagWriter(disk, max_bytes=100 * size, on_drop=said.append)
    bag.add_topic('/a', JOINT_STATE, message_definition(JOINT_STATE, READ_MSG), QOS)
    bag.add_topic('/b', JOINT_STATE, message_definition(JOINT_STATE, READ_MSG), QOS)
    bag.write('/a', joint_state_cdr(0), 1)
    assert disk.entered.wait(10)  # the writer took message 0 and stands still on it
    # while it stands: message 0 is held until written, 99 more fit the bound of 100
    # messages' bytes, the 151 after them do not (1 to 99 kept: /a the odd, /b the even)
    for k in range(1, 251):  # returns at once each time, or this test would hang here
        bag.write('/a' if k % 2 else '/b', joint_state_cdr(k), k + 1)
    assert bag.dropped == 151 and bag.queued_bytes == 100 * size
    assert bag.dropped_on == {'/a': 75, '/b': 76}
    assert len(said) == 1 and '1 message(s) dropped' in said[0], said  # once a second
    disk.go.set()
    metadata = bag.close()['rosbag2_bagfile_information']
    assert metadata['message_count'] == 100
    assert metadata['custom_data']['scara.messages_dropped_by_the_queue'] == '151'
    assert metadata['custom_data']['scara.messages_dropped_by_the_queue./b'] == '76'
    on_disk = yaml.safe_load((tmp_path / 'bag' / 'metadata.yaml').read_text())
    assert on_disk['rosbag2_bagfile_information']['custom_data'] == metadata['custom_data']
    # in order: message 0, then the 99 the queue took, none of the dropped
    with open(tmp_path / 'bag' / 'bag_0.mcap', 'rb') as f:
        times = [m.log_time for _, _, m in make_reader(f).iter_messages(log_time_order=False)]
    assert times == list(range(1, 101))


def test_a_quick_disk_drops_nothing_and_writes_everything_in_order(tmp_path):
    bag = QueuedBagWriter(BagWriter(tmp_path / 'bag'))
    bag.add_topic('/a', JOINT_STATE, message_definition(JOINT_STATE, READ_MSG), QOS)
    for k in range(5000):
        bag.write('/a', joint_state_cdr(k), k + 1)
    metadata = bag.close()['rosbag2_bagfile_information']
    assert bag.dropped == 0 and metadata['message_count'] == 5000
    assert 'scara.messages_dropped_by_the_queue' not in metadata['custom_data']
    with open(tmp_path / 'bag' / 'bag_0.mcap', 'rb') as f:
        data = [m.data for _, _, m in make_reader(f).iter_messages(log_time_order=False)]
    assert data == [joint_state_cdr(k) for k in range(5000)]


def test_a_bound_that_holds_nothing_is_refused(tmp_path):
    with pytest.raises(ValueError, match='must be positive'):
        QueuedBagWriter(BagWriter(tmp_path / 'bag'), max_bytes=0)
