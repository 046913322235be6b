"""Rules across sections and against the channel: piers and trees inside it, logs that fit, water where
logs are released, a slope where normal depth needs one. Runs on the NumPy geometry, before any Taichi
field exists.
"""

from __future__ import annotations

import numpy as np

from .errors import SceneError
from .geometry import cell_of_point, distance_to_polyline, make_geometry, pier_centre, tree_density_cell
from .sections import SIDES

RELEASE_PACKING_LIMIT = 0.3  # largest fraction of the release region the logs' plan area may cover


def check_consistency(scene) -> None:
    geo = make_geometry(scene)
    _check_boundaries(scene)
    _check_initial(scene, geo)
    _check_piers(scene, geo.grid)
    _check_forest(scene, geo.grid)
    if scene.logs is not None:
        _check_logs(scene, geo)


def _check_boundaries(scene) -> None:
    for side in SIDES:
        bc = scene.boundary.side(side)
        if bc.kind == "normal_depth" and bc.slope is None and not scene.bed.slope > 0:
            raise SceneError(f"boundary.{side}.slope", None,
                             f"required: normal depth needs a slope > 0 and bed.slope = {scene.bed.slope:g}")


def inflow_discharge(scene, t: float = 0.0) -> float:
    """Total inflow discharge [m3/s] over all inflow sides at time t."""
    return sum(scene.boundary.side(s).discharge_at(t) for s in SIDES
               if scene.boundary.side(s).kind == "inflow_discharge")


def _check_initial(scene, geo) -> None:
    init = scene.initial
    if init.kind == "uniform":
        if init.discharge is None and not any(scene.boundary.side(s).kind == "inflow_discharge" for s in SIDES):
            raise SceneError("initial.discharge", None,
                             "required: initial.kind = 'uniform' needs a discharge (or an inflow_discharge boundary)")
        if not scene.bed.slope > 0:
            raise SceneError("initial.kind", "uniform", f"uniform (normal-depth) flow needs bed.slope > 0, got {scene.bed.slope:g}")
    if init.kind == "file":
        from .geometry import _cell_array
        for name in ("h", "u", "v"):
            a = _cell_array(init.file, (name,), "initial.file", geo.grid.shape)
            if name == "h" and np.any(a < 0):
                raise SceneError("initial.file", init.file, "array 'h' holds negative depths")


def _check_same_drag_coefficient(items, name: str) -> None:
    """The flow solver has one C_D per drag term (F_b, F_v): all piers (all patches) must share it."""
    for k, item in enumerate(items[1:], start=2):
        if item.C_D != items[0].C_D:
            raise SceneError(f"{name}[{k}].C_D", item.C_D, f"every {name} must have the same C_D as {name}[1] "
                                                         f"({items[0].C_D:g}); different values are not supported yet")


def _check_piers(scene, grid) -> None:
    _check_same_drag_coefficient(scene.pier, "pier")
    centres = []
    banks = [grid.bank("eta_min"), grid.bank("eta_max")]
    sections = [grid.section("xi_min"), grid.section("xi_max")]
    for k, pier in enumerate(scene.pier):
        at = f"pier[{k + 1}]"
        if pier.s is not None and pier.s > grid.length:
            raise SceneError(f"{at}.s", pier.s, f"beyond the outlet; allowed 0 <= s <= {grid.length:.6g} m")
        x, y = pier_centre(grid, pier)
        if cell_of_point(grid, x, y) is None:
            raise SceneError(f"{at}.x", [round(x, 3), round(y, 3)], "the pier's centre (x, y) lies outside the channel")
        clearance = min(distance_to_polyline(p, x, y) for p in banks + sections)
        if clearance < pier.half_extent:
            where = f"{at}.eta" if pier.eta is not None else f"{at}.x"
            value = pier.eta if pier.eta is not None else [pier.x, pier.y]
            raise SceneError(where, value, f"the pier reaches out of the channel: its centre is {clearance:.3g} m from "
                                           f"the bank or section, its half-size {pier.half_extent:.3g} m")
        for m, (other, r_other) in enumerate(centres):
            if np.hypot(*(other - (x, y))) < pier.half_extent + r_other:
                raise SceneError(at, None, f"overlaps pier[{m + 1}]")
        centres.append((np.array([x, y]), pier.half_extent))


def _check_forest(scene, grid) -> None:
    _check_same_drag_coefficient(scene.forest, "forest")
    for k, patch in enumerate(scene.forest):
        at = f"forest[{k + 1}]"
        if patch.s_end > grid.length + 1e-9:
            raise SceneError(f"{at}.s_end", patch.s_end, f"beyond the outlet; allowed s_end <= {grid.length:.6g} m")
        if not np.any(tree_density_cell(grid, [patch]) > 0):
            raise SceneError(at, None, "the patch holds no cell centre; widen it or refine the grid")


def _check_logs(scene, geo) -> None:
    logs, grid = scene.logs, geo.grid
    rel = logs.release
    for k, length in enumerate(logs.lengths):
        if length >= grid.length:
            raise SceneError(f"logs.lengths[{k + 1}]", length,
                             f"longer than the reach; allowed length < {grid.length:.6g} m (the centreline length)")
    if rel.s_end > grid.length:
        raise SceneError("logs.release.s_end", rel.s_end, f"beyond the outlet; allowed s_end <= {grid.length:.6g} m")
    width = float(np.mean(grid.length_xiface.sum(axis=1)))
    region = (rel.s_end - rel.s_start) * (rel.eta_to - rel.eta_from) * width
    plan = sum(logs.length_of(k) * logs.diameter for k in range(logs.count))
    if plan > RELEASE_PACKING_LIMIT * region:
        raise SceneError("logs.count", logs.count,
                         f"the logs cover {plan / region:.0%} of the release region ({region:.4g} m2); allowed at most "
                         f"{RELEASE_PACKING_LIMIT:.0%}: enlarge logs.release or release fewer logs")
    _check_release_placement(scene, grid)
    _check_dem_step(scene)
    if scene.initial.kind == "dry" and rel.start == 0 and logs.count:
        raise SceneError("logs.release.start", rel.start,
                         "the channel starts dry (initial.kind = 'dry'): release the logs after the water arrives")
    if scene.initial.kind == "still":
        s = grid.s_cell[:, None]
        eta = grid.eta_fraction_cell
        inside = (s >= rel.s_start) & (s <= rel.s_end) & (eta >= rel.eta_from) & (eta <= rel.eta_to)
        dry = inside & (geo.z_bed >= scene.initial.level - logs.diameter)
        if rel.start == 0 and np.any(dry):
            raise SceneError("logs.release", None, f"{int(dry.sum())} cells of the release region are dry or shallower "
                                                   f"than the log diameter at t = 0 (initial.level = "
                                                   f"{scene.initial.level:g} m)")


def _check_release_placement(scene, grid) -> None:
    """The seeded release places every log clear of the others and of the banks (the packing check
    above is necessary, not sufficient): place them now, with NumPy, rather than after compiling."""
    from ..build_logs import release_pose
    from ..release import ReleaseError
    try:
        release_pose(scene, grid)
    except ReleaseError as err:
        raise SceneError("logs.release", None, str(err).removeprefix("logs.release: ")) from None


def _check_dem_step(scene) -> None:
    """dem.dt within the bed friction's stable bound and the contact law's for a jam's stiffest mode, a
    stack of logs side by side, of the lightest element (logs/params.py: above it the bend's jam was
    measured to jitter and not come to rest; docs/logs.md, Time step)."""
    import dataclasses

    from ..build_logs import dem_params, log_shapes
    from ..logs.params import STACK_CONTACTS, DemParams, stable_dt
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
