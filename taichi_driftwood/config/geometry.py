"""The scene's geometry in NumPy (no Taichi): grid, bed, roughness, piers and tree patches on the cells.

Used twice from one place: by the validator (to check positions against the channel before anything is
compiled) and by :func:`taichi_driftwood.build.build_simulation`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..grid import Grid, GridError, PointBar, bend, from_centreline, read_arrays, read_grid, sine_meander, \
    sloping_bed, straight
from .errors import SceneError
from .sections import GridConfig, PierConfig

BED_KEYS = ("z_bed", "z_b")
MANNING_KEYS = ("manning", "n")


@dataclass(frozen=True, eq=False)
class Geometry:
    grid: Grid
    z_bed: np.ndarray  # (ni, nj) bed elevation at cell centres [m]
    manning: np.ndarray  # (ni, nj) Manning n [s/m^(1/3)]


def cell_length(cfg: GridConfig) -> float:
    """ds [m]: the scene's, or aspect x width / nj (GridConfig.check fills ds in; this also serves a
    GridConfig built in Python without validation)."""
    if cfg.ds is not None:
        return cfg.ds
    if cfg.aspect is None or cfg.nj is None or cfg.width is None:
        raise SceneError("grid.ds", None, "required: give grid.ds, or grid.aspect with grid.width and grid.nj")
    return cfg.aspect * cfg.width / cfg.nj


def make_grid(cfg: GridConfig) -> Grid:
    """The grid a [grid] section describes; a GridError becomes a SceneError on [grid]."""
    try:
        if cfg.kind == "file":
            return read_grid(cfg.file)
        ds = cell_length(cfg)
        if cfg.kind == "straight":
            ni = max(1, int(round(cfg.length / ds)))
            return straight(cfg.length, cfg.width, ni, cfg.nj, angle_deg=cfg.heading_deg)
        if cfg.kind == "bend":
            return bend(cfg.upstream_length, cfg.radius, cfg.angle_deg, cfg.downstream_length, cfg.width, ds, cfg.nj)
        if cfg.kind == "sine_meander":
            return sine_meander(cfg.wavelength, cfg.max_angle_deg, cfg.n_bends, cfg.width, ds, cfg.nj)
        if cfg.kind == "centreline":
            return from_centreline(np.asarray(cfg.points), cfg.width, ds, cfg.nj)
        raise SceneError("grid.kind", cfg.kind, f"allowed values {', '.join(GridConfig.KINDS)}")
    except GridError as err:
        raise SceneError(f"grid.{'file' if cfg.kind == 'file' else 'kind'}",
                         cfg.file if cfg.kind == "file" else cfg.kind, str(err).replace("\n", " ")) from None


def _cell_array(path: str, names: tuple[str, ...], key: str, shape) -> np.ndarray:
    try:
        arrays = read_arrays(path)
    except (GridError, OSError) as err:
        raise SceneError(key, path, str(err)) from None
    for name in names:
        if name in arrays:
            a = np.asarray(arrays[name], dtype=np.float64)
            if a.shape != tuple(shape):
                raise SceneError(key, path, f"array {name!r} has shape {a.shape}; the grid needs {tuple(shape)} (ni, nj)")
            if not np.all(np.isfinite(a)):
                raise SceneError(key, path, f"array {name!r} holds NaN or Inf")
            return a
    raise SceneError(key, path, f"needs an array named {' or '.join(map(repr, names))}; found {sorted(arrays)}")


def make_geometry(scene) -> Geometry:
    grid = make_grid(scene.grid)
    bed = scene.bed
    if bed.file is not None:
        z_bed = _cell_array(bed.file, BED_KEYS, "bed.file", grid.shape)
    else:
        for k, bar in enumerate(bed.point_bar):
            if bar.s_end > grid.length + 1e-9 or bar.s_start >= grid.length:
                raise SceneError(f"bed.point_bar[{k + 1}].s_end", bar.s_end,
                                 f"outside the reach; allowed 0 <= s_start < s_end <= {grid.length:.6g} m")
        bars = [PointBar(b.side, b.height, b.width_fraction, b.s_start, b.s_end, b.ramp) for b in bed.point_bar]
        z_bed = sloping_bed(grid, bed.slope, bed.z_outlet, shapes=bars)
    if bed.manning_file is not None:
        manning = _cell_array(bed.manning_file, MANNING_KEYS, "bed.manning_file", grid.shape)
        if not np.all(manning > 0):
            raise SceneError("bed.manning_file", bed.manning_file, "Manning n must be > 0 in every cell")
    else:
        manning = np.full(grid.shape, bed.manning)
    return Geometry(grid, z_bed, manning)


# ---- points on the curvilinear grid -----------------------------------------------------------------

def cell_of_point(grid: Grid, x: float, y: float, rows: slice = slice(None)) -> tuple[int, int] | None:
    """The cell (i, j) whose quadrilateral holds (x, y), or None outside the grid (or outside the
    cell rows ``rows``, when given: a cheaper search near a known section)."""
    start = rows.start or 0
    stop = None if rows.stop is None else rows.stop + 1  # node rows: one more than cell rows
    X, Y = grid.x_node[rows.start:stop], grid.y_node[rows.start:stop]
    corners = [(X[:-1, :-1], Y[:-1, :-1]), (X[1:, :-1], Y[1:, :-1]), (X[1:, 1:], Y[1:, 1:]), (X[:-1, 1:], Y[:-1, 1:])]
    inside = np.ones((X.shape[0] - 1, X.shape[1] - 1), dtype=bool)
    for (xa, ya), (xb, yb) in zip(corners, corners[1:] + corners[:1]):  # counter-clockwise edges
        inside &= (xb - xa) * (y - ya) - (yb - ya) * (x - xa) >= -1e-12 * (np.abs(xb - xa) + np.abs(yb - ya)) ** 2
    hits = np.argwhere(inside)
    return (start + int(hits[0, 0]), int(hits[0, 1])) if len(hits) else None


def distance_to_polyline(points: np.ndarray, x: float, y: float) -> float:
    a, b = points[:-1], points[1:]
    ab = b - a
    t = np.clip(((x - a[:, 0]) * ab[:, 0] + (y - a[:, 1]) * ab[:, 1]) / np.maximum((ab ** 2).sum(axis=1), 1e-300), 0, 1)
    px, py = a[:, 0] + t * ab[:, 0], a[:, 1] + t * ab[:, 1]
    return float(np.min(np.hypot(px - x, py - y)))


def pier_centre(grid: Grid, pier: PierConfig) -> np.ndarray:
    if pier.x is not None:
        return np.array([pier.x, pier.y])
    return np.asarray(grid.point_at(pier.s, pier.eta))


def pier_width_cell(grid: Grid, piers) -> np.ndarray:
    """(ni, nj) sum of pier widths D facing the flow in each cell [m] (F_b of Eq. 17), each pier counted
    in the cell that holds its centre; a rectangle's D is its width across the local channel direction."""
    width = np.zeros(grid.shape)
    for pier in piers:
        x, y = pier_centre(grid, pier)
        i, j = cell_of_point(grid, x, y)
        width[i, j] += pier.frontal_width()  # flow taken along the channel: angle_deg is relative to it
    return width


def tree_density_cell(grid: Grid, patches) -> np.ndarray:
    """(ni, nj) frontal area of trunks per unit volume lambda [1/m] (F_v of Eq. 17): a cell belongs to a
    patch when its centre lies inside the patch's s and eta range."""
    density = np.zeros(grid.shape)
    s = grid.s_cell[:, None]
    eta = grid.eta_fraction_cell
    for patch in patches:
        inside = (s >= patch.s_start) & (s <= patch.s_end) & (eta >= patch.eta_from) & (eta <= patch.eta_to)
        density = np.where(inside, density + patch.density, density)
    return density


def tree_positions(grid: Grid, patch) -> np.ndarray:
    """(n, 2) trunk centres [m] of a patch: a square lattice at ``spacing`` in (s, distance across)."""
    width = float(np.mean(grid.length_xiface.sum(axis=1)))
    s = np.arange(patch.s_start + 0.5 * patch.spacing, patch.s_end, patch.spacing)
    across = np.arange(patch.eta_from * width + 0.5 * patch.spacing, patch.eta_to * width, patch.spacing)
    ss, aa = np.meshgrid(s, across / width, indexing="ij")
    return np.asarray(grid.point_at(ss.ravel(), aa.ravel())).reshape(-1, 2)
