"""Extremes matrix, flow half (issue 5): Froude 0.1 to 3, depths 1 mm to 20 m, slopes 0 to 1/20, a dry
start with a wetting front, zero discharge. Each case runs through Scene.from_dict -> build_simulation
-> sim.run and must keep its volume to round-off (the flow's ledger), stay finite with h >= 0, keep its
energy bounded, and match the exact answer where there is one.

Cost: every FlowSolver compiles its kernels (~4 s), so each case is built once (module fixtures) and
several checks share it; grids are 10-20 cells long and 3 across.
"""

import numpy as np
import pytest

from taichi_driftwood.build import build_simulation
from taichi_driftwood.config import Scene
from taichi_driftwood.flow.solver import INFLOW_WETTING_FRACTION

from extreme_cases import (G, VOLUME_TOLERANCE, Ledger, assert_sane, channel, flow_energy, froude,
                           uniform_channel)

# ---- uniform flow at Froude 0.1, 1 and 3 --------------------------------------------------------------


def _slope_for(fr, depth, manning):
    """Bed slope at which uniform flow of this depth has Froude number fr: Fr = h^(1/6) sqrt(S) / (n sqrt(g))."""
    return (fr * manning * np.sqrt(G) / depth ** (1.0 / 6.0)) ** 2


def _manning_for(fr, depth, slope):
    return depth ** (1.0 / 6.0) * np.sqrt(slope) / (fr * np.sqrt(G))


UNIFORM = {  # Froude number: (normal depth [m], slope, Manning n)
    0.1: (20.0, _slope_for(0.1, 20.0, 0.03), 0.03),     # the deepest case: 20 m, S = 3.3e-5
    1.0: (1.0, _slope_for(1.0, 1.0, 0.03), 0.03),       # critical flow, S = 8.8e-3
    3.0: (0.5, 0.05, _manning_for(3.0, 0.5, 0.05)),     # the steepest slope 1/20, n = 0.021
}


@pytest.fixture(scope="module", params=sorted(UNIFORM), ids=lambda fr: f"Fr{fr:g}")
def uniform_run(request):
    fr = request.param
    depth, slope, manning = UNIFORM[fr]
    raw, q = uniform_channel(f"uniform_fr{fr:g}", depth=depth, slope=slope, manning=manning)
    assert froude(q, depth) == pytest.approx(fr, rel=1e-12)
    sim = build_simulation(Scene.from_dict(raw))
    flow = sim.flow
    ledger = Ledger(flow)
    ke0, _ = flow_energy(flow)
    # three passes of the fastest wave through the 100 m reach (20 cells): any boundary disturbance has crossed it
    end = 3 * 100.0 / (q / depth + np.sqrt(G * depth))
    kinetic = []
    for k in range(1, 11):
        sim.run(until=end * k / 10)
        kinetic.append(flow_energy(flow)[0])
    state = flow.get_state()
    return dict(fr=fr, depth=depth, slope=slope, q=q, state=state, ke0=ke0, kinetic=np.array(kinetic),
                volume_error=ledger.error(), clipped=flow.clipped_volume, dt=flow.stable_dt(), flow=flow)


def test_uniform_flow_conserves_volume_and_its_energy_does_not_grow(uniform_run):
    r = uniform_run
    assert abs(r["volume_error"]) < VOLUME_TOLERANCE
    assert r["clipped"] == 0.0
    assert_sane(r["flow"])
    # steady flow: the kinetic energy never grows above its normal-flow value, nor falls far below it
    assert r["kinetic"].max() <= r["ke0"] * (1.0 + 1e-6)
    assert r["kinetic"].min() >= 0.9 * r["ke0"]


def test_uniform_flow_keeps_the_normal_depth(uniform_run):
    """Order 2 is exact for uniform flow on a linear bed (docs/validation.md: 0.025 % of h_n); what is left
    is the boundary cells: at Fr 3 on the 1/20 slope the worst (inlet)
    cell is 1.0e-3 off at ds = 10 m, 4.2e-4 at the 5 m used here. 1e-3 is the bound of
    tests/flow/test_validation_manning.py for max |h/h_n - 1|. (The inflow ghost's depth floor is
    0.25 h_c, below h_n up to Fr 8; a floor of 0.5 h_c exceeds h_n at Fr 3 and sets the inlet cells 3 %
    too deep.)"""
    r = uniform_run
    deviation = np.abs(r["state"]["h"] / r["depth"] - 1.0)
    assert deviation.max() < 1e-3, deviation.max(axis=1)


def test_uniform_flow_carries_its_discharge_exactly(uniform_run):
    """Friction is semi-implicit inside each SSP-RK2 stage with the stage's starting speed, so the
    uniform flow is a fixed point of both stages: the stored discharge is the inflow q to round-off
    (with friction applied once after the transport it sat below q by g h S dt / (2 q), up to 0.7 %
    at Fr 3)."""
    r = uniform_run
    error = np.abs(r["state"]["hu"] / r["q"] - 1.0).max()
    assert error < 1e-9, error
    assert np.abs(r["state"]["hv"]).max() < 1e-9 * r["q"]  # nothing turns across a straight channel


# ---- a lake 20 m deep on slope 1/20, fed by a zero discharge ---------------------------------------------

LAKE_LEVEL = 20.0  # [m]
# The bed rises downstream (slope -1/20) from -0.25 m in the inlet cell to 23.5 m in the last cell
# (z_outlet is the bed of the last cell centre): 20.25 m deep at the inlet, whose inflow carries zero
# discharge, and a dry beach of three cells against the outlet wall.
LAKE = dict(length=500.0, width=10.0, ds=25.0, nj=3, slope=-0.05, z_outlet=23.5)


@pytest.fixture(scope="module")
def lake():
    raw = channel("lake", **LAKE, boundary={"xi_min": {"kind": "inflow_discharge", "discharge": 0.0}},
                  initial={"kind": "still", "level": LAKE_LEVEL})  # the other sides are walls
    return build_simulation(Scene.from_dict(raw))


def test_lake_twenty_metres_deep_with_a_shoreline_stays_at_rest(lake):
    flow = lake.flow
    flow.set_state(*_still(flow, LAKE_LEVEL))
    ledger = Ledger(flow)
    h0 = flow.get_state()["h"]
    assert h0.max() > 20.0 and (h0 == 0).any()  # 20 m at the inlet, a dry beach at the outlet
    lake.run(duration=60.0)  # 1.7 crossings of c = 14 m/s over the 400 m lake
    state = flow.get_state()
    wet = h0 > 0
    assert np.abs(state["u"]).max() < 1e-12 and np.abs(state["v"]).max() < 1e-12
    assert np.abs(state["z_s"] - LAKE_LEVEL)[wet].max() < 1e-11
    np.testing.assert_array_equal(state["h"] == 0, ~wet)
    assert abs(ledger.error()) < VOLUME_TOLERANCE
    assert flow.boundary_volume_total()["xi_min"] == 0.0  # zero discharge brings no water


def test_one_millimetre_sheet_runs_down_the_beach_into_the_lake(lake):
    """Depths from 1 mm (the beach) to 20 m (the inlet) in one run; zero inflow and walls: no energy
    enters, so the mechanical energy of the water can only fall (friction, numerical dissipation)."""
    flow = lake.flow
    h, u, v = _still(flow, LAKE_LEVEL)
    beach = h == 0
    h = np.where(beach, 1e-3, h)
    flow.set_state(h, u, v)
    ledger = Ledger(flow)
    _, e0 = flow_energy(flow)
    energies = []
    for _ in range(10):
        lake.run(duration=10.0)
        assert_sane(flow)
        energies.append(flow_energy(flow)[1])
    state = flow.get_state()
    assert abs(ledger.error()) < VOLUME_TOLERANCE and flow.clipped_volume == 0.0
    assert max(energies) <= e0 and np.all(np.diff(energies) <= 0.0), (e0, energies)
    assert state["h"][-1].max() < 1e-3  # the top of the beach drains
    assert np.hypot(state["u"], state["v"])[beach].max() < 1.0  # a sheet flow, no runaway speed


def test_one_millimetre_sheet_alone_on_slope_one_in_twenty_runs_down(lake):
    """The same slope without the lake: a 1 mm sheet at rest on every cell, closed by the walls and the
    zero-discharge inflow. It must run down towards the inlet, finite, h >= 0, its volume kept and its
    energy falling. (The CFL step of a 1 mm sheet is dt_max = 10 s, in which the first, frictionless
    SSP-RK2 stage accelerates it by g S dt = 4.9 m/s: Courant 2 in the second stage. Before the flow
    learnt to split such a step (Simulation.recovered_steps) the run aborted at t = 0.)"""
    flow = lake.flow
    h = np.full(flow.grid.shape, 1e-3)
    flow.set_state(h, 0 * h, 0 * h)
    ledger = Ledger(flow)
    _, e0 = flow_energy(flow)
    lake.run(duration=100.0)
    assert_sane(flow)
    assert abs(ledger.error()) < VOLUME_TOLERANCE and flow.clipped_volume == 0.0
    assert flow_energy(flow)[1] <= e0
    state = flow.get_state()
    assert state["h"][0].mean() > 1e-3 > state["h"][-1].mean()  # water gathers at the low (inlet) end


def test_dry_channel_with_zero_discharge_stays_dry(lake):
    """Every cell dry, the inflow carrying Q = 0 over its dry inlet cell. (The inflow ghost's velocity
    q / h was once 0 / 0 there: NaN in the first step.)"""
    flow = lake.flow
    flow.set_state(*_still(flow, -100.0))  # every cell dry, the zero-discharge inflow included
    ledger = Ledger(flow)
    lake.run(duration=50.0)
    state = flow.get_state()
    assert np.all(state["h"] == 0.0) and np.all(state["hu"] == 0.0) and np.all(state["hv"] == 0.0)
    assert flow.volume() == 0.0 and ledger.error() == 0.0


def _still(flow, level):
    z = flow.z_bed.to_numpy()
    h = np.maximum(0.0, level - z)
    return h, np.zeros_like(h), np.zeros_like(h)


# ---- slope 0, dry start: a wetting front fills the basin, then the inflow stops -------------------------

FILL_Q, FILL_STOP = 5.0, 40.0  # [m3/s] until t = 40 s, falling to 0 at 41 s (zero discharge after)


def test_flat_dry_basin_fills_behind_a_wetting_front_then_rests_with_zero_discharge():
    raw = channel("fill", length=100.0, width=10.0, ds=5.0, nj=3, slope=0.0,
                  boundary={"xi_min": {"kind": "inflow_discharge",
                                       "hydrograph": [[0.0, FILL_Q], [FILL_STOP, FILL_Q], [FILL_STOP + 1.0, 0.0]]}},
                  initial={"kind": "dry"})
    sim = build_simulation(Scene.from_dict(raw))
    flow = sim.flow
    ledger = Ledger(flow)
    assert flow.volume() == 0.0
    s = flow.grid.s_cell
    influx_bound, h_inlet_max, energies, fronts = 0.0, 0.0, [], []
    q = FILL_Q / 10.0
    h_c = (q * q / G) ** (1.0 / 3.0)
    for t_next in sorted(set(np.arange(4.0, 121.0, 4.0)) | {FILL_STOP + 1.0}):  # land on the kinks too
        t0 = sim.clock.time
        sim.run(until=t_next)
        h = flow.h.to_numpy()
        assert_sane(flow)
        h_inlet_max = max(h_inlet_max, h[0].max())
        t = sim.clock.time
        # energy entering with the inflow, bounded through its ghost state (flow/boundaries.py: ghost
        # depth h_g >= f h_c, f = INFLOW_WETTING_FRACTION, velocity q / h_g): per unit discharge
        # u_g^2 / 2 + g h_g <= g h_c / (2 f^2) + g max(h_inlet, f h_c)
        inflow = FILL_Q * (min(t, FILL_STOP + 1.0) - min(t0, FILL_STOP + 1.0))
        f = INFLOW_WETTING_FRACTION
        influx_bound += 1000.0 * inflow * G * (h_c / (2.0 * f * f) + max(h_inlet_max, f * h_c))
        energies.append((t, flow_energy(flow)[1], influx_bound))
        wet = (h > 1e-3).all(axis=1)  # rows wet across the whole section
        assert np.all(wet[:wet.sum()]), wet  # contiguous from the inlet: one front, no islands
        fronts.append((t, s[wet].max() if wet.any() else 0.0, h.max()))
        assert abs(ledger.error()) < VOLUME_TOLERANCE
    # the volume is exactly the inflow: 5 m3/s for 40 s plus the 1 s ramp to zero
    assert flow.boundary_volume_total()["xi_min"] == pytest.approx(FILL_Q * (FILL_STOP + 0.5), rel=1e-12)
    assert flow.volume() == pytest.approx(FILL_Q * (FILL_STOP + 0.5), rel=1e-12)
    assert flow.clipped_volume == 0.0
    # the wetting front: at t = 8 s it has left the inlet but not reached the far wall; the wet part is
    # contiguous from the inlet and never ahead of the fastest dry-bed front: u + 2 sqrt(g h) of the
    # inflow ghost (velocity at most q / (f h_c)) and of the deepest water, plus one cell of slack
    t8, front8, _ = fronts[1]  # the second chunk ends at 8 s
    assert t8 == pytest.approx(8.0) and 10.0 < front8 < 90.0
    for t, front, hmax in fronts:
        assert front <= (q / (INFLOW_WETTING_FRACTION * h_c) + 2.0 * np.sqrt(G * hmax)) * t + 5.0, (t, front)
    h = flow.h.to_numpy()
    assert (h > 0.05).all()  # filled: 202.5 m3 on 1000 m2, 0.2 m mean depth, everywhere wet
    # energy: below what the inflow can bring in; after the inflow stops it only falls
    for t, e, bound in energies:
        assert e <= bound, (t, e, bound)
    after = [e for t, e, _ in energies if t >= FILL_STOP + 1.0]
    assert np.all(np.diff(after) <= 0.0), after
