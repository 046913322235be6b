"""The exact solutions themselves: each satisfies the conservation laws it claims to."""

import numpy as np
import pytest

from taichi_driftwood.validation import exact

G = exact.G


def test_stoker_shock_satisfies_rankine_hugoniot():
    h_l, h_r = 1.0, 0.1
    h_m, u_m, s = exact.stoker_middle_state(h_l, h_r)
    # mass and momentum jumps across the shock moving at s
    assert s * (h_m - h_r) == pytest.approx(h_m * u_m, rel=1e-13)
    flux_jump = h_m * u_m**2 + 0.5 * G * h_m**2 - 0.5 * G * h_r**2
    assert s * h_m * u_m == pytest.approx(flux_jump, rel=1e-12)
    assert u_m + 2 * np.sqrt(G * h_m) == pytest.approx(2 * np.sqrt(G * h_l), rel=1e-13)  # left Riemann invariant


DAM_BREAKS = {  # name: (solution of (x, t), downstream depth) for a 1 m column released at x = 0
    "stoker": (lambda x, t: exact.stoker(x, t, 1.0, 0.1), 0.1),
    "ritter": (lambda x, t: exact.ritter(x, t, 1.0), 0.0),
}


@pytest.mark.parametrize("name", sorted(DAM_BREAKS))
def test_dam_breaks_conserve_mass_and_are_continuous_at_the_fan(name):
    solution, h_right = DAM_BREAKS[name]
    t = 2.0
    x = np.linspace(-20.0, 30.0, 200001)
    h, _ = solution(x, t)
    dx = x[1] - x[0]
    assert np.sum(h) * dx == pytest.approx(np.sum(np.where(x < 0, 1.0, h_right)) * dx, rel=1e-5)  # quadrature
    # the fan joins the still column continuously at x = -c t
    tail = -np.sqrt(G * 1.0) * t
    h_tail, u_tail = solution(np.array([tail - 1e-9, tail + 1e-9]), t)
    np.testing.assert_allclose(h_tail, 1.0, rtol=1e-8)
    np.testing.assert_allclose(u_tail, 0.0, atol=1e-8)


@pytest.mark.parametrize("case", sorted(exact.BUMP_CASES))
def test_bump_keeps_bernoulli_head_on_each_branch(case):
    q, h_out = exact.BUMP_CASES[case]
    bump = exact.Bump()
    x = np.linspace(0.0, bump.length, 2001)
    h, x_jump = exact.steady_bump(x, q, h_out)
    head = bump.bed(x) + h + q**2 / (2 * G * h**2)
    up = x < (x_jump if x_jump is not None else np.inf)
    np.testing.assert_allclose(head[up], head[0], rtol=1e-10)
    np.testing.assert_allclose(head[~up], h_out + q**2 / (2 * G * h_out**2), rtol=1e-10)
    if case == "subcritical":
        assert np.all(h > exact.critical_depth(q))
    if case == "transcritical":
        assert x_jump is None and h[-1] < exact.critical_depth(q)


def test_bump_jump_position_and_conjugate_depths():
    q, h_out = exact.BUMP_CASES["transcritical_jump"]
    h, x_jump = exact.steady_bump(np.array([11.0, 12.5]), q, h_out)
    assert x_jump == pytest.approx(11.6656, abs=1e-3)  # Goutal and Maurel (1997), SWASHES
    bump = exact.Bump()
    x = np.array([x_jump - 1e-7, x_jump + 1e-7])
    h1, h2 = exact.steady_bump(x, q, h_out)[0]
    froude1 = q / (h1 * np.sqrt(G * h1))
    assert h2 == pytest.approx(0.5 * h1 * (np.sqrt(1 + 8 * froude1**2) - 1), rel=1e-5)  # Belanger
    assert 8 < x_jump < bump.crest_x + bump.half_width


def test_thacker_planar_surface_solves_the_equations():
    case = exact.ThackerPlanar()
    n, t, eps = 801, 0.7, 1e-5
    x = np.linspace(0.0, 4.0, n)
    X, Y = np.meshgrid(x, x, indexing="ij")
    h, u, v = case.state(X, Y, t)
    assert np.sum(h) * (x[1] - x[0]) ** 2 == pytest.approx(case.volume(), rel=1e-4)
    # continuity h_t + (h u)_x + (h v)_y = 0 in the wet interior, by central differences
    h_t = (case.state(X, Y, t + eps)[0] - case.state(X, Y, t - eps)[0]) / (2 * eps)
    dx = x[1] - x[0]
    div = np.gradient(h * u, dx, axis=0) + np.gradient(h * v, dx, axis=1)
    wet = np.ones_like(h, bool)
    for axis in (0, 1):
        for shift in (-2, -1, 1, 2):
            wet &= np.roll(h, shift, axis=axis) > 0
    assert np.max(np.abs(h_t + div)[wet]) < 1e-6
    # momentum: du/dt = -g dz_s/dx with a uniform velocity
    surface = h + case.bed(X, Y)
    du_dt = (case.state(X, Y, t + eps)[1] - case.state(X, Y, t - eps)[1]) / (2 * eps)
    assert np.allclose(du_dt[wet], -G * np.gradient(surface, dx, axis=0)[wet], rtol=1e-6, atol=1e-8)


def test_normal_depths():
    q, s, n = 1.2, 1e-3, 0.03
    h = exact.normal_depth_wide(q, s, n)
    assert q == pytest.approx(h ** (5 / 3) * np.sqrt(s) / n, rel=1e-13)
    # walls add friction, so the finite channel is deeper, and tends to the wide one as B -> oo
    assert exact.normal_depth_rectangular(5 * q, 5.0, s, n) > h
    assert exact.normal_depth_rectangular(1e5 * q, 1e5, s, n) == pytest.approx(h, rel=1e-4)


def test_free_vortex_superelevation_tends_to_the_simple_formula():
    for ratio in (0.1, 0.01):  # B / r
        simple = exact.superelevation(1.0, ratio * 100.0, 100.0)
        vortex = exact.free_vortex_superelevation(1.0, ratio * 100.0, 100.0)
        assert abs(vortex / simple - 1.0) < ratio**2  # the corrections are O((B/r)^2)
