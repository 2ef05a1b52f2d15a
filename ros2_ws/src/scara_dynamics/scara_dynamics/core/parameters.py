"""The parameters of joint_state_simulator and dynamics_server, declared once.
No rclpy import here (scara_runtime.parameter_schema)."""
from __future__ import annotations

from scara_runtime.parameter_schema import DIAGNOSTICS, LIFECYCLE, NodeSchema, Parameter

from .backends import BACKENDS
from .simulator import INTEGRATORS
from .simulator_loop import MODES, TIMEOUT_ACTIONS

_NOISE = tuple(
    Parameter(f'noise.{name}', 'double[]', [0.0] * 4, f'standard deviation of the noise on '
              f'the published {name}; 0: none', unit=unit, minimum=0.0)
    for name, unit in (('position', 'm | rad'), ('velocity', 'm/s | rad/s'),
                       ('effort', 'N | N*m')))

SIMULATOR = NodeSchema('joint_state_simulator', 'the torque-driven simulator: the hardware', (
    Parameter('mode', 'string', 'dynamic', 'what drives the arm: dynamic (effort_command '
              'through the dynamics) or kinematic (follow reference, report its effort)',
              choices=MODES),
    Parameter('rate_hz', 'double', 1000.0, 'joint_states rate', unit='Hz', low=1.0,
              high=20000.0),
    Parameter('command_timeout', 'double', 0.1, 'an effort_command (or, kinematic mode, a '
              'reference) older than this counts as absent: the stream is lost '
              '(command_timeout_action; kinematic mode: rest)', unit='s', low=1e-3,
              high=3600.0),
    Parameter('command_timeout_action', 'string', 'hold', 'a lost effort_command stream: hold '
              '(brake the arm where it was lost, gravity compensated) or zero (zero effort: '
              'the quill drops onto its stop)', choices=TIMEOUT_ACTIONS),
    Parameter('integrator', 'string', 'rk4', 'fixed-step integration scheme',
              choices=INTEGRATORS),
    Parameter('substeps', 'int', 1, 'integration steps per period', low=1, high=1000),
    Parameter('friction.viscous', 'double[]', None, 'viscous friction per joint',
              unit='N*s/m | N*m*s/rad', minimum=0.0, derived='robot.friction.viscous'),
    Parameter('friction.coulomb', 'double[]', None, 'Coulomb friction per joint',
              unit='N | N*m', minimum=0.0, derived='robot.friction.coulomb'),
    *_NOISE,
    Parameter('noise.seed', 'int', 0, 'seed of the noise generator', low=0, high=2 ** 31 - 1),
    Parameter('clock.publish', 'bool', False, 'publish /clock each tick: the simulator is the '
              'ROS clock'),
    Parameter('clock.real_time_factor', 'double', 1.0, 'simulated seconds per wall second '
              'with clock.publish; 0: as fast as it goes', low=0.0, high=1000.0),
    Parameter('lockstep', 'bool', False, 'integrate tick k + 1 only once the effort_command '
              'answering tick k is in (needs clock.publish)'),
    Parameter('lockstep_timeout', 'double', 1.0, 'wall time between two warnings while '
              'lockstep waits for an answer', unit='s', low=0.01, high=3600.0),
    Parameter('lockstep_recorder', 'string', '', "lockstep's tick 0 also waits until this "
              'bag recorder (a node name, in the namespace or absolute) records joint_states, '
              "reference, effort_command and controller_state: its bag holds every tick from "
              "0 ('': no wait; launch.sh --lockstep --record sets it)"),
), (LIFECYCLE, DIAGNOSTICS))

DYNAMICS_SERVER = NodeSchema('dynamics_server', 'the compute_dynamics service', (
    Parameter('backend', 'string', 'closed_form', 'default dynamics backend of a request '
              'that names none', choices=tuple(sorted(BACKENDS))),
), (DIAGNOSTICS,))
