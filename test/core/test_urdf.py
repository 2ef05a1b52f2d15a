"""The generated URDF: not stale, and Pinocchio reads it into the same robot."""
import subprocess
import sys

import numpy as np
import pinocchio as pin
import pytest
from conftest import CONFIG, ROOT
from scara_description.core.description import load_description
from scara_dynamics.core.pinocchio_dynamics import PinocchioDynamics

URDF = ROOT / 'config' / 'scara.urdf'


def test_committed_urdf_is_not_stale():
    result = subprocess.run([sys.executable, 'scripts/generate_urdf.py', '--check'],
                            cwd=ROOT, capture_output=True, text=True)
    assert result.returncode == 0, result.stderr


def test_pinocchio_from_urdf_equals_pinocchio_from_description():
    robot = load_description(str(CONFIG))
    ours = PinocchioDynamics(robot)
    model = pin.buildModelFromUrdf(str(URDF))
    model.gravity.linear = np.array(robot.gravity)  # URDF carries no gravity
    data = model.createData()
    assert [model.names[i] for i in range(1, model.njoints)] == list(robot.joint_names)
    np.testing.assert_allclose(model.lowerPositionLimit, robot.lower)
    np.testing.assert_allclose(model.upperPositionLimit, robot.upper)
    np.testing.assert_allclose(model.effortLimit, robot.effort_limit)
    tool = model.getFrameId(robot.tool_frame)
    rng = np.random.default_rng(11)
    for _ in range(50):
        q = rng.uniform(robot.lower, robot.upper)
        qd, qdd = rng.uniform(-2, 2, 4), rng.uniform(-5, 5, 4)
        np.testing.assert_allclose(pin.rnea(model, data, q, qd, qdd),
                                   ours.inverse_dynamics(q, qd, qdd), atol=1e-10)
        m = pin.crba(model, data, q)
        np.testing.assert_allclose(np.triu(m) + np.triu(m, 1).T, ours.mass_matrix(q),
                                   atol=1e-10)
        pin.framesForwardKinematics(model, data, q)
        pin.framesForwardKinematics(ours.model, ours.data, q)
        np.testing.assert_allclose(data.oMf[tool].homogeneous,
                                   ours.data.oMf[ours.model.getFrameId(robot.tool_frame)]
                                   .homogeneous, atol=1e-12)


LINKS = ('base_link', 'link1', 'link2', 'link3', 'link4')


def _tree():
    import xml.etree.ElementTree as ElementTree

    return ElementTree.parse(URDF).getroot()


def test_every_link_draws_with_a_material_of_its_own():
    root = _tree()
    materials = []
    for link in root.iter('link'):
        if link.get('name') not in LINKS:
            continue
        visuals, collisions = link.findall('visual'), link.findall('collision')
        assert visuals and len(collisions) == len(visuals), link.get('name')
        materials.append({v.find('material').get('name') for v in visuals})
    assert len(materials) == 5 and all(len(m) == 1 for m in materials)
    assert len(set.union(*materials)) == 5  # distinct per link
    model = pin.buildModelFromUrdf(str(URDF))
    visual = pin.buildGeomFromUrdfString(model, URDF.read_text(), pin.GeometryType.VISUAL)
    assert visual.ngeoms == sum(len(link.findall('visual')) for link in root.iter('link'))


def test_each_visual_ends_where_the_next_joint_starts():
    root = _tree()
    joints = {j.find('parent').get('link'): j for j in root.iter('joint')}
    for name, axis in (('link2', 0), ('link3', 0)):  # beams along x to the next joint
        link = next(li for li in root.iter('link') if li.get('name') == name)
        beam = link.findall('visual')[-1]
        centre = [float(v) for v in beam.find('origin').get('xyz').split()]
        size = [float(v) for v in beam.find('geometry/box').get('size').split()]
        joint = [float(v) for v in joints[name].find('origin').get('xyz').split()]
        assert centre[axis] + size[axis] / 2 == pytest.approx(joint[axis], abs=1e-12)
        assert centre[2] == pytest.approx(joint[2], abs=1e-12)  # at the joint's height
    quill = next(li for li in root.iter('link') if li.get('name') == 'link4').find('visual')
    z = float(quill.find('origin').get('xyz').split()[2])
    length = float(quill.find('geometry/cylinder').get('length'))
    assert z + length / 2 == pytest.approx(0.0, abs=1e-12)  # the tip at tool0 (a4 = d4 = 0)


def test_yourdfpy_reads_the_frames_of_the_dh_table():
    import yourdfpy
    from scara_kinematics.core.dh import dh_chain, dh_transform
    from scara_kinematics.core.forward import forward
    from scara_kinematics.core.model import kinematic_model

    robot = load_description(str(CONFIG))
    urdf = yourdfpy.URDF.load(str(URDF), load_meshes=False)
    assert [j for j in urdf.actuated_joint_names] == list(robot.joint_names)
    rng = np.random.default_rng(5)
    for _ in range(50):
        q = rng.uniform(robot.lower, robot.upper)
        urdf.update_cfg(q)
        chain = dh_chain(robot, q)  # DH frames 1..4 in frame 0
        for k in range(4):
            # link k+1 is the frame of joint k+1; DH frame k+1 is it times the fixed part
            fixed = dh_transform(robot.dh_theta[k], robot.dh_d[k], robot.dh_a[k],
                                 robot.dh_alpha[k])
            link = urdf.get_transform(f'link{k + 1}', robot.base_frame)
            np.testing.assert_allclose(link @ fixed, chain[k], atol=1e-12)
        tool = urdf.get_transform(robot.tool_frame, robot.base_frame)
        pose = forward(kinematic_model(robot), q)
        np.testing.assert_allclose(tool[:3, 3], pose.position, atol=1e-12)
        np.testing.assert_allclose(tool[:3, :3], pose.rotation, atol=1e-12)


def other_arms():
    from test_scara_class import ARMS

    return ARMS[1:]


@pytest.mark.parametrize('name, robot, arrangement', other_arms(),
                         ids=[a[0] for a in other_arms()])
def test_another_arms_urdf_is_its_chain_to_pinocchio_and_yourdfpy(
        name, robot, arrangement, tmp_path):
    """The URDF of an RRPR (standard and modified DH) and a lift-first PRRR: Pinocchio reads
    it into the description's dynamics (the generated model, a second route), yourdfpy
    into its DH frames and tool, and every link draws something, each with a material."""
    import xml.etree.ElementTree as ElementTree

    import yourdfpy
    from scara_description.core.urdf import urdf_text
    from scara_dynamics.core.generated import GeneratedDynamics
    from scara_kinematics.core.dh import dh_chain
    from scara_description.core.robot_tree import dh_frame_on_link

    path = tmp_path / 'arm.urdf'
    path.write_text(urdf_text(robot))
    model = pin.buildModelFromUrdf(str(path))
    model.gravity.linear = np.array(robot.gravity)
    data = model.createData()
    generated = GeneratedDynamics(robot)
    urdf = yourdfpy.URDF.load(str(path), load_meshes=False)
    rng = np.random.default_rng(6)
    for _ in range(30):
        q = rng.uniform(robot.lower, robot.upper)
        qd, qdd = rng.uniform(-2, 2, 4), rng.uniform(-5, 5, 4)
        np.testing.assert_allclose(pin.rnea(model, data, q, qd, qdd),
                                   generated.inverse_dynamics(q, qd, qdd), atol=1e-9)
        urdf.update_cfg(q)
        chain = dh_chain(robot, q)
        for k in range(4):
            link = urdf.get_transform(f'link{k + 1}', robot.base_frame)
            np.testing.assert_allclose(link @ dh_frame_on_link(robot, k), chain[k],
                                       atol=1e-12)
        tool = urdf.get_transform(robot.tool_frame, robot.base_frame)
        np.testing.assert_allclose(tool, chain[-1], atol=1e-12)
    root = ElementTree.fromstring(path.read_text())
    for link in root.findall('link')[:5]:
        visuals = link.findall('visual')
        assert visuals and all(v.find('material') is not None for v in visuals), \
            link.get('name')
