"""A staggered release (logs.release.interval): each log enters the water at its own time, where it
was placed, and only once no log in the water lies over that place; until then it is held out of
every stage."""

import numpy as np

from taichi_driftwood.coupling import FlowLogCoupler
from taichi_driftwood.logs import LogShape, LogSystem, Obstacles

from test_exchange import _channel


def test_each_log_enters_at_its_time_and_is_held_where_it_was_placed_before():
    grid, flow = _channel(discharge=40.0, length=160.0, ds=4.0, nj=5, width=10.0)
    placed = np.array([[30.0, -2.0], [30.0, 2.0], [45.0, 0.0]])
    logs = LogSystem([LogShape(3.0, 0.2)] * 3, placed, np.zeros(3),
                     obstacles=Obstacles(left_bank=grid.bank("eta_max"), right_bank=grid.bank("eta_min")))
    coupling = FlowLogCoupler(grid, flow, logs, release_times=[1.0, 3.0, 5.0])
    entered = {}
    while flow.time < 7.0:
        coupling.step(min(coupling.stable_dt(), 0.05))
        released = coupling.released_logs()
        state = logs.log_state()
        for log in range(3):
            if released[log]:
                entered.setdefault(log, flow.time)
            else:   # held: where it was placed, at rest, out of the drag
                np.testing.assert_array_equal(state["centroid"][log], placed[log])
                assert not state["velocity"][log].any()
    assert sorted(entered) == [0, 1, 2]
    for log, due in enumerate([1.0, 3.0, 5.0]):
        assert due <= entered[log] < due + 0.1   # the first step that ends after its time
    moved = logs.log_state()["centroid"][:, 0] - placed[:, 0]
    assert np.all(moved > 0.5)   # all carried downstream once in
    assert moved[0] > moved[1] > moved[2]   # the earlier in, the farther


def test_a_log_waits_while_another_lies_over_its_place():
    grid, flow = _channel(discharge=40.0, length=160.0, ds=4.0, nj=5, width=10.0)
    logs = LogSystem([LogShape(3.0, 0.2)] * 2, np.array([[30.0, 0.0], [60.0, 0.0]]), np.zeros(2),
                     obstacles=Obstacles(left_bank=grid.bank("eta_max"), right_bank=grid.bank("eta_min")))
    coupling = FlowLogCoupler(grid, flow, logs, release_times=[0.0, 0.5])
    state = logs.log_state()
    state["centroid"][0] = [60.5, 0.0]   # log 0 moved over log 1's place (in the water: it drifts on)
    logs.set_log_state(state["centroid"], state["angle"], state["velocity"], state["omega"])
    logs.hold_logs([False, True])        # (set_log_state puts every log back in play)
    owner, radius = logs.log_of.to_numpy(), logs.radius.to_numpy()
    entered = None
    while flow.time < 6.0 and entered is None:
        before = logs.element_positions()
        coupling.step(min(coupling.stable_dt(), 0.05))
        if coupling.released_logs()[1]:
            entered = flow.time
    assert entered is not None and entered > 0.5 + 0.5   # held back well past its time
    # when it entered (at the start of that step) log 0 lay clear of its place
    gaps = np.linalg.norm(before[owner == 0][:, None] - before[owner == 1][None], axis=-1)
    assert gaps.min() >= 2 * radius.max()
