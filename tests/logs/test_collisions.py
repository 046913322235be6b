"""Exact mechanics of collisions: restitution and contact time of the linear spring-dashpot,
momentum, angular momentum, and the response to an off-centre impulse (issue 3, Tests)."""

import dataclasses
import math

import numpy as np
import pytest

from taichi_driftwood.logs import DemParams, LogShape, LogSystem, reference_log

from log_scenes import NO_DRAG, PAPER_LOG, pair, run_until_apart

ROUND_OFF = 1e-12


def damped_collision(params: DemParams, effective_mass: float) -> tuple[float, float]:
    """(e, t_c) of a linear spring-dashpot contact: exp(-pi zeta/sqrt(1-zeta^2)), pi/omega_d."""
    omega = math.sqrt(params.k_n / effective_mass)
    zeta = params.eta_n / (2.0 * math.sqrt(params.k_n * effective_mass))
    return math.exp(-math.pi * zeta / math.sqrt(1.0 - zeta * zeta)), math.pi / (omega * math.sqrt(1.0 - zeta * zeta))


@pytest.mark.parametrize("shape, eta_n", [(LogShape(0.2, 0.2), 2.0e3),    # one element each, paper
                                          (LogShape(0.2, 0.2), 2.0e2),    # lightly damped
                                          (PAPER_LOG, 2.0e3)])            # logs end to end, paper
def test_head_on_restitution_and_contact_time(shape, eta_n):
    # Tension allowed: the exact solution of the linear oscillator ends where the overlap closes.
    # dt = t_c / ~1000: the O(omega dt) error of the explicit scheme is ~1e-3.
    ref = reference_log(shape, DemParams())
    e, t_c = damped_collision(dataclasses.replace(DemParams(), eta_n=eta_n), ref.mass / 2.0)
    params = DemParams(dt=t_c / 1000.0, eta_n=eta_n, no_tension=False)
    speed = 0.5
    system = pair(shape, gap=speed * 2 * params.dt, speed=speed, params=params)
    steps = run_until_apart(system, 2000)
    v = system.log_state()["velocity"][:, 0]
    measured_e = (v[1] - v[0]) / (2 * speed)
    # The exponent pi zeta / sqrt(1 - zeta^2) (up to 5 for the paper's damping) to 1%: a few times
    # the first-order error zeta omega dt of the explicit scheme, plus one step's timing.
    assert math.log(measured_e) == pytest.approx(math.log(e), rel=0.01)
    assert steps * params.dt == pytest.approx(t_c, rel=0.01)   # the same first-order error


def test_no_tension_never_pulls():
    # With the clip the contact releases earlier and loses less energy than the oscillator: e larger
    ref = reference_log(PAPER_LOG, DemParams())
    e, _ = damped_collision(DemParams(), ref.mass / 2.0)
    system = pair(PAPER_LOG, gap=1e-3, speed=0.5)
    run_until_apart(system, 2000)
    v = system.log_state()["velocity"][:, 0]
    assert 0 < v[1] < 0.5 and e < (v[1] - v[0]) / 1.0 < 1.0


def oblique_collision(params: DemParams = DemParams()) -> LogSystem:
    """Two logs at an angle, the second hit off-centre near one end, both spinning, friction on."""
    shapes = [LogShape(4.0, 0.2), LogShape(3.0, 0.2, root_wad_diameter=0.5)]
    return LogSystem(shapes, [[0.0, 0.0], [1.0, 2.3]], [0.3, -1.2], [[1.0, 1.5], [-0.5, -1.0]],
                     params=params, features=NO_DRAG, omegas=[0.4, -0.3])


def test_momentum_and_angular_momentum_conserved():
    system = oblique_collision()
    p0, l0 = system.momentum(), system.angular_momentum()
    touched = 0
    for _ in range(40):
        system.advance(25)
        touched += system.contact_count()
    assert touched > 0   # the logs did collide
    scale = np.linalg.norm(p0)
    np.testing.assert_allclose(system.momentum(), p0, atol=ROUND_OFF * scale)
    # contact point in the middle of the overlap: pair torques cancel exactly
    assert system.angular_momentum() == pytest.approx(l0, abs=ROUND_OFF * scale * 10.0)
    # and the collision did exchange momentum between the logs
    assert not np.allclose(system.log_state()["velocity"][0], [1.0, 1.5], atol=0.05)


def test_off_centre_impulse():
    """dV = J/M and d omega = (a x J)/I for an impulse J on one element at arm a (Eqs. 5-8)."""
    shape = LogShape(4.0, 0.2)
    ref = reference_log(shape, DemParams())
    system = LogSystem([shape], [[0.0, 0.0]], [0.0])
    k = 3   # an element near the tip: arm = ref.offsets[k] along x
    flow = np.zeros((system.n_elements, 2))
    flow[k] = [0.0, 2.0]
    system.set_flow(flow)
    system.advance(1)
    J = system.drag_impulse.to_numpy()
    assert np.count_nonzero(J.any(axis=1)) == 1   # only element k was pushed (the rest was at rest)
    state = system.log_state()
    np.testing.assert_allclose(state["velocity"][0], J[k] / ref.mass, rtol=ROUND_OFF)
    assert state["omega"][0] == pytest.approx(ref.offsets[k] * J[k][1] / ref.inertia, rel=ROUND_OFF)
    assert state["omega"][0] < 0   # pushed towards +y at the tip on the -x side: clockwise


@pytest.mark.parametrize("loop", ["serial", "parallel"])
def test_a_retired_log_takes_no_part_in_contacts(loop):
    """retire_logs takes a log out of the model: it stops, and a log driven at it passes through it
    untouched (the coupling retires logs that left the reach)."""
    import taichi as ti

    params = DemParams(loop=loop)
    hit, passed = pair(PAPER_LOG, gap=0.01, speed=0.5, params=params), pair(PAPER_LOG, gap=0.01, speed=0.5,
                                                                            params=params)
    where = ti.field(ti.i32, passed.n_elements)
    where.from_numpy((passed.log_of.to_numpy() == 1).astype(np.int32))   # log 1's elements are "outside"
    assert passed.retire_logs(where, 1) == 1 and passed.retire_logs(where, 1) == 0
    assert list(passed.retired_logs()) == [False, True]
    standing = passed.log_state()["centroid"][1].copy()
    hit.advance(400)
    passed.advance(400)
    v_hit, v_passed = hit.log_state()["velocity"], passed.log_state()["velocity"]
    assert v_hit[0, 0] < 0.0                                  # bounced off the other log
    assert v_passed[0, 0] == 0.5 and np.all(v_passed[1] == 0.0)   # went through the retired one
    np.testing.assert_array_equal(passed.log_state()["centroid"][1], standing)
    assert passed.contact_count() == 0
