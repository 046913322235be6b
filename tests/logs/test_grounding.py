"""Grounding: a log in water shallower than its draft stops on the bed and floats off again when
the depth rises (docs/logs.md, Grounding)."""

import numpy as np
import pytest

from taichi_driftwood.logs import DemFeatures, DemParams, LogShape, LogSystem, reference_log
from taichi_driftwood.logs.shapes import A2
from taichi_driftwood.logs.grounding import draft_fraction, submerged_volume_fraction

SHAPE = LogShape(2.0, 0.2)
GROUNDED = DemFeatures(grounding=True)
P = DemParams()


def test_grounded_log_stops_and_refloats():
    ref = reference_log(SHAPE, P)
    shallow = 0.05
    assert shallow < draft_fraction(SHAPE.density, P.rho_w) * SHAPE.diameter   # below the draft
    system = LogSystem([SHAPE], [[0.0, 0.0]], [0.3], [[1.0, 0.0]], features=GROUNDED)
    system.set_flow([0.0, 0.0], shallow)
    system.advance(2000)
    state = system.log_state()
    # Bed friction alone would stop it within v^2 / (2 a), a = mu_bed N / m_e; drag shortens this
    normal = P.g * ref.volumes[0] * (SHAPE.density - P.rho_w * submerged_volume_fraction(shallow / SHAPE.diameter))
    a = P.mu_bed * normal / ref.masses[0]
    assert 0.0 < state["centroid"][0, 0] < 1.0 / (2.0 * a)
    assert np.linalg.norm(state["velocity"][0]) < 1e-6      # at rest, no chatter
    # a current slower than the friction can overcome leaves it in place (creep below the slip speed)
    system.set_flow([0.5, 0.0], shallow)
    system.advance(2000)
    assert np.linalg.norm(system.log_state()["velocity"][0]) < P.bed_slip_speed
    # the water rises: it floats and drifts off, from rest, as m dv/dt = c (U - v)^2 (Eq. 1)
    U, steps = 0.5, 6000
    system.set_flow([U, 0.0], 1.0)
    system.advance(steps)
    c = 0.5 * P.rho_w * P.C_D * A2 * SHAPE.diameter ** 2
    expected = U - 1.0 / (1.0 / U + c * steps * P.dt / ref.masses[0])
    assert system.log_state()["velocity"][0, 0] == pytest.approx(expected, rel=0.01)


def test_wood_heavier_than_water_grounds_in_any_depth():
    heavy = LogShape(2.0, 0.2, density=1100.0)
    system = LogSystem([heavy], [[0.0, 0.0]], [0.0], [[1.0, 0.0]], features=GROUNDED)
    system.set_flow([0.0, 0.0], 5.0)
    system.advance(4000)
    assert np.linalg.norm(system.log_state()["velocity"][0]) < 1e-6
