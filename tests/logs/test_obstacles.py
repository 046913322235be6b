"""Logs against fixed obstacles: Coulomb sliding on a bank, the capture geometry between two piers,
and 10 m/s impacts that must not tunnel through banks, piers, trees or other logs."""

import math

import numpy as np
import pytest

from taichi_driftwood.logs import DemParams, LogShape, LogSystem, Obstacles, reference_log
from taichi_driftwood.logs.shapes import A2

from log_scenes import NO_DRAG, straight_channel

P = DemParams()


def test_coulomb_sliding_along_a_bank_decelerates_at_mu_g_effective():
    """A log pressed on the bank y = 0 by a cross current U slides with a = mu c U^2 / m_e, c the
    drag constant of an element: the water moves along with the log, so drag only presses it on."""
    shape = LogShape(2.0, 0.2)
    ref = reference_log(shape, P)
    system = LogSystem([shape], [[0.0, 0.1]], [0.0], [[1.0, 0.0]], obstacles=straight_channel(5.0))
    U = 2.0
    c = 0.5 * P.rho_w * P.C_D * A2 * shape.diameter ** 2
    a = P.mu * c * U * U / ref.masses[0]
    times, speeds = [], []
    for n in range(600):
        flow = np.zeros((system.n_elements, 2))
        flow[:, 0] = system.log_state()["velocity"][0, 0]
        flow[:, 1] = -U
        system.set_flow(flow)
        system.advance(1)
        times.append((n + 1) * P.dt)
        speeds.append(system.log_state()["velocity"][0, 0])
    times, speeds = np.array(times), np.array(speeds)
    sliding = (times > 0.03) & (speeds > 0.2)      # after the normal contact settled (~5/omega)
    slope = np.polyfit(times[sliding], speeds[sliding], 1)[0]
    assert slope == pytest.approx(-a, rel=0.02)    # 2%: the normal load still rings slightly
    assert abs(speeds[-1]) < 1e-3                  # and it stops (static friction holds it)


def across_two_piers(length: float) -> LogSystem:
    """A log across the current (2 m/s along x), centred between piers of radius 0.5 m whose
    centres are 6 m apart (a 5 m clear gap)."""
    piers = Obstacles(circles=[[0.0, -3.0, 0.5], [0.0, 3.0, 0.5]])
    system = LogSystem([LogShape(length, 0.2)], [[-3.0, 0.0]], [math.pi / 2], [[2.0, 0.0]], obstacles=piers)
    system.set_flow([2.0, 0.0])
    return system


def test_capture_geometry_between_two_piers():
    shorter = across_two_piers(4.0)
    longer = across_two_piers(8.0)
    for system in (shorter, longer):
        system.advance(8000)   # 4 s: 8 m of drift at the current speed
    assert shorter.log_state()["centroid"][0, 0] > 4.0          # passed the piers
    state = longer.log_state()
    assert state["centroid"][0, 0] < -0.5                       # lodged upstream of both piers
    assert np.linalg.norm(state["velocity"][0]) < 1e-2          # held at rest
    assert abs(state["angle"][0] - math.pi / 2) < 0.05          # still across both


IMPACT = 10.0   # m/s, issue 3: no tunnelling up to this speed with the paper's time step
TEN_METRE_LOG = LogShape(10.0, 0.2)


@pytest.mark.parametrize("radius", [0.5, 0.15])   # a bridge pier, a tree
def test_ten_metre_log_end_on_at_ten_m_per_s_does_not_pass_a_pier(radius):
    obstacle = Obstacles(circles=[[6.0, 0.0, radius]])
    system = LogSystem([TEN_METRE_LOG], [[0.0, 0.0]], [0.0], [[IMPACT, 0.0]], obstacles=obstacle,
                       features=NO_DRAG)
    deepest = 0.0
    for _ in range(40):
        system.advance(50)
        deepest = max(deepest, system.element_positions()[:, 0].max())
    assert deepest < 6.0                                      # no element centre beyond the pier's
    assert system.log_state()["velocity"][0, 0] < 0.0        # it bounced back


def test_ten_m_per_s_into_a_bank_stays_in_the_channel():
    channel = straight_channel(20.0)
    system = LogSystem([TEN_METRE_LOG], [[0.0, 10.0]], [-math.pi / 2], [[0.0, -IMPACT]], obstacles=channel,
                       features=NO_DRAG)
    lowest = np.inf
    for _ in range(40):
        system.advance(50)
        lowest = min(lowest, system.element_positions()[:, 1].min())
    # the tip element may press into the bank by its overlap, but its centre stays in the water band
    assert lowest > -TEN_METRE_LOG.diameter / 2
    assert system.element_positions()[:, 1].min() > 0.0 and system.log_state()["velocity"][0, 1] > 0.0


def test_ten_m_per_s_log_into_the_side_of_another_does_not_pass_through():
    shapes = [TEN_METRE_LOG, TEN_METRE_LOG]
    system = LogSystem(shapes, [[0.0, 0.0], [5.3, 0.0]], [0.0, math.pi / 2], [[IMPACT, 0.0], [0.0, 0.0]],
                       features=NO_DRAG)
    for _ in range(40):
        system.advance(50)
        x = system.element_positions()
        n = system.n_elements // 2
        target = system.log_state()["centroid"][1, 0]
        assert x[:n, 0].max() < target       # the striking log's tip never crosses the target's axis


def test_obstacle_lists_find_the_contacts_of_a_search_every_step():
    """The Verlet list of obstacles (listed within r + skin/2, relisted after skin/2 of motion)
    misses no contact: logs thrown at 4 m/s across a wavy channel of 0.3 m bank segments (vertices
    everywhere), a skewed rectangular pier and a tree give the state of skin 0, where every step
    lists only what touches.

    To round-off, not bitwise: with skin 0 a log near an obstacle it does not touch lists nothing and
    moves alone (LogSystem.mark_alone), with a skin the same log has the obstacle listed and goes
    through the element loop. Both apply the same operations, but under Taichi's fast math the two
    kernels may be contracted differently, and how depends on the CPU that LLVM compiles for (bitwise
    equal on one machine, 10 of 400 velocities 4.4e-16 apart on another). A missed contact changes
    a velocity by the impact's own scale, 0.1-4 m/s."""
    x = np.arange(-10.0, 30.0, 0.3)
    wave = 0.5 * np.sin(x / 2.0)
    banks = dict(left_bank=np.stack([x, wave], axis=1), right_bank=np.stack([x, 6.0 + wave], axis=1),
                 rectangles=[[10.0, 2.0, 1.0, 0.3, 0.4]], circles=[[11.0, 4.5, 0.4]])
    rng = np.random.default_rng(5)
    n = 20
    centroids = np.column_stack([rng.uniform(-4.0, 6.0, n), rng.uniform(1.2, 4.8, n)])
    angles = rng.uniform(0.0, np.pi, n)
    velocities = np.column_stack([np.full(n, 4.0), rng.uniform(-3.0, 3.0, n)])

    def run(skin):
        system = LogSystem([LogShape(2.0, 0.2)] * n, centroids, angles, velocities, obstacles=Obstacles(**banks),
                           params=DemParams(skin=skin, loop="serial"))
        system.set_flow([3.0, -1.5])
        system.record_contacts()
        touched = 0
        for _ in range(40):
            system.advance(50)
            touched = max(touched, len(system.contact_forces()["obstacles"]["obstacle"]))
        return system, touched

    (every_step, touched), (listed, _) = run(0.0), run(None)
    assert listed.skin > 0 and touched >= 3   # element-obstacle contacts in one step
    assert not np.isnan(listed.element_positions()).any()
    np.testing.assert_allclose(listed.element_positions(), every_step.element_positions(), rtol=0, atol=1e-12)
    np.testing.assert_allclose(listed.element_velocities(), every_step.element_velocities(), rtol=0, atol=1e-12)
