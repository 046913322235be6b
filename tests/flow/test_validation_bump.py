"""Steady flow over the Goutal and Maurel (1997) bump: subcritical (q = 4.42 m2/s, h_out = 2 m) and
transcritical with a hydraulic jump (q = 0.18 m2/s, h_out = 0.33 m); L1 error of depth and the jump
position. Bounds: 1.5 x the errors of docs/validation.md at the same resolution."""

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parents[2] / "benchmarks"))
import convergence as cases  # noqa: E402  (the case set-ups shared with the convergence study)


@pytest.fixture(scope="module")
def subcritical():
    return {(order, n): cases.bump_subcritical(n, order) for order in (1, 2) for n in (25, 50)}


def test_subcritical_converges_faster_at_second_order(subcritical):
    orders = {order: cases.measured_orders([25, 50], [subcritical[(order, n)].error for n in (25, 50)])[0]
              for order in (1, 2)}
    # smooth steady flow: theory 1 and 2; the limiter clips the crest extremum, so order 2 measures ~1.5-2
    assert 0.8 < orders[1] < 1.3
    assert orders[2] > 1.4
    assert subcritical[(1, 50)].error < 1.5 * 5.95e-3
    assert subcritical[(2, 50)].error < 1.5 * 2.41e-3
    for outcome in subcritical.values():
        assert outcome.extra["imbalance"] < 1e-6  # steady: what comes in goes out


def test_subcritical_on_a_perturbed_grid(subcritical):
    perturbed = cases.bump_subcritical(50, 2, "perturbed")
    assert perturbed.error < 1.2 * subcritical[(2, 50)].error


def test_transcritical_jump():
    outcome = cases.bump_transcritical_jump(50, 2)
    assert outcome.error < 1.5 * 2.44e-3  # measured at n = 50, order 2
    cell = cases.exact.Bump().length / 50
    assert outcome.extra["jump_error"] < cell  # a captured shock sits within one cell of Rankine-Hugoniot
