"""Channel generators make valid grids of the requested geometry; transforms keep the area."""

import numpy as np
import pytest

from taichi_driftwood.grid import GridError, bend, from_centreline, perturbed, rotated, sine_meander, straight


def _bank_width(grid):
    return np.hypot(grid.x_node[:, -1] - grid.x_node[:, 0], grid.y_node[:, -1] - grid.y_node[:, 0])


def test_straight_channel_is_exact():
    grid = straight(40.0, 5.0, 16, 4, angle_deg=30.0, origin=(2.0, -1.0))
    np.testing.assert_allclose(grid.area_cell, 40.0 * 5.0 / (16 * 4), rtol=1e-13)
    np.testing.assert_allclose(grid.s_cell, (np.arange(16) + 0.5) * 2.5, rtol=1e-13)
    np.testing.assert_allclose(grid.section("xi_min").mean(axis=0), (2.0, -1.0), atol=1e-13)


def test_bend_geometry():
    up, radius, angle, down, width = 10.0, 15.0, 90.0, 6.0, 4.0
    length = up + radius * np.pi / 2 + down
    coarse, fine = (bend(up, radius, angle, down, width, ds, 8) for ds in (1.0, 0.5))
    for grid in (coarse, fine):
        assert np.all(grid.area_cell > 0)
        np.testing.assert_allclose(_bank_width(grid), width, rtol=1e-13)  # nodes on straight normals
        # the exit section is centred on the end of the arc + exit reach, heading +y
        np.testing.assert_allclose(grid.section("xi_max").mean(axis=0), (up + radius, radius + down), atol=1e-12)
    # a tube of half-width w/2 around a curve of length L has area w L; the chords of the arc lose
    # O((ds/R)^2) of it, so halving ds quarters the deficit
    deficits = [abs(g.total_area() - width * length) for g in (coarse, fine)]
    assert deficits[0] < 1e-3 * width * length
    assert deficits[0] / deficits[1] == pytest.approx(4.0, rel=0.05)


def test_bend_turns_right_for_a_negative_angle():
    grid = bend(5.0, 10.0, -60.0, 0.0, 3.0, 0.5, 4)
    assert np.all(grid.area_cell > 0)
    assert grid.section("xi_max").mean(axis=0)[1] < 0


def test_bend_tighter_than_half_width_is_refused():
    with pytest.raises(GridError, match="radius"):
        bend(5.0, 1.9, 90.0, 5.0, 4.0, 0.5, 4)


def test_sine_meander_is_valid_and_periodic():
    wavelength, theta0, width = 80.0, 60.0, 6.0
    grid = sine_meander(wavelength, theta0, 4, width, 1.0, 6)
    assert np.all(grid.area_cell > 0)
    np.testing.assert_allclose(_bank_width(grid), width, rtol=1e-13)
    xc, yc = grid.centre_line()
    # after two full wavelengths the centreline is back on the x-axis, heading +x
    assert abs(yc[-1]) < 1e-6 * wavelength
    s = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(xc), np.diff(yc)))])
    assert s[-1] == pytest.approx(2 * wavelength, rel=1e-3)


def test_from_centreline_follows_the_polyline():
    theta = np.linspace(0.0, np.pi, 200)
    arc = np.stack([20.0 * np.cos(theta), 20.0 * np.sin(theta)], -1)  # half circle of radius 20 m
    grid = from_centreline(arc, 4.0, 0.5, 4)
    assert np.all(grid.area_cell > 0)
    xc, yc = grid.centre_line()
    np.testing.assert_allclose(np.hypot(xc, yc), 20.0, rtol=1e-3)
    assert grid.total_area() == pytest.approx(4.0 * 20.0 * np.pi, rel=1e-3)


def test_from_centreline_rejects_repeated_points():
    with pytest.raises(GridError):
        from_centreline([[0.0, 0.0], [0.0, 0.0], [1.0, 0.0]], 1.0, 0.1, 2)


def test_rotated_grid_keeps_areas_and_turns_normals():
    grid = bend(5.0, 8.0, 75.0, 3.0, 2.0, 0.4, 5)
    turned = rotated(grid, 50.0, origin=(3.0, 4.0))
    np.testing.assert_allclose(turned.area_cell, grid.area_cell, rtol=1e-12)
    c, s = np.cos(np.deg2rad(50.0)), np.sin(np.deg2rad(50.0))
    n = grid.normal_xiface
    np.testing.assert_allclose(turned.normal_xiface, np.stack([c * n[..., 0] - s * n[..., 1],
                                                               s * n[..., 0] + c * n[..., 1]], -1), atol=1e-13)


def test_perturbed_grid_keeps_boundary_and_total_area():
    grid = bend(5.0, 10.0, 90.0, 5.0, 3.0, 0.5, 8)
    moved = perturbed(grid, 0.2)
    for side in ("eta_min", "eta_max"):
        np.testing.assert_array_equal(moved.bank(side), grid.bank(side))
    for side in ("xi_min", "xi_max"):
        np.testing.assert_array_equal(moved.section(side), grid.section(side))
    # same boundary polygon -> same total area to round-off, although every interior cell changed
    assert moved.total_area() == pytest.approx(grid.total_area(), rel=1e-13)
    assert np.max(np.abs(moved.area_cell / grid.area_cell - 1.0)) > 0.1
    # and it is no longer orthogonal: xi- and eta-lines meet more than 3 degrees away from 90
    cos_angle = (moved.x_xi * moved.x_eta + moved.y_xi * moved.y_eta) / (
        np.hypot(moved.x_xi, moved.y_xi) * np.hypot(moved.x_eta, moved.y_eta))
    assert np.max(np.abs(cos_angle)) > np.sin(np.deg2rad(3.0))


def test_perturbation_amplitude_out_of_range_is_refused():
    with pytest.raises(GridError, match="amplitude"):
        perturbed(straight(10.0, 1.0, 4, 4), 0.3)


def test_inverted_grid_raises():
    grid = straight(10.0, 2.0, 5, 3)
    with pytest.raises(GridError, match="inverted"):
        type(grid)(grid.x_node[:, ::-1], grid.y_node[:, ::-1])  # j reversed: cells run clockwise
