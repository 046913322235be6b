"""Sparse contact search: agrees with brute force, is deterministic, and reports overflow."""

import numpy as np
import pytest
import taichi as ti

from taichi_driftwood.logs import DemParams, LogShape, LogSystem, Obstacles
from taichi_driftwood.logs.neighbours import buckets_host, cells_host

from log_scenes import NO_DRAG, straight_channel


def random_heap(n_logs: int, seed: int, params: DemParams = DemParams(), **kwargs) -> LogSystem:
    """Logs of mixed lengths (one with a root wad) dropped at random in a 6 m x 6 m square."""
    rng = np.random.default_rng(seed)
    shapes = [LogShape(float(rng.choice([1.0, 2.0, 3.0])), 0.2) for _ in range(n_logs - 1)]
    shapes.append(LogShape(2.0, 0.2, root_wad_diameter=0.4))
    return LogSystem(shapes, rng.uniform(-3.0, 3.0, (n_logs, 2)), rng.uniform(0.0, np.pi, n_logs),
                     rng.normal(0.0, 0.5, (n_logs, 2)), params=params, **kwargs)


def brute_force_contacts(system: LogSystem) -> int:
    """Element pairs of different logs that overlap now, counted once (all pairs tested)."""
    x = system.element_positions()
    r = system.radius.to_numpy()
    log = system.log_of.to_numpy()
    distance = np.linalg.norm(x[:, None] - x[None], axis=2)
    touching = (distance < r[:, None] + r[None]) & (log[:, None] != log[None])
    return int(np.count_nonzero(np.triu(touching)))


def test_hashed_search_finds_exactly_the_brute_force_contacts():
    system = random_heap(40, seed=3, features=NO_DRAG)
    expected = brute_force_contacts(system)
    assert expected > 20            # a heap with many contacts, across cell boundaries
    system.advance(1)               # the search runs on the positions before the step
    assert system.contact_count() == expected


def test_device_hash_equals_host_hash():
    system = random_heap(10, seed=5, features=NO_DRAG)
    x_before = system.element_positions()   # binned at the start of the next step (its relist)
    system.advance(1)
    cells = cells_host(x_before, system.cell_size)
    np.testing.assert_array_equal(system.hash.cell.to_numpy(), cells)
    np.testing.assert_array_equal(system.hash.bucket.to_numpy(), buckets_host(cells, system.hash.mask))


def jam(loop: str) -> LogSystem:
    system = random_heap(30, seed=7, params=DemParams(loop=loop),
                         obstacles=straight_channel(8.0, n=9, circles=[[4.0, 4.0, 0.5]]))
    system.set_log_state(system.log_state()["centroid"] + [0.0, 4.0], system.log_state()["angle"],
                         system.log_state()["velocity"], system.log_state()["omega"])
    system.set_flow([3.0, 0.0])
    system.advance(400)
    return system


def test_runs_are_bitwise_reproducible_and_loop_strategies_agree():
    first, second, parallel = jam("serial"), jam("serial"), jam("parallel")
    assert first.contact_count() > 10
    np.testing.assert_array_equal(first.element_positions(), second.element_positions())
    # serial: each pair once, the reaction scattered; parallel: gathered, each pair by both elements.
    # Both sum an element's contacts in partner order, so they differ only where fast-math lets the
    # compiler reassociate the two kernels differently (bitwise equal with TI_FAST_MATH=0); a lost or
    # doubled reaction would show as millimetres after 400 steps of this jam.
    np.testing.assert_allclose(first.element_positions(), parallel.element_positions(), rtol=0, atol=1e-12)
    np.testing.assert_allclose(first.element_velocities(), parallel.element_velocities(), rtol=0, atol=1e-10)
    assert first.contact_count() == parallel.contact_count()


def test_contact_capacity_overflow_is_reported():
    # the middle element of a cross touches three others: more than a capacity of 2
    shapes = [LogShape(0.2, 0.2)] * 4
    system = LogSystem(shapes, [[0.0, 0.0], [0.19, 0.0], [-0.19, 0.0], [0.0, 0.19]], [0.0] * 4,
                       params=DemParams(contact_capacity=2), features=NO_DRAG)
    with pytest.raises(RuntimeError, match="contact capacity exceeded"):
        system.advance(1)


def test_bucket_overflow_is_reported():
    shapes = [LogShape(0.2, 0.2)] * 3
    system = LogSystem(shapes, [[0.05, 0.05], [0.06, 0.05], [0.07, 0.05]], [0.0] * 3,
                       params=DemParams(bucket_capacity=2), features=NO_DRAG)
    with pytest.raises(RuntimeError, match="bucket capacity exceeded"):
        system.advance(1)


def test_obstacle_bins_hold_every_obstacle_near_an_element():
    """Thousands of trees: an element next to any of them finds it through its own cell."""
    rng = np.random.default_rng(11)
    trees = np.column_stack([rng.uniform(0, 200, 2000), rng.uniform(0, 200, 2000), np.full(2000, 0.15)])
    probes = trees[:50, :2] + [0.2, 0.0]     # an element overlapping each of 50 trees by 0.05 m
    shapes = [LogShape(0.2, 0.2)] * 50
    system = LogSystem(shapes, probes, np.zeros(50), obstacles=Obstacles(circles=trees), features=NO_DRAG)
    system.advance(1)
    assert system.contact_count() >= 50


def assert_same_motion(a: LogSystem, b: LogSystem) -> None:
    """The element states of two runs of one scene that list differently: bitwise without fast math
    (TI_FAST_MATH=0). With it (Taichi's default), a log with nothing listed moves alone in one run
    (skin 0, or no partner left) and goes through the element loop in the other, which the compiler
    may contract differently (docs/logs.md, Logs that move alone): there to round-off, far below
    what a missed or a spurious contact changes (0.1-3 m/s)."""
    if ti.lang.impl.current_cfg().fast_math:
        np.testing.assert_allclose(a.element_positions(), b.element_positions(), rtol=0, atol=1e-12)
        np.testing.assert_allclose(a.element_velocities(), b.element_velocities(), rtol=0, atol=1e-12)
    else:
        np.testing.assert_array_equal(a.element_positions(), b.element_positions())
        np.testing.assert_array_equal(a.element_velocities(), b.element_velocities())


def test_verlet_skin_changes_nothing_but_the_cost():
    """Listing with a skin (relisted after skin/2 of motion) finds the contacts of a search every
    step (skin 0): the same jam at 3 m/s gives the same state (assert_same_motion), with far fewer
    relists."""
    def run(skin):
        system = random_heap(30, seed=7, params=DemParams(skin=skin, loop="serial"),
                             obstacles=straight_channel(8.0, n=9, circles=[[4.0, 4.0, 0.5]]))
        state = system.log_state()
        system.set_log_state(state["centroid"] + [0.0, 4.0], state["angle"], state["velocity"], state["omega"])
        system.set_flow([3.0, 0.0])
        system.advance(300)
        return system
    every_step, listed = run(0.0), run(None)
    assert listed.skin > 0 and listed.contact_count() > 10
    assert_same_motion(every_step, listed)


def carried_heap(partial_relist_max: float, skin: float | None = None, relist_along: float = 1.0) -> LogSystem:
    """40 logs carried at four speeds (0.3 to 3 m/s) into a heap against a pier: some logs relist
    every few steps, others seldom."""
    params = DemParams(loop="serial", skin=skin, partial_relist_max=partial_relist_max, relist_along=relist_along)
    system = random_heap(40, seed=7, params=params, obstacles=straight_channel(8.0, n=9, circles=[[4.0, 4.0, 0.5]]))
    state = system.log_state()
    system.set_log_state(state["centroid"] + [0.0, 4.0], state["angle"], state["velocity"], state["omega"])
    speed = 0.3 + 0.9 * (system.log_of.to_numpy() % 4)
    system.set_flow(np.column_stack([speed, np.zeros_like(speed)]))
    system.record_contacts()   # retire_a_touching_log reads them
    return system


def retire_a_touching_log(system: LogSystem) -> None:
    """Retire the highest log in contact (its pairs sit in its partners' half lists)."""
    log = system.log_of.to_numpy()
    where = ti.field(ti.i32, system.n_elements)
    where.from_numpy((log == system.contact_forces()["logs"]["logs"].max()).astype(np.int32))
    assert system.retire_logs(where, 1) == 1


def listed_pairs(system: LogSystem) -> set:
    neighbour, count = system.neighbour.to_numpy(), system.n_neighbours.to_numpy()
    return {(i, int(j)) for i in range(system.n_elements) for j in neighbour[i, :count[i]]}


def pairs_within_listing_distance(system: LogSystem) -> tuple[set, set]:
    """(pairs i < j of different live logs whose listed positions lie within r_i + r_j + skin,
    those of them within 1e-12 m of that distance: either way is right in floating point)."""
    at, r = system.listed_at.to_numpy(), system.radius.to_numpy()
    log, live = system.log_of.to_numpy(), system.element_retired.to_numpy() == 0
    distance = np.linalg.norm(at[:, None] - at[None], axis=2) - (r[:, None] + r[None] + system.skin)
    candidate = (log[:, None] != log[None]) & live[:, None] & live[None]
    within = np.argwhere(np.triu(candidate & (distance < 0.0), 1))
    edge = np.argwhere(np.triu(candidate & (np.abs(distance) < 1e-12), 1))
    return {tuple(p) for p in within.tolist()}, {tuple(p) for p in edge.tolist()}


@pytest.mark.parametrize("relist_along", [1.0, 0.5])
def test_partial_relists_list_exactly_the_pairs_within_the_listing_distance(relist_along):
    """Relisting only the logs that moved skin/2 (and, with relist_along < 1, those that moved
    part of it) keeps the invariant that makes the lists complete: a pair is listed (once, in its
    lower element's list) exactly when the positions its elements were listed at lie within
    r_i + r_j + skin; a retired log's elements are in no list."""
    system = carried_heap(1.0, relist_along=relist_along)
    for call in range(80):
        if call == 40:
            retire_a_touching_log(system)
        system.advance(5)
        expected, edge = pairs_within_listing_distance(system)
        assert listed_pairs(system) ^ expected <= edge


def test_relisting_the_moved_logs_alone_changes_nothing_but_the_cost():
    """Relisting only the logs that moved skin/2 (and the retired ones), in the heap above with a
    log retired on the way, gives the state (assert_same_motion) of rebuilding every list at every
    relist, of relisting with them the logs that moved a fifth or half of skin/2 (relist_along), and
    of a search at every step (skin 0)."""
    def run(partial_relist_max, skin=None, relist_along=1.0):
        system = carried_heap(partial_relist_max, skin, relist_along)
        system.advance(300)
        retire_a_touching_log(system)
        system.advance(300)
        return system
    partial, full, every_step = run(1.0), run(0.0), run(1.0, skin=0.0)
    along = [run(1.0, relist_along=f) for f in (0.5, 0.2)]
    assert partial.contact_count() > 10
    # relisting along: fewer relists
    one_by_one, batched = partial.relist_counts(), along[0].relist_counts()
    assert batched["full"] + batched["partial"] < one_by_one["full"] + one_by_one["partial"]
    every = every_step.relist_counts()
    assert full.relist_counts()["partial"] == 0 and every["full"] + every["partial"] == 600   # skin 0: each step
    for other in (full, every_step, *along):
        assert_same_motion(partial, other)
        assert partial.contact_count() == other.contact_count()


def test_advance_in_pieces_equals_advance_at_once():
    """The lists carry over between advance calls (no relist forced at a call): 300 steps in
    pieces give bitwise the state of 300 steps at once, and set_log_state still forces a relist
    (a log teleported onto another one is found at the next step)."""
    def heap():
        system = random_heap(30, seed=7, params=DemParams(loop="serial"),
                             obstacles=straight_channel(8.0, n=9, circles=[[4.0, 4.0, 0.5]]))
        system.set_flow([3.0, 0.0])
        return system
    at_once, pieces = heap(), heap()
    at_once.advance(300)
    for n in (1, 49, 100, 150):
        pieces.advance(n)
    np.testing.assert_array_equal(at_once.element_positions(), pieces.element_positions())
    np.testing.assert_array_equal(at_once.element_velocities(), pieces.element_velocities())

    loose = random_heap(30, seed=7, features=NO_DRAG)     # no obstacles: contacts are element pairs
    loose.advance(50)
    state = loose.log_state()
    centroid = state["centroid"].copy()
    centroid[1] = centroid[0] + [0.05, 0.1]     # log 1 laid onto log 0, all at rest
    loose.set_log_state(centroid, state["angle"], np.zeros_like(centroid), np.zeros(len(centroid)))
    expected = brute_force_contacts(loose)
    loose.advance(1)
    assert expected > 0 and loose.contact_count() == expected


def test_neighbour_capacity_overflow_is_reported():
    shapes = [LogShape(0.2, 0.2)] * 4
    system = LogSystem(shapes, [[0.0, 0.0], [0.19, 0.0], [-0.19, 0.0], [0.0, 0.19]], [0.0] * 4,
                       params=DemParams(neighbour_capacity=2), features=NO_DRAG)
    with pytest.raises(RuntimeError, match="neighbour capacity exceeded"):
        system.advance(1)
