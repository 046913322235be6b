"""The normal spring of Eq. 4 taken from the geometry, e_n = k_n overlap: logs placed overlapping are
pushed apart, a state set anew keeps its contact forces, and where nothing is reset the contact law
is Eq. 4's incremental spring summed from first touch."""

import dataclasses
import math

import numpy as np
import pytest

from taichi_driftwood.logs import DemParams, LogShape, LogSystem, Obstacles, reference_log
from taichi_driftwood.logs.shapes import A2

from log_scenes import NO_DRAG, PAPER_LOG, pair, run_until_apart
from test_collisions import damped_collision

ROUND_OFF = 1e-12
TEN_METRE_LOG = LogShape(10.0, 0.2)


def element_gap(system: LogSystem) -> float:
    """The smallest surface gap between two elements of different logs [m] (negative: overlap)."""
    x = system.element_positions()
    n = system.n_elements // 2   # two logs of the same shape
    distance = np.linalg.norm(x[:n, None] - x[None, n:], axis=2)
    return float(distance.min()) - PAPER_LOG.diameter


@pytest.mark.parametrize("second", [((0.0, 0.15), 0.0),              # side by side, 5 cm into each other
                                    ((0.95, 0.0), math.pi / 2)])     # crossing at the first log's tip
def test_logs_created_overlapping_are_pushed_apart(second):
    centroid, angle = second
    system = LogSystem([PAPER_LOG, PAPER_LOG], [[0.0, 0.0], centroid], [0.0, angle], params=DemParams(),
                       features=NO_DRAG)
    assert element_gap(system) < -0.04
    system.advance(1)
    assert system.contact_count() > 0
    system.advance(2000)   # 1 s
    assert system.contact_count() == 0 and element_gap(system) > 0.0
    state = system.log_state()
    apart = (state["velocity"][1] - state["velocity"][0]) @ (state["centroid"][1] - state["centroid"][0])
    assert apart > 0.0                                               # and they move apart
    np.testing.assert_allclose(system.momentum(), [0.0, 0.0], atol=ROUND_OFF)   # pushed by each other alone


def pier_overlap(system: LogSystem, pier: tuple[float, float, float]) -> float:
    """The overlap of the log's downstream tip element with the pier [m] (log along x at y = 0)."""
    tip = system.element_positions()[:, 0].max()
    return (tip + TEN_METRE_LOG.diameter / 2) - (pier[0] - pier[2])


def test_a_log_resting_on_a_pier_keeps_its_overlap_when_its_own_state_is_set():
    """A 10 m log end-on against a pier in a 2 m/s current settles where k_n overlap carries its
    drag; set with the state it already has, it stays there (an incremental normal spring restarts
    from zero and the log settles at twice the overlap)."""
    current = 2.0
    pier = (5.5 + 1e-3, 0.0, 0.5)   # 1 mm ahead of the log's tip
    system = LogSystem([TEN_METRE_LOG], [[0.0, 0.0]], [0.0], obstacles=Obstacles(circles=[pier]))
    system.set_flow([current, 0.0])
    settle = 8000   # 4 s: the contact rings down by e^-35
    system.advance(settle)
    before = pier_overlap(system, pier)
    p = system.params
    drag = system.n_elements * 0.5 * p.rho_w * p.C_D * A2 * TEN_METRE_LOG.diameter ** 2 * current ** 2
    assert before == pytest.approx(drag / p.k_n, rel=1e-9)   # at rest: k_n overlap = the drag, 6.3 mm
    state = system.log_state()
    system.set_log_state(state["centroid"], state["angle"], state["velocity"], state["omega"])
    system.advance(settle)
    assert pier_overlap(system, pier) == pytest.approx(before, rel=1e-9)


def incremental_head_on(shape: LogShape, params: DemParams, gap: float, speed: float) -> tuple[int, float]:
    """(steps in contact, restitution) of two logs end to end, ``gap`` apart, meeting at ``speed``
    each, by Eq. 4's incremental normal spring e_n <- e_n + k_n du_n dt summed from first touch: at
    the first step in contact, the overlap then reached (the part of a step after touching), and the
    explicit scheme of LogSystem (velocity by the force, then position by the velocity)."""
    ref = reference_log(shape, params)
    reach = 2.0 * ref.radii[0] + ref.offsets.max() - ref.offsets.min()   # tips touch at this centroid distance
    half = shape.length / 2.0 + gap / 2.0
    x, v = np.array([-half, half]), np.array([speed, -speed])
    spring, steps = None, 0
    while steps == 0 or spring is not None:
        overlap = reach - (x[1] - x[0])
        du = v[0] - v[1]   # log 0 relative to log 1 along the normal from 0 to 1: positive closes
        if overlap > 0.0:
            spring = params.k_n * overlap if spring is None else spring + params.k_n * du * params.dt
            force = spring + params.eta_n * du   # tension allowed: no clip
            v = v + np.array([-force, force]) / ref.mass * params.dt
            steps += 1
        else:
            spring = None
        x = x + v * params.dt
    return steps, (v[1] - v[0]) / (2.0 * speed)


@pytest.mark.parametrize("shape, eta_n", [(LogShape(0.2, 0.2), 2.0e3),    # one element each, paper
                                          (LogShape(0.2, 0.2), 2.0e2),    # lightly damped
                                          (PAPER_LOG, 2.0e3)])            # logs end to end, paper
@pytest.mark.parametrize("closing_steps", [2.5, 3.7])   # the tips touch within a step
def test_head_on_collision_is_the_incremental_spring_summed_from_first_touch(shape, eta_n, closing_steps):
    """Where nothing is reset, e_n = k_n overlap is Eq. 4's incremental spring summed from the
    instant of touch: the same contact steps and restitution as that sum, to round-off, in the
    collisions of tests/logs/test_collisions.py. (Eq. 4 summed from the first step in contact adds
    the whole step's k_n du_n dt: k_n g more, g the gap left at the last step apart, 0 <= g <
    du_n dt; the two are equal where g = 0.)"""
    ref = reference_log(shape, DemParams())
    _, t_c = damped_collision(dataclasses.replace(DemParams(), eta_n=eta_n), ref.mass / 2.0)
    params = DemParams(dt=t_c / 1000.0, eta_n=eta_n, no_tension=False)
    speed = 0.5
    gap = closing_steps * 2.0 * speed * params.dt
    system = pair(shape, gap=gap, speed=speed, params=params)
    steps = run_until_apart(system, 2000)
    v = system.log_state()["velocity"][:, 0]
    expected_steps, expected_e = incremental_head_on(shape, params, gap, speed)
    assert steps == expected_steps
    assert (v[1] - v[0]) / (2.0 * speed) == pytest.approx(expected_e, rel=1e-9)
