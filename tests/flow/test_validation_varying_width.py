"""Subcritical flow with Manning friction through a smooth contraction on a boundary-fitted grid read
from a file (cases.varying_width; exact: the gradually varied flow equation, exact.VaryingWidth).
Order 2 must settle to round-off and beat order 1 by far; measured at 50 cells: order 2 L1 = 1.9e-4 m
(worst section 0.16 % of h), residual 2.5e-11 m over 100 s at 4000 s; order 1 L1 = 6.2e-3 m; order 2
at 100 cells 4.8e-5 m (measured order 1.98)."""

from taichi_driftwood.validation import cases


def test_contraction_on_a_grid_from_a_file_settles_at_second_order():
    second = cases.varying_width(50, 2)
    assert second.extra["residual"] < 1e-9
    assert second.error < 3e-4
    assert second.extra["max |h/h_ex - 1|"] < 3e-3  # measured 1.6e-3
    first = cases.varying_width(50, 1)
    assert second.error < 0.1 * first.error
