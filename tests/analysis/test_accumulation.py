"""Caught-log bookkeeping: rest clocks, direct contact, chains of resting logs."""

import dataclasses

import numpy as np

from taichi_driftwood.analysis import AccumulationTracker, Catcher, Loads
from taichi_driftwood.config import CaughtConfig

CAUGHT = dataclasses.asdict(CaughtConfig())  # the scene's default thresholds

D = 0.2  # element diameter [m]


def _log(x0, y0, length, heading_deg=90.0):
    n = int(round(length / D))
    t = (np.arange(n) - (n - 1) / 2) * D
    h = np.deg2rad(heading_deg)
    return np.stack([x0 + t * np.cos(h), y0 + t * np.sin(h)], axis=-1)


def _scene():
    piers = [Catcher(f"pier {k + 1}", np.array([[0.0, 10.0 * k]]), radii=np.array([0.5])) for k in range(2)]
    logs = [
        _log(-0.6, 5.0, 12.0),  # 0: across both piers, just upstream of them
        _log(-0.8, 5.0, 8.0),  # 1: rests against log 0 (gap 0) -> caught through the chain
        _log(-1.0, 5.0, 8.0),  # 2: against log 1 but still moving -> not caught
        _log(-30.0, 5.0, 8.0),  # 3: resting far away -> not caught
        _log(-1.2, 5.0, 8.0),  # 4: against log 2 only: the chain breaks at the moving log
    ]
    xy = np.concatenate(logs)
    owner = np.concatenate([np.full(len(l), k) for k, l in enumerate(logs)])
    return piers, xy, np.full(len(xy), 0.5 * D), owner


def test_resting_logs_are_caught_directly_or_through_a_chain():
    piers, xy, rad, owner = _scene()
    tracker = AccumulationTracker(piers, n_logs=5, rest_speed=0.1, rest_time=10.0, touch_gap=0.05)
    speed = np.array([0.0, 0.05, 0.5, 0.0, 0.0])
    released = np.ones(5, bool)
    first = tracker.update(0.0, speed, released, xy, rad, owner)
    assert (first == -1).all()  # nobody has rested for rest_time yet
    caught = tracker.update(10.0, speed, released, xy, rad, owner)
    # log 0 touches both piers at once: pier 1 wins the tie (lower index); log 1 inherits it
    np.testing.assert_array_equal(caught, [0, 0, -1, -1, -1])
    np.testing.assert_array_equal(tracker.counts(), [2, 0])
    assert tracker.ratio() == 2 / 5


def test_a_log_that_moves_again_restarts_its_rest_clock():
    piers, xy, rad, owner = _scene()
    tracker = AccumulationTracker(piers, n_logs=5, **{**CAUGHT, "rest_time": 10.0})
    released = np.ones(5, bool)
    slow = np.zeros(5)
    tracker.update(0.0, slow, released, xy, rad, owner)
    tracker.update(5.0, np.array([1.0, 0, 0, 0, 0]), released, xy, rad, owner)  # log 0 moves
    caught = tracker.update(12.0, slow, released, xy, rad, owner)
    assert caught[0] == -1 and caught[1] == -1  # log 0 has rested 0 s; log 1 touches no resting catcher chain
    caught = tracker.update(12.0 + 10.0, slow, released, xy, rad, owner)
    assert caught[0] == 0 and caught[1] == 0


def test_rectangular_pier_gap():
    pier = Catcher("pier", np.array([[0.0, 0.0]]), half_size=(2.0, 0.5), angle_deg=90.0)
    pts = np.array([[0.0, 2.5], [1.0, 0.0], [0.6, 0.0]])
    np.testing.assert_allclose(pier.gap(pts, np.full(3, 0.1)), [0.4, 0.4, 0.0], atol=1e-12)


def test_touching_logs_matches_all_pairs():
    """The binned, vectorised pair search finds exactly the log pairs an all-pairs search finds,
    including pairs that straddle cells and negative coordinates."""
    from taichi_driftwood.analysis.accumulation import _touching_logs

    rng = np.random.default_rng(3)
    logs = [_log(*rng.uniform(-6.0, 6.0, 2), rng.choice([8.0, 10.0, 12.0]), rng.uniform(0, 180)) for _ in range(40)]
    xy = np.concatenate(logs)
    owner = np.concatenate([np.full(len(l), k) for k, l in enumerate(logs)])
    rad = 0.5 * D * rng.uniform(0.8, 1.2, len(xy))
    gap = np.hypot(*(xy[:, None, :] - xy[None, :, :]).transpose(2, 0, 1)) - rad[:, None] - rad[None, :]
    ia, ib = np.nonzero((gap < 0.05) & (owner[:, None] != owner[None, :]))
    expected: dict[int, set[int]] = {}
    for a, b in zip(owner[ia].tolist(), owner[ib].tolist()):
        expected.setdefault(a, set()).add(b)
    assert len(expected) > 20  # the random logs cross: the test has pairs to find
    assert _touching_logs(xy, rad, owner, 0.05) == expected


def _jam_beside_a_tree():
    """Pier 1 at the origin; log 0 rests against it, log 1 against log 0 and brushes a tree (the
    forest's last trunk) on its other side; log 2 rests against the tree alone."""
    pier = Catcher("pier 1", np.array([[0.0, 0.0]]), radii=np.array([0.5]))
    forest = Catcher("forest", np.array([[-1.5, 0.0], [-1.5, 8.0]]), radii=np.array([0.6, 0.6]))
    logs = [_log(-0.6, 0.0, 4.0), _log(-0.8, 0.0, 4.0), _log(-2.2, 8.0, 4.0)]
    xy = np.concatenate(logs)
    owner = np.concatenate([np.full(len(l), k) for k, l in enumerate(logs)])
    tracker = AccumulationTracker([pier, forest], n_logs=3, **{**CAUGHT, "rest_time": 0.0})
    return tracker, xy, np.full(len(xy), 0.5 * D), owner


def test_a_log_in_a_pier_jam_that_brushes_a_tree_is_the_piers():
    tracker, xy, rad, owner = _jam_beside_a_tree()
    still, released = np.zeros(3), np.ones(3, bool)
    # by geometry alone log 1 touches the tree directly and the pier only through log 0
    np.testing.assert_array_equal(tracker.update(0.0, still, released, xy, rad, owner), [0, 1, 1])
    # the drag on logs 0 and 1 goes to the pier through their contact; the tree only brushes log 1
    loads = Loads(held=np.array([[0, 0, 800.0], [1, 1, 5.0], [2, 1, 300.0]]), pairs=np.array([[0, 1, 300.0]]))
    np.testing.assert_array_equal(tracker.update(1.0, still, released, xy, rad, owner, loads), [0, 0, 1])
    np.testing.assert_array_equal(tracker.counts(), [2, 1])


def test_the_strongest_load_path_wins():
    tracker, xy, rad, owner = _jam_beside_a_tree()
    still, released = np.zeros(3), np.ones(3, bool)
    # log 1 presses on the tree harder than its weak contact with log 0 can carry to the pier
    loads = Loads(held=np.array([[0, 0, 800.0], [1, 1, 120.0]]), pairs=np.array([[0, 1, 40.0]]))
    np.testing.assert_array_equal(tracker.update(0.0, still, released, xy, rad, owner, loads), [0, 1, 1])
    # a log pressed on nothing by the last step falls back to the touch rule (log 2 here)
    loads = Loads(held=np.array([[0, 0, 800.0]]), pairs=np.array([[0, 1, 300.0]]))
    np.testing.assert_array_equal(tracker.update(1.0, still, released, xy, rad, owner, loads), [0, 0, 1])
    # a moving log carries no load path: log 0 moves, and log 1 falls back to the touch rule (the tree)
    moving = np.array([1.0, 0.0, 0.0])
    np.testing.assert_array_equal(tracker.update(2.0, moving, released, xy, rad, owner, loads), [-1, 1, 1])
