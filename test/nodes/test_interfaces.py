"""Every scara_interfaces type round-trips through rclpy.serialization."""
import math

import pytest
from rclpy.serialization import deserialize_message, serialize_message
from scara_interfaces import msg, srv


def _filled(cls):
    """An instance with every field set to a non-default value of its type."""
    instance = cls()
    for name, kind in cls.get_fields_and_field_types().items():
        if kind == 'string':
            value = f'{name}-x'
        elif kind == 'boolean':
            value = True
        elif kind in ('float64', 'double'):
            value = math.pi
        elif kind in ('uint32', 'int32', 'uint8'):
            value = 3
        elif kind == 'sequence<double>':
            value = [1.5, -2.25, 1e-300]
        elif kind == 'sequence<string>':
            value = ['a', 'bc']
        elif kind == 'sequence<boolean>':
            value = [True, False, True]
        elif kind == 'std_msgs/Header':
            value = getattr(instance, name)
            value.frame_id = 'base_link'
            value.stamp.sec, value.stamp.nanosec = 12, 345
        elif kind == 'geometry_msgs/PoseStamped':
            value = getattr(instance, name)
            value.header.frame_id = 'base_link'
            value.pose.position.x = 0.5
            value.pose.orientation.w = 1.0
        elif kind == 'geometry_msgs/Pose':
            value = getattr(instance, name)
            value.position.z = 0.25
            value.orientation.w = 1.0
        elif kind.startswith('sequence<'):
            package, _, inner = kind[len('sequence<'):-1].rpartition('/')
            module = __import__(f'{package}.msg', fromlist=[inner])
            element = getattr(module, inner)
            value = [_filled(element), _filled(element)]
        else:
            raise AssertionError(f'{cls.__name__}.{name}: no filler for {kind}')
        setattr(instance, name, value)
    return instance


TYPES = [msg.JointSolution, msg.JacobianStamped, msg.JointSetpoint, msg.ControllerState]
for service in (srv.ComputeFK, srv.ComputeIK, srv.ComputeJacobian, srv.ComputeDynamics):
    TYPES += [service.Request, service.Response]


@pytest.mark.parametrize('cls', TYPES, ids=[t.__qualname__ for t in TYPES])
def test_round_trip(cls):
    original = _filled(cls)
    assert original != cls()
    assert deserialize_message(serialize_message(original), cls) == original


def test_ik_error_codes_are_moveits():
    # moveit_msgs/MoveItErrorCodes: SUCCESS=1, FAILURE=99999, INVALID_GOAL_CONSTRAINTS=-16,
    # INVALID_ROBOT_STATE=-17, NO_IK_SOLUTION=-31
    response = srv.ComputeIK.Response
    assert (response.SUCCESS, response.FAILURE, response.INVALID_GOAL_CONSTRAINTS,
            response.INVALID_ROBOT_STATE, response.NO_IK_SOLUTION) == (1, 99999, -16, -17, -31)


def test_documented_fields_exist():
    # DESIGN §3: the fields other programs rely on.
    expected = {
        srv.ComputeFK.Request: ['positions'],
        srv.ComputeFK.Response: ['success', 'message', 'pose', 'frames', 'tool_angle'],
        srv.ComputeIK.Request: ['pose', 'seed_positions', 'ignore_limits'],
        srv.ComputeIK.Response: ['success', 'message', 'positions', 'solutions',
                                 'error_code'],
        srv.ComputeJacobian.Response: ['success', 'message', 'rows', 'cols', 'data',
                                       'manipulability'],
        srv.ComputeDynamics.Request: ['positions', 'velocities', 'accelerations', 'backend'],
        srv.ComputeDynamics.Response: ['success', 'message', 'effort', 'mass_matrix',
                                       'coriolis', 'gravity'],
        msg.JacobianStamped: ['header', 'joint_names', 'rows', 'cols', 'data',
                              'manipulability', 'near_singular'],
        msg.JointSetpoint: ['header', 'name', 'position', 'velocity', 'acceleration'],
        msg.JointSolution: ['positions', 'within_limits'],
    }
    for cls, fields in expected.items():
        missing = set(fields) - set(cls.get_fields_and_field_types())
        assert not missing, f'{cls.__name__} lacks {missing}'
