"""The Euler-Lagrange model of any arm of the SCARA class, generated from its description:
derived by sympy from the DH chain (either convention), compiled to numpy, cached per
description. No rclpy here.

With link k's centre of mass c_k(q) (com in frame k) and its angular velocity
omega_k = Jw_k qd (the axes of joints 1..k: revolute ones only),
    M(q) = sum_k m_k Jv_k^T Jv_k + Jw_k^T (R_k I_k R_k^T) Jw_k,   Jv_k = dc_k/dq,
    C(q, qd) qd = (sum_j dM/dq_j qd_j) qd - 1/2 [qd^T (dM/dq_i) qd]_i,
    g(q) = -sum_k m_k Jv_k^T g_0,
the Lagrangian's equations M qdd + C qd + g = tau written through the Jacobians (the
seed's hand-derived closed form, closed_form.py, is this model on the seed; the tests
show it, and show Pinocchio's RNEA and CRBA equal to it on other arms). The numbers of
the description are in the expressions before they are differentiated, so what is
compiled is the arm's own model: polynomials in the cosines and sines of its revolute
joints (reduced by s^2 = 1 - c^2), common subexpressions shared, printed as Python
arithmetic on floats (a few microseconds a call: on the seed less than the hand-derived
form). sympy is imported when a model is first derived (0.3 to 1.5 s for these arms);
the printed functions are kept in memory per description and on disk
(``$XDG_CACHE_HOME/scara_suite/generated``, ``~/.cache`` by default; SCARA_GENERATED_CACHE
names another directory, ``off`` none), so a second start of the same arm derives
nothing.
"""
from __future__ import annotations

import hashlib
import json
import math
import os
import pathlib
import tempfile

import numpy as np
from scara_description.core.description import REVOLUTE, RobotDescription
from scara_description.core.scara_class import MODIFIED


def _sympy():
    """sympy, imported when a model is derived (a node that never asks pays nothing)."""
    import sympy

    return sympy


def _number(value: float):
    """A float of the description as sympy takes it: 0 and +-1 exactly (cos(pi/2) and
    the like then come out as zeros that the derivatives drop)."""
    sp = _sympy()
    value = float(value)
    for exact in (0.0, 1.0, -1.0):
        if abs(value - exact) < 1e-15:
            return sp.Integer(int(exact))
    return sp.Float(value, 17)


def _cos_sin(angle):
    return _number(math.cos(angle)), _number(math.sin(angle))


def _rx(alpha):
    c, s = _cos_sin(alpha)
    return _sympy().Matrix([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1]])


def _rz(c, s):
    return _sympy().Matrix([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])


def _move(x=0, y=0, z=0):
    return _sympy().Matrix([[1, 0, 0, x], [0, 1, 0, y], [0, 0, 1, z], [0, 0, 0, 1]])


class _Symbols:
    """q, qd and, for each revolute joint k, c_k = cos q_k and s_k = sin q_k: the model is a
    polynomial in them (and in the prismatic q_k), reduced by s_k^2 = 1 - c_k^2."""

    def __init__(self, description: RobotDescription) -> None:
        sp = _sympy()
        self.q = sp.symbols('q1:5', real=True)
        self.qd = sp.symbols('qd1:5', real=True)
        self.revolute = [k for k in range(4) if description.joint_types[k] == REVOLUTE]
        self.c = {k: sp.Symbol(f'c{k + 1}', real=True) for k in self.revolute}
        self.s = {k: sp.Symbol(f's{k + 1}', real=True) for k in self.revolute}

    def reduce(self, expression, tolerance: float = 1e-13):
        """Expanded, s_k^2 -> 1 - c_k^2, terms below ``tolerance`` of the largest dropped
        (the 1e-17 left of a cos(pi/2) the table's numbers carry)."""
        sp = _sympy()
        expression = sp.expand(expression)
        for k in self.revolute:
            s, c = self.s[k], self.c[k]
            expression = sp.expand(expression.replace(
                lambda e: e.is_Pow and e.base == s and e.exp >= 2,
                lambda e: s ** (e.exp % 2) * (1 - c * c) ** (e.exp // 2)))
        terms = sp.Add.make_args(expression)
        largest = max((abs(float(t.as_coeff_Mul()[0])) for t in terms), default=0.0)
        kept = [t for t in terms if abs(float(t.as_coeff_Mul()[0])) > tolerance * largest]
        return sp.Add(*kept)

    def diff(self, expression, k: int):
        """d/dq_k: through c_k and s_k for a revolute joint (dc = -s dq, ds = c dq)."""
        if k in self.c:
            c, s = self.c[k], self.s[k]
            return self.reduce(-s * expression.diff(c) + c * expression.diff(s))
        return self.reduce(expression.diff(self.q[k]))


def derive(description: RobotDescription):
    """(symbols, M, C qd, g): polynomials in c_k, s_k of the revolute joints, the prismatic
    q_k and qd (the _Symbols of the description)."""
    sp = _sympy()
    symbols = _Symbols(description)
    q = symbols.q
    modified = description.dh_convention == MODIFIED
    current = sp.eye(4)
    axes = []  # joint k's axis in frame 0, for the links after it
    links = []
    for k in range(4):
        revolute = description.joint_types[k] == REVOLUTE
        # Rz(theta_k + q_k) = Rz(theta_k) Rz(q_k): the table's angle, then the joint's
        turn = _rz(*_cos_sin(float(description.dh_theta[k])))
        if revolute:
            turn = turn * _rz(symbols.c[k], symbols.s[k])
        d = _number(description.dh_d[k]) + (0 if revolute else q[k])
        a, alpha = _number(description.dh_a[k]), float(description.dh_alpha[k])
        if modified:
            current = current * _rx(alpha) * _move(x=a)
            axes.append(current[:3, 2] if revolute else None)
            current = current * turn * _move(z=d)
        else:
            axes.append(current[:3, 2] if revolute else None)
            current = current * turn * _move(z=d) * _move(x=a) * _rx(alpha)
        current = current.applyfunc(symbols.reduce)
        links.append(current)
    gravity = sp.Matrix([_number(v) for v in description.gravity])
    mass_matrix = sp.zeros(4, 4)
    gravity_torque = sp.zeros(4, 1)
    for k, transform in enumerate(links):
        rotation = transform[:3, :3]
        centre = rotation * sp.Matrix([_number(v) for v in description.com[k]]) \
            + transform[:3, 3]
        jv = sp.Matrix.hstack(*[centre.applyfunc(lambda e, j=j: symbols.diff(e, j))
                                for j in range(4)])
        jw = sp.zeros(3, 4)
        for j in range(k + 1):
            if axes[j] is not None:
                jw[:, j] = axes[j]
        inertia = rotation * sp.Matrix([[_number(v) for v in row]
                                        for row in description.inertia[k]]) * rotation.T
        mass = _number(description.mass[k])
        mass_matrix += mass * jv.T * jv + jw.T * inertia * jw
        gravity_torque += -mass * jv.T * gravity
    mass_matrix = mass_matrix.applyfunc(symbols.reduce)
    gravity_torque = gravity_torque.applyfunc(symbols.reduce)
    derivatives = [mass_matrix.applyfunc(lambda e, j=j: symbols.diff(e, j)) for j in range(4)]
    velocity = sp.Matrix(symbols.qd)
    rate = sum((derivatives[j] * symbols.qd[j] for j in range(4)), sp.zeros(4, 4))
    coriolis = rate * velocity - sp.Matrix(
        [(velocity.T * derivatives[i] * velocity)[0] / 2 for i in range(4)])
    return symbols, mass_matrix, coriolis.applyfunc(symbols.reduce), gravity_torque


def _function(symbols: _Symbols, arguments: tuple[str, ...], outputs, shape: str) -> str:
    """Python source of f(*arguments) -> outputs (sympy expressions), common subexpressions
    shared, the cosines and sines of the revolute joints taken once: plain float arithmetic
    (on 4 values it costs less than numpy's calls). ``shape``: 'lists' returns lists of the
    output groups, 'flat' one list."""
    sp = _sympy()
    flat = [e for group in outputs for e in group]
    assignments, reduced = sp.cse(flat, symbols=sp.numbered_symbols('t'), order='none')
    lines = [f'def generated({", ".join(arguments)}):']
    names = {'q': symbols.q, 'qd': symbols.qd}
    for name in arguments:
        variables = names.get(name) or sp.symbols(f'{name}1:5', real=True)
        lines.append(f'    {", ".join(map(str, variables))}, = {name}')
    for k in symbols.revolute:
        lines.append(f'    c{k + 1} = cos(q{k + 1}); s{k + 1} = sin(q{k + 1})')
    for symbol, expression in assignments:
        lines.append(f'    {symbol} = {sp.pycode(expression, fully_qualified_modules=False)}')
    code = [sp.pycode(e, fully_qualified_modules=False) for e in reduced]
    groups, at = [], 0
    for group in outputs:
        groups.append('[' + ', '.join(code[at:at + len(group)]) + ']')
        at += len(group)
    lines.append('    return ' + (', '.join(groups) if shape == 'lists' else groups[0]))
    return '\n'.join(lines)


def _load(source: str):
    """The function printed in ``source`` (ours: written by _function, from the model)."""
    namespace = {'cos': math.cos, 'sin': math.sin}
    exec(source, namespace)
    return namespace['generated']


#: Bump when what _function prints changes: the disk cache then derives again.
GENERATOR_VERSION = 2


def _key(description: RobotDescription) -> str:
    """What the model depends on: the chain and the inertial set (not limits, friction),
    and the generator's version."""
    params = description.to_parameters()
    used = {k: v for k, v in params.items() if k.startswith(('robot.dh.', 'robot.links.',
                                                             'robot.gravity',
                                                             'robot.joint_types'))}
    used['generator'] = GENERATOR_VERSION
    return hashlib.sha256(json.dumps(used, sort_keys=True).encode()).hexdigest()


#: compiled models by _key: a description of the same chain and inertias shares one
_COMPILED: dict[str, tuple] = {}
_NAMES = ('mass_matrix', 'coriolis', 'gravity', 'law_terms', 'inverse_dynamics')


def cache_directory() -> pathlib.Path | None:
    """Where printed models are kept between processes, or None (SCARA_GENERATED_CACHE=off)."""
    chosen = os.environ.get('SCARA_GENERATED_CACHE')
    if chosen == 'off':
        return None
    if chosen:
        return pathlib.Path(chosen)
    base = os.environ.get('XDG_CACHE_HOME') or os.path.join(os.path.expanduser('~'), '.cache')
    return pathlib.Path(base) / 'scara_suite' / 'generated'


def _read_cache(key: str) -> dict | None:
    directory = cache_directory()
    if directory is None:
        return None
    try:
        sources = json.loads((directory / f'{key}.json').read_text(encoding='utf-8'))
    except (OSError, ValueError):
        return None  # none yet, or unreadable: derived again (and written anew)
    if not isinstance(sources, dict) or sorted(sources) != sorted(_NAMES) or not all(
            isinstance(v, str) for v in sources.values()):
        return None
    return sources


def _write_cache(key: str, sources: dict) -> None:
    """Written whole or not at all (a temporary file renamed); a directory that cannot be
    written only costs the next start a derivation."""
    directory = cache_directory()
    if directory is None:
        return
    try:
        directory.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile('w', dir=directory, suffix='.tmp', delete=False,
                                         encoding='utf-8') as stream:
            json.dump(sources, stream)
        os.replace(stream.name, directory / f'{key}.json')
    except OSError:
        pass


def _derived_sources(description: RobotDescription) -> dict:
    sp = _sympy()
    symbols, mass_matrix, coriolis, gravity = derive(description)
    qdd = sp.Matrix(sp.symbols('qdd1:5', real=True))
    v = sp.Matrix(sp.symbols('v1:5', real=True))
    # the computed-torque law's two products with M, as closed_form.law_terms
    feedforward = mass_matrix * qdd + coriolis + gravity
    feedback = mass_matrix * v
    return {
        'mass_matrix': _function(symbols, ('q',), [list(mass_matrix)], 'flat'),
        'coriolis': _function(symbols, ('q', 'qd'), [list(coriolis)], 'flat'),
        'gravity': _function(symbols, ('q',), [list(gravity)], 'flat'),
        'law_terms': _function(symbols, ('q', 'qd', 'qdd', 'v'),
                               [list(feedforward), list(feedback)], 'lists'),
        'inverse_dynamics': _function(symbols, ('q', 'qd', 'qdd'), [list(feedforward)],
                                      'flat')}


def _compiled(description: RobotDescription) -> tuple:
    key = _key(description)
    if key not in _COMPILED:
        sources = _read_cache(key)
        functions = None
        if sources is not None:
            try:
                functions = tuple(_load(sources[name]) for name in _NAMES)
            except Exception:  # a damaged file: derived again below
                functions = None
        if functions is None:
            sources = _derived_sources(description)
            functions = tuple(_load(sources[name]) for name in _NAMES)
            _write_cache(key, sources)
        _COMPILED[key] = functions
    return _COMPILED[key]


def _floats(values):
    """Plain floats for the printed functions: numpy's scalars cost several times Python's
    in their arithmetic."""
    return values.tolist() if isinstance(values, np.ndarray) else values


class GeneratedDynamics:
    """M, C qd, g, tau and qdd of the arm, from its generated model (compiled once per
    description: a second description of the same chain and inertias shares it)."""

    name = 'generated'

    def __init__(self, description: RobotDescription) -> None:
        self.description = description
        (self._mass, self._coriolis, self._gravity, self._law,
         self._tau) = _compiled(description)

    def mass_matrix(self, q) -> np.ndarray:
        return np.array(self._mass(_floats(q)), dtype=float).reshape(4, 4)

    def coriolis(self, q, qd) -> np.ndarray:
        """C(q, qd) qd (N, N m)."""
        return np.array(self._coriolis(_floats(q), _floats(qd)), dtype=float)

    def gravity(self, q) -> np.ndarray:
        return np.array(self._gravity(_floats(q)), dtype=float)

    def law_terms(self, q, qd, qdd, v) -> tuple[list[float], list[float]]:
        """(M qdd + C qd + g, M v) on plain floats (sequences of 4), for the control law."""
        return self._law(_floats(q), _floats(qd), _floats(qdd), _floats(v))

    def inverse_dynamics(self, q, qd, qdd) -> np.ndarray:
        """tau = M qdd + C qd + g (N, N m), in one printed function."""
        return np.array(self._tau(_floats(q), _floats(qd), _floats(qdd)), dtype=float)

    def forward_dynamics(self, q, qd, tau) -> np.ndarray:
        return np.linalg.solve(self.mass_matrix(q), np.asarray(tau, dtype=float)
                               - self.coriolis(q, qd) - self.gravity(q))

    def kinetic_energy(self, q, qd) -> float:
        qd = np.asarray(qd, dtype=float)
        return 0.5 * float(qd @ self.mass_matrix(q) @ qd)
