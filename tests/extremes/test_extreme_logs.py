"""Extremes matrix, log half (issue 5): 1 log and 5,000 logs, logs packed edge to edge at release, a log
longer than the channel is wide, wood of density 300 and 1200 kg/m3, contacts ten times stiffer.

Each coupled case keeps the flow's volume to round-off, no element leaves the channel
(coupling.lost_elements == 0 at every check) and the logs' kinetic energy stays below that of the logs
all moving at the fastest flow speed seen (drag can only pull a log towards the local flow velocity,
and the dissipative contacts only pass energy on). Logs are built once per case (a LogSystem compiles
its kernels, ~2 s).
"""

import math

import numpy as np
import pytest

from taichi_driftwood.build import build_flow, build_simulation
from taichi_driftwood.build_logs import dem_params, log_shapes, obstacles
from taichi_driftwood.config import Scene, make_geometry
from taichi_driftwood.coupling import FlowLogCoupler
from taichi_driftwood.logs import DemFeatures, DemParams, LogShape, LogSystem, Obstacles, reference_log
from taichi_driftwood.logs.params import stable_dt
from taichi_driftwood.logs.shapes import A2, A3
from taichi_driftwood.simulation import Simulation

from extreme_cases import G, RHO, VOLUME_TOLERANCE, Ledger, assert_sane, flow_energy, max_flow_speed, uniform_channel

D = 0.2  # log (element) diameter [m], the paper's


class CoupledRun:
    """Runs a coupled Simulation in chunks and records what the checks need at the end of each chunk."""

    def __init__(self, sim):
        self.sim, self.flow, self.logs, self.coupling = sim, sim.flow, sim.logs, sim.coupling
        self.ledger = Ledger(self.flow)
        self.ke_flow0 = flow_energy(self.flow)[0]
        self.mass = np.array([m for m in self.logs._log_mass_host])  # with added mass [kg]
        self.u_max = max_flow_speed(self.flow)
        self.lost, self.log_ke, self.flow_ke = [], [], []

    def run(self, until, chunks=10):
        start = self.sim.clock.time
        for k in range(1, chunks + 1):
            self.sim.run(until=start + (until - start) * k / chunks)
            self.u_max = max(self.u_max, max_flow_speed(self.flow))
            self.lost.append(self.coupling.lost_elements)
            self.log_ke.append(self.logs.kinetic_energy())
            self.flow_ke.append(flow_energy(self.flow)[0])
            assert_sane(self.flow)
            assert np.all(np.isfinite(self.logs.element_positions()))

    def assert_conserved_and_bounded(self):
        assert abs(self.ledger.error()) < VOLUME_TOLERANCE, self.ledger.error()
        assert self.flow.clipped_volume == 0.0
        assert max(self.lost) == 0 and self.coupling.past_end_elements == 0
        bound = 0.5 * self.mass.sum() * self.u_max ** 2
        assert max(self.log_ke) <= bound, (max(self.log_ke), bound)


def log_scene(name, *, width, length, ds, nj, depth, speed, logs, **sections):
    """Uniform flow ``depth`` deep at mean speed ``speed`` (n = 0.03) with a [logs] section."""
    slope = (speed * 0.03 / depth ** (2.0 / 3.0)) ** 2
    raw, q = uniform_channel(name, depth=depth, slope=slope, manning=0.03, width=width, length=length, ds=ds,
                             nj=nj, logs=logs, **sections)
    return raw


# ---- one log, wood of density 300 and 1200 kg/m3 ---------------------------------------------------

U = 0.7  # flow speed [m/s] of the density cases: a 1200 kg/m3 log on the bed slides at 0.14 m/s


def _sliding_speed(u_flow, density, p=DemParams()):
    """Speed of a sunken element whose drag balances its Coulomb bed friction:
    0.5 rho C_D A2 d^2 (u - v)^2 = mu_bed g A3 d^3 (sigma - rho) (docs/logs.md, Grounding)."""
    slip = math.sqrt(p.mu_bed * G * A3 * D ** 3 * (density - RHO) / (0.5 * RHO * p.C_D * A2 * D ** 2))
    return max(0.0, u_flow - slip)


@pytest.fixture(scope="module", params=[300.0, 1200.0], ids=lambda rho: f"density{rho:g}")
def one_log(request):
    density = request.param
    raw = log_scene(f"one_log_{density:g}", width=10.0, length=80.0, ds=4.0, nj=5, depth=1.0, speed=U,
                    logs={"count": 1, "lengths": [4.0], "density": density,
                          "release": {"s_start": 10.0, "s_end": 20.0, "eta_from": 0.3, "eta_to": 0.7}})
    sim = build_simulation(Scene.from_dict(raw))
    run = CoupledRun(sim)
    x0 = sim.logs.log_state()["centroid"][0].copy()
    run.run(until=20.0)
    return density, run, x0


def test_one_log_keeps_the_water_and_stays_in_the_channel(one_log):
    density, run, _ = one_log
    run.assert_conserved_and_bounded()
    assert max(run.flow_ke) <= run.ke_flow0 * (1.0 + 1e-3)  # one log only takes energy from the flow


def test_light_log_floats_and_drifts_at_the_flow_speed_heavy_log_grounds_and_slides_slowly(one_log):
    density, run, x0 = one_log
    logs = run.logs
    state = logs.log_state()
    speed = float(np.hypot(*state["velocity"][0]))
    u_local = float(np.hypot(*logs.flow_velocity.to_numpy()[: logs.n_elements].mean(axis=0)))
    depth = logs.flow_depth.to_numpy()[: logs.n_elements]
    travelled = state["centroid"][0, 0] - x0[0]
    if density < RHO:
        # draft 0.07 m in 1 m of water: afloat; after 20 s (relaxation ~1 s) at the local flow speed
        assert depth.min() > 0.5
        assert abs(speed / u_local - 1.0) < 0.02, (speed, u_local)
        assert travelled > 0.8 * U * 20.0
    else:
        # wood heavier than water has no draft and always lies on the bed (submerged weight 1.6 N per
        # element): it slides where drag and bed friction balance, at 0.14 m/s in a 0.7 m/s current
        v_slide = _sliding_speed(u_local, density)
        assert abs(speed - v_slide) < 0.02, (speed, v_slide)
        assert speed < 0.3 * u_local
        assert 0.0 < travelled < 0.3 * U * 20.0


# ---- 5,000 logs ------------------------------------------------------------------------------------


def test_five_thousand_logs_a_few_coupled_steps():
    """5,000 logs of 0.4 m (10,000 elements) on a lattice (0.2 m clear gaps along, 0.3 m across,
    25 % of the plan area) in 20 m x 120 m of uniform flow; the scene's seeded random release is
    replaced by the lattice, since release.random_cluster places 250 logs in ~10 s and would take
    hours for 5,000. Three coupled flow steps of 400 DEM steps each."""
    across = -9.25 + 0.5 * np.arange(38)
    along = 20.0 + 0.6 * np.arange(132)
    xy = np.array([[x, y] for x in along for y in across])[:5000]
    raw = log_scene("logs5000", width=20.0, length=120.0, ds=6.0, nj=5, depth=1.0, speed=1.0,
                    logs={"count": 5000, "lengths": [0.4],
                          "release": {"s_start": 19.0, "s_end": 100.0}})
    scene = Scene.from_dict(raw)
    geometry = make_geometry(scene)
    flow = build_flow(scene, geometry)
    logs = LogSystem(log_shapes(scene), xy, np.zeros(len(xy)), obstacles=obstacles(scene, geometry),
                     params=dem_params(scene), features=DemFeatures(drag=True, grounding=True, log_contacts=True))
    coupling = FlowLogCoupler(geometry.grid, flow, logs)
    assert logs.n_logs == 5000 and logs.n_elements == 10000
    run = CoupledRun(Simulation(flow, logs=logs, coupling=coupling))
    run.run(until=0.6, chunks=3)
    run.assert_conserved_and_bounded()
    # the lattice drifts apart-free: no contact presses anything
    assert logs.max_overlap() < 1e-3 * D
    # what the logs took from the water in the last step is what the water lost (round-off)
    gained, lost = coupling.momentum_exchange(run.sim.clock.last_dt)
    assert np.linalg.norm(gained) > 0
    np.testing.assert_allclose(lost, gained, rtol=1e-10, atol=1e-10 * np.linalg.norm(gained))
    x = logs.element_positions()
    assert np.abs(x[:, 1]).max() < 10.0 and x[:, 0].min() > 0.0


# ---- a log longer than the channel is wide ---------------------------------------------------------


def test_log_longer_than_the_channel_width_drifts_without_leaving_it():
    """config/consistency.py refuses only logs longer than the reach; a 6 m log in a 4 m channel is
    accepted, released within about 35 degrees of the channel axis (bank clearance) and must then drift
    between the banks, never through them."""
    raw = log_scene("long_log", width=4.0, length=60.0, ds=3.0, nj=4, depth=1.0, speed=1.0,
                    logs={"count": 1, "lengths": [6.0], "release": {"s_start": 10.0, "s_end": 16.0}})
    sim = build_simulation(Scene.from_dict(raw))
    run = CoupledRun(sim)
    x0 = sim.logs.log_state()["centroid"][0].copy()
    run.run(until=20.0)
    run.assert_conserved_and_bounded()
    y = sim.logs.element_positions()[:, 1]
    assert np.abs(y).max() < 2.0  # element centres between the banks at y = +-2 m
    assert sim.logs.log_state()["centroid"][0, 0] - x0[0] > 10.0  # carried down, not wedged


# ---- packed edge to edge at release, into a pile-up at a rack of piers: paper and 10x stiff contacts --

WIDTH = 4.0                                   # banks at y = 0 and y = 4 m
PIERS = [[0.0, y, 0.45] for y in 0.5 + np.arange(4)]   # 0.9 m piers, 0.1 m gaps: no log fits through
SHAPE = LogShape(2.0, D)                      # 10 elements
CURRENT = 2.0                                 # [m/s], the flow the logs feel (prescribed)
PAPER = dict(k_n=5e5, k_s=1.5e5, dt=5e-4)
STIFF = dict(k_n=5e6, k_s=1.5e6, dt=5e-4 / math.sqrt(10.0))  # omega dt unchanged: dt ~ 1 / sqrt(k)


def _packed():
    """18 logs side by side (centres one diameter apart: touching) in each of 3 rows whose tips touch."""
    ys = 0.3 + D * np.arange(18)
    xs = -2.0 - SHAPE.length * np.arange(3)
    return np.array([[x, y] for x in xs for y in ys])


def _pile_up(contact):
    raw = log_scene("pileup_params", width=WIDTH, length=40.0, ds=4.0, nj=2, depth=1.0, speed=1.0,
                    logs={"count": 1, "lengths": [SHAPE.length], "release": {"s_start": 5.0, "s_end": 10.0}},
                    dem=contact)
    params = dem_params(Scene.from_dict(raw))  # the scene accepts the stiff contact law and its step
    assert params.dt <= stable_dt(params, [SHAPE])
    centroids = _packed()
    n = len(centroids)
    x = np.linspace(-30.0, 10.0, 9)
    banks = Obstacles(circles=PIERS, left_bank=np.stack([x, np.zeros_like(x)], 1),
                      right_bank=np.stack([x, np.full_like(x, WIDTH)], 1))
    system = LogSystem([SHAPE] * n, centroids, np.zeros(n), np.tile([CURRENT, 0.0], (n, 1)), obstacles=banks,
                       params=params, features=DemFeatures(drag=True, log_contacts=True))
    system.set_flow([CURRENT, 0.0])
    steps_per_second = round(1.0 / params.dt)
    system.advance(steps_per_second // 5)  # 0.2 s: the packed logs drift, the front row 0.15 m short of the piers
    release_overlap = system.max_overlap()
    energy = [system.kinetic_energy()]
    inside, through = [], []
    for _ in range(8):  # 4 s more: the three rows ram the rack and settle into a jam
        system.advance(steps_per_second // 2)
        xe = system.element_positions()
        inside.append(bool(np.all((xe[:, 1] > 0.0) & (xe[:, 1] < WIDTH))))
        through.append(bool(np.any(xe[:, 0] > 0.0)))
        energy.append(system.kinetic_energy())
    return dict(params=params, system=system, release_overlap=release_overlap, energy=np.array(energy),
                inside=inside, through=through, overlap=system.max_overlap(), contacts=system.contact_count())


@pytest.fixture(scope="module")
def pile_ups():
    return {"paper": _pile_up(PAPER), "stiff": _pile_up(STIFF)}


@pytest.mark.parametrize("contact", ["paper", "stiff"])
def test_logs_packed_edge_to_edge_release_without_overlap_and_jam_at_the_piers(pile_ups, contact):
    r = pile_ups[contact]
    n = r["system"].n_logs
    assert r["release_overlap"] < 1e-6 * D  # touching at equal speed: nothing presses at release
    assert all(r["inside"]) and not any(r["through"])
    assert r["contacts"] > 2 * n  # a dense jam, not a queue
    # energy: never above the 0.5 M U^2 they were released with; the jam comes to rest (as in
    # tests/logs/test_pileup.py)
    assert r["energy"][1:].max() <= r["energy"][0] and r["energy"][-1] < 1e-2 * r["energy"][0]
    # overlap bound of tests/logs/test_pileup.py: the larger of the jam's drag shared by the piers
    # (static, ~1/k_n) and a log arriving end-on at the current speed (dynamic, ~1/sqrt(k_n)), x 1.2
    p = r["params"]
    c = 0.5 * p.rho_w * p.C_D * A2 * D ** 2
    static = r["system"].n_elements * c * CURRENT ** 2 / (len(PIERS) * p.k_n)
    dynamic = CURRENT * math.sqrt(reference_log(SHAPE, p).mass / p.k_n)
    assert r["overlap"] < 1.2 * max(static, dynamic), (r["overlap"], static, dynamic)


def test_ten_times_stiffer_contacts_overlap_less(pile_ups):
    paper, stiff = pile_ups["paper"]["overlap"], pile_ups["stiff"]["overlap"]
    # 10x k_n: static overlaps fall 10x, impacts sqrt(10) = 3.2x; at least the impact factor, 20 % slack
    assert stiff < paper / math.sqrt(10.0) * 1.2, (stiff, paper)


def test_zz_print(pile_ups, one_log):
    for k, r in pile_ups.items():
        print("PILE", k, r["release_overlap"], r["overlap"], r["contacts"], r["energy"] / r["energy"][0])
