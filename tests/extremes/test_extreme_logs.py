"""Extremes matrix, log half (issue 5): 1 log and 5,000 logs, logs packed edge to edge at release, a log
longer than the channel is wide, wood of density 300 and 1200 kg/m3, contacts ten times stiffer.

Each coupled case keeps the flow's volume to round-off, no element leaves the channel
(coupling.lost_elements == 0 at every check) and the logs' kinetic energy stays below that of the logs
all moving at the fastest flow speed seen (drag can only pull a log towards the local flow velocity,
and the dissipative contacts only pass energy on). Each case builds its logs once (a LogSystem compiles
its kernels: seconds).
"""

import contextlib
import math
import signal

import numpy as np
import pytest

from taichi_driftwood.build import build_flow, build_simulation
from taichi_driftwood.build import validate
from taichi_driftwood.build.logs import obstacles
from taichi_driftwood.build.params import dem_params
from taichi_driftwood.config import Scene
from taichi_driftwood.config.presets import PAPER_CONTACTS, stiffer_contacts
from taichi_driftwood.coupling import CoupledModel, FlowLogCoupler
from taichi_driftwood.logs import DemFeatures, DemParams, LogShape, LogSystem, Obstacles, reference_log
from taichi_driftwood.logs.timestep import stable_dt
from taichi_driftwood.logs.shapes import A2, A3
from taichi_driftwood.simulation import Simulation

from extreme_cases import (G, RHO, VOLUME_TOLERANCE, Ledger, assert_sane, checked_scene, flow_energy, max_flow_speed,
                           uniform_channel)

D = 0.2  # log (element) diameter [m], the paper's


class CoupledRun:
    """Runs a coupled Simulation in chunks and records what the checks need at the end of each chunk."""

    def __init__(self, sim):
        self.sim, self.flow, self.logs, self.coupling = sim, sim.flow, sim.logs, sim.coupling
        self.ledger = Ledger(self.flow)
        self.ke_flow0 = flow_energy(self.flow)[0]
        self.mass = self.logs.log_mass.to_numpy()[: self.logs.n_logs]  # with added mass [kg]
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


# ---- wood of density 300 and 1200 kg/m3 ---------------------------------------------------

U = 0.7  # flow speed [m/s] of the density cases: a 1200 kg/m3 log on the bed slides at 0.14 m/s


def _sliding_speed(u_flow, density, p: DemParams):
    """Speed of a sunken element whose drag balances its Coulomb bed friction:
    0.5 rho C_D A2 d^2 (u - v)^2 = mu_bed g A3 d^3 (sigma - rho) (docs/logs.md, Grounding)."""
    slip = math.sqrt(p.mu_bed * G * A3 * D ** 3 * (density - RHO) / (0.5 * RHO * p.C_D * A2 * D ** 2))
    return max(0.0, u_flow - slip)


def _direct_logs(scene, shapes, centroids, angles):
    """Flow, logs and coupling of a scene as build_simulation makes them, but with the logs placed here
    (the build places them at random; this also lets logs of different wood share one run)."""
    site = validate(scene)
    flow = build_flow(scene, site)
    logs = LogSystem(shapes, np.asarray(centroids, float), np.asarray(angles, float),
                     obstacles=obstacles(site), params=dem_params(scene),
                     features=DemFeatures(drag=True, grounding=True, log_contacts=True))
    return Simulation(CoupledModel(flow, FlowLogCoupler(site.grid, flow, logs)))


DENSITIES = (300.0, 1200.0)  # [kg/m3]: log 0 and log 1, 5 m apart across the channel


@pytest.fixture(scope="module")
def two_woods():
    raw = log_scene("two_woods", width=10.0, length=80.0, ds=4.0, nj=5, depth=1.0, speed=U,
                    logs={"count": 2, "lengths": [4.0], "release": {"s_start": 10.0, "s_end": 20.0}})
    shapes = [LogShape(4.0, D, density=rho) for rho in DENSITIES]
    sim = _direct_logs(Scene.from_dict(raw), shapes, [[15.0, -2.5], [15.0, 2.5]], [0.0, 0.0])
    run = CoupledRun(sim)
    x0 = sim.logs.log_state()["centroid"][:, 0].copy()
    run.run(until=20.0)
    return run, x0


def test_logs_of_light_and_heavy_wood_keep_the_water_and_stay_in_the_channel(two_woods):
    run, _ = two_woods
    run.assert_conserved_and_bounded()
    assert max(run.flow_ke) <= run.ke_flow0 * (1.0 + 1e-3)  # two logs only take energy from the flow


@pytest.mark.parametrize("k", [0, 1], ids=[f"density{rho:g}" for rho in DENSITIES])
def test_light_log_floats_and_drifts_at_the_flow_speed_heavy_log_grounds_and_slides_slowly(two_woods, k):
    run, x0 = two_woods
    logs = run.logs
    state = logs.log_state()
    speed = float(np.hypot(*state["velocity"][k]))
    first, count = int(logs.first[k]), int(logs.count[k])
    mine = slice(first, first + count)
    u_local = float(np.hypot(*logs.flow_velocity.to_numpy()[mine].mean(axis=0)))
    depth = logs.flow_depth.to_numpy()[mine]
    travelled = state["centroid"][k, 0] - x0[k]
    if DENSITIES[k] < RHO:
        # draft 0.07 m in 1 m of water: afloat. Pulled from rest by quadratic drag, a log closes on the
        # flow speed as u - v < m_e / (c t) (m_e with added mass, c = rho C_D A2 d^2 / 2): 1.1 cm/s after
        # 20 s; 1.5x for the flow seen along the way (it varies by ~1 % near the log)
        p = logs.params
        m_e = RHO * (DENSITIES[k] / RHO + p.C_M) * A3 * D ** 3
        c = 0.5 * RHO * p.C_D * A2 * D ** 2
        assert depth.min() > 0.5
        assert abs(u_local - speed) < 1.5 * m_e / (c * 20.0), (speed, u_local, m_e / (c * 20.0))
        assert travelled > 0.8 * U * 20.0
    else:
        # wood heavier than water has no draft and always lies on the bed (submerged weight 8.2 N per
        # element, friction 4.9 N): it slides where drag and bed friction balance, 0.12 m/s in 0.68 m/s
        v_slide = _sliding_speed(u_local, DENSITIES[k], logs.params)
        assert abs(speed - v_slide) < 0.02, (speed, v_slide)
        assert speed < 0.3 * u_local
        assert 0.0 < travelled < 0.3 * U * 20.0


# ---- 5,000 logs ------------------------------------------------------------------------------------

LATTICE_LOG = LogShape(0.4, D)  # 2 elements


def test_five_thousand_logs_a_few_coupled_steps():
    """5,000 logs of 0.4 m (10,000 elements) on a lattice (0.2 m clear gaps along, 0.3 m across, 25 %
    of the plan area) in 20 m x 120 m of uniform flow, three coupled flow steps of 400 DEM steps. The
    scene (flow, banks, contact law) is a one-log scene: a 5,000-log scene cannot be validated in
    reasonable time (see the next test)."""
    across = -9.25 + 0.5 * np.arange(38)
    along = 20.0 + 0.6 * np.arange(132)
    xy = np.array([[x, y] for x in along for y in across])[:5000]
    raw = log_scene("logs5000", width=20.0, length=120.0, ds=6.0, nj=5, depth=1.0, speed=1.0,
                    logs={"count": 1, "lengths": [LATTICE_LOG.length], "release": {"s_start": 19.0, "s_end": 100.0}})
    sim = _direct_logs(Scene.from_dict(raw), [LATTICE_LOG] * len(xy), xy, np.zeros(len(xy)))
    logs, coupling = sim.logs, sim.coupling
    assert logs.n_logs == 5000 and logs.n_elements == 10000
    run = CoupledRun(sim)
    run.run(until=0.6, chunks=3)
    run.assert_conserved_and_bounded()
    assert logs.max_overlap() < 1e-3 * D  # the lattice drifts as a whole: nothing presses
    # what the logs took from the water in the last step is what the water lost (round-off)
    gained, lost = coupling.momentum_exchange(run.sim.clock.last_dt)
    assert np.linalg.norm(gained) > 0
    np.testing.assert_allclose(lost, gained, rtol=1e-10, atol=1e-10 * np.linalg.norm(gained))
    x = logs.element_positions()
    assert np.abs(x[:, 1]).max() < 10.0 and x[:, 0].min() > 0.0


class DeadlineExceeded(BaseException):
    """Raised by the alarm. Not an Exception: library code that wraps whatever an ``except Exception``
    catches (NumPy turned a TimeoutError raised inside ``int(axis)`` into a TypeError) lets it through."""


@contextlib.contextmanager
def _deadline(seconds):
    def expire(signum, frame):
        raise DeadlineExceeded(f"still running after {seconds} s")
    previous = signal.signal(signal.SIGALRM, expire)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        signal.signal(signal.SIGALRM, previous)


VALIDATION_TIME = 3.0  # [s] allowed for validating a 5,000-log scene

SLOW_RELEASE_REASON = (
    "build/validate.py places the release (site.random_cluster) at validation. The "
    "test is vectorised and limited to nearby logs and rows, and the build reuses the placement, but each "
    "candidate still costs about a millisecond of NumPy calls (centreline point and tangent, bank "
    "distances), so 5,000 logs take more than the 3 s allowed here")


@pytest.mark.xfail(reason=SLOW_RELEASE_REASON, strict=True, raises=DeadlineExceeded)
def test_a_scene_of_five_thousand_logs_validates_in_seconds():
    raw = log_scene("logs5000_scene", width=20.0, length=200.0, ds=10.0, nj=5, depth=1.0, speed=1.0,
                    logs={"count": 5000, "lengths": [LATTICE_LOG.length],
                          "release": {"s_start": 10.0, "s_end": 170.0}})  # 12.5 % of the region
    with _deadline(VALIDATION_TIME):
        scene = checked_scene(raw)
    assert scene.logs.count == 5000


# ---- a log longer than the channel is wide ---------------------------------------------------------


@pytest.mark.parametrize("width, length, count, seed", [(50.0, 8.0, 100, 0), (4.0, 6.0, 1, 0)],
                         ids=["100_logs_8m_in_50m", "6m_log_in_4m"])
def test_release_puts_every_element_inside_the_banks(width, length, count, seed):
    """Logs longer than the distance from their centre to a bank must not be released through it (the
    release once tested only the unsigned distance of the ends to the bank lines: 9 of these 100 logs,
    and the 6 m log in the 4 m channel, poked through a bank and stayed there)."""
    from taichi_driftwood.site import random_cluster
    raw = log_scene("release", width=width, length=200.0, ds=10.0, nj=5, depth=1.0, speed=1.0,
                    logs={"count": count, "lengths": [length],
                          "release": {"seed": seed, "s_start": 10.0, "s_end": 150.0}})
    scene = Scene.from_dict(raw)
    grid = validate(scene).grid
    rel = scene.logs.release
    pose = random_cluster(grid, [length] * count, D, (rel.s_start, rel.s_end), (rel.eta_from, rel.eta_to), seed)
    offsets = reference_log(LogShape(length, D), DemParams()).offsets
    axis = np.stack([np.cos(pose.angle), np.sin(pose.angle)], axis=1)
    y = pose.centroid[:, None, 1] + offsets[None, :] * axis[:, None, 1]  # element centres across [m]
    straddling = int(np.sum(np.any(np.abs(y) >= 0.5 * width, axis=1)))
    assert straddling == 0, f"{straddling} of {count} logs released with elements beyond a bank"


def test_log_longer_than_the_channel_width_wedges_at_a_pier_without_leaving_the_channel():
    """build/validate.py refuses only logs longer than the reach: a 12 m log in a 10 m channel is
    accepted (one log, built by build_simulation), then placed on the axis at 30 degrees, 15 m above a
    1 m pier 3 m off the axis. It drifts, strikes the pier with its leading end, turns to 56 degrees and
    wedges between the pier and the banks: no element may cross a bank, the contacts stay shallow and
    the log comes to rest."""
    raw = log_scene("long_log", width=10.0, length=80.0, ds=4.0, nj=5, depth=1.0, speed=U,
                    logs={"count": 1, "lengths": [12.0], "release": {"s_start": 20.0, "s_end": 30.0}},
                    pier=[{"shape": "circle", "s": 40.0, "eta": 0.8, "diameter": 1.0}])
    sim = build_simulation(Scene.from_dict(raw))
    logs = sim.logs
    logs.set_log_state([[25.0, 0.0]], [np.deg2rad(30.0)], [[0.0, 0.0]], [0.0])
    sim.coupling.locator.seed(logs.element_positions())
    run = CoupledRun(sim)
    run.run(until=30.0)
    run.assert_conserved_and_bounded()
    state = logs.log_state()
    y = logs.element_positions()[:, 1]
    assert np.abs(y).max() < 5.0  # element centres between the banks at y = +-5 m
    assert 30.0 < state["centroid"][0, 0] < 40.0 and np.rad2deg(state["angle"][0]) > 45.0  # wedged across
    assert np.hypot(*state["velocity"][0]) < 1e-3  # and held there
    contacts = sim.callbacks["logs"].func.history  # the monitor resets max_overlap every second
    # overlap bound: the whole log (334 kg) stopped undamped from the fastest flow speed, u sqrt(M / k_n)
    impact = run.u_max * math.sqrt(run.mass.sum() / logs.params.k_n)
    assert max(contacts.max_overlap) < impact and max(contacts.lost_elements) == 0


# ---- packed edge to edge at release, into a pile-up at a rack of piers: paper and 10x stiff contacts --

WIDTH = 4.0                                   # banks at y = 0 and y = 4 m
PIERS = [[0.0, y, 0.45] for y in 0.5 + np.arange(4)]   # 0.9 m piers, 0.1 m gaps: no log fits through
SHAPE = LogShape(2.0, D)                      # 10 elements
CURRENT = 2.0                                 # [m/s], the flow the logs feel (prescribed)
PAPER = dict(PAPER_CONTACTS, dt=5e-4)  # the paper's springs and dashpots and step
# k_n = 5e6, k_s = 1.5e6 N/m; dashpots x sqrt(10) keep the damping ratio (the restitution); the step
# scaled by 1/sqrt(10) keeps omega dt
STIFF = dict(stiffer_contacts(10.0), dt=5e-4 / math.sqrt(10.0))


def _packed():
    """18 logs side by side (centres one diameter apart: touching) in each of 3 rows whose tips touch."""
    ys = 0.3 + D * np.arange(18)
    xs = -2.0 - SHAPE.length * np.arange(3)
    return np.array([[x, y] for x in xs for y in ys])


def _pile_up(contact):
    raw = log_scene("pileup_params", width=WIDTH, length=40.0, ds=4.0, nj=2, depth=1.0, speed=1.0,
                    logs={"count": 1, "lengths": [SHAPE.length], "release": {"s_start": 5.0, "s_end": 10.0}},
                    dem=contact)
    params = dem_params(checked_scene(raw))  # the scene accepts the stiff contact law and its step
    assert (params.k_n, params.k_s, params.dt) == (contact["k_n"], contact["k_s"], contact["dt"])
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
    for _ in range(6):  # 3 s more: the three rows ram the rack and settle into a jam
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
    # 10x k_n at the same damping ratio: a static load presses 10x less, an impact sqrt(10) = 3.2x less;
    # ask for the impact factor with 10 % slack
    assert stiff < 1.1 * paper / math.sqrt(10.0), (stiff, paper)

