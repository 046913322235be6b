"""The grid generated between two bank lines: exact on a straight channel, bounded quality on a
meander (smoothing beats the transfinite interpolation it starts from), bad banks refused in one line."""

import numpy as np
import pytest

from taichi_driftwood.grid import GridError, between_banks, distance_to_polyline, grid_quality, sine_meander, straight

MEANDER = dict(wavelength=400.0, max_angle_deg=60.0, n_bends=4, width=40.0)  # R_min = 1.5 widths
DS, NJ = 10.0, 10


@pytest.fixture(scope="module")
def meander():
    analytic = sine_meander(**MEANDER, ds=DS / 2.5, nj=NJ)
    banks = analytic.bank("eta_min"), analytic.bank("eta_max")
    return between_banks(*banks, DS, NJ, sweeps=0), between_banks(*banks, DS, NJ)


def test_a_straight_channel_between_its_banks_is_the_straight_grid():
    analytic = straight(300.0, 30.0, 30, 6, angle_deg=20.0)
    grid = between_banks(analytic.bank("eta_min")[[0, -1]], analytic.bank("eta_max")[[0, -1]], 10.0, 6)
    assert grid.shape == analytic.shape
    assert np.max(np.abs(grid.x_node - analytic.x_node)) < 1e-9
    assert np.max(np.abs(grid.y_node - analytic.y_node)) < 1e-9


def test_meander_grid_quality_is_bounded_and_smoothing_improves_it(meander):
    tfi, smooth = meander
    before, after = grid_quality(tfi), grid_quality(smooth)
    print(f"\ntransfinite: {before}\nsmoothed:    {after}")
    # equal arc fractions on an inner and an outer bank shear the cross-sections (measured 48 deg);
    # smoothing with sliding bank nodes brings them to within a few degrees of normal (measured
    # 4.7 deg max, at the fixed inlet/outlet corners; 0.5 deg mean)
    assert before.orthogonality_max_deg > 30.0
    assert after.orthogonality_max_deg < 0.2 * before.orthogonality_max_deg
    assert after.orthogonality_max_deg < 6.0 and after.orthogonality_mean_deg < 1.0
    # cells 2.5 times as long as wide on the centreline: shorter on the inner bank, longer on the outer
    assert 1.5 < after.aspect_min < 2.5 < after.aspect_max < 3.5
    # neighbouring cells differ by less than the 30 % growth a finite-volume grid is usually held to
    assert after.expansion_max < 1.3


def test_the_meander_grid_fills_the_channel_with_its_sides_on_the_banks(meander):
    _, smooth = meander
    analytic = sine_meander(**MEANDER, ds=DS / 2.5, nj=NJ)
    for side in ("eta_min", "eta_max"):
        bank = analytic.bank(side)
        assert max(distance_to_polyline(bank, x, y) for x, y in smooth.bank(side)) < 1e-9
    # the grid's sides are chords c of the finer bank polylines between its bank nodes: each changes the
    # area by at most the segment of a circle of the smallest radius R (inner bank), 2/3 c c^2 / (8 R)
    chord = np.hypot(*np.diff(smooth.bank("eta_max"), axis=0).T)
    r_inner = 1.0 / (np.radians(MEANDER["max_angle_deg"]) * 2.0 * np.pi / MEANDER["wavelength"]) - 0.5 * MEANDER["width"]
    bound = 2.0 * np.sum(2.0 / 3.0 * chord ** 3 / (8.0 * r_inner))
    assert abs(smooth.total_area() - analytic.total_area()) < bound


def banks(length=200.0, width=20.0):
    return np.array([[0.0, 0.0], [length, 0.0]]), np.array([[0.0, width], [length, width]])


@pytest.mark.parametrize("case, change, message", [
    ("banks crossing", lambda r, l: (r, np.array([[0.0, 20.0], [100.0, -5.0], [200.0, 20.0]])),
     r"the bank lines cross themselves or each other near x = "),
    ("a bank crossing itself", lambda r, l: (np.array([[0.0, 0.0], [120.0, 0.0], [120.0, 8.0], [100.0, -4.0],
                                                        [200.0, 0.0]]), l),
     r"the bank lines cross themselves or each other"),
    ("digitised against each other", lambda r, l: (r, l[::-1]), r"the banks run in opposite directions"),
    ("left and right swapped", lambda r, l: (l, r), r"the left bank lies to the right of the right bank"),
    ("one point only", lambda r, l: (r[[0, 0]], l), r"the right bank has fewer than 2 distinct points"),
])
def test_bad_banks_are_refused_in_one_line(case, change, message):
    with pytest.raises(GridError, match=message) as err:
        between_banks(*change(*banks()), 10.0, 4)
    assert "\n" not in str(err.value)
