"""Pointwise pieces of Koshizuka's rigid correction (MODEL.md Eqs. 5-9) in the horizontal plane.

In 2D the rotational velocity R of Eq. 6 is a scalar about the vertical. With the cross products as
written, R = (1/I) sum m_i (u_i x q_i) is minus the anticlockwise angular velocity omega, and
Eq. 8 u_i = T + q_i x R gives u_i = T + omega z x q_i.
"""

from __future__ import annotations

import taichi as ti


@ti.func
def axis_of(angle):
    """Unit vector along a log at ``angle`` (anticlockwise from +x)."""
    return ti.Vector([ti.cos(angle), ti.sin(angle)])


@ti.func
def rigid_velocity(T, q, R):
    """Eq. 8: u = T + q x R, with R along the vertical: q x (R z) = R (q_y, -q_x)."""
    return T + R * ti.Vector([q[1], -q[0]])


@ti.func
def wrap_angle(angle):
    """The same orientation in [-pi, pi), so that long runs keep the angle's precision."""
    return angle - 2.0 * ti.math.pi * ti.floor((angle + ti.math.pi) / (2.0 * ti.math.pi))
