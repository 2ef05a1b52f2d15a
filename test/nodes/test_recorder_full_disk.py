"""Recording onto a full disk over DDS (a 1 MB tmpfs; CI runs as root, without root this
module is skipped, saying why): the recorder says it in one line naming the file and the
space, writes no more, stops on SIGTERM with exit 1 and no traceback, and leaves a bag
rosbags reads, its metadata.yaml true to the file. Hosted in the container, the loop goes
on at its rate meanwhile. An output that cannot be a bag (read-only, existing, without
the room to finish one) is refused in one line, exit 2, before anything is recorded."""
import os
import signal
import time

import pytest
import yaml
from rosbags.rosbag2 import Reader
from scara_runtime.qos import PUBLISH_QOS
from scara_testing.disk import tmpfs
from scara_testing.ros import NodeProcess
from sensor_msgs.msg import JointState

pytestmark = [pytest.mark.ros, pytest.mark.skipif(
    os.geteuid() != 0, reason='a small tmpfs needs root (CI runs as root)')]
FULL = 'no space left on the device'


@pytest.fixture
def disk(tmp_path):
    with tmpfs(tmp_path / 'disk') as mount:  # 1 MB
        yield mount


def wait_for(process: NodeProcess, words: str, timeout: float, publish=None) -> None:
    deadline = time.monotonic() + timeout
    while words not in process.output():
        assert process.alive() and time.monotonic() < deadline, process.output()[-3000:]
        if publish is not None:
            publish()
        time.sleep(0.001 if publish is not None else 0.05)


def read_back(bag) -> tuple[dict, int]:
    """(metadata.yaml's information, the messages rosbags reads from the file)."""
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    with Reader(bag) as reader:
        return info, sum(1 for _ in reader.messages())


def test_a_full_disk_is_said_once_and_the_bag_is_finished_readable(ros_client, disk,
                                                                   tmp_path):
    node, _ = ros_client
    bag = disk / 'bag'
    recorder = NodeProcess('scara_runtime', 'bag_recorder', namespace='/fulldisk',
                           params_file=None, log_dir=tmp_path,
                           arguments=[str(bag), 'joint_states'])
    publisher = node.create_publisher(JointState, '/fulldisk/joint_states', PUBLISH_QOS)
    try:
        wait_for(recorder, 'recording /fulldisk/joint_states', 30)
        deadline = time.monotonic() + 20.0
        while publisher.get_subscription_count() == 0:
            assert time.monotonic() < deadline, recorder.output()
            time.sleep(0.05)
        # ~1 KB a message (random-looking positions zstd cannot shrink) at up to 1 kHz:
        # 1 MB fills within seconds
        state = JointState(name=['joint1'], position=[0.0] * 125)
        sent = [0]

        def publish() -> None:
            sent[0] += 1
            state.header.stamp.sec = sent[0]
            state.position = [((sent[0] * 7919 + k * 104729) % 1000003) / 1000003.0
                              for k in range(125)]
            publisher.publish(state)
        wait_for(recorder, FULL, 60, publish)
        for _ in range(500):  # and more after it: not written, not said again
            publish()
            time.sleep(0.001)
        code = recorder.stop(signal.SIGTERM, timeout=30)
    finally:
        recorder.stop()
        node.destroy_publisher(publisher)
    out = recorder.output()
    assert code == 1, out[-3000:]
    assert 'Traceback' not in out, out[-3000:]
    assert out.count(FULL) == 1, out[-3000:]
    line = next(x for x in out.splitlines() if FULL in x)
    assert str(bag / 'bag_0.mcap') in line and 'free of 1.0 MB' in line, line
    info, read = read_back(bag)
    assert read == info['message_count'] > 100  # true to the file, and it holds the start
    not_written = int(info['custom_data']['scara.messages_not_written'])
    assert not_written >= 400, info['custom_data']
    assert f'{not_written} messages not written' in out


def test_the_hosted_loop_goes_on_while_its_bag_is_full(start_node, capture, disk):
    bag = disk / 'hosted'
    container = start_node('scara_bringup', 'scara_container', namespace='/fullhost',
                           arguments=['--nodes', 'reference,simulator,controller',
                                      '--record', str(bag)])
    rx = capture({'/fullhost/joint_states': JointState}, 'fullhost')
    rx.wait_for_publishers(30)
    # three 1 kHz streams and their answers: 1 MB fills in a few seconds
    wait_for(container, FULL, 90)
    after = rx.count('/fullhost/joint_states')
    rx.wait_for('/fullhost/joint_states', after + 2000, timeout=30)  # the loop goes on
    assert container.alive()
    assert container.stop(signal.SIGTERM, timeout=30) == 1
    out = container.output()
    assert 'Traceback' not in out and out.count(FULL) == 1, out[-3000:]
    info, read = read_back(bag)
    assert read == info['message_count'] > 100


@pytest.mark.parametrize('case', ['read-only', 'not empty', 'no room'])
def test_an_output_that_cannot_be_a_bag_is_refused_in_one_line_before_anything(
        tmp_path, case):
    options = {'read-only': 'size=1m,ro', 'not empty': 'size=1m', 'no room': 'size=256k'}
    with tmpfs(tmp_path / 'mount', options[case]) as mount:
        bag = mount / 'bag'
        if case == 'not empty':
            bag.mkdir()
            (bag / 'notes.txt').write_text('a bag is never written over this')
        recorder = NodeProcess('scara_runtime', 'bag_recorder', params_file=None,
                               log_dir=tmp_path, arguments=[str(bag), 'joint_states'])
        assert recorder.process.wait(30) == 2
        out = recorder.output()
        errors = [x for x in out.splitlines() if x.startswith('[ERROR]')]
        assert len(errors) == 1 and 'Traceback' not in out, out
        assert str(bag) in errors[0]
        assert {'read-only': 'Read-only file system', 'not empty': 'exists (a bag is never',
                'no room': 'are needed to finish a bag there'}[case] in errors[0], errors[0]
        assert 'recording' not in out  # refused before it subscribed to anything
