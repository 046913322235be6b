"""The load of the logs on each catcher (LogMonitor.catcher_forces, /logs/catcher_force): a log held
across two piers by the current presses on them with its whole drag, half on each, downstream."""

import dataclasses

import numpy as np

from taichi_driftwood.analysis import AccumulationTracker, Catcher
from taichi_driftwood.analysis.monitor import LogMonitor
from taichi_driftwood.config import CaughtConfig
from taichi_driftwood.logs import LogShape, LogSystem, Obstacles

CAUGHT = dataclasses.asdict(CaughtConfig())  # the scene's default thresholds

PIERS = np.array([[0.0, -4.0, 0.5], [0.0, 4.0, 0.5]])   # x, y, radius [m]


def test_a_log_across_two_piers_loads_each_with_half_its_drag():
    logs = LogSystem([LogShape(12.0, 0.2)], np.array([[-0.7, 0.0]]), np.array([np.pi / 2]),
                     obstacles=Obstacles(circles=PIERS))
    tracker = AccumulationTracker([Catcher(f"pier {k + 1}", PIERS[k:k + 1, :2], radii=PIERS[k:k + 1, 2])
                                   for k in range(2)], n_logs=1, **CAUGHT)
    monitor = LogMonitor(logs, None, tracker, [12.0], [0.2], catcher_of={"circle": np.array([0, 1])})
    logs.set_flow([2.0, 0.0])
    logs.advance(8000)   # 4 s: pushed onto the piers, at rest against them
    assert np.linalg.norm(logs.log_state()["velocity"]) < 1e-4
    n = logs.n_elements
    relative = logs.flow_velocity.to_numpy()[:n] - logs.element_velocities()
    drag = (logs.drag_coefficient.to_numpy()[:n, None] * np.linalg.norm(relative, axis=1)[:, None] * relative).sum(axis=0)
    force = monitor.catcher_forces(logs.contact_forces())
    np.testing.assert_allclose(force.sum(axis=0), drag, rtol=1e-3, atol=1e-3 * abs(drag[0]))   # statics
    assert drag[0] > 100.0 and force[0, 0] > 0 and force[1, 0] > 0      # downstream, on both
    np.testing.assert_allclose(force[0], force[1] * [1, -1], rtol=0.05, atol=0.05 * drag[0])  # symmetric halves
