"""scripts/identify.sh on bags it must refuse, and on a good one: one clear line, exit 2,
or the report and a parameter file the description loader accepts. The bags are written
by the bag writer core with rosbags' own CDR serializer (no ROS)."""
import os
import subprocess
import sys

import numpy as np
import pytest
from conftest import CONFIG, ROOT
from scara_testing.offline_run import closed_loop
from rosbags.typesys import Stores, get_typestore
from scara_control.core.profiles import checked_profile
from scara_description.core.description import load_description
from scara_runtime.bag.mcap_writer import BagWriter, message_definition, share_msg_reader

TYPESTORE = get_typestore(Stores.ROS2_JAZZY)
JOINT_STATE = 'sensor_msgs/msg/JointState'
PRIOR = load_description(str(CONFIG))
QOS = [{'history': 'unknown', 'depth': 0, 'reliability': 'reliable', 'durability': 'volatile',
        'deadline': {'sec': 9223372036, 'nsec': 854775807},
        'lifespan': {'sec': 9223372036, 'nsec': 854775807}, 'liveliness': 'automatic',
        'liveliness_lease_duration': {'sec': 9223372036, 'nsec': 854775807},
        'avoid_ros_namespace_conventions': False}]


def write_bag(path, stamps, position, velocity, effort, topic='/scara/joint_states'):
    types = TYPESTORE.types
    bag = BagWriter(path)
    reader = share_msg_reader(os.environ['AMENT_PREFIX_PATH'].split(':'))
    bag.add_topic(topic, JOINT_STATE, message_definition(JOINT_STATE, reader), QOS,
                  'RIHS01_' + 'ab' * 32)
    for k, stamp in enumerate(stamps):
        msg = types[JOINT_STATE](
            header=types['std_msgs/msg/Header'](stamp=types['builtin_interfaces/msg/Time'](
                sec=int(stamp // 10**9), nanosec=int(stamp % 10**9)), frame_id=''),
            name=list(PRIOR.joint_names), position=np.array(position[k]),
            velocity=np.array(velocity[k]),
            effort=np.array(effort[k] if effort is not None else [], dtype=float))
        bag.write(topic, bytes(TYPESTORE.serialize_cdr(msg, JOINT_STATE)), int(stamp),
                  sequence=k + 1)
    bag.close()
    return path


def identify(*args):
    return subprocess.run([sys.executable, str(ROOT / 'scripts' / 'identify.py'), *map(str, args)],
                          capture_output=True, text=True, timeout=120)


@pytest.fixture(scope='module')
def excitation_record():
    profile = checked_profile('excitation', PRIOR, 1e-3, base_frequency=0.25)
    return closed_loop(PRIOR, PRIOR, profile, 9.0)


def test_a_bag_without_efforts_is_refused_naming_them(tmp_path, excitation_record):
    stamps, q, qd, _ = excitation_record
    bag = write_bag(tmp_path / 'bag', stamps[:2000], q, qd, None)
    run = identify(bag)
    assert run.returncode == 2 and 'has no efforts' in run.stderr, run.stderr
    assert len(run.stderr.strip().splitlines()) == 1


def test_too_short_a_record_and_an_unexciting_one_are_refused(tmp_path, excitation_record):
    stamps, q, qd, effort = excitation_record
    short = write_bag(tmp_path / 'short', stamps[1000:1200], q[1000:], qd[1000:], effort[1000:])
    run = identify(short)
    assert run.returncode == 2 and 'too short a record' in run.stderr, run.stderr
    still = np.tile(PRIOR.initial_positions + [0.1, 0.2, 0.3, 0.1], (3000, 1))
    resting = write_bag(tmp_path / 'resting', stamps[:3000], still, np.zeros((3000, 4)),
                        np.tile([0.0, 0.0, 0.0, -4.9], (3000, 1)))
    run = identify(resting)
    assert run.returncode == 2 and 'rank-deficient' in run.stderr, run.stderr
    assert 'excitation' in run.stderr  # and says what to record instead
    run = identify(tmp_path / 'nowhere')
    assert run.returncode == 2 and 'no such bag' in run.stderr
    other = write_bag(tmp_path / 'other', stamps[:10], q, qd, effort, topic='/arm/joint_states')
    run = identify(other)
    assert run.returncode == 2 and 'no /scara/joint_states topic' in run.stderr


def test_a_good_bag_gives_the_report_the_file_and_the_plot(tmp_path, excitation_record):
    bag = write_bag(tmp_path / 'bag', *excitation_record)
    out = tmp_path / 'identified.yaml'
    run = identify(bag, '--out', out, '--validate', bag)
    assert run.returncode == 0, run.stderr
    assert 'condition number' in run.stdout and 'm1 + m2 + m3' in run.stdout
    assert f'on {bag}:' in run.stdout  # the validation line
    learned = load_description(str(out))  # a parameter file like config/scara.yaml
    # the record was made on the config itself: it comes back (sum and quill mass)
    assert learned.mass.sum() == pytest.approx(PRIOR.mass.sum(), rel=1e-4)
    assert learned.mass[3] == pytest.approx(PRIOR.mass[3], rel=1e-4)
    assert out.with_suffix('.png').read_bytes()[:4] == b'\x89PNG'
