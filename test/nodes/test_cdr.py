"""runtime.cdr writes exactly the bytes rmw writes when rclpy publishes a message object,
and runtime.cdr_reader reads rmw's bytes into the message rclpy's own take gives.

The reference is not serialize_message (stray bytes here, DESIGN §4): each random
message is published by rclpy over Fast DDS and taken by a raw subscription, and
those bytes must equal ours, all of them (padding included: rmw zeroes it). A
second reader, rosbags' own CDR deserializer, must read ours back field by field.
"""
import math
import random
import time

import numpy as np
import pytest

pytestmark = pytest.mark.ros


def _names(rng):
    alphabet = 'abcxyz_0123456789é'
    return [''.join(rng.choice(alphabet) for _ in range(rng.randrange(0, 9)))
            for _ in range(rng.randrange(0, 6))]


def _floats(rng, n=None):
    n = rng.randrange(0, 8) if n is None else n
    special = [0.0, -0.0, math.inf, -math.inf, 1e-310, 1.7e308]
    return [rng.choice(special) if rng.random() < 0.1 else rng.uniform(-1e3, 1e3)
            for _ in range(n)]


def _header(msg, rng):
    msg.header.stamp.sec = rng.randrange(-2**31, 2**31)
    msg.header.stamp.nanosec = rng.randrange(0, 10**9)
    msg.header.frame_id = rng.choice(['', 'world', 'link_4', 'ü'])
    return msg


def _joint_state(rng):
    from sensor_msgs.msg import JointState

    msg = _header(JointState(), rng)
    msg.name, msg.position, msg.velocity, msg.effort = (
        _names(rng), _floats(rng), _floats(rng), _floats(rng))
    return msg


def _joint_setpoint(rng):
    from scara_interfaces.msg import JointSetpoint

    msg = _header(JointSetpoint(), rng)
    msg.name, msg.position, msg.velocity, msg.acceleration = (
        _names(rng), _floats(rng), _floats(rng), _floats(rng))
    return msg


def _multi_array(rng):
    from std_msgs.msg import Float64MultiArray, MultiArrayDimension

    msg = Float64MultiArray()
    msg.layout.dim = [MultiArrayDimension(label=rng.choice(['', 'rows', 'joint']),
                                          size=rng.randrange(0, 2**32),
                                          stride=rng.randrange(0, 2**32))
                      for _ in range(rng.randrange(0, 3))]
    msg.layout.data_offset = rng.randrange(0, 2**32)
    msg.data = np.array(_floats(rng))  # numpy, as a node may hand it
    return msg


def _controller_state(rng):
    from scara_interfaces.msg import ControllerState

    msg = _header(ControllerState(), rng)
    msg.mode = rng.randrange(0, 256)
    msg.joint_names = _names(rng)
    for field in ('reference', 'reference_velocity', 'reference_acceleration', 'error',
                  'error_rate', 'feedforward_effort', 'feedback_effort', 'commanded_effort'):
        setattr(msg, field, _floats(rng))
    msg.saturated = [rng.random() < 0.5 for _ in range(rng.randrange(0, 6))]
    return msg


def _jacobian(rng):
    from scara_interfaces.msg import JacobianStamped

    msg = _header(JacobianStamped(), rng)
    msg.joint_names = _names(rng)
    msg.rows, msg.cols = rng.randrange(0, 2**32), rng.randrange(0, 2**32)
    msg.data, msg.data_dot = _floats(rng, 24), _floats(rng)
    msg.manipulability = rng.uniform(-1.0, 1.0)
    msg.near_singular = rng.random() < 0.5
    return msg


def _tf(rng):
    from geometry_msgs.msg import TransformStamped
    from tf2_msgs.msg import TFMessage

    msg = TFMessage()
    for _ in range(rng.randrange(0, 4)):
        t = _header(TransformStamped(), rng)
        t.child_frame_id = rng.choice(['link_1', 'tool0', ''])
        t.transform.translation.x, t.transform.translation.y, t.transform.translation.z = \
            _floats(rng, 3)
        t.transform.rotation.w = rng.uniform(-1, 1)
        msg.transforms.append(t)
    return msg


def _imu(rng):  # fixed-size arrays (float64[9]) and nested messages
    from sensor_msgs.msg import Imu

    msg = _header(Imu(), rng)
    msg.orientation.x = rng.uniform(-1, 1)
    msg.orientation_covariance = np.array(_floats(rng, 9))
    msg.angular_velocity.z = rng.uniform(-5, 5)
    msg.linear_acceleration_covariance = np.array(_floats(rng, 9))
    return msg


MAKERS = [_joint_state, _joint_setpoint, _multi_array, _controller_state, _jacobian, _tf,
          _imu]


def _clock(rng):
    from rosgraph_msgs.msg import Clock

    msg = Clock()
    msg.clock.sec, msg.clock.nanosec = rng.randrange(-2**31, 2**31), rng.randrange(0, 10**9)
    return msg


def _trajectory(rng):  # a sequence of messages with sequences and a Duration each
    from builtin_interfaces.msg import Duration
    from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

    msg = _header(JointTrajectory(), rng)
    msg.joint_names = _names(rng)
    for _ in range(rng.randrange(0, 4)):
        msg.points.append(JointTrajectoryPoint(
            positions=_floats(rng), velocities=_floats(rng), accelerations=_floats(rng),
            effort=_floats(rng), time_from_start=Duration(sec=rng.randrange(0, 100),
                                                          nanosec=rng.randrange(0, 10**9))))
    return msg


def _rmw_bytes(node, executor, messages):
    """What a raw subscription takes when rclpy publishes each of ``messages``."""
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    qos = QoSProfile(depth=len(messages) + 1, reliability=ReliabilityPolicy.RELIABLE)
    msg_type = type(messages[0])
    topic = f'/cdr_test/{msg_type.__name__.lower()}'
    got = []
    sub = node.create_subscription(msg_type, topic, got.append, qos, raw=True)
    pub = node.create_publisher(msg_type, topic, qos)
    try:
        deadline = time.monotonic() + 20
        while pub.get_subscription_count() == 0 and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        for msg in messages:
            pub.publish(msg)
        while len(got) < len(messages) and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
    finally:
        node.destroy_publisher(pub)
        node.destroy_subscription(sub)
    assert len(got) == len(messages), f'{topic}: {len(got)} of {len(messages)} came back'
    return got


@pytest.mark.parametrize('make', MAKERS, ids=lambda m: m.__name__.strip('_'))
def test_the_bytes_are_rmws_own(ros_client, make):
    from scara_runtime.cdr import encoder

    node, executor = ros_client
    rng = random.Random(hash(make.__name__) % 2**32)
    messages = [make(rng) for _ in range(60)]
    encode = encoder(type(messages[0]))
    for k, (theirs, msg) in enumerate(zip(_rmw_bytes(node, executor, messages), messages)):
        ours = encode(msg)
        assert ours == theirs, f'message {k}: {ours.hex()} != {theirs.hex()}'


def _stream(make, rng, count=80):
    """A stream's messages: one shape (the first message's strings and lengths), new
    numbers and stamps each time, and now and then another frame or name (a new shape
    that the encoder must see: its packer of the old shape would write the old strings)."""
    import copy

    first = make(rng)
    messages = []
    for k in range(count):
        msg = copy.deepcopy(first)
        for field, kind in msg.get_fields_and_field_types().items():
            value = getattr(msg, field)
            if kind.startswith('sequence<double') and len(value):
                setattr(msg, field, _floats(rng, len(value)))
        if hasattr(msg, 'header'):
            msg.header.stamp.sec = rng.randrange(0, 2**31)
            msg.header.stamp.nanosec = rng.randrange(0, 10**9)
            if k % 10 == 9:
                msg.header.frame_id = 'changed'
        if k % 15 == 14 and hasattr(msg, 'name') and msg.name:
            msg.name = ['renamed'] + list(msg.name[1:])
        messages.append(msg)
    return messages


@pytest.mark.parametrize('make', [_joint_state, _joint_setpoint, _controller_state,
                                  _multi_array], ids=lambda m: m.__name__.strip('_'))
def test_a_streams_bytes_are_rmws_own(ros_client, make):
    """The same over a stream: its shape's packer serves most messages, a change of shape
    makes a new one, and every message is still rmw's bytes."""
    from scara_runtime.cdr import encoder

    node, executor = ros_client
    messages = _stream(make, random.Random(hash(make.__name__) % 2**32 + 1))
    encode = encoder(type(messages[0]))
    for k, (theirs, msg) in enumerate(zip(_rmw_bytes(node, executor, messages), messages)):
        ours = encode(msg)
        assert ours == theirs, f'message {k}: {ours.hex()} != {theirs.hex()}'
    shapes = encode.__self__
    assert shapes.hits > len(messages) // 2, 'the shape packer served too few messages'


def _same(a, b, path='msg'):
    """rosbags' dataclass ``a`` equals rclpy's message ``b``, field by field."""
    if hasattr(b, 'get_fields_and_field_types'):
        for field in b.get_fields_and_field_types():
            _same(getattr(a, field), getattr(b, field), f'{path}.{field}')
    elif isinstance(b, str):
        assert a == b, path
    elif hasattr(b, '__len__') and not isinstance(b, bytes):
        assert len(a) == len(b), path
        for k, (x, y) in enumerate(zip(a, b)):
            _same(x, y, f'{path}[{k}]')
    else:
        assert a == b or (a != a and b != b), f'{path}: {a!r} != {b!r}'


@pytest.mark.parametrize('make', MAKERS, ids=lambda m: m.__name__.strip('_'))
def test_a_second_reader_reads_the_fields_back(make):
    from rosbags.typesys import Stores, get_typestore
    from scara_runtime.cdr import encode

    store = get_typestore(Stores.ROS2_JAZZY)
    if make in (_joint_setpoint, _controller_state, _jacobian):
        from rosbags.typesys import get_types_from_msg

        from conftest import ROOT
        msg_dir = ROOT / 'ros2_ws' / 'src' / 'scara_interfaces' / 'msg'
        for name in ('JointSetpoint', 'ControllerState', 'JacobianStamped'):
            store.register(get_types_from_msg((msg_dir / f'{name}.msg').read_text(),
                                              f'scara_interfaces/msg/{name}'))
    rng = random.Random(7)
    for _ in range(30):
        msg = make(rng)
        kind = f'{type(msg).__module__.split(".")[0]}/msg/{type(msg).__name__}'
        _same(store.deserialize_cdr(encode(msg), kind), msg)


def test_a_type_with_an_unsupported_field_is_refused_by_name():
    from scara_runtime.cdr import _field

    with pytest.raises(ValueError, match='wstring'):
        _field('msg.text', 'wstring', 0, {})


READ = [_joint_state, _joint_setpoint, _multi_array, _controller_state, _jacobian, _tf,
        _clock, _trajectory]


@pytest.mark.parametrize('make', READ, ids=lambda m: m.__name__.strip('_'))
def test_the_reader_gives_what_rclpys_take_gives(ros_client, make):
    """rmw's bytes of random messages, read by runtime.cdr_reader: equal to rclpy's own
    deserialization of the same bytes and to the message published, with rclpy's kinds
    of values (array.array for numbers, str, the nested classes)."""
    import array

    from rclpy.serialization import deserialize_message
    from scara_runtime.cdr_reader import reader

    node, executor = ros_client
    rng = random.Random(hash(make.__name__) % 2**32 + 2)
    messages = [make(rng) for _ in range(40)]
    msg_type = type(messages[0])
    read = reader(msg_type)
    assert read is not None
    for k, (data, msg) in enumerate(zip(_rmw_bytes(node, executor, messages), messages)):
        ours, theirs = read(data), deserialize_message(data, msg_type)
        assert type(ours) is msg_type and ours == theirs == msg, (k, ours, theirs)
        for field in msg_type.get_fields_and_field_types():
            mine, rclpys = getattr(ours, field), getattr(theirs, field)
            assert type(mine) is type(rclpys), (field, type(mine), type(rclpys))
            if isinstance(mine, array.array):
                assert mine.typecode == rclpys.typecode
            setattr(ours, field, rclpys)  # its setters work as on rclpy's message


def test_the_reader_leaves_to_rclpy_what_it_does_not_read():
    """Fixed-size arrays (numpy in rclpy) and octet fields: no reader, rclpy's take."""
    from diagnostic_msgs.msg import DiagnosticArray
    from scara_runtime.cdr_reader import reader
    from sensor_msgs.msg import Imu

    assert reader(Imu) is None and reader(DiagnosticArray) is None


def test_the_two_hosts_reader_takes_a_controller_states_stamp_from_rmws_bytes(ros_client):
    """scara_testing.two_hosts reads only the stamp of each bagged controller_state, by
    hand from its CDR: the stamp rclpy reads from rmw's own bytes of random messages."""
    from rclpy.serialization import deserialize_message
    from scara_interfaces.msg import ControllerState
    from scara_testing.two_hosts import _stamp_only, stamp_ns

    node, executor = ros_client
    rng = random.Random(11)
    messages = [_controller_state(rng) for _ in range(40)]
    for data, msg in zip(_rmw_bytes(node, executor, messages), messages):
        assert stamp_ns(_stamp_only(data)) == stamp_ns(deserialize_message(
            data, ControllerState)) == stamp_ns(msg)
