"""Shapes, masses, inertia and the stable time step."""

import math

import numpy as np
import pytest

from taichi_driftwood.logs import DemParams, LogShape, LogSystem, reference_log, stable_dt
from taichi_driftwood.logs.timestep import damped_oscillator_dt

P = DemParams()


def test_reference_log_masses_and_inertia():
    shape = LogShape(8.0, 0.2)
    ref = reference_log(shape, P)
    m = P.rho_w * (shape.density / P.rho_w + P.C_M) * math.pi / 6 * 0.2 ** 3   # Eq. 1 added mass
    assert len(ref.offsets) == 40 and np.allclose(ref.masses, m)
    assert ref.offsets.sum() == pytest.approx(0.0, abs=1e-12)
    np.testing.assert_allclose(np.diff(ref.offsets), 0.2)
    q = ref.offsets
    assert ref.inertia == pytest.approx(m * np.sum(q ** 2) + 40 * m * 0.2 ** 2 / 10, rel=1e-12)


def test_root_wad_moves_the_centroid_and_keeps_the_length():
    shape = LogShape(4.0, 0.2, root_wad_diameter=0.6)
    ref = reference_log(shape, P)
    assert ref.radii[-1] == 0.3 and ref.masses[-1] == pytest.approx(27 * ref.masses[0])
    assert np.sum(ref.masses * ref.offsets) == pytest.approx(0.0, abs=1e-12)   # mass-weighted centroid
    extent = (ref.offsets[-1] + ref.radii[-1]) - (ref.offsets[0] - ref.radii[0])
    assert extent == pytest.approx(4.0)


def test_spacing_never_coarser_than_asked():
    ref = reference_log(LogShape(8.0, 0.2, spacing=0.45), P)
    gaps = np.diff(ref.offsets)
    assert np.all(gaps <= 0.45) and gaps[0] == pytest.approx(7.8 / 18)


def test_stable_dt_and_refusal():
    shape = LogShape(2.0, 0.2)
    bound = stable_dt(P, [shape])
    assert P.dt < bound < 10 * P.dt    # the paper's step is stable with a margin of a few
    m = reference_log(shape, P).masses[0]
    assert bound == pytest.approx(min(damped_oscillator_dt(P.k_n, P.eta_n, m / 2),
                                      damped_oscillator_dt(P.k_s, P.eta_s, m / 7)))
    # small elements under the paper's dashpots are overdamped: the bound drops below dt
    small = LogShape(1.0, 0.05)
    with pytest.raises(ValueError, match="exceeds the stable bound"):
        LogSystem([small], [[0.0, 0.0]], [0.0])


def test_params_are_validated():
    with pytest.raises(ValueError):
        DemParams(dt=-1.0)
    with pytest.raises(ValueError, match="bed_slip_speed"):
        DemParams(bed_slip_speed=1e-4)
    for name in ("partial_relist_max", "relist_along"):
        with pytest.raises(ValueError, match=rf"DemParams.{name} = 1.5 must be in \[0, 1\]"):
            DemParams(**{name: 1.5})
    with pytest.raises(ValueError):
        LogShape(1.0, 0.2, root_wad_diameter=0.1)
