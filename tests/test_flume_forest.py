"""The flume forest (taichi_driftwood/scenes/flume_forest.toml, demos/flume_forest.py): the scene and
the members the demo builds validate, at flume scale (trunks on the 3 cm lattice, the DEM step inside
the contact law's jam bound for 3 mm elements, the normal depth asked for); short runs of 8 logs (the
same release) at the 0.4 m forest: the forest holds some 5 cm logs (2 of 8 when written) and fewer
3 cm logs (0), with overlaps far below a diameter (0.03 d)."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from taichi_driftwood.build import build_simulation, validate
from taichi_driftwood.build.params import dem_params, initial_state, log_shapes
from taichi_driftwood.config import Scene, find_scene
from taichi_driftwood.logs.timestep import STACK_CONTACTS, stable_dt

DEMO = Path(__file__).resolve().parents[1] / "demos" / "flume_forest.py"
SHORT_COUNT = 8        # logs, 0.5 s apart
SHORT_DURATION = 12.0  # [s]: the last enters at 3.5 s, drifts 0.4-0.8 m to the forest at 0.2 m/s, rests 1.2 s


def demo():
    spec = importlib.util.spec_from_file_location("flume_forest", DEMO)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_flume_scene_validates_at_flume_scale():
    scene = Scene.from_toml(find_scene("flume_forest"))
    site = validate(scene)
    patch = scene.forest[0]
    rows = round((patch.s_end - patch.s_start) / patch.spacing)
    across = round(scene.grid.width / patch.spacing)
    assert site.trees.shape == (rows * across, 2) and np.all(site.tree_radii == 0.5 * patch.diameter)
    assert scene.dem.dt < stable_dt(dem_params(scene), list(set(log_shapes(scene))), contacts=STACK_CONTACTS)
    h = initial_state(scene, site)[0]
    assert np.allclose(h, 0.05, rtol=1e-3)   # the slope of the 5 cm normal depth


@pytest.mark.parametrize("width", [0.1, 0.2, 0.4])
@pytest.mark.parametrize("depth", [0.05, 0.03])
def test_every_demo_member_validates_with_its_forest_and_depth(width, depth):
    flume = demo()
    raw, _ = flume.scene_raw(flume.SCENE)
    scene = Scene.from_dict(flume.build(raw, 0.05, width, depth, seed=1))
    site = validate(scene)
    assert scene.forest[0].s_end - scene.forest[0].s_start == pytest.approx(width)
    assert np.allclose(initial_state(scene, site)[0], depth, rtol=1e-3)
    last = scene.logs.release.start + scene.logs.release.interval * (scene.logs.count - 1)
    assert scene.run.duration == pytest.approx(last + flume.PASS_TIME)


def short_run(length: float):
    """(logs caught at the forest, largest overlap / d) of SHORT_COUNT logs of ``length`` at the 0.4 m forest."""
    flume = demo()
    raw, _ = flume.scene_raw(flume.SCENE)
    raw = flume.build(raw, length, 0.4, 0.05, seed=1)
    raw = {**raw, "logs": {**raw["logs"], "count": SHORT_COUNT}, "run": {"duration": SHORT_DURATION}}
    scene = Scene.from_dict(raw)
    sim = build_simulation(scene)
    assert sim.accumulation.rest_time == scene.logs.caught.rest_time == pytest.approx(10.0 * 0.015 ** 0.5, rel=1e-4)
    sim.run(until=scene.run.duration)
    monitor = sim.callbacks["logs"].func
    assert monitor.latest["released"].all()
    caught = sim.accumulation.counts()[sim.accumulation.labels.index("forest")]
    return caught, max(monitor.history.max_overlap) / scene.logs.diameter


def test_a_short_run_holds_more_5_cm_logs_than_3_cm_logs_at_the_forest():
    caught_5, overlap_5 = short_run(0.05)
    caught_3, overlap_3 = short_run(0.03)
    assert 1 <= caught_5 < SHORT_COUNT and caught_3 < caught_5
    assert max(overlap_5, overlap_3) < 0.5
