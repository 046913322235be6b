"""Piers and tree patches placed on the grid once; the flow's drag cells (F_b, F_v of Eq. 17) are
derived from them here, the DEM obstacles and the catchers in build/, the outlines in output/render.py.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..config.sections import ForestConfig, PierConfig
from ..grid import Grid, cell_of_point


@dataclass(frozen=True, eq=False)
class PlacedPier:
    config: PierConfig
    centre: np.ndarray  # (2,) [m]
    heading: float | None  # a rectangle's long side from +x [rad]; None for a circle
    cell: tuple[int, int] | None  # the cell (i, j) that holds the centre; None outside the grid

    @property
    def half_extent(self) -> float:
        return self.config.half_extent


@dataclass(frozen=True, eq=False)
class PlacedPatch:
    config: ForestConfig
    trees: np.ndarray  # (n, 2) trunk centres [m]


def pier_centre(grid: Grid, pier: PierConfig, origin=(0.0, 0.0)) -> np.ndarray:
    """The pier's centre [m] in the grid's local coordinates: its (x, y) (map coordinates where the
    scene names a CRS) less the local ``origin``, or the point at (s, eta) of the channel."""
    if pier.x is not None:
        return np.array([pier.x - origin[0], pier.y - origin[1]])
    return np.asarray(grid.point_at(pier.s, pier.eta))


def pier_heading(grid: Grid, pier: PierConfig, centre: np.ndarray) -> float:
    """Angle of a rectangular pier's long side from +x [rad]: the local channel direction plus angle_deg."""
    if pier.s is not None:
        t = grid.tangent_at(pier.s)
    else:
        i = int(np.argmin(np.hypot(grid.x_cell - centre[0], grid.y_cell - centre[1])) // grid.nj)
        t = grid.tangent_at(grid.s_cell[i])
    return math.atan2(t[1], t[0]) + math.radians(pier.angle_deg or 0.0)


def place_pier(grid: Grid, pier: PierConfig, origin=(0.0, 0.0)) -> PlacedPier:
    centre = pier_centre(grid, pier, origin)
    return PlacedPier(pier, centre, None if pier.shape == "circle" else pier_heading(grid, pier, centre),
                      cell_of_point(grid, *centre))


def tree_positions(grid: Grid, patch: ForestConfig) -> np.ndarray:
    """(n, 2) trunk centres [m] of a patch: a square lattice at ``spacing`` in (s, distance across)."""
    width = float(np.mean(grid.length_xiface.sum(axis=1)))
    s = np.arange(patch.s_start + 0.5 * patch.spacing, patch.s_end, patch.spacing)
    across = np.arange(patch.eta_from * width + 0.5 * patch.spacing, patch.eta_to * width, patch.spacing)
    ss, aa = np.meshgrid(s, across / width, indexing="ij")
    return np.asarray(grid.point_at(ss.ravel(), aa.ravel())).reshape(-1, 2)


def place_patch(grid: Grid, patch: ForestConfig) -> PlacedPatch:
    return PlacedPatch(patch, tree_positions(grid, patch))


def pier_width_cell(grid: Grid, piers: tuple[PlacedPier, ...]) -> np.ndarray:
    """(ni, nj) sum of pier widths D facing the flow in each cell [m] (F_b of Eq. 17), each pier counted
    in the cell that holds its centre; a rectangle's D is its width across the local channel direction."""
    width = np.zeros(grid.shape)
    for pier in piers:
        i, j = pier.cell
        width[i, j] += pier.config.frontal_width()  # flow taken along the channel: angle_deg is relative to it
    return width


def tree_density_cell(grid: Grid, patches) -> np.ndarray:
    """(ni, nj) frontal area of trunks per unit volume lambda [1/m] (F_v of Eq. 17): a cell belongs to a
    patch (a ForestConfig) when its centre lies inside the patch's s and eta range."""
    density = np.zeros(grid.shape)
    s = grid.s_cell[:, None]
    eta = grid.eta_fraction_cell
    for patch in patches:
        inside = (s >= patch.s_start) & (s <= patch.s_end) & (eta >= patch.eta_from) & (eta <= patch.eta_to)
        density = np.where(inside, density + patch.density, density)
    return density
