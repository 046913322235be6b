"""Piers and tree patches placed on the grid once; the flow's drag cells (F_b, F_v of Eq. 17) are
derived from them here, the DEM obstacles and the catchers in build/, the outlines in output/render.py.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..config.sections import ForestConfig, PierConfig
from ..grid import Grid, cell_of_point, inside_polygon


@dataclass(frozen=True, eq=False)
class PlacedPier:
    config: PierConfig
    centre: np.ndarray  # (2,) [m]
    heading: float | None  # a rectangle's long side from +x [rad]; None for a circle
    cell: tuple[int, int] | None  # the cell (i, j) that holds the centre; None outside the grid
    skew: float = 0.0  # a rectangle's long side from the local channel direction [rad]

    @property
    def half_extent(self) -> float:
        return self.config.half_extent


@dataclass(frozen=True, eq=False)
class PlacedPatch:
    config: ForestConfig
    trees: np.ndarray  # (n, 2) trunk centres [m]
    polygon: np.ndarray | None = None  # (n, 2) the patch's outline in local coordinates [m]; None: by s, eta


def pier_centre(grid: Grid, pier: PierConfig, origin=(0.0, 0.0)) -> np.ndarray:
    """The pier's centre [m] in the grid's local coordinates: its (x, y) (map coordinates where the
    scene names a CRS) less the local ``origin``, or the point at (s, eta) of the channel."""
    if pier.x is not None:
        return np.array([pier.x - origin[0], pier.y - origin[1]])
    return np.asarray(grid.point_at(pier.s, pier.eta))


def channel_direction(grid: Grid, pier: PierConfig, centre: np.ndarray) -> float:
    """The local downstream direction of the channel at the pier, from +x [rad]."""
    if pier.s is not None:
        t = grid.tangent_at(pier.s)
    else:
        i = int(np.argmin(np.hypot(grid.x_cell - centre[0], grid.y_cell - centre[1])) // grid.nj)
        t = grid.tangent_at(grid.s_cell[i])
    return math.atan2(t[1], t[0])


def place_pier(grid: Grid, pier: PierConfig, origin=(0.0, 0.0)) -> PlacedPier:
    """The pier on the grid; a rectangle's heading is heading_deg, or the local channel direction
    plus angle_deg."""
    centre = pier_centre(grid, pier, origin)
    if pier.shape == "circle":
        return PlacedPier(pier, centre, None, cell_of_point(grid, *centre))
    if pier.heading_deg is None:
        skew = math.radians(pier.angle_deg or 0.0)
        heading = channel_direction(grid, pier, centre) + skew
    else:
        heading = math.radians(pier.heading_deg)
        skew = heading - channel_direction(grid, pier, centre)
    return PlacedPier(pier, centre, heading, cell_of_point(grid, *centre), skew)


def tree_positions(grid: Grid, patch: ForestConfig, polygon: np.ndarray | None = None) -> np.ndarray:
    """(n, 2) trunk centres [m] of a patch: a square lattice at ``spacing`` in (s, distance across), or
    in (x, y) within its local ``polygon`` and the channel."""
    if polygon is not None:
        lo, hi = polygon.min(axis=0), polygon.max(axis=0)
        xx, yy = np.meshgrid(np.arange(lo[0] + 0.5 * patch.spacing, hi[0], patch.spacing),
                             np.arange(lo[1] + 0.5 * patch.spacing, hi[1], patch.spacing), indexing="ij")
        outline = np.concatenate([grid.bank("eta_min"), grid.bank("eta_max")[::-1]])
        keep = inside_polygon(polygon, xx, yy) & inside_polygon(outline, xx, yy)
        return np.stack([xx[keep], yy[keep]], axis=-1)
    width = float(np.mean(grid.length_xiface.sum(axis=1)))
    s = np.arange(patch.s_start + 0.5 * patch.spacing, patch.s_end, patch.spacing)
    across = np.arange(patch.eta_from * width + 0.5 * patch.spacing, patch.eta_to * width, patch.spacing)
    ss, aa = np.meshgrid(s, across / width, indexing="ij")
    return np.asarray(grid.point_at(ss.ravel(), aa.ravel())).reshape(-1, 2)


def place_patch(grid: Grid, patch: ForestConfig, origin=(0.0, 0.0)) -> PlacedPatch:
    polygon = None if patch.polygon is None else np.asarray(patch.polygon, dtype=np.float64) - origin
    return PlacedPatch(patch, tree_positions(grid, patch, polygon), polygon)


def pier_width_cell(grid: Grid, piers: tuple[PlacedPier, ...]) -> np.ndarray:
    """(ni, nj) sum of pier widths D facing the flow in each cell [m] (F_b of Eq. 17), each pier counted
    in the cell that holds its centre; a rectangle's D is its width across the local channel direction."""
    width = np.zeros(grid.shape)
    for pier in piers:
        i, j = pier.cell
        cfg = pier.config
        if cfg.shape == "rectangle" and cfg.heading_deg is not None:  # flow taken along the channel
            width[i, j] += cfg.frontal_width(math.radians(cfg.angle_deg or 0.0) - pier.skew)
        else:  # angle_deg is relative to the channel already
            width[i, j] += cfg.frontal_width()
    return width


def tree_density_cell(grid: Grid, patches: tuple[PlacedPatch, ...]) -> np.ndarray:
    """(ni, nj) frontal area of trunks per unit volume lambda [1/m] (F_v of Eq. 17): a cell belongs to a
    patch when its centre lies inside the patch's polygon, or its s and eta range."""
    density = np.zeros(grid.shape)
    s = grid.s_cell[:, None]
    eta = grid.eta_fraction_cell
    for placed in patches:
        patch = placed.config
        if placed.polygon is not None:
            inside = inside_polygon(placed.polygon, grid.x_cell, grid.y_cell)
        else:
            inside = (s >= patch.s_start) & (s <= patch.s_end) & (eta >= patch.eta_from) & (eta <= patch.eta_to)
        density = np.where(inside, density + patch.density, density)
    return density
