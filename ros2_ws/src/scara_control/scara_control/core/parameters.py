"""The parameters of computed_torque_controller and reference_generator, declared once.
No rclpy import here (scara_runtime.parameter_schema)."""
from __future__ import annotations

from scara_dynamics.core.backends import BACKENDS
from scara_runtime.parameter_schema import DIAGNOSTICS, LIFECYCLE, NodeSchema, Parameter

from .control_law import SAFE_MODES, critically_damped
from .excitation import DEFAULT_ACCELERATION, MAX_HARMONICS
from .profiles import PROFILES
from .supervisor import ControllerSettings

_KP, _KD = critically_damped(20.0)

CONTROLLER = NodeSchema('computed_torque_controller', 'the computed-torque law on joint_states', (
    Parameter('backend', 'string', 'closed_form', 'dynamics model of the law',
              choices=tuple(sorted(BACKENDS))),
    Parameter('gains.kp', 'double[]', _KP.tolist(), 'Kp per joint; default w^2, w = 20 rad/s',
              unit='1/s^2', minimum=0.0, live=True),
    Parameter('gains.kd', 'double[]', _KD.tolist(), 'Kd per joint; default 2 w (critically '
              'damped)', unit='1/s', minimum=0.0, live=True),
    Parameter('watchdog.timeout', 'double', 0.1, 'a joint state or setpoint older than this '
              'triggers the safe output', unit='s', low=ControllerSettings.TIMEOUT_RANGE[0],
              high=ControllerSettings.TIMEOUT_RANGE[1], live=True),
    Parameter('watchdog.safe_mode', 'string', 'gravity', 'output while inputs are stale or '
              'non-finite', choices=SAFE_MODES, live=True),
    Parameter('activation.tolerance', 'double[]', [0.005, 0.01, 0.01, 0.005],
              'after an activation the arm is held where it is until the reference comes '
              'this close to it, per joint, or a trajectory arrives', unit='m | rad',
              minimum=0.0),
    Parameter('stale_after', 'double', 0.005, 'of joint states waiting together (a backlog '
              'after a stall), those older than the newest by more than this are skipped, '
              'counted on /diagnostics: the answer is to the arm as it is now', unit='s',
              low=0.0, high=10.0),
    Parameter('lockstep', 'bool', False, 'answer each joint state only once the setpoint of '
              'its stamp is in (with a simulator in lockstep, which waits for the answer, a '
              'late reference then cannot change the run); after watchdog.timeout of wall '
              'time without it and no reference publisher left (5 s with one: a stalled '
              'machine only slows the run), answer anyway'),
    Parameter('constraints.{joint}.trajectory', 'double', 0.0, 'path position tolerance of '
              'the joint during a goal; 0: not checked', unit='m | rad', low=0.0, high=1e3,
              live=True),
    Parameter('constraints.{joint}.goal', 'double', 0.0, 'goal position tolerance of the '
              'joint at the end of a goal; 0: not checked', unit='m | rad', low=0.0,
              high=1e3, live=True),
    Parameter('constraints.goal_time', 'double', 0.5, 'time after the end of a goal to reach '
              'its goal tolerance', unit='s', low=0.0, high=3600.0, live=True),
    Parameter('constraints.stopped_velocity_tolerance', 'double', 0.01, 'velocity below '
              'which a joint counts as stopped at the goal; 0: not checked',
              unit='m/s | rad/s', low=0.0, high=1e3, live=True),
    Parameter('goal_stamp_tolerance', 'double', 0.5, 'how far in the past a goal\'s '
              'header.stamp may be (0 means now)', unit='s', low=0.0, high=3600.0, live=True),
    Parameter('action_monitor_rate', 'double', 20.0, 'feedback rate of '
              'follow_joint_trajectory', unit='Hz', low=0.1, high=1000.0),
), (LIFECYCLE, DIAGNOSTICS))

#: quintic and cartesian: what a waypoint's 4 values are, and the example waypoints
WAYPOINTS = {
    'quintic': ('joint positions (m | rad)', [0.2, 0.5, -0.5, 0.1, 0.1, -0.5, 0.5, 0.05]),
    'cartesian': ('tool x y z (m, frame 0) and gamma (rad)',
                  [0.45, -0.35, 0.40, -0.1, 0.35, -0.30, 0.60, 0.4]),
}


def _segments(profile: str) -> tuple[Parameter, ...]:
    what, waypoints = WAYPOINTS[profile]
    return (
        Parameter(f'{profile}.waypoints', 'double[]', waypoints,
                  f'waypoints, 4 values each: {what}', size=0, when=f'profile {profile}'),
        Parameter(f'{profile}.durations', 'double[]', [2.0] * (len(waypoints) // 4),
                  'seconds per segment, one per waypoint', unit='s', size=0, minimum=0.0,
                  when=f'profile {profile}'),
    )


REFERENCE = NodeSchema('reference_generator', 'the reference setpoints, on a fixed-rate grid', (
    Parameter('profile', 'string', 'sine', 'reference profile', choices=PROFILES),
    Parameter('rate_hz', 'double', 1000.0, 'reference rate', unit='Hz', low=1.0,
              high=20000.0),
    Parameter('start_positions', 'double[]', None, 'q0, where every profile starts',
              unit='m | rad', derived='robot.initial_positions'),
    Parameter('sine.amplitude', 'double[]', [0.05, 0.5, 0.5, 0.02],
              'A in q0 + A (1 - cos 2 pi f t); live with profile sine', unit='m | rad',
              live=True),
    Parameter('sine.frequency', 'double', 0.5, 'f; live with profile sine', unit='Hz',
              low=1e-6, high=1e3, live=True),
    *_segments('quintic'),
    *_segments('cartesian'),
    Parameter('excitation.harmonics', 'int', 5, 'harmonics of the Fourier series', low=2,
              high=MAX_HARMONICS, when='profile excitation'),
    Parameter('excitation.base_frequency', 'double', 0.1, 'base frequency: the series '
              'repeats every 1 / f', unit='Hz', low=1e-3, high=10.0, when='profile excitation'),
    Parameter('excitation.acceleration', 'double[]', list(DEFAULT_ACCELERATION),
              'acceleration limits the series stays within', unit='m/s^2 | rad/s^2',
              minimum=1e-6, when='profile excitation'),
    Parameter('excitation.scale', 'double', 0.9, 'share of the position range, velocity and '
              'acceleration limits the series may use', low=0.01, high=1.0,
              when='profile excitation'),
    Parameter('publish_ahead', 'double', None, 'publish each setpoint this long before its '
              'stamp, so it reaches the controller before the joint state it answers',
              unit='s', low=0.0, high=1.0, derived='2 / rate_hz'),
    Parameter('lockstep', 'bool', False, 'under use_sim_time, publish the first setpoint only '
              'once a subscriber is matched (a simulation in lockstep then loses none)'),
), (LIFECYCLE, DIAGNOSTICS))
