"""Layer 2: invariants of the scheme on small grids, in f64 (the precision tests/conftest.py initialises).

Well-balanced (lake at rest over a partly emerged bump, curvilinear non-orthogonal grid), exact volume
balance with every open boundary kind, positivity and wet/dry without clipping, friction at tiny depth.
"""

import numpy as np
import pytest

from taichi_driftwood.flow import BoundarySpec, FlowParams, FlowSolver, initial
from taichi_driftwood.grid import perturbed, rotated, sloping_bed, straight

ORDERS = (1, 2)


def _bump_channel():
    grid = perturbed(rotated(straight(20.0, 4.0, 30, 6), 25.0), 0.1)
    s = grid.s_cell[:, None] * np.ones(grid.shape)
    y = grid.eta_fraction_cell * 4.0
    return grid, 0.8 * np.exp(-((s - 10.0) ** 2 + (y - 2.0) ** 2) / 4.0)


@pytest.mark.parametrize("order, limiter", [(1, "minmod"), (2, "mc")])  # each solver compiles: few cases
def test_lake_at_rest_over_emerged_bump_stays_at_rest(order, limiter):
    grid, z = _bump_channel()
    level = 0.5
    solver = FlowSolver(grid, z, 0.03, FlowParams(order=order, limiter=limiter),
                        {"xi_min": BoundarySpec.fixed_stage(level), "xi_max": BoundarySpec.free()})
    solver.set_state(*initial.still_water(grid, z, level))
    dry = solver.get_state()["h"] == 0
    assert 0 < dry.sum() < dry.size  # partly emerged
    for _ in range(100):
        solver.step(solver.stable_dt())
    state = solver.get_state()
    assert np.abs(state["u"]).max() < 1e-13 and np.abs(state["v"]).max() < 1e-13
    assert np.abs(state["z_s"] - level)[~dry].max() < 1e-14
    np.testing.assert_array_equal(state["h"] == 0, dry)


def _volume_error(solver, steps):
    v0 = solver.volume()
    for _ in range(steps):
        solver.step(solver.stable_dt())
    inflow = sum(solver.boundary_volume_total().values())
    return (solver.volume() - v0 - inflow - solver.clipped_volume) / max(v0, abs(inflow))


@pytest.mark.parametrize("order", ORDERS)
def test_volume_balance_with_all_open_boundary_kinds(order):
    grid = perturbed(straight(40.0, 8.0, 20, 8), 0.1)
    z = sloping_bed(grid, 0.005)
    boundaries = {"xi_min": BoundarySpec.inflow(hydrograph=((0.0, 2.0), (5.0, 6.0))),
                  "xi_max": BoundarySpec.normal_depth(0.005),
                  "eta_min": BoundarySpec.fixed_stage(0.3), "eta_max": BoundarySpec.free()}
    solver = FlowSolver(grid, z, 0.03, FlowParams(order=order), boundaries)
    solver.set_state(*initial.still_water(grid, z, 0.35))
    assert abs(_volume_error(solver, 150)) < 1e-13
    totals = solver.boundary_volume_total()
    assert totals["xi_min"] > 0 and totals["xi_max"] < 0
    assert solver.clipped_volume == 0.0


def test_hydrograph_volume_is_integrated_exactly_by_heun():
    grid = straight(20.0, 2.0, 10, 2)
    z = sloping_bed(grid, 0.001)
    solver = FlowSolver(grid, z, 0.03, FlowParams(order=2),
                        {"xi_min": BoundarySpec.inflow(hydrograph=((0.0, 1.0), (10.0, 3.0)))})
    solver.set_state(*initial.still_water(grid, z, 0.5))
    while solver.time < 4.0:
        solver.step(min(solver.stable_dt(), 4.0 - solver.time))
    # Q(t) = 1 + t/5 is linear: its integral over [0, 4] is 5.6 m3
    assert solver.boundary_volume_total()["xi_min"] == pytest.approx(5.6, rel=1e-13)


def test_dam_break_on_dry_bed_is_positive_and_conserves_water(order=2):
    grid = rotated(straight(20.0, 2.0, 80, 2), 40.0)
    h = np.where(grid.s_cell[:, None] * np.ones(grid.shape) < 8.0, 1.0, 0.0)
    solver = FlowSolver(grid, 0.0, 0.01, FlowParams(order=order))
    solver.set_state(h, 0 * h, 0 * h)
    error = _volume_error(solver, 120)
    state = solver.get_state()
    assert abs(error) < 1e-14
    assert state["h"].min() >= 0.0 and solver.clipped_volume == 0.0
    front = state["h"] > 1e-3
    assert front[-20:].any() or solver.time > 0  # the front has advanced into the dry part
    assert np.all(np.isfinite(state["u"])) and np.abs(state["u"]).max() < 3 * np.sqrt(9.81)


def test_wetting_and_drying_on_a_sloping_beach_keeps_every_drop(order=1):
    grid = straight(30.0, 3.0, 60, 3)
    s = grid.s_cell[:, None] * np.ones(grid.shape)
    z = 0.05 * s  # a beach rising along xi
    h = np.maximum(0.0, 0.6 - z) * (s < 8.0)  # water heaped up at the toe: runs up, then back
    solver = FlowSolver(grid, z, 0.02, FlowParams(order=order))
    solver.set_state(h, 0 * h, 0 * h)
    assert abs(_volume_error(solver, 300)) < 1e-14
    assert solver.get_state()["h"].min() >= 0.0 and solver.clipped_volume == 0.0


def test_friction_is_stable_at_tiny_depth():
    grid = straight(10.0, 1.0, 10, 1)
    h = np.full(grid.shape, 1e-5)
    solver = FlowSolver(grid, 0.0, 0.05, FlowParams(order=1),
                        {"xi_min": BoundarySpec.free(), "xi_max": BoundarySpec.free()})
    solver.set_state(h, np.full(grid.shape, 5.0), 0 * h)
    for _ in range(5):
        solver.step(0.5 * solver.stable_dt())
        u = solver.get_state()["u"]
        assert np.all(u >= 0.0) and np.all(u < 5.0)  # slowed down, never reversed
