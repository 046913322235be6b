"""Reconstruction of face values: MUSCL slopes in index space with a TVD limiter, and the hydrostatic
reconstruction of Audusse, Bouchut, Bristeau, Klein and Perthame (2004, SIAM J. Sci. Comput. 25).

Reconstructed per cell: water level z_s = z_b + h, velocity (u, v) and, where the cell and its
neighbours are wet, the bed alone (depth slope = level slope - bed slope while both face depths stay
>= 0), else the depth h itself; the bed at a face is z_s - h (solver._face_values). Every limiter here
keeps a face value between the two neighbouring cell values, so depths stay >= 0 and a shoreline at
rest stays at rest.
"""

import taichi as ti

from .params import Limiter


@ti.func
def minmod(a, b):
    return ti.select(a * b > 0.0, ti.select(ti.abs(a) < ti.abs(b), a, b), 0.0 * a)


@ti.func
def monotonised_central(a, b):
    """van Leer's MC limiter: minmod(2a, (a + b)/2, 2b)."""
    return minmod(minmod(2.0 * a, 2.0 * b), 0.5 * (a + b))


@ti.func
def harmonic(a, b):
    """van Leer's harmonic limiter 2ab / (a + b) for ab > 0."""
    return ti.select(a * b > 0.0, 2.0 * a * b / (a + b + ti.select(a + b == 0.0, 1.0, 0.0)), 0.0 * a)


@ti.func
def limited_slope(backward, forward, limiter: ti.template()):
    """Limited slope per unit index from the one-sided differences (elementwise on vectors)."""
    slope = backward * 0.0
    if ti.static(limiter == Limiter.MINMOD):
        slope = minmod(backward, forward)
    elif ti.static(limiter == Limiter.MC):
        slope = monotonised_central(backward, forward)
    else:
        slope = harmonic(backward, forward)
    return slope


@ti.func
def hydrostatic_depths(level_L, z_L, level_R, z_R):
    """Audusse et al. (2004) Eq. 2.7: the face bed is the higher of the two reconstructed beds, and each
    side keeps its water level above it: h* = max(0, z_s - max(z_L, z_R))."""
    z_face = ti.max(z_L, z_R)
    return ti.max(0.0, level_L - z_face), ti.max(0.0, level_R - z_face)
