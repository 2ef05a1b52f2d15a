"""Choosing a dynamics backend by name: ``closed_form`` (the seed's hand-derived model),
``generated`` (the Euler-Lagrange model derived from the description by sympy, compiled
once per description) or ``pinocchio``."""
from __future__ import annotations

from scara_description.core.description import RobotDescription

from .closed_form import ClosedFormDynamics
from .generated import GeneratedDynamics
from .pinocchio_dynamics import PinocchioDynamics

BACKENDS = {'closed_form': ClosedFormDynamics, 'generated': GeneratedDynamics,
            'pinocchio': PinocchioDynamics}


def make_dynamics(description: RobotDescription, backend: str = 'closed_form'):
    """The model of ``description`` computed by ``backend``; ValueError names the choices."""
    try:
        cls = BACKENDS[backend]
    except KeyError:
        raise ValueError(f'unknown backend {backend!r} (expected one of '
                         f'{", ".join(sorted(BACKENDS))})') from None
    return cls(description)
