"""Thacker's planar surface oscillating in a paraboloid (2-D, moving wet/dry shoreline), one period."""

import pytest

from taichi_driftwood.validation import cases


@pytest.fixture(scope="module")
def runs():
    return {(order, n): cases.thacker(n, order) for order, n in ((2, 25), (2, 50), (1, 50))}


def test_thacker_error_and_order(runs):
    # measured at n = 40: 4.8e-3 (order 1), 7.2e-4 (order 2) m
    assert runs[(2, 50)].error < runs[(1, 50)].error / 3
    p = cases.measured_orders([25, 50], [runs[(2, n)].error for n in (25, 50)])[0]
    assert p > 1.0  # the shoreline (a kink in h) limits the order below 2


def test_thacker_conserves_volume(runs):
    for outcome in runs.values():
        assert outcome.extra["volume_error"] < 1e-13
