"""The whole scene check, before anything is compiled: the rules across sections and against the
channel (piers and trees inside it, logs that fit, water where logs are released, a slope where
normal depth needs one), checked while the :class:`~taichi_driftwood.site.Site` is laid out. Used by
``check``, ``run`` and the builder; :meth:`Scene.from_toml` checks each key and section alone.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ..config import SceneError
from ..flow.boundaries import side_cells
from ..grid import channel_crossing, distance_to_polyline
from ..kinds import SIDES
from ..logs.params import DemParams
from ..logs.timestep import STACK_CONTACTS, stable_dt
from ..output.hdf5 import MAX_DIAGNOSTICS_ROWS, MAX_SNAPSHOTS
from ..simulation import SCHEDULE_TOLERANCE
from ..site import ReleaseError, Site, file_forest, file_piers, ground, log_diameters, log_lengths, log_volumes, \
    place_patch, place_pier, random_cluster, read_cell_array, release_times, tree_density_cell
from .params import dem_params, log_shapes

RELEASE_PACKING_LIMIT = 0.3  # largest fraction of the release region the logs' plan area may cover


def validate(scene) -> Site:
    """The scene's Site, laid out and checked; a scene that breaks a rule raises SceneError (one line)."""
    _check_output_rows(scene)
    grid, z_bed, manning, origin = ground(scene)
    _check_channel(scene, grid)
    _check_boundaries(scene, manning)
    _check_initial(scene, grid, manning)
    piers = _placed_piers(scene, grid, origin)
    forest = _placed_forest(scene, grid, origin)
    release = _checked_logs(scene, grid, z_bed, _fixed_circles(piers, forest)) if scene.has_logs else None  # count 0: none
    return Site(grid, z_bed, manning, piers, forest, release, origin)


def _check_output_rows(scene) -> None:
    """A bounded number of snapshots and diagnostics rows (each schedule also shortens the steps to land
    on its times, so a tiny interval is also a run of as many steps)."""
    duration = scene.run.duration
    for key, limit in (("snapshot_interval", MAX_SNAPSHOTS), ("diagnostics_interval", MAX_DIAGNOSTICS_ROWS)):
        interval = getattr(scene.output, key)
        multiples = math.floor(duration / interval + SCHEDULE_TOLERANCE)
        rows = multiples + 1 + (duration - multiples * interval > SCHEDULE_TOLERANCE * interval)  # + the final state
        if rows > limit:
            least = _round_up(duration / (limit - 2))
            what = "snapshots" if key == "snapshot_interval" else "diagnostics rows"
            raise SceneError(f"output.{key}", interval, f"{rows} {what} over run.duration = {duration:g} s; allowed "
                                                        f"at most {limit}: {key} >= {least:g} s")


def _round_up(x: float, digits: int = 4) -> float:
    """``x`` rounded up to ``digits`` significant digits (a bound that stays a bound once printed)."""
    scale = 10.0 ** (digits - 1 - math.floor(math.log10(x)))
    return math.ceil(x * scale) / scale


def _check_channel(scene, grid) -> None:
    """The channel does not overlap itself (its cells need not invert for its banks to cross)."""
    crossing = channel_crossing(grid)
    if crossing is not None:
        x, y = crossing
        raise SceneError(f"grid.{'file' if scene.grid.kind == 'file' else 'kind'}", scene.grid.file or scene.grid.kind,
                         f"the channel crosses itself near x = {x:.6g} m, y = {y:.6g} m (its banks overlap: a bend "
                         f"turning too far for its reaches, or a meander too tight for its width)")


def _check_boundaries(scene, manning) -> None:
    for side in SIDES:
        bc = scene.boundary.side(side)
        if bc.kind == "normal_depth" and not np.all(side_cells(manning, side) > 0):
            raise SceneError(f"boundary.{side}.kind", bc.kind, "needs Manning n > 0 in the side's cells (frictionless "
                             "flow has no normal depth); use stage or free")
        if bc.kind == "normal_depth" and bc.slope is None and not scene.bed.slope > 0:
            raise SceneError(f"boundary.{side}.slope", None,
                             f"required: normal depth needs a slope > 0 and bed.slope = {scene.bed.slope:g}")


def _check_initial(scene, grid, manning) -> None:
    init = scene.initial
    if init.kind == "uniform":
        if not np.all(manning > 0):
            raise SceneError("initial.kind", init.kind, "needs Manning n > 0 in every cell (frictionless flow has no "
                             "normal depth); use still or file")
        if init.discharge is None and not any(scene.boundary.side(s).kind == "inflow_discharge" for s in SIDES):
            raise SceneError("initial.discharge", None,
                             "required: initial.kind = 'uniform' needs a discharge (or an inflow_discharge boundary)")
        if not scene.bed.slope > 0:
            raise SceneError("initial.kind", "uniform", f"uniform (normal-depth) flow needs bed.slope > 0, got {scene.bed.slope:g}")
    if init.kind == "file":
        for name in ("h", "u", "v"):
            a = read_cell_array(init.file, (name,), "initial.file", grid.shape)
            if name == "h" and np.any(a < 0):
                raise SceneError("initial.file", init.file, "array 'h' holds negative depths")


def _check_same_drag_coefficient(items, name: str) -> None:
    """The flow solver has one C_D per drag term (F_b, F_v): all piers (all patches) must share it;
    ``items``: [(label, config)] in scene order."""
    (first_label, first), *rest = items or [(None, None)]
    for label, item in rest:
        if item.C_D != first.C_D:
            raise SceneError(f"{label}.C_D", item.C_D, f"every {name} must have the same C_D as {first_label} "
                                                       f"({first.C_D:g}); different values are not supported yet")


def _placed_piers(scene, grid, origin) -> tuple:
    piers = [(f"pier[{k + 1}]", pier) for k, pier in enumerate(scene.pier)] + file_piers(scene)
    _check_same_drag_coefficient(piers, "pier")
    placed = []
    banks = [grid.bank("eta_min"), grid.bank("eta_max")]
    sections = [grid.section("xi_min"), grid.section("xi_max")]
    for at, pier in piers:
        if pier.s is not None and pier.s > grid.length:
            raise SceneError(f"{at}.s", pier.s, f"beyond the outlet; allowed 0 <= s <= {grid.length:.6g} m")
        placed_pier = place_pier(grid, pier, origin)
        x, y = placed_pier.centre
        if placed_pier.cell is None:
            raise SceneError(f"{at}.x", [pier.x, pier.y], "the pier's centre (x, y) lies outside the channel")
        clearance = min(distance_to_polyline(p, x, y) for p in banks + sections)
        if clearance < pier.half_extent:
            where = f"{at}.eta" if pier.eta is not None else f"{at}.x"
            value = pier.eta if pier.eta is not None else [pier.x, pier.y]
            raise SceneError(where, value, f"the pier reaches out of the channel: its centre is {clearance:.3g} m from "
                                           f"the bank or section, its half-size {pier.half_extent:.3g} m")
        for (other_at, _), other in zip(piers, placed):
            if np.hypot(*(other.centre - (x, y))) < pier.half_extent + other.half_extent:
                raise SceneError(at, None, f"overlaps {other_at}")
        placed.append(placed_pier)
    return tuple(placed)


def _placed_forest(scene, grid, origin) -> tuple:
    patches = [(f"forest[{k + 1}]", patch) for k, patch in enumerate(scene.forest)] + file_forest(scene)
    _check_same_drag_coefficient(patches, "forest")
    placed = []
    for at, patch in patches:
        if patch.s_end is not None and patch.s_end > grid.length + 1e-9:
            raise SceneError(f"{at}.s_end", patch.s_end, f"beyond the outlet; allowed s_end <= {grid.length:.6g} m")
        placed.append(place_patch(grid, patch, origin))
        if not np.any(tree_density_cell(grid, placed[-1:]) > 0):
            raise SceneError(at, None, "the patch holds no cell centre; widen it or refine the grid")
    return tuple(placed)


def _fixed_circles(piers, forest) -> np.ndarray:
    """(n, 3) circles (x, y, radius) [m] the released logs keep clear of: each pier's enclosing circle
    and each trunk."""
    circles = [[*pier.centre, pier.half_extent] for pier in piers]
    circles += [[x, y, 0.5 * patch.config.diameter] for patch in forest for x, y in patch.trees]
    return np.array(circles, dtype=np.float64).reshape(-1, 3)


def _checked_logs(scene, grid, z_bed, fixed):
    """The seeded release poses of the logs, once the logs, their release and the DEM step are checked;
    ``fixed``: the circles the logs are placed clear of (_fixed_circles)."""
    logs = scene.logs
    rel = logs.release
    if rel.start >= scene.run.duration:
        raise SceneError("logs.release.start", rel.start, f"at or after the end of the run (run.duration = "
                                                          f"{scene.run.duration:g} s); allowed start < run.duration")
    for k, length in enumerate(logs.lengths or ()):
        if length >= grid.length:
            raise SceneError(f"logs.lengths[{k + 1}]", length,
                             f"longer than the reach; allowed length < {grid.length:.6g} m (the centreline length)")
    if logs.length_distribution is not None and logs.length_distribution.bounds[1] >= grid.length:
        name = "high" if logs.length_distribution.kind == "uniform" else "max"
        raise SceneError(f"logs.length_distribution.{name}", logs.length_distribution.bounds[1],
                         f"longer than the reach; allowed length < {grid.length:.6g} m (the centreline length)")
    if rel.s_end > grid.length:
        raise SceneError("logs.release.s_end", rel.s_end, f"beyond the outlet; allowed s_end <= {grid.length:.6g} m")
    volume = rel.volume_rate
    if volume is not None and volume[-1][1] == 0:
        supplied = sum(0.5 * (r0 + r1) * (t1 - t0) for (t0, r0), (t1, r1) in zip(volume, volume[1:]))
        needed = float(log_volumes(logs).sum())
        if supplied < needed:
            raise SceneError("logs.release.volume_rate", None, f"supplies {supplied:.4g} m3 of wood and then none; "
                                                               f"the {logs.count} logs hold {needed:.4g} m3")
    width = float(np.mean(grid.length_xiface.sum(axis=1)))
    region = (rel.s_end - rel.s_start) * (rel.eta_to - rel.eta_from) * width
    areas = log_lengths(logs) * log_diameters(logs)
    if rel.places == "reused":  # the logs that enter together must fit together
        together = np.unique(release_times(logs), return_inverse=True)[1]
        plan = float(np.bincount(together, weights=areas).max(initial=0.0))
    else:
        plan = float(areas.sum())
    if plan > RELEASE_PACKING_LIMIT * region:
        raise SceneError("logs.count", logs.count,
                         f"the logs cover {plan / region:.0%} of the release region ({region:.4g} m2); allowed at most "
                         f"{RELEASE_PACKING_LIMIT:.0%}: enlarge logs.release or release fewer logs")
    poses = _placed_release(scene, grid, fixed)
    _check_dem_step(scene)
    if scene.initial.kind == "dry" and rel.start == 0 and logs.count:
        raise SceneError("logs.release.start", rel.start,
                         "the channel starts dry (initial.kind = 'dry'): release the logs after the water arrives")
    if scene.initial.kind == "still":
        s = grid.s_cell[:, None]
        eta = grid.eta_fraction_cell
        inside = (s >= rel.s_start) & (s <= rel.s_end) & (eta >= rel.eta_from) & (eta <= rel.eta_to)
        dry = inside & (z_bed >= scene.initial.level - log_diameters(logs).max(initial=0.0))
        if rel.start == 0 and np.any(dry):
            raise SceneError("logs.release", None, f"{int(dry.sum())} cells of the release region are dry or shallower "
                                                   f"than the log diameter at t = 0 (initial.level = "
                                                   f"{scene.initial.level:g} m)")
    return poses


def _placed_release(scene, grid, fixed):
    """The seeded release: every log placed clear of the others, the banks, the piers and the trees
    (the packing check above is necessary, not sufficient), with NumPy, before anything is compiled.
    Logs of several diameters are kept as far apart as the thickest needs."""
    logs, release = scene.logs, scene.logs.release
    try:
        return random_cluster(grid, log_lengths(logs), float(log_diameters(logs).max(initial=0.0)),
                              (release.s_start, release.s_end), (release.eta_from, release.eta_to), seed=release.seed,
                              heading_spread_deg=release.heading_spread_deg, fixed=fixed,
                              groups=release_times(logs) if release.places == "reused" else None)
    except ReleaseError as err:
        raise SceneError("logs.release", None, str(err).removeprefix("logs.release: ")) from None


def _check_dem_step(scene) -> None:
    """dem.dt within the bed friction's stable bound and the contact law's for a jam's stiffest mode, a
    stack of logs side by side, of the lightest element (logs/params.py: above it the bend's jam was
    measured to jitter and not come to rest; docs/logs.md, Time step)."""
    friction = DemParams.bed_slip_speed / (DemParams.mu_bed * DemParams.g)  # the bed friction's own bound
    params = dem_params(dataclasses.replace(scene, dem=dataclasses.replace(scene.dem, dt=min(scene.dem.dt, friction))))
    bound = stable_dt(params, list(set(log_shapes(scene))), contacts=STACK_CONTACTS)
    if scene.dem.dt > friction and friction < bound:   # the error names the bound that binds
        raise SceneError("dem.dt", scene.dem.dt, f"above the stable step {friction:.3g} s of the bed friction "
                                                 f"(regularised below {DemParams.bed_slip_speed:g} m/s); allowed "
                                                 f"dem.dt <= {friction:.3g} s")
    if scene.dem.dt > bound:
        raise SceneError("dem.dt", scene.dem.dt, f"above the stable step {bound:.3g} s of the contact law in a jam "
                                                 f"(logs stacked side by side; dem.k_n, k_s, eta_n, eta_s and the "
                                                 f"lightest element); allowed dem.dt <= {bound:.3g} s, or softer "
                                                 f"contacts")
