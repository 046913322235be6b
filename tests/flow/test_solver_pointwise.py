"""Layer 1: the pointwise physics (@ti.func) against NumPy references, through one-line kernels."""

import numpy as np
import pytest
import taichi as ti

from taichi_driftwood.flow import Limiter
from taichi_driftwood.flow.reconstruction import hydrostatic_depths, limited_slope
from taichi_driftwood.flow.riemann import hllc_flux, physical_flux, wall_flux
from taichi_driftwood.flow.sources import implicit_resistance, manning_resistance

G = 9.81


@ti.kernel
def _hllc(a: ti.types.ndarray(), out: ti.types.ndarray()):
    for k in range(a.shape[0]):
        f = hllc_flux(a[k, 0], a[k, 1], a[k, 2], a[k, 3], a[k, 4], a[k, 5], a[k, 6], a[k, 7], G)
        for c in ti.static(range(3)):
            out[k, c] = f[c]


@ti.kernel
def _physical(a: ti.types.ndarray(), out: ti.types.ndarray()):
    for k in range(a.shape[0]):
        f = physical_flux(a[k, 0], a[k, 1], a[k, 2], a[k, 6], a[k, 7], G)
        for c in ti.static(range(3)):
            out[k, c] = f[c]


@ti.kernel
def _wall(a: ti.types.ndarray(), out: ti.types.ndarray()):
    for k in range(a.shape[0]):
        f = wall_flux(a[k, 0], a[k, 1], a[k, 2], a[k, 6], a[k, 7], G)
        for c in ti.static(range(3)):
            out[k, c] = f[c]


def _flux(kernel, states):
    out = np.zeros((len(states), 3))
    kernel(np.ascontiguousarray(states), out)
    return out


def _random_states(n=64, seed=0):
    rng = np.random.default_rng(seed)
    angle = rng.uniform(0, 2 * np.pi, n)
    return np.column_stack([rng.uniform(0.1, 2, n), rng.normal(0, 2, n), rng.normal(0, 2, n),
                            rng.uniform(0.1, 2, n), rng.normal(0, 2, n), rng.normal(0, 2, n),
                            np.cos(angle), np.sin(angle)])


def test_hllc_is_consistent_with_the_physical_flux():
    s = _random_states()
    s[:, 3:6] = s[:, 0:3]
    np.testing.assert_allclose(_flux(_hllc, s), _flux(_physical, s), rtol=1e-12, atol=1e-12)


def test_hllc_is_rotation_invariant_and_antisymmetric():
    s = _random_states()
    f = _flux(_hllc, s)
    swapped = np.column_stack([s[:, 3:6], s[:, 0:3], -s[:, 6:8]])
    np.testing.assert_allclose(_flux(_hllc, swapped), -f, rtol=1e-12, atol=1e-12)
    c, sn = np.cos(0.7), np.sin(0.7)
    rot = s.copy()
    for k in (1, 4, 6):
        rot[:, k], rot[:, k + 1] = c * s[:, k] - sn * s[:, k + 1], sn * s[:, k] + c * s[:, k + 1]
    fr = _flux(_hllc, rot)
    np.testing.assert_allclose(fr[:, 0], f[:, 0], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(fr[:, 1], c * f[:, 1] - sn * f[:, 2], rtol=1e-12, atol=1e-12)


def test_hllc_dry_sides():
    s = _random_states()
    s[:, 3] = 0.0
    s[:, 4:6] = 0.0
    f = _flux(_hllc, s)
    assert np.all(np.isfinite(f))
    both_dry = s.copy()
    both_dry[:, 0] = 0.0
    both_dry[:, 1:3] = 0.0
    assert np.all(_flux(_hllc, both_dry) == 0.0)


def test_wall_flux_carries_no_mass_and_rest_pressure_exactly():
    s = _random_states()
    f = _flux(_wall, s)
    assert np.all(f[:, 0] == 0.0)
    rest = s.copy()
    rest[:, 1:3] = 0.0
    f = _flux(_wall, rest)
    np.testing.assert_allclose(f[:, 1], 0.5 * G * rest[:, 0] ** 2 * rest[:, 6], rtol=1e-14)


@ti.kernel
def _limit(a: ti.types.ndarray(), b: ti.types.ndarray(), out: ti.types.ndarray(), limiter: ti.template()):
    for k in range(a.shape[0]):
        out[k] = limited_slope(a[k], b[k], limiter)


@pytest.mark.parametrize("limiter, reference", [
    (Limiter.MINMOD, lambda a, b: np.where(a * b > 0, np.where(abs(a) < abs(b), a, b), 0.0)),
    (Limiter.MC, lambda a, b: np.where(a * b > 0, np.sign(a) * np.minimum.reduce([2 * abs(a), 2 * abs(b), 0.5 * abs(a + b)]), 0.0)),
    (Limiter.VAN_LEER, lambda a, b: np.where(a * b > 0, 2 * a * b / np.where(a + b == 0, 1, a + b), 0.0)),
])
def test_limiters_against_numpy(limiter, reference):
    rng = np.random.default_rng(1)
    a, b = rng.normal(size=200), rng.normal(size=200)
    a[:5] = 0.0
    out = np.zeros(200)
    _limit(a, b, out, limiter)
    np.testing.assert_allclose(out, reference(a, b), rtol=1e-13, atol=1e-15)


@ti.kernel
def _hydro(a: ti.types.ndarray(), out: ti.types.ndarray()):
    for k in range(a.shape[0]):
        out[k, 0], out[k, 1] = hydrostatic_depths(a[k, 0], a[k, 1], a[k, 2], a[k, 3])


def test_hydrostatic_depths():
    a = np.array([[1.0, 0.2, 1.0, 0.5], [1.0, 0.2, 1.3, 1.3], [0.4, 0.0, 0.6, 0.5]])
    out = np.zeros((3, 2))
    _hydro(a, out)
    np.testing.assert_allclose(out, [[0.5, 0.5], [0.0, 0.0], [0.0, 0.1]], atol=1e-15)


@ti.kernel
def _friction(a: ti.types.ndarray(), out: ti.types.ndarray(), dt: float):
    for k in range(a.shape[0]):
        speed = ti.sqrt(a[k, 1] ** 2 + a[k, 2] ** 2) / a[k, 0]
        out[k, 0], out[k, 1] = implicit_resistance(a[k, 1], a[k, 2], a[k, 0], speed,
                                                   manning_resistance(a[k, 0], a[k, 3], G), dt)


def test_semi_implicit_friction_matches_formula_and_never_reverses():
    h = np.array([1.0, 1e-3, 1e-7])
    a = np.column_stack([h, h * 3.0, -h * 4.0, np.full(3, 0.03)])
    out = np.zeros((3, 2))
    dt = 0.5
    _friction(a, out, dt)
    K = G * 0.03 ** 2 / h ** (1 / 3)
    factor = 1 / (1 + dt * K * 5.0 / h)
    np.testing.assert_allclose(out, a[:, 1:3] * factor[:, None], rtol=1e-12)
    assert np.all(out[:, 0] >= 0) and np.all(out[:, 1] <= 0) and np.all(np.abs(out[:, 0]) <= np.abs(a[:, 1]))
