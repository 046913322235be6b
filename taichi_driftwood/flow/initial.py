"""Initial flow states, as numpy (h, u, v) arrays of shape (ni, nj) for FlowSolver.set_state.

dry, still water level, uniform (normal-depth) flow for a discharge with Manning, or arrays given
or read from a .npz file.
"""

from __future__ import annotations

import numpy as np

from ..grid import Grid

BISECTION_STEPS = 100  # water-level bisection: enough halvings for f64 round-off


def dry(grid: Grid):
    """No water anywhere."""
    zero = np.zeros(grid.shape)
    return zero, zero.copy(), zero.copy()


def still_water(grid: Grid, z_bed, level: float):
    """Water at rest at one level [m]; cells with the bed above it are dry."""
    h = np.maximum(0.0, level - np.broadcast_to(z_bed, grid.shape))
    return h, np.zeros(grid.shape), np.zeros(grid.shape)


def section_level(z_bed, width, manning, discharge: float, slope: float) -> float:
    """Water level [m] at which a section of strips (bed z_k, width L_k, Manning n_k) carries
    ``discharge`` [m3/s] in uniform flow: sqrt(S) sum_k L_k (level - z_k)_+^(5/3) / n_k = Q."""
    z, width, manning = (np.asarray(a, dtype=np.float64) for a in np.broadcast_arrays(z_bed, width, manning))
    if not slope > 0 or discharge < 0:
        raise ValueError(f"section_level: slope = {slope} must be > 0 and discharge = {discharge} >= 0")

    def carried(level):
        return np.sqrt(slope) * np.sum(width * np.maximum(0.0, level - z) ** (5.0 / 3.0) / manning)

    low, high = z.min(), z.min() + 1.0
    while carried(high) < discharge:
        low, high = high, z.min() + 2.0 * (high - z.min())
    for _ in range(BISECTION_STEPS):
        mid = 0.5 * (low + high)
        low, high = (mid, high) if carried(mid) < discharge else (low, mid)
    return 0.5 * (low + high) if discharge > 0 else float(z.min())


def uniform_flow(grid: Grid, z_bed, manning, discharge: float, slope: float):
    """Uniform flow carrying ``discharge`` [m3/s] down the channel at bed ``slope``: in each cross-section
    the Manning normal-depth level (:func:`section_level`), velocity h^(2/3) sqrt(S) / n along xi."""
    z = np.broadcast_to(np.asarray(z_bed, dtype=np.float64), grid.shape)
    n = np.broadcast_to(np.asarray(manning, dtype=np.float64), grid.shape)
    if not np.all(n > 0):
        raise ValueError("uniform_flow: needs Manning n > 0 in every cell (n = 0 has no normal depth)")
    width = 0.5 * (grid.length_xiface[:-1] + grid.length_xiface[1:])  # cell width across [m]
    h = np.empty(grid.shape)
    for i in range(grid.ni):
        h[i] = np.maximum(0.0, section_level(z[i], width[i], n[i], discharge, slope) - z[i])
    speed = h ** (2.0 / 3.0) * np.sqrt(slope) / n
    along = np.hypot(grid.x_xi, grid.y_xi)
    return h, speed * grid.x_xi / along, speed * grid.y_xi / along


def from_arrays(grid: Grid, h, u, v):
    """Given arrays, checked against the grid."""
    out = []
    for name, a in (("h", h), ("u", u), ("v", v)):
        a = np.asarray(a, dtype=np.float64)
        if a.shape != grid.shape or not np.all(np.isfinite(a)):
            raise ValueError(f"initial {name}: must be finite with the grid's cell shape {grid.shape}, got {a.shape}")
        out.append(a)
    if np.any(out[0] < 0):
        raise ValueError("initial h: depths must be >= 0 m")
    return tuple(out)


def read_state(grid: Grid, path):
    """Arrays h, u, v [m, m/s] from a .npz file."""
    with np.load(path) as data:
        missing = {"h", "u", "v"} - set(data.files)
        if missing:
            raise ValueError(f"{path}: missing arrays {sorted(missing)} (needs h, u, v)")
        return from_arrays(grid, data["h"], data["u"], data["v"])
