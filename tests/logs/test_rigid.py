"""The rigid correction keeps a log's exact shape and its rotational energy (Eqs. 5-9)."""

import math

import numpy as np
import pytest

from taichi_driftwood.logs import LogShape, LogSystem, reference_log, DemParams

from log_scenes import NO_DRAG


def test_free_spinning_log_keeps_length_and_energy():
    shape = LogShape(8.0, 0.2)
    system = LogSystem([shape], [[1.0, -2.0]], [0.3], [[0.2, 0.1]], features=NO_DRAG, omegas=[2.0])
    energy = system.kinetic_energy()
    steps = 100_000
    system.advance(steps)
    x = system.element_positions()
    spacing = shape.length - shape.diameter
    # Eq. 9 alone would stretch the log by sqrt(1 + (omega dt)^2) per step: by e^5 over this run
    assert np.linalg.norm(x[-1] - x[0]) == pytest.approx(spacing, rel=1e-12)
    assert system.kinetic_energy() == pytest.approx(energy, rel=1e-9)
    state = system.log_state()
    turns = 2.0 * steps * DemParams().dt
    assert math.remainder(state["angle"][0] - 0.3 - turns, 2 * math.pi) == pytest.approx(0.0, abs=1e-9)


def test_element_velocities_follow_an_anticlockwise_spin():
    """R = -omega pinned on the whole system: with omega > 0 the +x tip moves towards +y."""
    shape = LogShape(4.0, 0.2)
    system = LogSystem([shape], [[0.0, 0.0]], [0.0], features=NO_DRAG, omegas=[1.5])
    system.advance(1)
    u = system.element_velocities()
    offsets = reference_log(shape, DemParams()).offsets
    tip = int(np.argmax(offsets))
    assert u[tip][1] > 0.0
    np.testing.assert_allclose(np.linalg.norm(u, axis=1), 1.5 * np.abs(offsets), rtol=1e-12)
