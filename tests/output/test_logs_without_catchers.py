"""A plain channel with logs and nothing to catch them (no pier, no forest) runs and writes its result:
the per-catcher series has rows of length zero."""

import h5py
import numpy as np

from taichi_driftwood.build import add_output, build_simulation
from taichi_driftwood.config import Scene

SCENE = """
[scene]
name = "plain_channel"
[grid]
kind = "straight"
length = 120.0
width = 20.0
ds = 4.0
nj = 6
[bed]
slope = 0.01
[boundary.xi_min]
kind = "inflow_discharge"
discharge = 40.0
[boundary.xi_max]
kind = "normal_depth"
[initial]
kind = "uniform"
[logs]
count = 6
lengths = [4.0, 6.0]
[logs.release]
s_start = 20.0
s_end = 32.0
eta_from = 0.3
eta_to = 0.7
start = 1.0
[run]
duration = 8.0
[output]
snapshot_interval = 2.0
"""


def test_logs_in_a_channel_without_piers_or_forest_drift_and_are_written(tmp_path):
    from taichi_driftwood.config.scene import tomllib
    scene = Scene.from_dict(tomllib.loads(SCENE), source_text=SCENE)
    assert not scene.pier and not scene.forest
    sim = build_simulation(scene)
    result = add_output(sim, tmp_path)
    sim.run(until=scene.run.duration)
    result.close()
    with h5py.File(tmp_path / "plain_channel.h5", "r") as f:
        logs = f["logs"]
        rows = logs["time"].shape[0]
        assert rows > 1 and logs["caught_per_catcher"].shape == (rows, 0)
        assert len(logs.attrs["catchers"]) == 0
        assert np.all(logs["released"][-1] == 1) and np.all(logs["caught_by"][-1] == -1)
        moved = logs["centroid"][-1][:, 0] - logs["centroid"][0][:, 0]
        assert np.all(moved > 5.0)          # carried downstream by the 2-3 m/s current
        assert np.all(logs["accumulation_ratio"][()] == 0.0)
