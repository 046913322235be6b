"""Logs that can touch nothing move alone (LogSystem.mark_alone): the same motion as the element loop.

A log with no pair and no obstacle listed, afloat, is moved from its log state in the rigid
correction, and its elements are placed only when read. The parallel loop never does this, so it is
the reference: both forms apply the same operations (bitwise equal with TI_FAST_MATH=0; here to
round-off, since fast math may contract the two kernels differently).
"""

import numpy as np

from taichi_driftwood.logs import DemParams, LogShape, LogSystem


def drifting(loop: str, centroids, velocities) -> LogSystem:
    shapes = [LogShape(2.0, 0.2), LogShape(3.0, 0.2), LogShape(1.0, 0.2)]
    system = LogSystem(shapes, np.asarray(centroids, float), np.array([0.0, 0.7, 1.9]), np.asarray(velocities, float),
                       params=DemParams(loop=loop))
    x = system.element_positions()
    system.set_flow(np.stack([1.0 + 0.3 * x[:, 1], -0.2 * x[:, 0]], axis=1))   # sheared: drag turns the logs
    return system


def placed(system: LogSystem) -> np.ndarray:
    """Where Eq. 8 puts each element from its log's state."""
    state = system.log_state()
    log, offset = system.log_of.to_numpy(), system.offset.to_numpy()
    axes = np.stack([np.cos(state["angle"]), np.sin(state["angle"])], axis=1)
    return state["centroid"][log] + offset[:, None] * axes[log]


def test_logs_apart_move_alone_as_in_the_element_loop():
    apart = ([[0.0, 0.0], [6.0, 3.0], [-5.0, 4.0]], [[0.5, 0.0], [0.0, 0.3], [-0.2, 0.1]])
    serial, parallel = drifting("serial", *apart), drifting("parallel", *apart)
    for _ in range(4):
        serial.advance(150)
        parallel.advance(150)
        assert serial.alone.to_numpy().all()          # nothing within reach: all three move alone
        assert not parallel.alone.to_numpy().any()    # the parallel loop keeps every element in its loop
        for key, value in serial.log_state().items():
            np.testing.assert_allclose(value, parallel.log_state()[key], rtol=0, atol=1e-12)
        np.testing.assert_allclose(serial.element_positions(), placed(serial), rtol=0, atol=1e-12)
        np.testing.assert_allclose(serial.element_velocities(), parallel.element_velocities(), rtol=0, atol=1e-12)
    assert np.abs(serial.log_state()["omega"]).max() > 1e-3   # the shear did turn them


def test_a_lone_log_rejoins_the_element_loop_before_it_touches():
    """Log 0, carried at 2 m/s, drifts onto log 1 in still water: it starts alone, is listed once
    within the skin, and the collision is the parallel loop's."""
    meeting = ([[0.0, 0.0], [2.0, 0.1], [-6.0, 5.0]], [[2.0, 0.0], [0.0, 0.0], [0.0, 0.0]])
    serial, parallel = drifting("serial", *meeting), drifting("parallel", *meeting)
    flow = np.array([[2.0, 0.0], [0.0, 0.0], [0.5, 0.2]])[serial.log_of.to_numpy()]
    for system in (serial, parallel):
        system.set_flow(flow)
    serial.advance(1)
    parallel.advance(1)
    assert serial.alone.to_numpy().tolist() == [1, 1, 1]
    touched = 0
    for _ in range(60):
        serial.advance(25)
        parallel.advance(25)
        touched = max(touched, serial.contact_count())
        assert serial.contact_count() == parallel.contact_count()
    assert touched > 0
    assert serial.alone.to_numpy()[2] == 1                   # the far one stayed alone throughout
    for key, value in serial.log_state().items():
        np.testing.assert_allclose(value, parallel.log_state()[key], rtol=0, atol=1e-9)
