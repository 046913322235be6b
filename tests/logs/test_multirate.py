"""Multi-rate stepping (issue 26): the exact linear drift against SciPy, and the worst cases of the
switch between drifting and substepping (a fast log at a pier, at another log, a log against a bank)."""

import numpy as np
import pytest
import taichi as ti
from scipy.linalg import expm

from taichi_driftwood.logs import DemFeatures, DemParams, LogShape, LogSystem, Obstacles
from taichi_driftwood.logs.drift import drag_tangent, linear_drift
from taichi_driftwood.logs.multirate import segment_gap, segment_gap_host

from log_scenes import straight_channel

MULTIRATE = DemParams(multirate=True)
AFLOAT = DemFeatures(grounding=False)
SHAPE = LogShape(length=4.0, diameter=0.2)
ADVANCE = 400   # DEM steps per advance: a 0.2 s flow step


@ti.kernel
def _linear_drift(B: ti.types.ndarray(), g: ti.types.ndarray(), V0: ti.types.ndarray(), h: float,
                  out: ti.types.ndarray()):
    Bm, gv, v = ti.Matrix.zero(float, 3, 3), ti.Vector([0.0, 0.0, 0.0]), ti.Vector([0.0, 0.0, 0.0])
    for r in ti.static(range(3)):
        gv[r], v[r] = g[r], V0[r]
        for c in ti.static(range(3)):
            Bm[r, c] = B[r, c]
    end, travel = linear_drift(Bm, gv, v, h)
    for r in ti.static(range(3)):
        out[0, r], out[1, r] = end[r], travel[r]


def test_linear_drift_is_the_exact_solution():
    """V(h) and int V of dV/dt = g - B V against the matrix exponential (SciPy), and int V by
    quadrature of the exact V(t)."""
    B = np.array([[3.0, 0.2, 0.1], [0.1, 2.0, 0.3], [0.05, 0.1, 1.0]])
    g, V0, h = np.array([1.0, 2.0, 0.5]), np.array([0.3, -0.2, 0.1]), 0.08
    out = np.zeros((2, 3))
    _linear_drift(B, g, V0, h, out)

    def exact(t):
        return expm(-B * t) @ V0 + np.linalg.solve(B, (np.eye(3) - expm(-B * t)) @ g)

    t = np.linspace(0.0, h, 2001)
    values = np.array([exact(s) for s in t])
    np.testing.assert_allclose(out[0], exact(h), rtol=1e-13)
    np.testing.assert_allclose(out[1], np.trapezoid(values, t, axis=0), rtol=1e-7)


@ti.kernel
def _tangent(c: float, slip: ti.types.ndarray(), dw: ti.types.ndarray(), out: ti.types.ndarray()):
    w = ti.Vector([slip[0], slip[1]])
    D, f = drag_tangent(c, w)
    near = D @ (w + ti.Vector([dw[0], dw[1]])) + f
    out[0], out[1] = near[0], near[1]


def test_drag_tangent_is_eq1_to_first_order():
    c, w = 15.7, np.array([0.7, -0.3])
    force = lambda v: c * np.linalg.norm(v) * v   # noqa: E731  Eq. 1
    for scale in (1e-3, 1e-4):
        dw = scale * np.array([0.3, 0.8])
        out = np.zeros(2)
        _tangent(c, w, dw, out)
        assert np.linalg.norm(out - force(w + dw)) < 2 * c * scale ** 2   # second order in dw


@ti.kernel
def _gap(p: ti.types.ndarray()) -> float:
    return segment_gap(ti.Vector([p[0], p[1]]), ti.Vector([p[2], p[3]]), ti.Vector([p[4], p[5]]),
                       ti.Vector([p[6], p[7]]))


def test_segment_gap_matches_numpy():
    rng = np.random.default_rng(3)
    for _ in range(50):
        p = rng.uniform(-2.0, 2.0, 8)
        assert _gap(p) == pytest.approx(segment_gap_host(p[0:2], p[2:4], p[4:6], p[6:8]), abs=1e-12)
    assert _gap(np.array([-1.0, 0.0, 1.0, 0.0, 0.0, -1.0, 0.0, 1.0])) == 0.0   # crossing


def _drift_flow(system, velocity):
    """The flow at every element: ``velocity`` (the log keeps its speed), deep."""
    system.set_flow(np.tile(np.asarray(velocity, float), (system.n_elements, 1)))


def test_free_log_drifts_as_the_substeps_do():
    """One log in a sheared current (3 m/s along x, -0.5..0.5 m/s across it along the log), from
    0.5 m/s and 0.2 rad/s, 10 advances of 0.2 s. Measured: the drift ends 2.0e-3 m from the
    substepped log after 5.07 m (its exact linearised steps are closer to an RK4 reference, 4e-4 m,
    than the DEM's explicit steps are) and 0.3e-3 rad; the bounds are twice that."""
    ends = []
    for params in (DemParams(), MULTIRATE):
        system = LogSystem([SHAPE], [[0.0, 0.0]], [0.3], [[0.5, 0.0]], params=params, features=AFLOAT, omegas=[0.2])
        flow = np.zeros((system.n_elements, 2))
        flow[:, 0], flow[:, 1] = 3.0, np.linspace(-0.5, 0.5, system.n_elements)
        system.set_flow(flow)
        for _ in range(10):
            system.advance(ADVANCE)
        ends.append(system.log_state())
    assert system.drift_counts()["drifting"] == 10
    substepped, drifted = ends
    assert np.linalg.norm(drifted["centroid"] - substepped["centroid"]) < 4e-3
    assert abs(drifted["angle"][0] - substepped["angle"][0]) < 6e-4
    assert np.linalg.norm(drifted["velocity"] - substepped["velocity"]) < 1e-3


def _advance_through(system, advances):
    """Advance, recording the largest overlap and the drift tallies (none when substepping)."""
    peak = 0.0
    for _ in range(advances):
        system.advance(ADVANCE)
        peak = max(peak, system.max_overlap())
    return peak, system.drift_counts() if system.params.multirate else None


def test_fast_log_at_a_pier_from_just_outside_the_reach_stops_at_it():
    """A log at 3 m/s (the flow with it) heading straight at a pier, its tip just beyond the reach
    rho = 2 x 3 m/s x 0.2 s = 1.2 m: it drifts one advance, then substeps into the contact and
    never gets through (it ends upstream; the overlap peaks at 0.19 d, as in the all-substep run)."""
    speed, reach = 3.0, 2.0 * 3.0 * ADVANCE * MULTIRATE.dt
    pier = Obstacles(circles=[[0.0, 0.0, 0.5]])
    tip = -0.5 - 0.1 - 1.01 * reach - 0.01           # the tip element's centre
    system = LogSystem([SHAPE], [[tip - 1.9, 0.0]], [0.0], [[speed, 0.0]], obstacles=pier,
                       params=MULTIRATE, features=AFLOAT)
    _drift_flow(system, [speed, 0.0])
    peak, counts = _advance_through(system, 6)
    assert counts["drifting"] == 1 and counts["beyond_reach"] == 0
    assert system.log_state()["centroid"][0, 0] < -0.5 - 2.0 + 0.2   # held upstream of the pier
    assert peak < 0.25 * SHAPE.diameter


@pytest.mark.parametrize("loop", ["serial", "parallel"])
def test_fast_logs_head_on_from_just_outside_the_reach_do_not_pass(loop):
    """Two logs closing at 2 x 3 m/s, their tips just beyond 2 rho apart: both drift one advance,
    then collide substepping; they keep their order, and the overlap peaks at 0.24 d, as in the
    all-substep run (both DEM loops)."""
    speed, reach = 3.0, 2.0 * 3.0 * ADVANCE * MULTIRATE.dt
    half = 2.0 + 1.01 * reach + 0.1
    system = LogSystem([SHAPE, SHAPE], [[-half, 0.0], [half, 0.0]], [0.0, 0.0], [[speed, 0.0], [-speed, 0.0]],
                       params=DemParams(multirate=True, loop=loop), features=AFLOAT)
    system.set_flow(np.repeat([[speed, 0.0], [-speed, 0.0]], system.n_elements // 2, axis=0))
    order = []
    peak = 0.0
    for _ in range(6):
        system.advance(ADVANCE)
        peak = max(peak, system.max_overlap())
        order.append(np.diff(system.log_state()["centroid"][:, 0])[0])
    counts = system.drift_counts()
    assert counts["drifting"] == 2 and counts["beyond_reach"] == 0
    assert min(order) > SHAPE.length - 0.2 * SHAPE.diameter   # pressed together, never through
    assert peak < 0.3 * SHAPE.diameter


def test_log_released_against_a_bank_never_drifts_and_stays_in():
    """A log released at rest touching the bank y = 0, a cross current of 2 m/s pressing it on:
    within the reach of the bank it substeps, held by the bank (overlap 8e-4 d, as substepped)."""
    system = LogSystem([SHAPE], [[0.0, 0.1]], [0.0], obstacles=straight_channel(5.0), params=MULTIRATE,
                       features=AFLOAT)
    _drift_flow(system, [1.0, -2.0])
    peak, counts = _advance_through(system, 5)
    assert counts["drifting"] == 0 and counts["beyond_reach"] == 0
    assert system.element_positions()[:, 1].min() > 0.0
    assert peak < 0.005 * SHAPE.diameter


def test_logs_carried_side_by_side_drift_closer_than_the_fixed_frame_reach():
    """Two logs 0.3 m apart (surface to surface) carried at 3 m/s by a current sheared by 0.1 m/s
    across them: in a fixed frame each could travel rho = 1.2 m in a flow step, and neither would
    drift; relative to each other they close at most at 0.1 m/s, so both drift every advance and end
    where the substepped logs do."""
    ends = []
    for params in (DemParams(), MULTIRATE):
        system = LogSystem([SHAPE, SHAPE], [[0.0, 0.0], [0.0, 0.5]], [0.0, 0.0], [[3.0, 0.0], [3.0, 0.0]],
                           params=params, features=AFLOAT)
        flow = np.zeros((system.n_elements, 2))
        flow[:, 0] = np.repeat([3.0, 3.1], system.n_elements // 2)
        system.set_flow(flow)
        peak, counts = _advance_through(system, 5)
        ends.append(system.log_state())
    assert counts["drifting"] == 10 and counts["beyond_reach"] == 0 and peak == 0.0
    substepped, drifted = ends
    assert np.abs(drifted["centroid"] - substepped["centroid"]).max() < 2e-3
    assert np.diff(drifted["centroid"][:, 1])[0] > 0.49   # still side by side


def test_a_log_beside_one_that_another_is_about_to_hit_substeps():
    """Logs A and B side by side at 3 m/s, 0.3 m apart, and log C 1 m beside B closing on it at 3 m/s
    across the flow: C may push B onto A within the flow step (B's pull is 3 m/s), so A substeps,
    though A and B alone would drift; the three keep their order and overlap as little as when every
    log substeps."""
    centroids = [[0.0, 0.5], [0.0, 0.0], [0.0, -1.2]]   # A, B, C: 0.3 m and 1.0 m surface gaps
    velocities = [[3.0, 0.0], [3.0, 0.0], [3.0, 3.0]]
    peaks, drifting = [], []
    for params in (DemParams(), MULTIRATE):
        system = LogSystem([SHAPE] * 3, centroids, [0.0] * 3, velocities, params=params, features=AFLOAT)
        system.set_flow(np.repeat(velocities, system.n_elements // 3, axis=0))
        system.advance(ADVANCE)
        if params.multirate:
            drifting.append(system.drift_counts()["drifting"])
        peak, counts = _advance_through(system, 4)
        peaks.append(peak)
        y = system.log_state()["centroid"][:, 1]
        assert y[0] > y[1] > y[2]   # A above B above C: nobody passed through
    assert drifting == [0] and counts["beyond_reach"] == 0
    assert peaks[1] < 1.5 * peaks[0] + 0.01 * SHAPE.diameter


def test_a_log_close_behind_one_that_substeps_substeps_too():
    """Log M at 3 m/s, its tip 0.3 m from a pier (so it substeps), and log L 0.1 m behind it at the
    same speed: in their own frame they close at nothing, but a drifting log is placed where it ends
    the advance before the DEM steps, 0.6 m on, into M's place; so L substeps, and the two press on
    the pier overlapping as little as when every log substeps."""
    pier = Obstacles(circles=[[0.0, 0.0, 0.5]])
    tip = -0.5 - 0.1 - 0.3                                  # M's tip element's centre
    centroids = [[tip - 1.9, 0.0], [tip - 1.9 - 4.1, 0.0]]   # M, then L 0.1 m behind (surfaces)
    peaks = []
    for params in (DemParams(), MULTIRATE):
        system = LogSystem([SHAPE, SHAPE], centroids, [0.0, 0.0], [[3.0, 0.0], [3.0, 0.0]], obstacles=pier,
                           params=params, features=AFLOAT)
        _drift_flow(system, [3.0, 0.0])
        system.advance(ADVANCE)
        first = system.drift_counts()["drifting"] if params.multirate else None
        peak, counts = _advance_through(system, 4)
        peaks.append(max(peak, system.max_overlap()))
    assert first == 0 and counts["beyond_reach"] == 0
    assert peaks[1] < 1.5 * peaks[0] + 0.01 * SHAPE.diameter
