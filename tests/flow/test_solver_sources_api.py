"""Sources (log reaction, piers, trees, turbulence) and the public API (CFL, checkpoints, specs)."""

import numpy as np
import pytest

from taichi_driftwood.flow import (BoundarySpec, CourantError, FlowDrag, FlowParams, FlowSolver, initial)
from taichi_driftwood.grid import bend, sloping_bed, straight


def _still(grid, order=1, drag=None, turbulence="none"):
    solver = FlowSolver(grid, 0.0, 0.03, FlowParams(order=order, turbulence=turbulence), drag=drag)
    solver.set_state(np.ones(grid.shape), np.full(grid.shape, 0.5), np.zeros(grid.shape))
    return solver


def _momentum(solver):
    return np.stack([solver.hu.to_numpy(), solver.hv.to_numpy()], axis=-1) * solver.grid.area_cell[..., None]


def test_log_force_adds_exactly_dt_area_force_of_momentum(order=1):
    grid = bend(10.0, 20.0, 60.0, 5.0, 4.0, 1.0, 4)
    force = np.zeros(grid.shape + (2,))
    force[5, 2] = (12.0, -7.0)  # [N/m2] of the logs on the water
    dt = 0.01
    reference, pushed = _still(grid, order), _still(grid, order)
    pushed.log_force.from_numpy(force)
    reference.step(dt)
    pushed.step(dt)
    gained = 1000.0 * (_momentum(pushed) - _momentum(reference))  # [N s]
    np.testing.assert_allclose(gained, dt * grid.area_cell[..., None] * force, rtol=1e-10, atol=1e-12)


def test_piers_and_trees_slow_the_flow_only_where_they_stand():
    grid = straight(20.0, 4.0, 10, 4)
    piers = np.zeros(grid.shape)
    piers[3, 1] = 1.0
    trees = np.zeros(grid.shape)
    trees[6, 2] = 0.5
    plain, dragged = _still(grid), _still(grid, drag=FlowDrag(pier_width_cell=piers, tree_density_cell=trees))
    plain.step(0.05)
    dragged.step(0.05)
    u_plain, u_drag = plain.get_state()["u"], dragged.get_state()["u"]
    obstacle = (piers > 0) | (trees > 0)
    assert np.all(u_drag[obstacle] < u_plain[obstacle])
    np.testing.assert_array_equal(u_drag[~obstacle], u_plain[~obstacle])


def test_eddy_viscosity_diffuses_a_shear_layer_and_conserves_momentum():
    grid = straight(10.0, 4.0, 5, 8)
    u = np.where(grid.eta_fraction_cell < 0.5, 1.0, 0.0)
    solvers = []
    for turbulence in ("none", "zero_equation"):
        solver = FlowSolver(grid, 0.0, 0.03, FlowParams(order=1, turbulence=turbulence),
                            {"xi_min": BoundarySpec.free(), "xi_max": BoundarySpec.free()})
        solver.set_state(np.ones(grid.shape), u, 0 * u)
        solver.step(0.02)
        solvers.append(solver)
    plain, turbulent = (s.get_state()["hu"] for s in solvers)
    assert np.abs(turbulent - plain).max() > 0  # the shear layer spreads
    change = turbulent - plain  # interior stresses cancel; only the friction's response to them remains
    assert abs(change.sum()) < 1e-2 * np.abs(change).sum()


def test_stable_dt_hits_the_courant_number_and_step_refuses_more():
    grid = straight(10.0, 1.0, 20, 2)
    solver = FlowSolver(grid, 0.0, 0.03, FlowParams(order=1, courant=0.4, courant_limit=0.9, max_halvings=0))
    solver.set_state(np.ones(grid.shape), np.full(grid.shape, 1.0), np.zeros(grid.shape))
    dt = solver.stable_dt()
    solver.step(dt)
    assert solver.max_courant == pytest.approx(0.4, rel=1e-2)
    before = solver.get_state()
    with pytest.raises(CourantError):
        solver.step(3.0 * dt)
    after = solver.get_state()
    np.testing.assert_array_equal(after["h"], before["h"])
    assert after["time"] == before["time"]


def test_a_step_above_the_courant_limit_is_redone_in_halves():
    """The recovery of issue 5: a step too long for the limit is split (2, 4, ...); the result is the
    same sequence of shorter steps taken by hand, bit for bit; too few halvings: refused, state restored."""
    grid = straight(10.0, 1.0, 20, 2)
    params = dict(order=2, courant=0.4, courant_limit=0.9)
    recovering = FlowSolver(grid, 0.0, 0.03, FlowParams(**params, max_halvings=3))
    by_hand = FlowSolver(grid, 0.0, 0.03, FlowParams(**params))
    h0 = np.where(grid.x_cell < 5.0, 1.0, 0.2)  # a dam break: the flow speeds up within the step
    for solver in (recovering, by_hand):
        solver.set_state(h0, np.zeros(grid.shape), np.zeros(grid.shape))
    dt = 5.0 * recovering.stable_dt()  # Courant about 2.0: dt / 2 still exceeds 0.9, dt / 4 does not
    volume = recovering.volume()
    recovering.step(dt)
    assert recovering.split_last == 4
    for _ in range(4):
        by_hand.step(dt / 4)
    for key in ("h", "hu", "hv"):
        np.testing.assert_array_equal(recovering.get_state()[key], by_hand.get_state()[key])
    assert recovering.time == pytest.approx(dt, rel=1e-15)
    assert recovering.volume() == pytest.approx(volume, rel=1e-13)

    short = FlowSolver(grid, 0.0, 0.03, FlowParams(**params, max_halvings=1))
    short.set_state(h0, np.zeros(grid.shape), np.zeros(grid.shape))
    before = short.get_state()
    with pytest.raises(CourantError, match="even in steps of dt/2; state restored"):
        short.step(dt)
    after = short.get_state()
    for key in ("h", "hu", "hv"):
        np.testing.assert_array_equal(after[key], before[key])
    assert after["time"] == before["time"] and list(short.boundary_volume_total().values()) == [0.0] * 4

    # a NaN cell fails the CFL test instead of being dropped by the max: nothing steps, nothing spreads
    h_nan = short.h.to_numpy()
    h_nan[7, 1] = np.nan
    short.h.from_numpy(h_nan)   # set_state refuses it: as if a bug or a bad source had made it
    with pytest.raises(FloatingPointError, match="not finite"):
        short.stable_dt()
    with pytest.raises(CourantError, match="state restored"):
        short.step(1e-3)
    assert np.isnan(short.get_state()["h"]).sum() == 1


def test_checkpoint_restores_exactly():
    grid = straight(20.0, 2.0, 20, 2)
    z = sloping_bed(grid, 0.001)
    solver = FlowSolver(grid, z, 0.03, FlowParams(order=1), {"xi_min": BoundarySpec.inflow(1.0)})
    solver.set_state(*initial.still_water(grid, z, 0.3))
    for _ in range(5):
        solver.step(solver.stable_dt())
    checkpoint = solver.state_dict()
    for _ in range(5):
        solver.step(0.01)
    first, first_total = solver.get_state(), solver.boundary_volume_total()
    solver.load_state_dict(checkpoint)
    for _ in range(5):
        solver.step(0.01)
    again = solver.get_state()
    for key in ("h", "hu", "hv"):
        np.testing.assert_array_equal(again[key], first[key])
    assert again["time"] == first["time"]
    assert solver.boundary_volume_total() == first_total


def test_uniform_flow_stays_at_normal_depth():
    grid = straight(200.0, 20.0, 40, 4)
    slope, n, discharge = 0.001, 0.03, 40.0
    z = sloping_bed(grid, slope)
    h, u, v = initial.uniform_flow(grid, z, n, discharge, slope)
    assert np.allclose(h, (n * discharge / 20.0 / np.sqrt(slope)) ** 0.6)
    solver = FlowSolver(grid, z, n, FlowParams(order=2), {"xi_min": BoundarySpec.inflow(discharge),
                                                          "xi_max": BoundarySpec.normal_depth(slope)})
    solver.set_state(h, u, v)
    for _ in range(400):
        solver.step(solver.stable_dt())
    assert np.abs(solver.get_state()["h"] / h - 1.0).max() < 5e-3


def test_boundary_specs_are_validated():
    with pytest.raises(ValueError):
        BoundarySpec.inflow()
    with pytest.raises(ValueError):
        BoundarySpec("river")
    with pytest.raises(ValueError):
        BoundarySpec.normal_depth(0.0)
    assert BoundarySpec.inflow(hydrograph=((0, 1.0), (10, 3.0))).discharge_at(5.0) == 2.0
    with pytest.raises(ValueError):
        FlowSolver(straight(1.0, 1.0, 2, 2), 0.0, 0.03, FlowParams(), {"upstream": BoundarySpec.wall()})
    with pytest.raises(ValueError):
        FlowParams(limiter="superbee")
