"""Uniform flow with Manning friction in a sloping straight channel (S = 1e-3, n = 0.03, q = 1 m2/s)
reaches the normal depth h_n = 0.969 m from a still start at half that depth; and a supercritical
inflow at the main scene's Froude number (1.08) keeps its normal depth right from the inlet cell.

Theory for the bounds (measured values in docs/validation.md, n = 25, dx = 16 m, bed drop per cell
dz = 0.016 m, dz / h_n = 1.7 %):
- order 2 is exact for uniform flow on a linear bed (linear reconstruction of h and z_s, both sides of
  every face on the same face bed, hydrostatic reconstruction inactive); what remains is the depth
  outlet section: measured L1 = 0.025 % of h_n,
  converging at ~1 (a boundary-cell error);
- order 1 is not exact: the hydrostatic reconstruction sees the downstream cell shallower by dz at each
  face, an O(dz / h) = O(dx) consistency error (Audusse et al. 2004, their Sec. 4 on steep slopes),
  so the whole reach sits 0.6-1 % below h_n at n = 25 and halves with each halving of dx.
The runs last 3000 s (cases.MANNING), until the reach has stopped filling (1200 s is not enough),
and the tests check the steady imbalance. At order 2 the outlet ghost is reconstructed to the face:
its centre bed in the hydrostatic reconstruction would be an O(dz) outlet error that backs up the
whole subcritical reach (docs/flow.md, "Second-order boundary faces and walls").
"""

import numpy as np
import pytest

from taichi_driftwood.flow import BoundarySpec, FlowParams, FlowSolver

from taichi_driftwood.validation import cases

H_N = cases.exact.normal_depth_wide(cases.MANNING["q"], cases.MANNING["slope"], cases.MANNING["n"])
STEADY = 1e-6  # |in + out| / in over a full step at steady state (measured < 1e-9)


@pytest.mark.parametrize("grid_kind", ["aligned", "perturbed"])
def test_second_order_uniform_flow_has_the_normal_depth(grid_kind):
    outcome = cases.manning_uniform(25, 2, grid_kind)
    # measured 2.4e-4 m aligned (0.025 % of h_n), 2.6e-4 m perturbed; bound 1.5 x: 0.04 % of h_n
    assert outcome.error < 4e-4 * H_N
    assert outcome.extra["max |h/h_n - 1|"] < 1e-3
    assert outcome.extra["imbalance"] < STEADY


def test_first_order_error_is_the_bed_drop_per_cell():
    outcome = cases.manning_uniform(25, 1)
    dz_over_h = cases.MANNING["slope"] * cases.MANNING["length"] / 25 / H_N  # 1.65 %
    # measured L1 = 0.76 % of h_n = 0.46 dz/h: the O(dz/h) error of first-order hydrostatic
    # reconstruction; bound 0.6 dz/h (it must stay below the size of the bed step itself)
    assert outcome.error < 0.6 * dz_over_h * H_N
    assert outcome.extra["imbalance"] < STEADY


# The main scene (scenes/bend.toml): S = 0.01, n = 0.030, q = 4 m2/s: h_n = 1.116 m, Fr = 1.08.
SUPER = {"slope": 0.01, "n": 0.03, "length": 200.0, "cells": 40, "t_end": 400.0}


@pytest.mark.parametrize("q", [2.05, 4.0])  # Fr = 1.014 and 1.084
def test_supercritical_inflow_keeps_the_normal_depth_at_the_inlet(q):
    """All characteristics enter a supercritical inflow. The ghost carries the discharge q_j and the
    inside depth, reconstructed to the face at order 2 (docs/flow.md, "Second-order boundary faces and
    walls"); with the ghost's centre bed, one bed drop above the inlet face, in the hydrostatic
    reconstruction the inlet cell would settle 5.6 % below h_n at Fr = 1.014 (2.0 % in the next cell).
    Measured within 0.02 % in every cell."""
    p = SUPER
    h_n = cases.exact.normal_depth_wide(q, p["slope"], p["n"])
    assert q / (h_n * np.sqrt(cases.exact.G * h_n)) > 1.0
    grid, axis = cases.channel("aligned", p["length"], p["cells"])
    z = p["slope"] * (p["length"] - cases.along(grid, axis))
    width = grid.length_xiface[0].sum()
    solver = FlowSolver(grid, z, p["n"], FlowParams(order=2),
                        {"xi_min": BoundarySpec.inflow(q * width), "xi_max": BoundarySpec.normal_depth(p["slope"])})
    solver.set_state(np.full(grid.shape, 0.5 * h_n), 0 * z, 0 * z)  # still water: the inflow must push through
    cases.run_until(solver, p["t_end"])
    h = solver.get_state()["h"]
    assert np.max(np.abs(h / h_n - 1.0)) < 2e-3  # 2 x the measured worst cell (the outlet cell, 0.10 %)
    assert np.max(np.abs(h[:5] / h_n - 1.0)) < 1e-3  # the first five cells: measured <= 2e-4
