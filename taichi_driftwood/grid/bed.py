"""Bed elevation z_b and Manning n at cell centres.

The bed is a plane sloping down the centreline (``slope`` = drop per metre of centreline distance,
so z_b = z_outlet + slope (s_end - s)) plus optional cross-section shapes such as a point bar, or an
array read from a file.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .grid import Grid


@dataclass(frozen=True)
class PointBar:
    """A raised bar along one bank: ``height`` [m] above the channel bed over the ``width_fraction``
    of the width next to ``side``, between centreline distances ``s_start`` and ``s_end`` [m], with
    linear ramps of ``ramp`` [m] at both ends and across its edge (a ramp of ``ramp`` metres too)."""

    side: str  # 'eta_min' or 'eta_max'
    height: float
    width_fraction: float
    s_start: float
    s_end: float
    ramp: float = 5.0

    def elevation(self, grid: Grid) -> np.ndarray:
        width = float(np.mean(grid.length_xiface.sum(axis=1)))
        eta = grid.eta_fraction_cell
        from_bank = eta if self.side == "eta_min" else 1.0 - eta  # 0 at the bar's bank
        s = np.broadcast_to(grid.s_cell[:, None], grid.shape)
        ramp = max(self.ramp, 1e-9)
        across = np.clip((self.width_fraction - from_bank) * width / ramp + 0.5, 0.0, 1.0)
        along = np.clip(np.minimum(s - self.s_start, self.s_end - s) / ramp + 0.5, 0.0, 1.0)
        return self.height * across * along


def sloping_bed(grid: Grid, slope: float, z_outlet: float = 0.0, shapes=()) -> np.ndarray:
    """(ni, nj) bed elevation [m]: a slope down the centreline plus each shape's elevation."""
    z = z_outlet + slope * (grid.s_cell[-1] - grid.s_cell)[:, None] * np.ones(grid.nj)
    for shape in shapes:
        z = z + shape.elevation(grid)
    return z
