"""The ground of a site, in NumPy: the grid, the bed and the roughness a scene describes."""

from __future__ import annotations

import math
import os

import numpy as np

from ..config import SceneError
from ..config.sections import GridConfig
from ..grid import Grid, GridError, PointBar, bend, from_centreline, read_arrays, read_grid, sine_meander, \
    sloping_bed, straight

BED_KEYS = ("z_bed", "z_b")
MANNING_KEYS = ("manning", "n")
# Peak memory a cell takes: grid metrics, bed and the flow's fields and work space (f64, second order)
# measured about 500 B (a straight flow-only channel of 2e5 and 8e5 cells); counted twice over, for the
# logs, the output and the transients.
BYTES_PER_CELL = 1000


def cell_length(cfg: GridConfig) -> float:
    """ds [m]: the scene's, or aspect x width / nj (GridConfig.check fills ds in; this also serves a
    GridConfig built in Python without validation)."""
    if cfg.ds is not None:
        return cfg.ds
    if cfg.aspect is None or cfg.nj is None or cfg.width is None:
        raise SceneError("grid.ds", None, "required: give grid.ds, or grid.aspect with grid.width and grid.nj")
    return cfg.aspect * cfg.width / cfg.nj


def centreline_length(cfg: GridConfig) -> float:
    """The channel length [m] a generated [grid] section describes (the grid has about that / ds rows)."""
    if cfg.kind == "straight":
        return cfg.length
    if cfg.kind == "bend":
        return cfg.upstream_length + cfg.radius * math.radians(cfg.angle_deg) + cfg.downstream_length
    if cfg.kind == "sine_meander":
        return 0.5 * cfg.wavelength * cfg.n_bends
    return float(np.sum(np.hypot(*np.diff(np.asarray(cfg.points, dtype=float), axis=0).T)))  # centreline


def available_memory() -> int | None:
    """Bytes of memory this machine can give a new process now (Linux: MemAvailable), or None."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return None


def check_memory(cfg: GridConfig) -> None:
    """Refuse, before anything is allocated, a generated grid whose cells would not fit in memory."""
    ds = cell_length(cfg)
    cells = max(1, round(centreline_length(cfg) / ds)) * cfg.nj
    need, have = cells * BYTES_PER_CELL, available_memory()
    if have is not None and need > have:
        raise SceneError("grid.ds", ds, f"{cells:.3g} cells need about {need / 2**30:.3g} GiB and this machine has "
                                        f"{have / 2**30:.3g} GiB available: make the cells larger (grid.ds, grid.aspect) "
                                        f"or fewer across (grid.nj)")


def make_grid(cfg: GridConfig) -> Grid:
    """The grid a [grid] section describes; a GridError becomes a SceneError on [grid]."""
    try:
        if cfg.kind == "file":
            return read_grid(cfg.file)
        check_memory(cfg)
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


def read_cell_array(path: str, names: tuple[str, ...], key: str, shape) -> np.ndarray:
    """The first of the arrays ``names`` in the file ``path``, checked to be finite and of the grid's
    ``shape``; any failure is a SceneError on the scene key ``key``."""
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


def ground(scene) -> tuple[Grid, np.ndarray, np.ndarray]:
    """(grid, z_bed, manning) of the scene: the bed elevation [m] and Manning n [s/m^(1/3)] per cell."""
    grid = make_grid(scene.grid)
    bed = scene.bed
    if bed.file is not None:
        z_bed = read_cell_array(bed.file, BED_KEYS, "bed.file", grid.shape)
    else:
        for k, bar in enumerate(bed.point_bar):
            if bar.s_end > grid.length + 1e-9 or bar.s_start >= grid.length:
                raise SceneError(f"bed.point_bar[{k + 1}].s_end", bar.s_end,
                                 f"outside the reach; allowed 0 <= s_start < s_end <= {grid.length:.6g} m")
        bars = [PointBar(b.side, b.height, b.width_fraction, b.s_start, b.s_end, b.ramp) for b in bed.point_bar]
        z_bed = sloping_bed(grid, bed.slope, bed.z_outlet, shapes=bars)
    if bed.manning_file is not None:
        manning = read_cell_array(bed.manning_file, MANNING_KEYS, "bed.manning_file", grid.shape)
        if not np.all(manning >= 0):
            raise SceneError("bed.manning_file", bed.manning_file, "Manning n must be >= 0 in every cell")
    else:
        manning = np.full(grid.shape, bed.manning)
    return grid, z_bed, manning
