"""Dam breaks of a 1 m column: Stoker (wet bed, 0.1 m) and Ritter (dry bed), L1 error of depth at
t = 2.5 s against the exact solution, on aligned, rotated and rotated + perturbed grids.

Bounds are 1.5 x the errors measured by benchmarks/convergence.py (docs/validation.md) at the same
resolution: a regression margin; the measured orders are checked against theory separately.
"""

import pytest

from taichi_driftwood.validation import cases


@pytest.fixture(scope="module")
def stoker():
    return {(order, n): cases.stoker(n, order) for order in (1, 2) for n in (100, 200)}


def test_stoker_error_and_order(stoker):
    # measured at n = 100: 1.21e-2 (order 1), 5.47e-3 (order 2)
    assert stoker[(1, 100)].error < 1.5 * 1.21e-2
    assert stoker[(2, 100)].error < 1.5 * 5.47e-3
    # a shock and the fan's corners bound the L1 order by 1 for both orders (theory); measured
    # 0.84 (order 1) and 1.05 (order 2) from n = 100 to 200
    for order, lowest in ((1, 0.7), (2, 0.9)):
        p = cases.measured_orders([100, 200], [stoker[(order, n)].error for n in (100, 200)])[0]
        assert lowest < p < 1.3, (order, p)
    assert stoker[(2, 200)].error < 0.5 * stoker[(1, 200)].error  # the limiter halves the error


def test_stoker_is_the_same_on_a_rotated_grid(stoker):
    # the HLLC flux in the face frame and a 1-D limiter on (u, v) are rotation invariant: round-off
    rotated = cases.stoker(100, 2, "rotated")
    assert rotated.error == pytest.approx(stoker[(2, 100)].error, rel=1e-9)


def test_stoker_is_as_accurate_on_a_perturbed_grid(stoker):
    # non-orthogonal cells of varying size (up to 20 % of a cell) cost at most 20 % more error
    perturbed = cases.stoker(100, 2, "perturbed")
    assert perturbed.error < 1.2 * stoker[(2, 100)].error
    assert perturbed.extra["volume_error"] < 1e-13


@pytest.mark.parametrize("order, grid_kind, measured", [(2, "aligned", 5.09e-3), (2, "perturbed", 5.09e-3)])
def test_ritter(order, grid_kind, measured):
    outcome = cases.ritter(100, order, grid_kind)
    assert outcome.error < 1.5 * measured
    assert outcome.extra["volume_error"] < 1e-13  # the wet/dry front neither loses nor makes water
