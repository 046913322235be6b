"""The local origin: the shipped straight channel on GIS files at (0, 0) and at UTM-sized coordinates
(500 km, 5000 km) runs to the same flow to round-off (f64), the same as the analytic channel, which
keeps its uniform-flow depth."""

import numpy as np
import pytest

from taichi_driftwood.build import build_simulation, validate
from taichi_driftwood.config import Scene
from taichi_driftwood.validation.exact import normal_depth_wide
from rivers import UTM, on_files, shipped

RUN = 10.0  # simulated seconds: about 30 flow steps, every cell's state updated many times [s]


def flow_after_run(tmp_path, offset):
    raw, _ = on_files(tmp_path, offset)
    scene = Scene.from_dict(raw, base_dir=tmp_path)
    site = validate(scene)
    sim = build_simulation(scene, site=site)
    sim.run(until=RUN)
    return scene, site, sim.flow.get_state()


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    return [flow_after_run(tmp_path_factory.mktemp(f"at_{k}"), offset) for k, offset in enumerate([(0.0, 0.0), UTM])]


def test_the_river_at_utm_coordinates_runs_as_at_the_origin(runs):
    (_, near, at_zero), (_, far, at_utm) = runs
    assert far.origin[0] - near.origin[0] == UTM[0] and far.origin[1] - near.origin[1] == UTM[1]
    assert np.max(np.abs(far.grid.x_node - near.grid.x_node)) < 1e-9  # the solver sees the same local grid
    for name in ("h", "u", "v"):
        difference = np.max(np.abs(at_utm[name] - at_zero[name]))
        print(f"max |{name}(UTM) - {name}(0, 0)| = {difference:.2e}")
        assert difference < 1e-9


def test_the_channel_on_files_runs_as_the_analytic_channel_at_its_normal_depth(runs):
    scene, site, state = runs[1]
    analytic = build_simulation(Scene.from_dict(shipped()))
    analytic.run(until=RUN)
    expected = analytic.flow.get_state()
    for name in ("h", "u", "v"):
        assert np.max(np.abs(state[name] - expected[name])) < 1e-9
    width = site.grid.length_xiface[0].sum()
    h_n = normal_depth_wide(scene.boundary.inflow_discharge() / width, scene.bed.slope, scene.bed.manning)
    # the inlet's and the outlet's adjustments spread from the ends (measured after 10 s: below 1e-14
    # beyond 175 m from the inlet and 85 m from the outlet); the middle fifth keeps h_n to round-off
    middle = np.abs(site.grid.s_cell / site.grid.length - 0.5) < 0.1
    error = np.max(np.abs(state["h"][middle] / h_n - 1.0))
    print(f"h_n = {h_n:.4f} m, max |h/h_n - 1| = {error:.1e} in the middle fifth after {RUN:g} s")
    assert error < 1e-12
