"""The log half of a build: the LogSystem with its obstacles (the site's piers, trees and banks), its
coupling to the flow, and the catchers the accumulation bookkeeping watches.

A pier or a forest patch is declared once in the scene and placed once on the Site; the flow's drag
cells (F_b, F_v of Eq. 17), the DEM obstacles and the catchers here, and the renderer's outlines are
all derived from the same placed object.
"""

from __future__ import annotations

import math

import numpy as np

from ..analysis import AccumulationTracker, Catcher
from ..coupling import FlowLogCoupler
from ..logs import LogSystem, Obstacles
from ..site import Site, release_times
from .params import dem_params, log_shapes, max_substeps


def obstacles(site: Site) -> Obstacles:
    circles, rectangles = [], []
    for pier in site.piers:
        x, y = pier.centre
        p = pier.config
        if p.shape == "circle":
            circles.append([x, y, 0.5 * p.diameter])
        else:
            rectangles.append([x, y, 0.5 * p.length, 0.5 * p.width, pier.heading])
    for patch in site.forest:
        for x, y in patch.trees:
            circles.append([x, y, 0.5 * patch.config.diameter])
    grid = site.grid
    return Obstacles(circles=np.array(circles).reshape(-1, 3), rectangles=np.array(rectangles).reshape(-1, 5),
                     left_bank=grid.bank("eta_max"), right_bank=grid.bank("eta_min"))


def obstacle_catchers(site: Site) -> dict[str, np.ndarray]:
    """{obstacle kind: catcher index of each obstacle of that kind (-1: none)} in the order
    :func:`obstacles` lays them out: circle piers, then trees (the forest, after the piers), and
    rectangular piers; catcher k is :func:`catchers`' k-th."""
    circles = [k for k, pier in enumerate(site.piers) if pier.config.shape == "circle"]
    rectangles = [k for k, pier in enumerate(site.piers) if pier.config.shape != "circle"]
    forest = len(site.piers)
    circles += [forest] * sum(len(patch.trees) for patch in site.forest)
    return {"circle": np.array(circles, dtype=np.int64), "rectangle": np.array(rectangles, dtype=np.int64)}


def catchers(site: Site) -> list[Catcher]:
    """'pier 1' .. 'pier N' in scene order (the paper numbers them from the outer bank), then 'forest'."""
    out = []
    for k, pier in enumerate(site.piers):
        centre = np.asarray(pier.centre)[None, :]
        p = pier.config
        if p.shape == "circle":
            out.append(Catcher(f"pier {k + 1}", centre, radii=np.array([0.5 * p.diameter])))
        else:
            out.append(Catcher(f"pier {k + 1}", centre, half_size=(0.5 * p.length, 0.5 * p.width),
                               angle_deg=math.degrees(pier.heading)))
    if site.forest:
        out.append(Catcher("forest", site.trees, radii=site.tree_radii))
    return out


def build_logs(scene, site: Site, flow):
    """(LogSystem, FlowLogCoupler, AccumulationTracker) for a scene with [logs]."""
    pose = site.release
    logs = LogSystem(log_shapes(scene), pose.centroid, pose.angle, obstacles=obstacles(site), params=dem_params(scene))
    coupling = FlowLogCoupler(site.grid, flow, logs, max_substeps=max_substeps(scene),
                              release_times=release_times(scene.logs))
    caught = scene.logs.caught
    tracker = AccumulationTracker(catchers(site), logs.n_logs, rest_speed=caught.rest_speed,
                                  rest_time=caught.rest_time, touch_gap=caught.touch_gap)
    return logs, coupling, tracker
