"""The log guards of issue 5: failed contacts and logs outside the channel stop the run in one line."""

import math

import numpy as np
import pytest

from taichi_driftwood.build import build_simulation
from taichi_driftwood.config import Scene
from taichi_driftwood.simulation import SimulationAborted

# Logs drift onto a pier. With contacts 250 times softer than the paper's, the current pushes them
# about a metre into it (drag ~ 10^3 N against k_n = 2 kN/m): far beyond one element diameter.
SCENE = """
[scene]
name = "soft_contacts"
[grid]
kind = "straight"
length = 100.0
width = 12.0
ds = 4.0
nj = 4
[bed]
slope = 0.01
[boundary.xi_min]
kind = "inflow_discharge"
discharge = 30.0
[boundary.xi_max]
kind = "normal_depth"
[initial]
kind = "uniform"
[[pier]]
shape = "circle"
s = 40.0
eta = 0.5
diameter = 1.0
[logs]
count = 2
lengths = [6.0]
[logs.release]
s_start = 24.0
s_end = 34.0
eta_from = 0.35
eta_to = 0.65
[dem]
k_n = 2.0e3
k_s = 6.0e2
[run]
duration = 60.0
"""


def test_overlap_above_the_limit_stops_the_run_and_a_log_beyond_the_bank_too():
    sim = build_simulation(Scene.from_text(SCENE))
    with pytest.raises(SimulationAborted) as stopped:
        sim.run(until=60.0)
    message = str(stopped.value)
    assert "\n" not in message
    assert message.startswith("DEM overlap ") and "above dem.overlap_limit = 1 d = 0.2 m at element" in message
    assert "raise dem.k_n with a smaller dem.dt" in message and "t = " in message
    overlap = float(message.split()[2])
    assert overlap > 0.2 and sim.clock.time < 60.0

    # A log put wholly beyond the left bank: the guard names it (as if the contacts had let it escape).
    monitor, guard = sim.callbacks["logs"].func, sim.callbacks["log_guard"].func
    guard.overlap_limit = math.inf
    state = sim.logs.log_state()
    centroid = state["centroid"].copy()
    centroid[1] = [centroid[1, 0], 6.0 + 3.0]  # the channel spans y = -6 .. 6 m
    sim.logs.set_log_state(centroid, state["angle"], np.zeros_like(state["velocity"]), np.zeros(2))
    sim.coupling.sample_flow_at_elements()
    monitor(sim)
    with pytest.raises(SimulationAborted, match=r"^log 1 is outside the channel: 30 of its 30 elements beyond a bank"):
        guard(sim)
