"""core.joint_state: fields read by name into the robot's joint order, checked."""
from array import array

import numpy as np
import pytest
from scara_runtime.messages.checks import InputError, NonFiniteInput
from scara_runtime.messages.joint_state import JointStateReader, read_setpoint

JOINTS = ('joint_1', 'joint_2', 'joint_3', 'joint_4')


def test_in_order_names_give_the_values_as_a_copy():
    reader = JointStateReader(JOINTS)
    position = array('d', [0.1, 0.2, 0.3, 0.4])  # how rclpy holds float64[]
    q, qd = reader.read(list(JOINTS), position)
    assert qd is None and q.tolist() == [0.1, 0.2, 0.3, 0.4]
    position[0] = 9.0  # a publisher reusing its message must not change what was read
    assert q[0] == 0.1


def test_permuted_names_are_put_in_joint_order():
    reader = JointStateReader(JOINTS)
    names = ['joint_3', 'joint_1', 'joint_4', 'joint_2']
    q, qd = reader.read(names, [3.0, 1.0, 4.0, 2.0], [30.0, 10.0, 40.0, 20.0])
    assert q.tolist() == [1.0, 2.0, 3.0, 4.0] and qd.tolist() == [10.0, 20.0, 30.0, 40.0]
    # the cached order is kept for the next message of the same names, and dropped for new
    assert reader.read(names, [3.0, 1.0, 4.0, 2.0])[0].tolist() == [1.0, 2.0, 3.0, 4.0]
    assert reader.read(list(JOINTS), [3.0, 1.0, 4.0, 2.0])[0].tolist() == [3.0, 1.0, 4.0, 2.0]


@pytest.mark.parametrize('bad', [float('nan'), float('inf'), -float('inf')])
def test_a_non_finite_value_is_refused_by_field(bad):
    reader = JointStateReader(JOINTS)
    with pytest.raises(NonFiniteInput, match='velocity'):
        reader.read(list(JOINTS), [0.0] * 4, [0.0, bad, 0.0, 0.0])
    with pytest.raises(NonFiniteInput, match='position'):
        reader.read(['joint_2', 'joint_1', 'joint_3', 'joint_4'], [0.0, 0.0, bad, 0.0])


def test_wrong_lengths_and_names_are_input_errors():
    reader = JointStateReader(JOINTS)
    with pytest.raises(InputError, match='3 values for 4 names'):
        reader.read(list(JOINTS), [0.0] * 3)
    with pytest.raises(InputError, match='missing'):
        reader.read(list(JOINTS[:3]), [0.0] * 3)
    with pytest.raises(InputError, match='twice'):
        reader.read(['joint_1', 'joint_1', 'joint_3', 'joint_4'], [0.0] * 4)


def test_a_setpoint_needs_all_three_fields():
    class Setpoint:
        name = list(JOINTS)
        position = np.array([0.1, 0.2, 0.3, 0.4])
        velocity = np.zeros(4)
        acceleration = array('d')

    with pytest.raises(InputError, match='acceleration has 0 values'):
        read_setpoint(JointStateReader(JOINTS), Setpoint())


def test_a_hosted_publishers_values_are_read_as_its_message_would_be():
    """read_values (runtime.intra_process.publish_values): the arrays themselves in joint
    order (handed over, not copied), permuted by name otherwise, and the message's errors
    for the same faults."""
    reader = JointStateReader(JOINTS)
    q, qd = np.array([0.1, 0.2, 0.3, 0.4]), np.array([1.0, 2.0, 3.0, 4.0])
    read_q, read_qd = reader.read_values(JOINTS, (q, qd), ('position', 'velocity'))
    assert read_q is q and read_qd is qd
    names = ('joint_3', 'joint_1', 'joint_4', 'joint_2')
    (permuted,) = reader.read_values(names, (np.array([3.0, 1.0, 4.0, 2.0]),), ('position',))
    assert permuted.tolist() == [1.0, 2.0, 3.0, 4.0]
    with pytest.raises(NonFiniteInput, match=r'velocity \[1.0, nan, 3.0, 4.0\] is not finite'):
        reader.read_values(JOINTS, (q, np.array([1.0, np.nan, 3.0, 4.0])),
                           ('position', 'velocity'))
    with pytest.raises(InputError, match='acceleration has 3 values for 4 names'):
        reader.read_values(JOINTS, (np.zeros(3),), ('acceleration',))
    with pytest.raises(InputError, match='missing'):
        reader.read_values(JOINTS[:3], (np.zeros(3),), ('position',))
