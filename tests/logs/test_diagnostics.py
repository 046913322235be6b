"""LogSystem's diagnostics: the contact forces of the last step, the energy in the springs, and the
angular momentum about a point."""

import numpy as np
import pytest

from taichi_driftwood.logs import DemParams, LogShape, LogSystem, Obstacles, reference_log
from taichi_driftwood.logs.shapes import A2

from log_scenes import NO_DRAG, PAPER_LOG

ROUND_OFF = 1e-12


def cross(a, b):
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def thrown_across_a_channel(params: DemParams) -> LogSystem:
    """20 logs of 2 m thrown at 4 m/s, placed overlapping at random, down a wavy channel of 0.3 m bank
    segments with a skewed rectangular pier and a tree (as in test_obstacles.py), without drag."""
    x = np.arange(-10.0, 30.0, 0.3)
    wave = 0.5 * np.sin(x / 2.0)
    obstacles = Obstacles(left_bank=np.stack([x, wave], axis=1), right_bank=np.stack([x, 6.0 + wave], axis=1),
                          rectangles=[[6.0, 2.0, 1.0, 0.3, 0.4]], circles=[[7.0, 4.5, 0.4]])
    rng = np.random.default_rng(5)
    n = 20
    centroids = np.column_stack([rng.uniform(0.0, 5.0, n), rng.uniform(1.2, 4.8, n)])
    velocities = np.column_stack([np.full(n, 4.0), rng.uniform(-3.0, 3.0, n)])
    return LogSystem([PAPER_LOG] * n, centroids, rng.uniform(0.0, np.pi, n), velocities, obstacles=obstacles,
                     params=params, features=NO_DRAG, omegas=rng.uniform(-2.0, 2.0, n))


def glancing_impact(params: DemParams = DemParams()) -> LogSystem:
    """Two spinning logs of 2 m meeting at a glancing angle, without drag."""
    return LogSystem([PAPER_LOG, PAPER_LOG], [[0.0, 0.0], [0.6, 1.2]], [0.3, 1.3], [[1.0, 0.5], [0.0, -1.0]],
                     params=params, features=NO_DRAG, omegas=[1.5, -2.0])


def add_load(force, moment, log, f, point, centroid):
    """Forces f acting at points on logs: into each log's force and moment about its centroid."""
    np.add.at(force, log, f)
    np.add.at(moment, log, cross(point - centroid[log], f))


def contact_loads(contacts: dict, x: np.ndarray, centroid: np.ndarray, radius: float):
    """The force on each log and its moment about the centroid from contact_forces(): the force on
    the first element acts at the contact point, in the middle of the overlap (Eq. 3), and a pair's
    partner takes minus it at the same point."""
    force, moment = np.zeros_like(centroid), np.zeros(len(centroid))
    pairs, obstacles = contacts["logs"], contacts["obstacles"]
    point = x[pairs["elements"][:, 0]] + (radius - 0.5 * pairs["overlap"])[:, None] * pairs["normal"]
    add_load(force, moment, pairs["logs"][:, 0], pairs["force"], point, centroid)
    add_load(force, moment, pairs["logs"][:, 1], -pairs["force"], point, centroid)
    point = x[obstacles["element"]] + (radius - 0.5 * obstacles["overlap"])[:, None] * obstacles["normal"]
    add_load(force, moment, obstacles["log"], obstacles["force"], point, centroid)
    return force, moment


@pytest.mark.parametrize("loop", ["serial", "parallel"])
def test_contact_forces_are_the_forces_that_moved_the_logs(loop):
    """Without drag, the contact forces of the last step are what changed each log's momentum, M dT/dt
    (Eq. 5), and its angular momentum about the centroid, I d omega/dt (Eqs. 3 and 6), each pair's
    force equal and opposite on its two logs: logs thrown down a channel, against its banks, a pier,
    a tree and each other."""
    params = DemParams(loop=loop)
    system = thrown_across_a_channel(params)
    system.record_contacts()
    ref = reference_log(PAPER_LOG, params)
    kinds, pairs = set(), 0
    for _ in range(1000):
        before, x = system.log_state(), system.element_positions()
        system.advance(1)
        after, contacts = system.log_state(), system.contact_forces()
        force, moment = contact_loads(contacts, x, before["centroid"], PAPER_LOG.diameter / 2.0)
        scale = 1.0 + np.abs(force).max()
        np.testing.assert_allclose(ref.mass * (after["velocity"] - before["velocity"]) / params.dt, force,
                                   rtol=0, atol=1e-9 * scale)
        np.testing.assert_allclose(ref.inertia * (after["omega"] - before["omega"]) / params.dt, moment,
                                   rtol=0, atol=1e-9 * scale)
        pair = contacts["logs"]
        assert np.all(pair["logs"][:, 0] != pair["logs"][:, 1]) and np.all(pair["overlap"] > 0.0)
        kinds |= set(contacts["obstacles"]["kind"])
        pairs += len(pair["overlap"])
    assert pairs > 100 and kinds == {"left_bank", "right_bank", "circle", "rectangle"}


def test_contact_forces_name_the_obstacle_and_carry_the_drag():
    """A 10 m log at rest end-on against the second of two piers in a 2 m/s current: one contact,
    with that pier, whose normal force carries the drag of the whole log (k_n overlap at rest)."""
    current, shape = 2.0, LogShape(10.0, 0.2)
    piers = Obstacles(circles=[[0.0, 5.0, 0.5], [5.5 + 1e-3, 0.0, 0.5]])
    system = LogSystem([shape], [[0.0, 0.0]], [0.0], obstacles=piers)
    system.record_contacts()
    system.set_flow([current, 0.0])
    system.advance(8000)   # 4 s: at rest (tests/logs/test_normal_spring.py)
    contact = system.contact_forces()["obstacles"]
    p = system.params
    drag = system.n_elements * 0.5 * p.rho_w * p.C_D * A2 * shape.diameter ** 2 * current ** 2
    assert len(system.contact_forces()["logs"]["overlap"]) == 0
    assert list(contact["kind"]) == ["circle"] and list(contact["index"]) == [1] and list(contact["log"]) == [0]
    assert contact["element"][0] == system.element_positions()[:, 0].argmax()   # the downstream tip
    np.testing.assert_allclose(contact["normal"], [[1.0, 0.0]], atol=ROUND_OFF)
    assert contact["normal_force"][0] == pytest.approx(drag, rel=1e-9)
    assert contact["overlap"][0] == pytest.approx(drag / p.k_n, rel=1e-9)
    np.testing.assert_allclose(contact["force"], [[-drag, 0.0]], rtol=1e-9, atol=ROUND_OFF)
    assert system.spring_energy() == pytest.approx(0.5 * drag ** 2 / p.k_n, rel=1e-8)


def test_contacts_are_recorded_on_demand_and_change_nothing():
    """Recording is off by default (contact_forces refuses); a state set holds no contacts until the
    next step; a step records them, and the motion is bitwise that of a run that does not record."""
    recorded, plain = thrown_across_a_channel(DemParams()), thrown_across_a_channel(DemParams())
    with pytest.raises(RuntimeError, match="record_contacts"):
        recorded.contact_forces()
    recorded.record_contacts()
    state = recorded.log_state()
    recorded.set_log_state(state["centroid"], state["angle"], state["velocity"], state["omega"])
    assert all(len(table["overlap"]) == 0 for table in recorded.contact_forces().values())
    assert recorded.spring_energy() == 0.0
    recorded.advance(1)
    assert len(recorded.contact_forces()["logs"]["overlap"]) == recorded.contact_count() - len(
        recorded.contact_forces()["obstacles"]["obstacle"]) > 10   # placed overlapping
    recorded.advance(600)
    plain.advance(601)
    np.testing.assert_array_equal(recorded.element_positions(), plain.element_positions())
    np.testing.assert_array_equal(recorded.element_velocities(), plain.element_velocities())
    recorded.record_contacts(False)
    recorded.advance(1)
    with pytest.raises(RuntimeError, match="record_contacts"):
        recorded.spring_energy()


def test_spring_energy_completes_the_energy_of_an_undamped_elastic_collision():
    """Undamped springs that stick (eta_n = eta_s = 0, a Coulomb limit far off): two spinning logs in
    a glancing collision keep their kinetic plus spring energy while in contact, to the O(omega dt) of
    the explicit scheme (dt = 5e-5 s), though the springs hold up to 2/3 of it, the tangential one
    over half."""
    params = DemParams(dt=5e-5, eta_n=0.0, eta_s=0.0, mu=1e3)
    system = glancing_impact(params)
    system.record_contacts()
    energy = system.kinetic_energy()
    steps, worst, spring, tangential = 0, 0.0, 0.0, 0.0
    while steps == 0 or system.contact_count() > 0:
        system.advance(1)
        if system.contact_count() > 0:
            steps += 1
            stored = system.spring_energy()
            worst = max(worst, abs(system.kinetic_energy() + stored - energy))
            spring = max(spring, stored)
            tangential = max(tangential, np.sum(0.5 * system.contact_forces()["logs"]["tangential_spring"] ** 2
                                                / params.k_s))
        assert steps < 2000
    assert steps > 100 and spring > 0.5 * energy and tangential > 0.4 * energy
    assert worst < 5e-3 * energy


def test_angular_momentum_of_a_log_about_a_point():
    """M (r_g - p) x T + I omega: a log at (2, 5) moving at (3, 0) and spinning at 0.7 rad/s."""
    ref = reference_log(PAPER_LOG, DemParams())
    system = LogSystem([PAPER_LOG], [[2.0, 5.0]], [0.3], [[3.0, 0.0]], omegas=[0.7])
    assert system.angular_momentum(about=(2.0, 3.0)) == pytest.approx(ref.inertia * 0.7 - ref.mass * 6.0, rel=1e-12)
    assert system.angular_momentum(about=(-4.0, 5.0)) == pytest.approx(ref.inertia * 0.7, rel=1e-12)   # on its path
    assert system.angular_momentum() == pytest.approx(ref.inertia * 0.7 - ref.mass * 15.0, rel=1e-12)


@pytest.mark.parametrize("mu", [0.0, DemParams().mu])   # frictionless, and with the paper's friction
def test_angular_momentum_about_a_far_point_is_conserved_in_a_free_collision(mu):
    """Two free logs collide (a glancing, spinning impact): their angular momentum about a point far
    from both stays to round-off, and it is the one about the origin less p x P."""
    system = glancing_impact(DemParams(mu=mu))
    about = np.array([37.0, -12.0])
    momentum, before = system.momentum(), system.angular_momentum(about=about)
    touched = 0
    for _ in range(40):
        system.advance(25)
        touched += system.contact_count()
    assert touched > 0
    scale = np.linalg.norm(momentum) * np.linalg.norm(about)
    assert system.angular_momentum(about=about) == pytest.approx(before, abs=ROUND_OFF * scale)
    assert system.angular_momentum(about=about) == pytest.approx(
        system.angular_momentum() - float(cross(about, system.momentum())), abs=ROUND_OFF * scale)
    assert abs(system.log_state()["omega"][0] - 1.5) > 0.1   # the impact did spin the logs
