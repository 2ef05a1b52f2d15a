"""The robot description: one immutable, validated object that feeds everything.

Loaded from the ROS 2 parameter file ``config/scara.yaml`` (without ROS), or from
a flat ``{name: value}`` mapping of ROS parameters inside a node. FK, IK, the
Jacobian, the closed-form dynamics and the Pinocchio model are all built from
it. No rclpy import here.
"""
from __future__ import annotations

import dataclasses
import functools
import math
from typing import Any, Mapping

import numpy as np

from .limits import JointLimits
from .scara_class import PRISMATIC, REVOLUTE, STANDARD, NotAScara, classify

NUM_JOINTS = 4
#: The arm this suite models: rail, shoulder, elbow, quill.
PRRP = (PRISMATIC, REVOLUTE, REVOLUTE, PRISMATIC)
#: Link twists the seed's closed forms assume (rad).
PRRP_ALPHA = (math.pi / 2, 0.0, 0.0, 0.0)
_ANGLE_TOL = 1e-12


class ConfigError(ValueError):
    """A robot parameter is missing or wrong; the message names it and its value."""


@dataclasses.dataclass(frozen=True)
class ParameterSpec:
    """One ROS parameter of the robot block: name, element kind, length, meaning."""

    name: str
    kind: str  # 'string', 'string[]', 'double[]'
    length: int  # array length; 0 for a scalar
    description: str
    required: bool = True
    read_only: bool = True


#: Every parameter of the ``robot.`` block (DESIGN §2), in one table: the loader
#: checks against it and nodes declare their parameters from it.
PARAMETERS: tuple[ParameterSpec, ...] = (
    ParameterSpec('robot.joint_names', 'string[]', 4, 'joint names, joint order'),
    ParameterSpec('robot.joint_types', 'string[]', 4, 'prismatic | revolute per joint'),
    ParameterSpec('robot.dh.convention', 'string', 0,
                  'standard (A_k = Rz(theta_k) Tz(d_k) Tx(a_k) Rx(alpha_k)) or modified '
                  "(Craig's: row k holds a_{k-1}, alpha_{k-1}, d_k, theta_k; A_k = "
                  'Rx(alpha_{k-1}) Tx(a_{k-1}) Rz(theta_k) Tz(d_k))', required=False),
    ParameterSpec('robot.dh.a', 'double[]', 4, 'DH link lengths a_k (m)'),
    ParameterSpec('robot.dh.d', 'double[]', 4,
                  'DH offsets d_k (m); added to b_k for prismatic joints'),
    ParameterSpec('robot.dh.alpha', 'double[]', 4, 'DH link twists alpha_k (rad)'),
    ParameterSpec('robot.dh.theta', 'double[]', 4,
                  'DH angles theta_k (rad); added to theta_k for revolute joints'),
    ParameterSpec('robot.base_frame', 'string', 0, 'name of DH frame 0'),
    ParameterSpec('robot.tool_frame', 'string', 0, 'name of DH frame 4 (the tool)'),
    ParameterSpec('robot.gravity', 'double[]', 3, 'gravity in frame 0 (m/s^2)'),
    ParameterSpec('robot.links.mass', 'double[]', 4, 'link masses (kg)'),
    ParameterSpec('robot.links.com', 'double[]', 12,
                  'centre of mass per link, (x, y, z) in the link frame (m)'),
    ParameterSpec('robot.links.inertia', 'double[]', 24,
                  'inertia about the centre of mass per link, (ixx iyy izz ixy ixz iyz) '
                  'in link-frame axes (kg*m^2)'),
    ParameterSpec('robot.links.frame_rpy', 'double[]', 12,
                  'rotation of each link frame in DH frame k, (roll, pitch, yaw) (rad)',
                  required=False),
    ParameterSpec('robot.links.frame_offset', 'double[]', 12,
                  'origin of each link frame in DH frame k (m)', required=False),
    ParameterSpec('robot.friction.viscous', 'double[]', 4,
                  'viscous friction per joint, tau_f = viscous qd (N*s/m | N*m*s/rad)',
                  required=False),
    ParameterSpec('robot.friction.coulomb', 'double[]', 4,
                  'Coulomb friction per joint, tau_f = coulomb sign(qd) (N | N*m)',
                  required=False),
    ParameterSpec('robot.limits.lower', 'double[]', 4, 'lower joint limits (m | rad)'),
    ParameterSpec('robot.limits.upper', 'double[]', 4, 'upper joint limits (m | rad)'),
    ParameterSpec('robot.limits.velocity', 'double[]', 4,
                  'velocity limits (m/s | rad/s)'),
    ParameterSpec('robot.limits.effort', 'double[]', 4, 'effort limits (N | N*m)'),
    ParameterSpec('robot.initial_positions', 'double[]', 4,
                  'initial joint positions (m | rad)'),
)
_SPEC = {spec.name: spec for spec in PARAMETERS}
#: The optional parameters whose default is not zeros.
_DEFAULTS = {'robot.dh.convention': STANDARD}


def _frozen(values: Any, shape: tuple[int, ...]) -> np.ndarray:
    array = np.array(values, dtype=float).reshape(shape)
    array.setflags(write=False)
    return array


def rpy_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """Rotation Rz(yaw) Ry(pitch) Rx(roll) (URDF's rpy convention)."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    return np.array([
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ])


def inertia_matrix(ixx: float, iyy: float, izz: float,
                   ixy: float, ixz: float, iyz: float) -> np.ndarray:
    """Symmetric 3x3 inertia tensor from its six entries (kg*m^2)."""
    return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])


@dataclasses.dataclass(frozen=True, eq=False)
class RobotDescription:
    """A SCARA of the class (core.scara_class), validated, in SI units; arrays are
    read-only.

    Inertial data are held in DH frame k: ``com[k]`` (m) and ``inertia[k]``
    (3x3 about the centre of mass, kg*m^2), already moved from the link frame
    by [I]_k = Q [I]_link Q^T and [c]_k = Q [c]_link + T.
    """

    joint_names: tuple[str, ...]
    joint_types: tuple[str, ...]
    dh_convention: str  # 'standard' | 'modified' (core.scara_class)
    dh_a: np.ndarray
    dh_d: np.ndarray
    dh_alpha: np.ndarray
    dh_theta: np.ndarray
    base_frame: str
    tool_frame: str
    gravity: np.ndarray
    mass: np.ndarray
    com: np.ndarray  # (4, 3), frame k
    inertia: np.ndarray  # (4, 3, 3), about the com, frame-k axes
    viscous: np.ndarray  # (4,), N*s/m | N*m*s/rad
    coulomb: np.ndarray  # (4,), N | N*m
    lower: np.ndarray
    upper: np.ndarray
    velocity_limit: np.ndarray
    effort_limit: np.ndarray
    initial_positions: np.ndarray

    @functools.cached_property
    def seed_shaped(self) -> bool:
        """The seed's closed forms hold for this arm (``seed_shaped``)."""
        return seed_shaped(self)

    @property
    def is_revolute(self) -> np.ndarray:
        """Boolean mask of the revolute joints, joint order."""
        return np.array([t == REVOLUTE for t in self.joint_types])

    @functools.cached_property
    def limits(self) -> JointLimits:
        """The position limits, as the one check every part of the suite uses."""
        return JointLimits(self.joint_names, self.lower, self.upper)

    def within_limits(self, q: np.ndarray) -> bool:
        """True when every joint of ``q`` lies within its limits (``limits.contains``)."""
        return self.limits.contains(q)

    def replace(self, **changes: Any) -> 'RobotDescription':
        """A copy with some fields changed, validated again (e.g. gravity off)."""
        params = self.to_parameters()
        for key, value in changes.items():
            params['robot.' + key] = value
        return from_parameters(params)

    def to_parameters(self) -> dict[str, Any]:
        """The flat ROS parameter mapping this description was built from.

        Inertial data come out in DH frames (link frame = DH frame).
        """
        inertia = []
        for tensor in self.inertia:
            inertia += [tensor[0, 0], tensor[1, 1], tensor[2, 2],
                        tensor[0, 1], tensor[0, 2], tensor[1, 2]]
        return {
            'robot.joint_names': list(self.joint_names),
            'robot.joint_types': list(self.joint_types),
            'robot.dh.convention': self.dh_convention,
            'robot.dh.a': self.dh_a.tolist(),
            'robot.dh.d': self.dh_d.tolist(),
            'robot.dh.alpha': self.dh_alpha.tolist(),
            'robot.dh.theta': self.dh_theta.tolist(),
            'robot.base_frame': self.base_frame,
            'robot.tool_frame': self.tool_frame,
            'robot.gravity': self.gravity.tolist(),
            'robot.links.mass': self.mass.tolist(),
            'robot.links.com': self.com.reshape(-1).tolist(),
            'robot.links.inertia': [float(v) for v in inertia],
            'robot.friction.viscous': self.viscous.tolist(),
            'robot.friction.coulomb': self.coulomb.tolist(),
            'robot.limits.lower': self.lower.tolist(),
            'robot.limits.upper': self.upper.tolist(),
            'robot.limits.velocity': self.velocity_limit.tolist(),
            'robot.limits.effort': self.effort_limit.tolist(),
            'robot.initial_positions': self.initial_positions.tolist(),
        }


def _fmt(value: Any) -> str:
    if isinstance(value, (list, tuple, np.ndarray)):
        return '[' + ', '.join(_fmt(v) for v in value) + ']'
    return repr(value) if isinstance(value, str) else f'{value}'


def _get(params: Mapping[str, Any], name: str) -> Any:
    spec = _SPEC[name]
    if name not in params or params[name] is None:
        if not spec.required:
            return _DEFAULTS.get(name, [0.0] * spec.length)
        raise ConfigError(f'{name}: missing (expected {spec.description})')
    value = params[name]
    if spec.kind == 'string':
        if not isinstance(value, str) or not value:
            raise ConfigError(f'{name} = {_fmt(value)}: expected a non-empty string')
        return value
    if isinstance(value, (str, bytes)) or not hasattr(value, '__len__'):
        raise ConfigError(f'{name} = {_fmt(value)}: expected an array of {spec.length}')
    if len(value) != spec.length:
        raise ConfigError(
            f'{name} = {_fmt(value)}: expected {spec.length} values, got {len(value)}')
    if spec.kind == 'string[]':
        if not all(isinstance(v, str) and v for v in value):
            raise ConfigError(f'{name} = {_fmt(value)}: expected non-empty strings')
        return list(value)
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ConfigError(f'{name} = {_fmt(value)}: expected numbers') from None
    bad = np.flatnonzero(~np.isfinite(array))
    if bad.size:
        raise ConfigError(f'{name}[{bad[0]}] = {array[bad[0]]}: not a finite number')
    return array


def _check_inertia(name: str, k: int, tensor: np.ndarray) -> None:
    """Positive definite, and principal moments obey the triangle inequality."""
    moments = np.linalg.eigvalsh(tensor)
    entries = f'{name}[{6 * k}:{6 * k + 6}]'
    if moments[0] <= 0.0:
        raise ConfigError(
            f'{entries} (link {k + 1}): inertia not positive definite '
            f'(principal moments {_fmt(np.round(moments, 12))})')
    slack = 1e-12 * moments[2]
    a, b, c = moments
    if a + b < c - slack:
        raise ConfigError(
            f'{entries} (link {k + 1}): principal moments {_fmt(np.round(moments, 12))} '
            'break the triangle inequality (I1 + I2 >= I3): not a physical body')


def from_parameters(params: Mapping[str, Any]) -> RobotDescription:
    """Validate a flat ``{'robot.x': value}`` mapping into a RobotDescription.

    Raises ConfigError with one line naming the parameter and its value. An arm outside
    the SCARA class (core.scara_class) is refused naming the joint and why; every arm of
    the class is accepted.
    """
    unknown = sorted(k for k in params if k.startswith('robot.') and k not in _SPEC)
    if unknown:
        raise ConfigError(f'{unknown[0]}: unknown robot parameter')
    names = _get(params, 'robot.joint_names')
    if len(set(names)) != len(names):
        raise ConfigError(f'robot.joint_names = {_fmt(names)}: names must be unique')
    types = _get(params, 'robot.joint_types')
    for k, kind in enumerate(types):
        if kind not in (PRISMATIC, REVOLUTE):
            raise ConfigError(
                f'robot.joint_types[{k}] = {kind!r}: unknown joint type '
                f'(expected {PRISMATIC!r} or {REVOLUTE!r})')
    convention = _get(params, 'robot.dh.convention')
    a = _get(params, 'robot.dh.a')
    d = _get(params, 'robot.dh.d')
    alpha = _get(params, 'robot.dh.alpha')
    theta = _get(params, 'robot.dh.theta')
    try:
        classify(types, convention, a, d, alpha, theta, names)
    except NotAScara as error:
        raise ConfigError(str(error)) from None
    return _described(params, names, types, convention, a, d, alpha, theta)


def seed_shaped(description: 'RobotDescription') -> bool:
    """True when the seed's hand-derived closed forms hold for the arm: a PRRP in
    standard DH with alpha = [pi/2, 0, 0, 0], theta_1 = theta_4 = 0, a2 > 0 and a
    forearm a3 + a4 > 0. Every other arm of the class takes the chain's routes
    (scara_kinematics.core.chain_kinematics, scara_dynamics.core.generated)."""
    d = description
    return (d.joint_types == PRRP and d.dh_convention == STANDARD
            and float(np.max(np.abs(d.dh_alpha - np.array(PRRP_ALPHA)))) <= 1e-9
            and abs(d.dh_theta[0]) <= _ANGLE_TOL and abs(d.dh_theta[3]) <= _ANGLE_TOL
            and d.dh_a[1] > 0.0 and d.dh_a[2] + d.dh_a[3] > 0.0)


def _described(params, names, types, convention, a, d, alpha, theta) -> RobotDescription:
    """The rest of the checks (inertias, friction, limits), then the description."""
    mass = _get(params, 'robot.links.mass')
    for k, m in enumerate(mass):
        if m <= 0.0:
            raise ConfigError(f'robot.links.mass[{k}] = {m}: mass must be positive (kg)')
    com_link = _get(params, 'robot.links.com').reshape(4, 3)
    inertia_link = _get(params, 'robot.links.inertia').reshape(4, 6)
    rpy = np.asarray(_get(params, 'robot.links.frame_rpy'), dtype=float).reshape(4, 3)
    offset = np.asarray(_get(params, 'robot.links.frame_offset'), dtype=float).reshape(4, 3)
    com = np.empty((4, 3))
    inertia = np.empty((4, 3, 3))
    for k in range(NUM_JOINTS):
        tensor = inertia_matrix(*inertia_link[k])
        _check_inertia('robot.links.inertia', k, tensor)
        rotation = rpy_matrix(*rpy[k])
        inertia[k] = rotation @ tensor @ rotation.T
        com[k] = rotation @ com_link[k] + offset[k]

    friction = {}
    for name in ('viscous', 'coulomb'):
        values = np.asarray(_get(params, f'robot.friction.{name}'), dtype=float)
        for k, v in enumerate(values):
            if v < 0.0:
                raise ConfigError(f'robot.friction.{name}[{k}] = {v}: friction must be >= 0')
        friction[name] = _frozen(values, (4,))

    lower = _get(params, 'robot.limits.lower')
    upper = _get(params, 'robot.limits.upper')
    for k in range(NUM_JOINTS):
        if lower[k] > upper[k]:
            raise ConfigError(
                f'robot.limits.lower[{k}] = {lower[k]} is above '
                f'robot.limits.upper[{k}] = {upper[k]}')
    velocity = _get(params, 'robot.limits.velocity')
    effort = _get(params, 'robot.limits.effort')
    for name, values in (('robot.limits.velocity', velocity),
                         ('robot.limits.effort', effort)):
        for k, v in enumerate(values):
            if v <= 0.0:
                raise ConfigError(f'{name}[{k}] = {v}: must be positive')
    initial = _get(params, 'robot.initial_positions')
    for k in range(NUM_JOINTS):
        if not lower[k] <= initial[k] <= upper[k]:
            raise ConfigError(
                f'robot.initial_positions[{k}] = {initial[k]}: outside the limits '
                f'[{lower[k]}, {upper[k]}]')

    return RobotDescription(
        joint_names=tuple(names), joint_types=tuple(types), dh_convention=convention,
        dh_a=_frozen(a, (4,)), dh_d=_frozen(d, (4,)),
        dh_alpha=_frozen(alpha, (4,)), dh_theta=_frozen(theta, (4,)),
        base_frame=_get(params, 'robot.base_frame'),
        tool_frame=_get(params, 'robot.tool_frame'),
        gravity=_frozen(_get(params, 'robot.gravity'), (3,)),
        mass=_frozen(mass, (4,)), com=_frozen(com, (4, 3)),
        inertia=_frozen(inertia, (4, 3, 3)), **friction,
        lower=_frozen(lower, (4,)), upper=_frozen(upper, (4,)),
        velocity_limit=_frozen(velocity, (4,)), effort_limit=_frozen(effort, (4,)),
        initial_positions=_frozen(initial, (4,)),
    )


def flatten(tree: Mapping[str, Any], prefix: str = '') -> dict[str, Any]:
    """Flatten nested YAML mappings into dotted ROS parameter names."""
    flat: dict[str, Any] = {}
    for key, value in tree.items():
        name = f'{prefix}{key}'
        if isinstance(value, Mapping):
            flat.update(flatten(value, name + '.'))
        else:
            flat[name] = value
    return flat


def yaml_error_line(path: str, error: Exception) -> str:
    """A YAML error of file ``path`` in one line: the line it names and what is wrong."""
    mark = getattr(error, 'problem_mark', None) or getattr(error, 'context_mark', None)
    line = f'line {mark.line + 1}: ' if mark is not None else ''
    problem = getattr(error, 'problem', None) or ' '.join(str(error).split())
    return f'{path}: {line}not valid YAML ({problem})'


def parameters_from_yaml(path: str, node_name: str | None = None) -> dict[str, Any]:
    """The flat parameters a node would get from a ROS 2 parameter file.

    Merges the ``/**`` block with the block of ``node_name`` (if given), as
    ``--params-file`` does (the node's own block wins).
    """
    import yaml

    try:
        with open(path, encoding='utf-8') as stream:
            document = yaml.safe_load(stream)
    except OSError as error:
        raise ConfigError(f'{path}: cannot read ({error.strerror})') from None
    except (yaml.YAMLError, UnicodeDecodeError) as error:
        raise ConfigError(yaml_error_line(path, error)) from None
    if not isinstance(document, Mapping):
        raise ConfigError(f'{path}: expected a ROS 2 parameter file (a mapping)')
    flat: dict[str, Any] = {}
    keys = ['/**'] + ([node_name.lstrip('/'), '/' + node_name.lstrip('/')]
                      if node_name else [])
    found = False
    for key in keys:
        block = document.get(key)
        if isinstance(block, Mapping) and isinstance(block.get('ros__parameters'), Mapping):
            flat.update(flatten(block['ros__parameters']))
            found = True
    if not found:
        raise ConfigError(f'{path}: no "/**: ros__parameters:" block')
    return flat


def load_description(path: str, *more: str) -> RobotDescription:
    """Load and validate the robot of a ROS 2 parameter file (no ROS needed); with
    ``more`` files, layered as several ``--params-file`` are (later values winning), e.g.
    config/scara.yaml then an arm preset."""
    params = parameters_from_yaml(path)
    for extra in more:
        params.update(parameters_from_yaml(extra))
    try:
        return from_parameters(params)
    except ConfigError as error:
        raise ConfigError(f'{", ".join((path, *more))}: {error}') from None
