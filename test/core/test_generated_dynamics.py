"""The generated Euler-Lagrange model (scara_dynamics.core.generated; no ROS): on the seed
it is the hand-derived closed form; on other arms of the class (an RRPR in standard and in
modified DH, a lift-first PRRR), with hidden random inertial sets and gravity, it is
Pinocchio's CRBA, RNEA and gravity, and the gradient of the potential energy and the
kinetic energy of the links' own motion, both by finite differences of the DH chain."""
import math

import numpy as np
import pinocchio as pin
import pytest
from scara_dynamics.core.closed_form import ClosedFormDynamics
from scara_dynamics.core.generated import GeneratedDynamics
from scara_kinematics.core.dh import dh_chain
from scara_kinematics.core.pinocchio_model import build_pinocchio_model
from test_dynamics import random_robot, random_state
from test_scara_class import ARMS

OTHERS = ARMS[1:]


def state(robot, rng):
    q = rng.uniform(robot.lower, robot.upper)
    return q, rng.uniform(-3, 3, size=4), rng.uniform(-10, 10, size=4)


def close(a, b, rel=1e-9):
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    scale = max(1.0, float(np.max(np.abs(b))))
    assert np.max(np.abs(a - b)) <= rel * scale, f'\ngenerated:\n{a}\nexpected:\n{b}'


@pytest.mark.parametrize('trial', range(3))
def test_on_the_seed_it_is_the_hand_derived_closed_form(trial):
    rng = np.random.default_rng(350 + trial)
    robot = random_robot(rng)
    generated, closed = GeneratedDynamics(robot), ClosedFormDynamics(robot)
    for _ in range(30):
        q, qd, qdd = random_state(rng)
        close(generated.mass_matrix(q), closed.mass_matrix(q))
        close(generated.coriolis(q, qd), closed.coriolis(q, qd))
        close(generated.gravity(q), closed.gravity(q))
        close(generated.inverse_dynamics(q, qd, qdd), closed.inverse_dynamics(q, qd, qdd))


@pytest.mark.parametrize('name, base, arrangement', OTHERS, ids=[a[0] for a in OTHERS])
def test_on_another_arm_it_is_pinocchios(name, base, arrangement):
    rng = np.random.default_rng(sum(map(ord, name)))  # (str hash is salted per process)
    robot = random_robot(rng, base)
    generated = GeneratedDynamics(robot)
    model = build_pinocchio_model(robot)
    data = model.createData()
    for _ in range(30):
        q, qd, qdd = state(robot, rng)
        close(generated.mass_matrix(q), pin.crba(model, data, q))
        close(generated.gravity(q), pin.computeGeneralizedGravity(model, data, q))
        close(generated.inverse_dynamics(q, qd, qdd), pin.rnea(model, data, q, qd, qdd))
        close(generated.forward_dynamics(q, qd, generated.inverse_dynamics(q, qd, qdd)), qdd,
              rel=1e-8)


def potential(robot, q):
    """V = -sum m_k g . c_k, the centres of mass from the DH chain."""
    return -sum(robot.mass[k] * float(robot.gravity @ (t[:3, :3] @ robot.com[k] + t[:3, 3]))
                for k, t in enumerate(dh_chain(robot, q)))


def kinetic(robot, q, qd, h=1e-6):
    """T = sum 1/2 m |c_k'|^2 + 1/2 w^T (R I R^T) w, each link's velocity and spin by a
    central difference of the chain along qd."""
    ahead, behind, now = dh_chain(robot, q + h * qd), dh_chain(robot, q - h * qd), \
        dh_chain(robot, q)
    total = 0.0
    for k in range(4):
        def centre(t, k=k):
            return t[:3, :3] @ robot.com[k] + t[:3, 3]
        velocity = (centre(ahead[k]) - centre(behind[k])) / (2 * h)
        spin = (ahead[k][:3, :3] - behind[k][:3, :3]) / (2 * h) @ now[k][:3, :3].T
        omega = np.array([spin[2, 1], spin[0, 2], spin[1, 0]])
        inertia = now[k][:3, :3] @ robot.inertia[k] @ now[k][:3, :3].T
        total += 0.5 * robot.mass[k] * velocity @ velocity + 0.5 * omega @ inertia @ omega
    return total


@pytest.mark.parametrize('name, base, arrangement', ARMS, ids=[a[0] for a in ARMS])
def test_gravity_and_mass_are_the_energies_derivatives(name, base, arrangement):
    rng = np.random.default_rng(len(name) + 7)
    robot = random_robot(rng, base) if arrangement != 'PRRL' else random_robot(rng)
    generated = GeneratedDynamics(robot)
    h = 1e-6
    for _ in range(20):
        q, qd, _ = state(robot, rng)
        gradient = [(potential(robot, q + h * e) - potential(robot, q - h * e)) / (2 * h)
                    for e in np.eye(4)]
        close(generated.gravity(q), gradient, rel=1e-7)
        assert math.isclose(generated.kinetic_energy(q, qd), kinetic(robot, q, qd),
                            rel_tol=1e-7)


def test_a_description_of_the_same_arm_shares_the_compiled_model():
    robot = OTHERS[0][1]
    first = GeneratedDynamics(robot)
    again = GeneratedDynamics(robot.replace(**{'limits.effort': [9.0, 9.0, 9.0, 9.0]}))
    assert first._mass is again._mass  # limits are not in the model: compiled once
    other = GeneratedDynamics(robot.replace(**{'links.mass': [1.0, 2.0, 3.0, 4.0]}))
    assert other._mass is not first._mass  # the inertial set is


@pytest.mark.parametrize('name, base, arrangement', ARMS, ids=[a[0] for a in ARMS])
def test_the_laws_fused_products_are_m_qdd_plus_bias_and_m_v(name, base, arrangement):
    """law_terms (what the controller calls on floats) against Pinocchio's RNEA and CRBA."""
    rng = np.random.default_rng(len(name) + 70)
    robot = random_robot(rng, base) if arrangement != 'PRRL' else random_robot(rng)
    generated = GeneratedDynamics(robot)
    model = build_pinocchio_model(robot)
    data = model.createData()
    for _ in range(20):
        q, qd, qdd = state(robot, rng)
        v = rng.normal(size=4)
        feedforward, feedback = generated.law_terms(list(q), list(qd), list(qdd), list(v))
        close(feedforward, pin.rnea(model, data, q, qd, qdd))
        close(feedback, pin.crba(model, data, q) @ v)


def test_the_closed_form_backend_of_another_arm_is_its_generated_model():
    from scara_dynamics.core.backends import make_dynamics

    assert isinstance(make_dynamics(ARMS[0][1], 'closed_form'), ClosedFormDynamics)
    for name, robot, _ in OTHERS:
        assert isinstance(make_dynamics(robot, 'closed_form'), GeneratedDynamics), name


def test_a_second_process_reads_the_printed_model_from_the_disk_cache(tmp_path):
    """The first start derives (sympy) and writes the cache; a second process of the same
    arm loads it without importing sympy, and gives the same torques; a damaged file is
    derived again."""
    import json
    import subprocess
    import sys

    from conftest import ROOT
    script = '''
import sys, json
from scara_description.arms import arm_file
from scara_description.core.description import load_description
from scara_dynamics.core.generated import GeneratedDynamics
robot = load_description(sys.argv[1], arm_file('cobra600', sys.argv[2]))
tau = GeneratedDynamics(robot).inverse_dynamics([0.1, 0.2, 0.05, 0.3], [1, 2, 0.1, 3],
                                                [4, 5, 0.6, 7])
print(json.dumps({'sympy': 'sympy' in sys.modules, 'tau': list(tau)}))
'''
    env = {**__import__('os').environ, 'SCARA_GENERATED_CACHE': str(tmp_path)}

    def start():
        result = subprocess.run([sys.executable, '-c', script, str(ROOT / 'config' / 'scara.yaml'),
                                 str(ROOT / 'config' / 'arms')], capture_output=True,
                                text=True, env=env, timeout=120)
        assert result.returncode == 0, result.stderr
        return json.loads(result.stdout)
    first = start()
    files = list(tmp_path.glob('*.json'))
    assert first['sympy'] and len(files) == 1
    second = start()
    assert not second['sympy'] and second['tau'] == first['tau']
    files[0].write_text('{"mass_matrix": "def generated(:"}')  # damaged
    third = start()
    assert third['sympy'] and third['tau'] == first['tau']
