"""The log half of a scene: log shapes, the seeded release, the obstacles (piers, trees, banks), the
LogSystem and its coupling to the flow, and the catchers the accumulation bookkeeping watches.

A pier or a forest patch is declared once in the scene: :mod:`taichi_driftwood.config.geometry` puts it
on the flow's cells (F_b, F_v of Eq. 17) and this module makes the same object a DEM obstacle.
"""

from __future__ import annotations

import math

import numpy as np

from .analysis import AccumulationTracker, Catcher
from .config.geometry import Geometry, pier_centre, tree_positions
from .coupling import FlowLogCoupler
from .logs import DemFeatures, DemParams, LogShape, LogSystem, Obstacles
from .release import random_cluster


def dem_params(scene) -> DemParams:
    d, logs = scene.dem, scene.logs
    return DemParams(dt=d.dt, k_n=d.k_n, k_s=d.k_s, eta_n=d.eta_n, eta_s=d.eta_s, mu=d.mu, C_D=logs.C_D, C_M=logs.C_M)


AUTO_MAX_SUBSTEPS = 400  # dem.substeps = 'auto': the coupled flow step is at most this many DEM steps


def max_substeps(scene) -> int:
    """The cap on DEM steps per coupled flow step: ``dem.substeps`` (a count N caps the flow step at
    N dem.dt; the flow's CFL step still applies below it), or AUTO_MAX_SUBSTEPS for 'auto'."""
    n = scene.dem.substeps
    return AUTO_MAX_SUBSTEPS if n == "auto" else int(n)


def log_shapes(scene) -> list[LogShape]:
    logs = scene.logs
    spacing = logs.element_spacing if logs.element_spacing is not None else logs.diameter
    wad = logs.root_wad_diameter or None
    return [LogShape(length=logs.length_of(k), diameter=logs.diameter, spacing=spacing, density=logs.density,
                     root_wad_diameter=wad) for k in range(logs.count)]


def pier_heading(grid, pier) -> float:
    """Angle of a rectangular pier's long side from +x [rad]: the local channel direction plus angle_deg."""
    if pier.s is not None:
        t = grid.tangent_at(pier.s)
    else:
        i = int(np.argmin(np.hypot(grid.x_cell - pier.x, grid.y_cell - pier.y)) // grid.nj)
        t = grid.tangent_at(grid.s_cell[i])
    return math.atan2(t[1], t[0]) + math.radians(pier.angle_deg or 0.0)


def obstacles(scene, geometry: Geometry) -> Obstacles:
    grid = geometry.grid
    circles, rectangles = [], []
    for pier in scene.pier:
        x, y = pier_centre(grid, pier)
        if pier.shape == "circle":
            circles.append([x, y, 0.5 * pier.diameter])
        else:
            rectangles.append([x, y, 0.5 * pier.length, 0.5 * pier.width, pier_heading(grid, pier)])
    for patch in scene.forest:
        for x, y in tree_positions(grid, patch):
            circles.append([x, y, 0.5 * patch.diameter])
    return Obstacles(circles=np.array(circles).reshape(-1, 3), rectangles=np.array(rectangles).reshape(-1, 5),
                     left_bank=grid.bank("eta_max"), right_bank=grid.bank("eta_min"))


def catchers(scene, geometry: Geometry) -> list[Catcher]:
    """'pier 1' .. 'pier N' in scene order (the paper numbers them from the outer bank), then 'forest'."""
    grid = geometry.grid
    out = []
    for k, pier in enumerate(scene.pier):
        centre = np.asarray(pier_centre(grid, pier))[None, :]
        if pier.shape == "circle":
            out.append(Catcher(f"pier {k + 1}", centre, radii=np.array([0.5 * pier.diameter])))
        else:
            out.append(Catcher(f"pier {k + 1}", centre, half_size=(0.5 * pier.length, 0.5 * pier.width),
                               angle_deg=math.degrees(pier_heading(grid, pier))))
    if scene.forest:
        trees = [(xy, 0.5 * patch.diameter) for patch in scene.forest for xy in tree_positions(grid, patch)]
        out.append(Catcher("forest", np.array([t[0] for t in trees]), radii=np.array([t[1] for t in trees])))
    return out


_POSES: dict = {}  # (logs section, grid section) -> LogPose: validation places the logs, the build reuses them


def release_pose(scene, grid):
    """The seeded positions and headings of the logs at release (raises ReleaseError if they do not fit);
    computed once per (logs, grid) sections: the placement is pure NumPy and seeded."""
    key = (scene.logs, scene.grid)
    if key not in _POSES:
        if len(_POSES) > 16:
            _POSES.clear()
        _POSES[key] = _place(scene, grid)
    return _POSES[key]


def _place(scene, grid):
    release = scene.logs.release
    return random_cluster(grid, [scene.logs.length_of(k) for k in range(scene.logs.count)], scene.logs.diameter,
                          (release.s_start, release.s_end), (release.eta_from, release.eta_to), seed=release.seed)


def build_logs(scene, geometry: Geometry, flow):
    """(LogSystem, FlowLogCoupler, AccumulationTracker) for a scene with [logs]."""
    shapes = log_shapes(scene)
    release = scene.logs.release
    pose = release_pose(scene, geometry.grid)
    params = dem_params(scene)
    features = DemFeatures(drag=True, grounding=True, log_contacts=True)
    logs = LogSystem(shapes, pose.centroid, pose.angle, obstacles=obstacles(scene, geometry), params=params,
                     features=features)
    coupling = FlowLogCoupler(geometry.grid, flow, logs, max_substeps=max_substeps(scene), start_time=release.start)
    tracker = AccumulationTracker(catchers(scene, geometry), logs.n_logs)
    return logs, coupling, tracker
