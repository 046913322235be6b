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


def test_closed_form_sums_equal_eqs_5_and_6_over_the_elements():
    """The step sums the element forces in closed form (LogSystem.rigid_correction); Eqs. 5-6
    written out element by element, u = u_old + F dt / m and w = w_old + tau dt / I_p, then
    T = sum m u / M and R = sum (m u x q - I_p w) / I, must give the same log velocities: here with
    contacts (two logs crossing, one with a root wad), sheared drag and spin."""
    shapes = [LogShape(4.0, 0.2), LogShape(3.0, 0.2, root_wad_diameter=0.4)]
    params = DemParams()
    system = LogSystem(shapes, [[0.0, 0.0], [0.3, 0.15]], [0.1, 1.4], [[0.5, -0.2], [-0.3, 0.4]],
                       params=params, omegas=[0.8, -1.1])
    before = system.element_positions()
    system.set_flow(np.stack([1.0 + 0.3 * before[:, 1], -0.2 * before[:, 0]], axis=1))
    system.advance(1)      # contacts build springs
    state = system.log_state()
    u_old, w_old = system.element_velocities(), system.spin.to_numpy()
    system.advance(1)
    force, torque = system.force.to_numpy(), system.torque.to_numpy()
    assert system.contact_count() > 0 and np.abs(torque).max() > 0.0
    after = system.log_state()
    refs = [reference_log(shape, params) for shape in shapes]
    start = 0
    for l, ref in enumerate(refs):
        k = slice(start, start + len(ref.offsets))
        start += len(ref.offsets)
        axis = np.array([math.cos(state["angle"][l]), math.sin(state["angle"][l])])
        q = ref.offsets[:, None] * axis
        u = u_old[k] + force[k] / ref.masses[:, None] * params.dt
        w = w_old[k] + torque[k] / ref.spin_inertias * params.dt
        T = np.sum(ref.masses[:, None] * u, axis=0) / ref.mass
        R = np.sum(ref.masses * (u[:, 0] * q[:, 1] - u[:, 1] * q[:, 0]) - ref.spin_inertias * w) / ref.inertia
        np.testing.assert_allclose(after["velocity"][l], T, rtol=0, atol=1e-12)
        assert after["omega"][l] == pytest.approx(-R, abs=1e-12)
