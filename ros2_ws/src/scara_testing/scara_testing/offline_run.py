"""A closed loop without ROS, as the nodes run it, for tests of identification.

Tick n: the simulator publishes the state at t_n with the effort it held over
(t_{n-1}, t_n]; the controller answers with the effort for (t_n, t_{n+1}] from
that (measured) state and the reference at t_n. Returns what joint_states would
hold: stamps (ns), positions, velocities, efforts (N x 4). ``supervised_law``: the
controller node's supervisor and law, for tests (and benchmarks) of what it reports.
"""
from __future__ import annotations

import numpy as np
from scara_control.core.control_law import ComputedTorqueLaw, critically_damped
from scara_dynamics.core.backends import make_dynamics
from scara_dynamics.core.simulator import JointSimulator, SimulatorSettings


def supervised_law(robot, timeout: float = 0.1):
    """A ControllerSupervisor over the computed-torque law as the controller node builds
    it (kp 400, kd 40, a gravity-compensated safe output after ``timeout`` s)."""
    from scara_control.core.supervisor import ControllerSettings, ControllerSupervisor

    settings = ControllerSettings.from_values({
        'gains.kp': [400.0] * 4, 'gains.kd': [40.0] * 4, 'watchdog.timeout': timeout,
        'watchdog.safe_mode': 'gravity'})
    law = ComputedTorqueLaw(make_dynamics(robot), settings.kp, settings.kd,
                            robot.effort_limit)
    return ControllerSupervisor(law, robot, settings)


def closed_loop(truth, model, profile, seconds: float, rate_hz: float = 1000.0,
                noise=(None, None, None), seed: int = 0):
    """``truth`` is simulated, ``model`` is what the controller believes; noise is the
    (position, velocity, effort) standard deviations (4 each) or None."""
    rng = np.random.default_rng(seed)
    sim = JointSimulator(truth, SimulatorSettings(viscous=tuple(truth.viscous),
                                                  coulomb=tuple(truth.coulomb)))
    kp, kd = critically_damped(20.0)
    law = ComputedTorqueLaw(make_dynamics(model, 'closed_form'), kp, kd, model.effort_limit,
                            friction=(model.viscous, model.coulomb))
    dt = 1.0 / rate_hz
    count = int(round(seconds * rate_hz))
    out = np.zeros((3, count, 4))
    q_start = profile.sample(0.0)[0]
    sim.reset(q_start)
    effort = np.zeros(4)
    for n in range(count):
        measured = [sim.q.copy(), sim.qd.copy(), effort.copy()]
        for i, std in enumerate(noise):
            if std is not None:
                measured[i] = measured[i] + rng.normal(0.0, std)
        out[:, n] = measured
        q_ref, qd_ref, qdd_ref = profile.sample(n * dt)
        effort = sim.set_effort(law.compute(measured[0], measured[1], q_ref, qd_ref,
                                            qdd_ref).commanded)
        sim.step(dt)
    stamps = (np.arange(count) * (1e9 / rate_hz)).astype(np.int64)
    return stamps, out[0], out[1], out[2]
