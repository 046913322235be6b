"""The DEM's obstacles map onto the catchers the accumulation counts: each pier's obstacle to its
pier, each trunk to the forest (build.logs.obstacle_catchers against obstacles and catchers)."""

import numpy as np

from taichi_driftwood.build.logs import catchers, obstacle_catchers, obstacles
from taichi_driftwood.build.validate import validate
from taichi_driftwood.config import Scene, find_scene


def test_every_pier_and_trunk_obstacle_names_the_catcher_it_lies_in():
    raw = Scene.from_toml(find_scene("forest")).to_dict()
    first = raw["pier"][0]
    raw["pier"][0] = {"shape": "circle", "s": first["s"], "eta": first["eta"], "diameter": 1.0}   # one round pier
    site = validate(Scene.from_dict(raw))
    found, of, labels = obstacles(site), obstacle_catchers(site), catchers(site)
    radius = 0.05   # a small sphere at each obstacle's centre lies in its catcher
    for kind, centres in (("circle", found.circles[:, :2]), ("rectangle", found.rectangles[:, :2])):
        assert len(of[kind]) == len(centres) > 0
        for centre, k in zip(centres, of[kind]):
            gaps = [c.gap(centre[None], np.array([radius]))[0] for c in labels]
            assert gaps[k] < 0 and int(np.argmin(gaps)) == k
    assert labels[of["circle"][-1]].label == "forest" and labels[of["circle"][0]].label == "pier 1"
