"""The release places every log clear of the piers and the trunks, as of the banks and the other logs:
a release region over a forest or around a pier gives logs between the trunks, never through one."""

import numpy as np

from taichi_driftwood.build.validate import validate
from taichi_driftwood.config import Scene, find_scene


def _axis_gaps(site, centres, radii):
    """The smallest clear distance from any log's axis to any of the circles (x, y, r) [m]."""
    pose, worst = site.release, np.inf
    for c, a, length in zip(pose.centroid, pose.angle, pose.length):
        half = 0.5 * length * np.array([np.cos(a), np.sin(a)])
        p, q = c - half, c + half
        t = np.clip((centres - p) @ (q - p) / ((q - p) @ (q - p)), 0.0, 1.0)
        worst = min(worst, float(np.min(np.linalg.norm(centres - (p + t[:, None] * (q - p)), axis=1) - radii)))
    return worst


def test_logs_released_over_the_forest_and_the_piers_keep_clear_of_them():
    raw = Scene.from_toml(find_scene("forest")).to_dict()
    raw["logs"]["count"] = 40
    raw["logs"]["release"].update(s_start=180.0, s_end=290.0, eta_from=0.05, eta_to=0.95)   # over trunks and piers
    scene = Scene.from_dict(raw)
    site = validate(scene)
    trees = np.concatenate([patch.trees for patch in site.forest])
    piers = np.array([pier.centre for pier in site.piers])
    d = scene.logs.diameter
    assert _axis_gaps(site, trees, np.full(len(trees), 0.5 * 0.3)) >= 0.5 * d + d - 1e-9
    assert _axis_gaps(site, piers, np.array([p.half_extent for p in site.piers])) >= 0.5 * d + d - 1e-9
    nearest = np.min(np.linalg.norm(site.release.centroid[:, None] - trees[None], axis=-1), axis=1)
    assert np.sum(nearest < 3.0) >= 2   # some logs lie among the trunks (3 m apart): the test is not vacuous
