"""The arm presets of config/arms (issue 35; no ROS): each loads over config/scara.yaml
into the arm it says it is, says where its numbers come from, and every reference profile
with its settings can be followed; the Cobra 600 is its published table (FK by hand), and
its table in modified DH is the same arm (the FK and the dynamics of the two conventions,
two routes, equal)."""
import math

import numpy as np
import pytest
from conftest import CONFIG, ROOT
from scara_control.core.profiles import PROFILES, checked_profile
from scara_description.arms import UnknownArm, arm_file, arm_names
from scara_description.core.description import load_description, parameters_from_yaml
from scara_description.core.scara_class import classify
from scara_dynamics.core.backends import make_dynamics
from scara_kinematics.core.forward import forward
from scara_kinematics.core.model import kinematic_model

ARMS = ROOT / 'config' / 'arms'
ARRANGEMENT = {'seed': 'PRRL', 'cobra600': 'RRLR', 'cobra600_modified': 'RRLR',
               'lift_first_prrr': 'LRRR'}


def preset(name):
    return load_description(str(CONFIG), arm_file(name, ARMS))


def test_the_presets_are_the_four_arms_and_an_unknown_name_lists_them():
    assert arm_names(ARMS) == sorted(ARRANGEMENT)
    with pytest.raises(UnknownArm, match="'epson': no such arm preset .*cobra600, "):
        arm_file('epson', ARMS)


@pytest.mark.parametrize('name', sorted(ARRANGEMENT))
def test_each_preset_is_the_arm_it_says_and_says_where_its_numbers_come_from(name):
    robot = preset(name)
    place = classify(robot.joint_types, robot.dh_convention, robot.dh_a, robot.dh_d,
                     robot.dh_alpha, robot.dh_theta)
    assert place.arrangement == ARRANGEMENT[name]
    text = (ARMS / f'{name}.yaml').read_text()
    assert 'come from' in text or name == 'seed' and 'report' in text


def test_the_seed_preset_is_the_default_arm():
    assert preset('seed').to_parameters() == load_description(str(CONFIG)).to_parameters()


def test_the_cobra_600_is_its_published_table():
    robot = preset('cobra600')
    # by hand from d1 = 0.387, a1 = 0.325, a2 = 0.275, alpha2 = pi (the quill points down):
    # x = a1 c1 + a2 c12, y = a1 s1 + a2 s12, z = d1 - q3, the tool turned by q1 + q2 - q4
    q = np.array([0.3, 0.5, 0.1, 0.2])
    tool = forward(kinematic_model(robot), q)
    np.testing.assert_allclose(tool.position, [0.325 * math.cos(0.3) + 0.275 * math.cos(0.8),
                                               0.325 * math.sin(0.3) + 0.275 * math.sin(0.8),
                                               0.387 - 0.1], atol=1e-12)
    assert tool.gamma == pytest.approx(0.3 + 0.5 - 0.2, abs=1e-12)
    np.testing.assert_allclose(tool.rotation[:, 2], [0.0, 0.0, -1.0], atol=1e-12)
    np.testing.assert_allclose(np.degrees(robot.upper[:2]), [50.0, 88.0])
    assert (robot.lower[2], robot.upper[2]) == (0.0, 0.21)


def test_the_cobra_in_modified_dh_is_the_same_arm():
    standard, modified = preset('cobra600'), preset('cobra600_modified')
    assert modified.dh_convention == 'modified'
    a, b = kinematic_model(standard), kinematic_model(modified)
    da, db = make_dynamics(standard), make_dynamics(modified)
    rng = np.random.default_rng(600)
    for _ in range(30):
        q = rng.uniform(standard.lower, standard.upper)
        qd, qdd = rng.uniform(-2, 2, 4), rng.uniform(-5, 5, 4)
        ta, tb = forward(a, q), forward(b, q)
        np.testing.assert_allclose(tb.position, ta.position, atol=1e-12)
        np.testing.assert_allclose(tb.rotation, ta.rotation, atol=1e-12)
        np.testing.assert_allclose(db.inverse_dynamics(q, qd, qdd),
                                   da.inverse_dynamics(q, qd, qdd), atol=1e-9)


def reference_options(name):
    """The reference generator's settings of the preset (its /** block), as make_profile
    takes them."""
    params = parameters_from_yaml(str(CONFIG))
    params.update(parameters_from_yaml(arm_file(name, ARMS)))
    options = {}
    for key, option in (('sine.amplitude', 'amplitude'), ('excitation.acceleration',
                                                          'acceleration')):
        if key in params:
            options[option] = params[key]
    return params, options


@pytest.mark.parametrize('name', sorted(set(ARRANGEMENT) - {'seed'}))
@pytest.mark.parametrize('profile', PROFILES)
def test_every_profile_of_the_reference_can_be_followed_on_each_preset(name, profile):
    robot = preset(name)
    params, options = reference_options(name)
    if profile in ('quintic', 'cartesian'):
        options['waypoints'] = params[f'{profile}.waypoints']
        options['durations'] = [2.0, 2.0]  # the reference's default
    checked_profile(profile, robot, 1e-3, **options)  # ProfileError if it could not


@pytest.mark.parametrize('name', sorted(set(ARRANGEMENT) - {'seed'}))
def test_each_presets_generated_model_on_a_hidden_inertial_set(name):
    """The preset's chain with a hidden random inertial set (boxes of random size, mass
    and turn, gravity anywhere): its generated model is Pinocchio's RNEA, its gravity the
    gradient of the potential energy and its kinetic energy the links' own (finite
    differences of the DH chain, test_generated_dynamics), and the controller's law gives
    one torque with each backend."""
    import pinocchio as pin
    from scara_control.core.control_law import ComputedTorqueLaw, critically_damped
    from scara_dynamics.core.generated import GeneratedDynamics
    from scara_kinematics.core.pinocchio_model import build_pinocchio_model
    from test_dynamics import random_robot
    from test_generated_dynamics import close, kinetic, potential

    rng = np.random.default_rng(sum(map(ord, name)))
    robot = random_robot(rng, preset(name))
    generated = GeneratedDynamics(robot)
    model = build_pinocchio_model(robot)
    data = model.createData()
    kp, kd = critically_damped(20.0)
    laws = {backend: ComputedTorqueLaw(make_dynamics(robot, backend), kp, kd,
                                       robot.effort_limit * 100)
            for backend in ('closed_form', 'generated', 'pinocchio')}
    h = 1e-6
    for _ in range(15):
        q = rng.uniform(robot.lower, robot.upper)
        qd, qdd = rng.uniform(-2, 2, 4), rng.uniform(-5, 5, 4)
        close(generated.inverse_dynamics(q, qd, qdd), pin.rnea(model, data, q, qd, qdd))
        gradient = [(potential(robot, q + h * e) - potential(robot, q - h * e)) / (2 * h)
                    for e in np.eye(4)]
        close(generated.gravity(q), gradient, rel=1e-7)
        assert math.isclose(generated.kinetic_energy(q, qd), kinetic(robot, q, qd),
                            rel_tol=1e-7)
        reference = q + rng.uniform(-0.01, 0.01, 4)
        efforts = [law.compute(q, qd, reference, qd, qdd).commanded for law in laws.values()]
        for effort in efforts[1:]:
            close(effort, efforts[0])
