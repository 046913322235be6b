"""Grounding of an element on the bed where the water is shallower than its draft (our extension,
MODEL.md section 6; docs/logs.md "Grounding").

An element is a sphere of diameter d resting on the bed when grounded. With x = h/d the depth
relative to the diameter, the submerged volume fraction is x^2 (3 - 2x) (a spherical cap) and the
wetted fraction of the frontal disc is a circular segment. The draft solves
x^2 (3 - 2x) = sigma/rho_w; wood heavier than water has no draft and always grounds.
"""

from __future__ import annotations

import math

import taichi as ti

DRAFT_BISECTIONS = 60  # halves [0, 1] down to round-off in f64


def submerged_volume_fraction(x: float) -> float:
    """Host twin of :func:`submerged_fraction`: x = depth/diameter, clipped to [0, 1]."""
    x = min(max(x, 0.0), 1.0)
    return x * x * (3.0 - 2.0 * x)


def frontal_wet_fraction(x: float) -> float:
    """Host twin of :func:`wet_frontal_fraction`: wetted share of the frontal disc."""
    x = min(max(x, 0.0), 1.0)
    c = 1.0 - 2.0 * x
    return (math.acos(c) - c * math.sqrt(max(1.0 - c * c, 0.0))) / math.pi


def draft_fraction(density: float, rho_w: float) -> float:
    """Draft / diameter of a floating sphere of ``density``; 1 (always grounded) when it sinks."""
    target = density / rho_w
    if target >= 1.0:
        return 1.0
    low, high = 0.0, 1.0
    for _ in range(DRAFT_BISECTIONS):
        mid = 0.5 * (low + high)
        low, high = (mid, high) if submerged_volume_fraction(mid) < target else (low, mid)
    return 0.5 * (low + high)


@ti.func
def submerged_fraction(x):
    """Submerged volume fraction of a sphere on the bed at relative depth x = h/d."""
    y = ti.math.clamp(x, 0.0, 1.0)
    return y * y * (3.0 - 2.0 * y)


@ti.func
def wet_frontal_fraction(x):
    """Wetted fraction of the frontal disc of a sphere on the bed at relative depth x = h/d."""
    c = 1.0 - 2.0 * ti.math.clamp(x, 0.0, 1.0)
    return (ti.acos(c) - c * ti.sqrt(ti.max(1.0 - c * c, 0.0))) / ti.math.pi


@ti.func
def bed_normal_force(g, rho_w, density, volume, depth, diameter):
    """Weight minus buoyancy carried by the bed [N]; zero while the element floats."""
    return g * volume * ti.max(density - rho_w * submerged_fraction(depth / diameter), 0.0)


@ti.func
def bed_friction(velocity, normal_force, mu_bed, slip_speed):
    """Coulomb bed friction opposing ``velocity``, regularised below ``slip_speed`` so that an
    element comes to rest without chattering."""
    speed = ti.sqrt(velocity.dot(velocity) + slip_speed * slip_speed)
    return -mu_bed * normal_force * velocity / speed
