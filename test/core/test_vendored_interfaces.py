"""The interface packages the workspace carries for the pip runtime have upstream's type
hashes: each RIHS01 hash that rosidl wrote for the built package equals the one rosbags
computes, by its own implementation, from the field definitions of the Jazzy releases
written out here: control_msgs' (ros-controls/control_msgs, branch jazzy, 5.x) and
rosbag2_interfaces' (ros2/rosbag2, branch jazzy, 0.26.x)."""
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


#: rosbag2_interfaces' services (request, response), Jazzy; the player serves eight
ROSBAG2_SERVICES = {
    'Burst': ('uint64 num_messages\n', 'uint64 actually_burst\n'),
    'GetRate': ('', 'float64 rate\n'),
    'IsPaused': ('', 'bool paused\n'),
    'Pause': ('', ''),
    'Play': ('builtin_interfaces/Time start_offset\n'
             'builtin_interfaces/Duration playback_duration\n'
             'builtin_interfaces/Time playback_until_timestamp\n', 'bool success\n'),
    'PlayNext': ('', 'bool success\n'),
    'Resume': ('', ''),
    'Seek': ('builtin_interfaces/Time time\n', 'bool success\n'),
    'SetRate': ('float64 rate\n', 'bool success\n'),
    'Snapshot': ('', 'bool success\n'),
    'SplitBagfile': ('', ''),
    'Stop': ('', ''),
    'TogglePaused': ('', ''),
}
#: service_msgs' (Jazzy). A .msg ``char`` is rosidl's uint8 (ROS 2's msg-to-IDL mapping),
#: which rosbags' store keeps as char (another hash): written here as rosidl reads it.
SERVICE_EVENT_INFO = ('uint8 REQUEST_SENT = 0\nuint8 REQUEST_RECEIVED = 1\n'
                      'uint8 RESPONSE_SENT = 2\nuint8 RESPONSE_RECEIVED = 3\n'
                      'uint8 event_type\nbuiltin_interfaces/Time stamp\n'
                      'uint8[16] client_gid\nint64 sequence_number\n')


def _service_types(name: str, request: str, response: str) -> dict:
    """rosbags' definitions of a service as REP 2011 describes it: the type holds its
    request, response and event messages; the event, the info and at most one of each."""
    base = f'rosbag2_interfaces/srv/{name}'
    types = {}
    for text, type_name in (
            (request, f'{base}_Request'), (response, f'{base}_Response'),
            (f'service_msgs/ServiceEventInfo info\n{base}_Request[<=1] request\n'
             f'{base}_Response[<=1] response\n', f'{base}_Event'),
            (f'{base}_Request request_message\n{base}_Response response_message\n'
             f'{base}_Event event_message\n', base)):
        types.update(get_types_from_msg(text, type_name))

    def named(value):  # rosbags files "pkg/srv/X" under pkg/srv/msg/X: put it back
        if isinstance(value, str):
            return value.replace('/srv/msg/', '/srv/')
        if isinstance(value, (list, tuple)):
            return type(value)(named(v) for v in value)
        return value
    return {named(key): named(value) for key, value in types.items()}


@pytest.mark.parametrize('name', list(ROSBAG2_SERVICES))
def test_rosbag2_interfaces_services_have_upstreams_type_hashes(name):
    share = pathlib.Path(get_package_share_directory('rosbag2_interfaces'))
    built = {entry['type_name']: entry['hash_string'] for entry in
             json.loads((share / 'srv' / f'{name}.json').read_text())['type_hashes']}
    jazzy = get_typestore(Stores.ROS2_JAZZY)
    store = get_typestore(Stores.EMPTY)  # Jazzy's builtin_interfaces, the info as above
    store.register({name: definition for name, definition in jazzy.fielddefs.items()
                    if name.startswith('builtin_interfaces/')})
    store.register(get_types_from_msg(SERVICE_EVENT_INFO, 'service_msgs/msg/ServiceEventInfo'))
    store.register(_service_types(name, *ROSBAG2_SERVICES[name]))
    base = f'rosbag2_interfaces/srv/{name}'
    for type_name in (base, f'{base}_Request', f'{base}_Response', f'{base}_Event'):
        assert built[type_name] == store.hash_rihs01(type_name), type_name


@pytest.mark.parametrize('name', ['ReadSplitEvent', 'WriteSplitEvent'])
def test_rosbag2_interfaces_messages_have_the_type_hash_of_the_jazzy_type_store(name):
    share = pathlib.Path(get_package_share_directory('rosbag2_interfaces'))
    built = json.loads((share / 'msg' / f'{name}.json').read_text())['type_hashes'][0]
    assert built['hash_string'] == get_typestore(Stores.ROS2_JAZZY).hash_rihs01(
        f'rosbag2_interfaces/msg/{name}')
