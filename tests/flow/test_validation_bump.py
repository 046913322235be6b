"""Steady flow over the Goutal and Maurel (1997) bump: subcritical (q = 4.42 m2/s, h_out = 2 m) and
transcritical with a hydraulic jump (q = 0.18 m2/s, h_out = 0.33 m); L1 error of depth and the jump
position. Bounds: 1.5 x the errors of docs/validation.md at the same resolution.

The subcritical case starts from the exact steady state and is checked steady (imbalance < 1e-5):
from still water the frictionless channel between an inflow and a fixed stage rings for longer than
the 100 s run (imbalance 4e-4 - 9e-4), and the error would measure the transient (order 1 then reads
0.7999, below the order test's bound).
"""

import pytest

from taichi_driftwood.validation import cases

MEASURED = {(1, 25): 1.030e-2, (1, 50): 5.646e-3, (2, 25): 7.049e-3, (2, 50): 1.855e-3}  # L1 [m], docs/validation.md
# smooth steady flow: theory 1 and 2; measured 0.87 and 1.93 (25 -> 50), 0.97 and 1.95 (50 -> 100)
ORDER_1 = (0.7, 1.2)
ORDER_2_MIN = 1.6
JUMP_MEASURED = 2.444e-3  # L1 [m] at n = 50, order 2 (from still water, 300 s)
STEADY = 1e-5  # |in + out| / in over the last full step; measured 1e-6 - 3e-6 (subcritical), 2e-5 (jump)


@pytest.fixture(scope="module")
def subcritical():
    return {(order, n): cases.bump_subcritical(n, order) for order in (1, 2) for n in (25, 50)}


def test_subcritical_converges_faster_at_second_order(subcritical):
    orders = {order: cases.measured_orders([25, 50], [subcritical[(order, n)].error for n in (25, 50)])[0]
              for order in (1, 2)}
    assert ORDER_1[0] < orders[1] < ORDER_1[1]
    assert orders[2] > ORDER_2_MIN
    for key, measured in MEASURED.items():
        assert subcritical[key].error < 1.5 * measured, key
    for outcome in subcritical.values():
        assert outcome.extra["imbalance"] < STEADY  # steady: what comes in goes out


def test_subcritical_on_a_perturbed_grid(subcritical):
    perturbed = cases.bump_subcritical(50, 2, "perturbed")
    assert perturbed.error < 1.2 * subcritical[(2, 50)].error


def test_transcritical_jump():
    outcome = cases.bump_transcritical_jump(50, 2)
    assert outcome.error < 1.5 * JUMP_MEASURED
    cell = cases.exact.Bump().length / 50
    assert outcome.extra["jump_error"] < cell  # a captured shock sits within one cell of Rankine-Hugoniot
    assert outcome.extra["imbalance"] < 1e-4  # measured 2.1e-5: the jump still creeps by < 0.1 cell
