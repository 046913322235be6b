"""Pointwise physics (ti.func) against NumPy references: contact law, drag, obstacle geometry,
grounding fractions, and the pieces of the rigid correction."""

import math

import numpy as np
import pytest
import taichi as ti

from taichi_driftwood.logs import DemParams
from taichi_driftwood.logs.contacts import drag_factor, element_drag, spring_dashpot
from taichi_driftwood.logs.grounding import (draft_fraction, frontal_wet_fraction, submerged_fraction,
                                             submerged_volume_fraction, wet_frontal_fraction)
from taichi_driftwood.logs.obstacles import bank_contact, circle_contact, rectangle_contact
from taichi_driftwood.logs.rigid import rigid_velocity

ROUND_OFF = 1e-12   # f64 arithmetic of a few operations on O(1e3) values
P = DemParams()


def spring_dashpot_reference(overlap, spring_s, du, no_tension):
    """Eq. 4 with the normal spring k_n overlap, the incremental tangential spring, Coulomb sliding
    (Cundall-Strack) and the no-tension clip, in NumPy."""
    spring = np.array([P.k_n * overlap, spring_s + P.k_s * du[1] * P.dt])
    force = spring + np.array([P.eta_n, P.eta_s]) * du
    if no_tension:
        force[0] = max(force[0], 0.0)
    limit = P.mu * max(force[0], 0.0)
    if abs(force[1]) > limit:
        force[1] = math.copysign(limit, force[1])
        spring[1] = force[1]
    return force, spring[1]


@pytest.mark.parametrize("no_tension", [True, False])
def test_spring_dashpot_matches_numpy(no_tension):
    rng = np.random.default_rng(1)
    n = 200
    overlaps = rng.uniform(0.0, 4e-3, n)
    springs = rng.normal(0.0, 2e3, n)
    dus = rng.normal(0.0, 1.0, (n, 2))
    overlaps_in = ti.field(float, n)
    springs_in = ti.field(float, n)
    dus_in = ti.Vector.field(2, float, n)
    forces = ti.Vector.field(2, float, n)
    springs_out = ti.field(float, n)
    overlaps_in.from_numpy(overlaps)
    springs_in.from_numpy(springs)
    dus_in.from_numpy(dus)

    @ti.kernel
    def run():
        for i in range(n):
            f, s = spring_dashpot(overlaps_in[i], springs_in[i], dus_in[i], ti.Vector([P.k_n, P.k_s]),
                                  ti.Vector([P.eta_n, P.eta_s]), P.mu, P.dt, no_tension)
            forces[i] = f
            springs_out[i] = s

    run()
    slid = clipped = 0
    for i in range(n):
        force, new = spring_dashpot_reference(overlaps[i], springs[i], dus[i], no_tension)
        np.testing.assert_allclose(forces.to_numpy()[i], force, rtol=ROUND_OFF, atol=ROUND_OFF)
        assert springs_out.to_numpy()[i] == pytest.approx(new, rel=ROUND_OFF, abs=ROUND_OFF)
        slid += abs(force[1]) < abs(springs[i] + P.k_s * dus[i][1] * P.dt + P.eta_s * dus[i][1])
        clipped += P.k_n * overlaps[i] + P.eta_n * dus[i][0] < 0.0
    assert 0 < slid < n and 0 < clipped < n   # sticking, sliding and pulling contacts were exercised


def test_element_drag_matches_eq1():
    out = ti.Vector.field(2, float, ())

    @ti.kernel
    def run():
        out[None] = element_drag(drag_factor(P.rho_w, P.C_D, 0.2), ti.Vector([2.0, 1.0]), ti.Vector([0.5, -1.0]))

    run()
    slip = np.array([1.5, 2.0])
    expected = 0.5 * P.rho_w * P.C_D * math.pi / 4 * 0.2 ** 2 * np.linalg.norm(slip) * slip
    np.testing.assert_allclose(out.to_numpy(), expected, rtol=ROUND_OFF)


def geometry(kind, points, radius, *args):
    n = len(points)
    xs = ti.Vector.field(2, float, n)
    overlaps = ti.field(float, n)
    normals = ti.Vector.field(2, float, n)
    xs.from_numpy(points)
    a = [ti.Vector(list(v)) if isinstance(v, (list, tuple)) else v for v in args]

    @ti.kernel
    def run():
        for i in range(n):
            o = 0.0
            nrm = ti.Vector([0.0, 0.0])
            if ti.static(kind == "circle"):
                o, nrm = circle_contact(xs[i], radius, a[0], a[1])
            elif ti.static(kind == "rectangle"):
                o, nrm = rectangle_contact(xs[i], radius, a[0], a[1], a[2])
            else:
                o, nrm = bank_contact(xs[i], radius, a[0], a[1], a[2], a[3])
            overlaps[i] = o
            normals[i] = nrm

    run()
    return overlaps.to_numpy(), normals.to_numpy()


def test_circle_contact():
    overlap, normal = geometry("circle", np.array([[1.5, 0.0], [0.0, -0.55]]), 0.1, (1.0, 0.0), 0.45)
    np.testing.assert_allclose(overlap, [0.05, 0.1 + 0.45 - math.hypot(1.0, 0.55)], rtol=ROUND_OFF)
    np.testing.assert_allclose(normal[0], [-1.0, 0.0], atol=ROUND_OFF)  # from the element to the pier


def test_rectangle_contact_outside_inside_and_rotated():
    angle = math.pi / 2   # long axis along y: half sizes 2 along y, 0.5 along x
    axis = (math.cos(angle), math.sin(angle))
    points = np.array([[0.55, 0.0], [0.0, 2.05], [0.3, 0.0], [0.6, 2.1]])
    overlap, normal = geometry("rectangle", points, 0.1, (0.0, 0.0), (2.0, 0.5), axis)
    corner = math.hypot(0.1, 0.1)
    np.testing.assert_allclose(overlap, [0.05, 0.05, 0.1 + 0.2, 0.1 - corner], atol=ROUND_OFF)
    np.testing.assert_allclose(normal[2], [-1.0, 0.0], atol=ROUND_OFF)   # pushed out through x = 0.5
    np.testing.assert_allclose(normal[3], -np.array([1.0, 1.0]) / math.sqrt(2), atol=ROUND_OFF)


def test_bank_is_one_sided_and_vertices_act_once():
    a, b, water = (0.0, 0.0), (4.0, 0.0), (0.0, 1.0)
    points = np.array([[2.0, 0.05], [2.0, -0.3], [-0.05, 0.05], [4.05, 0.05]])
    owner, _ = geometry("bank", points, 0.1, a, b, water, True)
    not_owner, _ = geometry("bank", points, 0.1, a, b, water, False)
    # in front: 0.05; behind the line: r + depth (pushes back to the water); start vertex: owned
    np.testing.assert_allclose(owner[:3], [0.05, 0.4, 0.1 - math.hypot(0.05, 0.05)], atol=ROUND_OFF)
    assert owner[3] > 0 and not_owner[3] <= 0   # the end vertex acts only for the segment owning it


def test_grounding_fractions_match_host_twins():
    xs = np.linspace(-0.2, 1.2, 29)
    n = len(xs)
    values = ti.field(float, (n, 2))
    xs_f = ti.field(float, n)
    xs_f.from_numpy(xs)

    @ti.kernel
    def run():
        for i in range(n):
            values[i, 0] = submerged_fraction(xs_f[i])
            values[i, 1] = wet_frontal_fraction(xs_f[i])

    run()
    np.testing.assert_allclose(values.to_numpy()[:, 0], [submerged_volume_fraction(x) for x in xs], atol=ROUND_OFF)
    np.testing.assert_allclose(values.to_numpy()[:, 1], [frontal_wet_fraction(x) for x in xs], atol=ROUND_OFF)
    assert frontal_wet_fraction(0.5) == pytest.approx(0.5) and submerged_volume_fraction(0.5) == pytest.approx(0.5)
    x = draft_fraction(830.0, 1000.0)
    assert submerged_volume_fraction(x) == pytest.approx(0.83, abs=ROUND_OFF)
    assert draft_fraction(1100.0, 1000.0) == 1.0   # heavier than water: always grounded


def test_rotational_velocity_sign_is_minus_omega():
    """MODEL.md section 2: with the cross products of Eq. 6 as written, R = -omega in 2D."""
    omega, qs = 0.7, np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 2.0]])
    m = 3.0
    us = omega * np.stack([-qs[:, 1], qs[:, 0]], axis=1)   # anticlockwise rotation omega z x q
    R = np.sum(m * (us[:, 0] * qs[:, 1] - us[:, 1] * qs[:, 0])) / (m * 6.0)   # Eq. 6, I = m sum q^2
    assert R == pytest.approx(-omega, rel=ROUND_OFF)
    vel = ti.Vector.field(2, float, len(qs))
    q_f = ti.Vector.field(2, float, len(qs))
    q_f.from_numpy(qs)

    @ti.kernel
    def run():
        for k in ti.static(range(len(qs))):
            vel[k] = rigid_velocity(ti.Vector([0.0, 0.0]), q_f[k], R)

    run()
    np.testing.assert_allclose(vel.to_numpy(), omega * np.stack([-qs[:, 1], qs[:, 0]], axis=1), atol=ROUND_OFF)
