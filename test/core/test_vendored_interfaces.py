"""The interface packages the workspace carries for the pip runtime have upstream's type
hashes: each RIHS01 hash that rosidl wrote for the built package equals the one rosbags
computes, by its own implementation, from the field definitions of control_msgs' Jazzy
release (ros-controls/control_msgs, branch jazzy, 5.x), written out here."""
import json
import pathlib

import pytest
from ament_index_python.packages import get_package_share_directory
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

# the workspace's package on the pip runtime, the system's on a full install
SHARE = pathlib.Path(get_package_share_directory('control_msgs'))
UPSTREAM = {
    'control_msgs/msg/JointTolerance':
        'string name\nfloat64 position\nfloat64 velocity\nfloat64 acceleration\n',
    'control_msgs/msg/JointComponentTolerance':
        'uint16 X_AXIS=1\nuint16 Y_AXIS=2\nuint16 Z_AXIS=3\nuint16 TRANSLATION=4\n'
        'uint16 ROTATION=5\nstring joint_name\nuint16 component\nfloat64 position\n'
        'float64 velocity\nfloat64 acceleration\n',
    'control_msgs/action/FollowJointTrajectory_Goal':
        'trajectory_msgs/JointTrajectory trajectory\n'
        'trajectory_msgs/MultiDOFJointTrajectory multi_dof_trajectory\n'
        'control_msgs/JointTolerance[] path_tolerance\n'
        'control_msgs/JointComponentTolerance[] component_path_tolerance\n'
        'control_msgs/JointTolerance[] goal_tolerance\n'
        'control_msgs/JointComponentTolerance[] component_goal_tolerance\n'
        'builtin_interfaces/Duration goal_time_tolerance\n',
    'control_msgs/action/FollowJointTrajectory_Result':
        'int32 error_code\nint32 SUCCESSFUL = 0\nint32 INVALID_GOAL = -1\n'
        'int32 INVALID_JOINTS = -2\nint32 OLD_HEADER_TIMESTAMP = -3\n'
        'int32 PATH_TOLERANCE_VIOLATED = -4\nint32 GOAL_TOLERANCE_VIOLATED = -5\n'
        'string error_string\n',
    'control_msgs/action/FollowJointTrajectory_Feedback':
        'std_msgs/Header header\nstring[] joint_names\n'
        'trajectory_msgs/JointTrajectoryPoint desired\n'
        'trajectory_msgs/JointTrajectoryPoint actual\n'
        'trajectory_msgs/JointTrajectoryPoint error\nstring[] multi_dof_joint_names\n'
        'trajectory_msgs/MultiDOFJointTrajectoryPoint multi_dof_desired\n'
        'trajectory_msgs/MultiDOFJointTrajectoryPoint multi_dof_actual\n'
        'trajectory_msgs/MultiDOFJointTrajectoryPoint multi_dof_error\n',
}


def built_hashes() -> dict:
    hashes = {}
    for path in ('msg/JointTolerance.json', 'msg/JointComponentTolerance.json',
                 'action/FollowJointTrajectory.json'):
        for entry in json.loads((SHARE / path).read_text())['type_hashes']:
            hashes[entry['type_name']] = entry['hash_string']
    return hashes


@pytest.mark.parametrize('name', list(UPSTREAM))
def test_the_built_type_hash_is_upstreams(name):
    store = get_typestore(Stores.ROS2_JAZZY)
    for type_name, text in UPSTREAM.items():
        store.register(get_types_from_msg(text, type_name))
    assert built_hashes()[name] == store.hash_rihs01(name)


def test_tf_message_has_the_type_hash_of_the_jazzy_type_store():
    # rosbags carries tf2_msgs/msg/TFMessage in its Jazzy type store: its hash is upstream's
    share = pathlib.Path(get_package_share_directory('tf2_msgs'))
    built = json.loads((share / 'msg' / 'TFMessage.json').read_text())['type_hashes'][0]
    assert built['type_name'] == 'tf2_msgs/msg/TFMessage'
    assert built['hash_string'] == get_typestore(Stores.ROS2_JAZZY).hash_rihs01(
        'tf2_msgs/msg/TFMessage')
