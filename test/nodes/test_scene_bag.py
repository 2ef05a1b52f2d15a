"""A bag of the suite opens as a scene: launch.sh --record in lockstep records /tf,
/tf_static and robot_description with their QoS (the latched ones transient-local), so a
reader of the bag (rosbags here, Foxglove for a person) has the arm. A module of its own:
its suite owns /clock, which no other lockstep suite in this worker's domain may share
(test_state_publisher's runs for its whole module)."""
import pytest
from conftest import ROOT

pytestmark = pytest.mark.ros


def test_a_bag_of_the_suite_opens_as_a_scene(tmp_path):
    import subprocess

    import yaml
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import Stores, get_typestore

    bag = tmp_path / 'scene'
    # in lockstep, 3 simulated seconds however slow the start: on one core, 6 s of wall
    # time left 0.4 s of /tf after the start-up
    result = subprocess.run([str(ROOT / 'scripts' / 'launch.sh'), '--lockstep', '--duration',
                             '3', '--record', str(bag)], capture_output=True, text=True,
                            timeout=120)
    assert result.returncode == 0, result.stdout + result.stderr
    store = get_typestore(Stores.ROS2_JAZZY)
    metadata = yaml.safe_load((bag / 'metadata.yaml').read_text())
    offered = {t['topic_metadata']['name']: t['topic_metadata']['offered_qos_profiles']
               for t in metadata['rosbag2_bagfile_information']['topics_with_message_count']}
    for latched in ('/tf_static', '/scara/robot_description'):  # kept transient-local
        # (another test's state_publisher may offer /tf_static too: every offer is latched)
        assert {q['durability'] for q in offered[latched]} == {'transient_local'}, offered
    with Reader(bag) as reader:
        found = {}
        scene = [c for c in reader.connections
                 if c.topic in ('/tf', '/tf_static', '/scara/robot_description')]
        for connection, _, raw in reader.messages(scene):
            found.setdefault(connection.topic, []).append(
                store.deserialize_cdr(raw, connection.msgtype))
    assert found['/scara/robot_description'][0].data == (ROOT / 'config' /
                                                         'scara.urdf').read_text()
    # (other tests of this module may publish prefixed frames on the same domain)
    assert 'tool0' in {t.child_frame_id for m in found['/tf_static'] for t in m.transforms}
    ours = [m for m in found['/tf'] if m.transforms[0].header.frame_id == 'base_link']
    assert len(ours) >= 30  # /tf over the recording, 20 Hz of simulated time (its rate is
    # test_tf_comes_at_...'s)
    assert {t.child_frame_id for t in ours[-1].transforms} == {
        'link1', 'link2', 'link3', 'link4'}
