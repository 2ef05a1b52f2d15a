"""Choosing a dynamics backend by name: ``closed_form`` (the closed-form Euler-Lagrange
model: the seed's hand-derived one, or for any other arm the one generated from its
description), ``generated`` (the model derived from the description by sympy, compiled
once per description, on every arm) or ``pinocchio``."""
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
    if cls is ClosedFormDynamics and not description.seed_shaped:
        cls = GeneratedDynamics  # the hand-derived model holds for the seed's PRRP alone
    return cls(description)
