"""The stable time step of the contact law (docs/logs.md, Time step): the explicit bound of the
stiffest contact modes of the smallest element."""

from __future__ import annotations

import math

from .params import DemParams
from .shapes import LogShape, reference_log

# Effective masses of the stiffest two-body contact modes, as multiples of the smallest element mass
# m: two free spheres pressed together (m/2) and two free spheres sheared with their own spin free
# (each contributes 1/m + r^2/I_p = 3.5/m with I_p = m d^2/10, hence m/7).
NORMAL_MODE_MASS_FRACTION = 1.0 / 2.0
TANGENTIAL_MODE_MASS_FRACTION = 1.0 / 7.0
# Contacts per element in the stiffest mode of a jam: logs stacked side by side, each element
# between its counterparts in the two neighbouring logs (docs/logs.md, Time step).
STACK_CONTACTS = 2


def damped_oscillator_dt(stiffness: float, damping: float, mass: float) -> float:
    """Largest stable explicit step of a damped linear oscillator: (2/omega)(sqrt(1+zeta^2) - zeta)."""
    omega = math.sqrt(stiffness / mass)
    zeta = damping / (2.0 * math.sqrt(stiffness * mass))
    return 2.0 / omega * (math.sqrt(1.0 + zeta * zeta) - zeta)


def stable_dt(params: DemParams, shapes: list[LogShape], contacts: int = 1) -> float:
    """Stable time step bound [s] of the contact law for the smallest element among ``shapes``.

    ``contacts`` = 1: the modes of two free elements of the smallest mass, in normal and in
    tangential contact (see the mass fractions above), the hard limit of any contact. ``contacts``
    = c: the fastest mode elements with c such contacts each can have (Gershgorin: springs and
    dashpots c times, on the same mass). A jam's stack of three or more logs side by side has
    c = STACK_CONTACTS = 2, a mode up to sqrt(2) faster with twice the damping (docs/logs.md, Time
    step): a scene's dem.dt must stay below that bound, measured to corrupt the jam above it.
    """
    smallest = min(float(reference_log(shape, params).masses.min()) for shape in shapes)
    normal = damped_oscillator_dt(contacts * params.k_n, contacts * params.eta_n, NORMAL_MODE_MASS_FRACTION * smallest)
    tangential = damped_oscillator_dt(contacts * params.k_s, contacts * params.eta_s,
                                      TANGENTIAL_MODE_MASS_FRACTION * smallest)
    return min(normal, tangential)
