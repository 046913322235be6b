"""Metrics, areas and faces of the annulus (polar) grid against the exact polar map.

x = r cos(theta), y = r sin(theta) with theta = theta_0 + xi dtheta (i along the angle) and
r = r_outer - eta dr (j from the outer to the inner circle), so d xi = d eta = 1 per cell.
"""

import numpy as np
import pytest

from taichi_driftwood.grid import annulus

R_INNER, R_OUTER, ANGLE_DEG = 2.0, 5.0, 90.0
ROUND_OFF = 1e-12  # relative, f64 with a few operations per value


def _polar(ni, nj):
    grid = annulus(R_INNER, R_OUTER, ANGLE_DEG, ni, nj)
    dtheta = np.deg2rad(ANGLE_DEG) / ni
    dr = (R_OUTER - R_INNER) / nj
    theta_c, r_c = np.meshgrid((np.arange(ni) + 0.5) * dtheta, R_OUTER - (np.arange(nj) + 0.5) * dr, indexing="ij")
    return grid, dtheta, dr, theta_c, r_c  # cell-centre angle and radius, (ni, nj)


def test_cell_areas_are_exact_to_round_off():
    grid, dtheta, dr, _, r_c = _polar(12, 5)
    r_out, r_in = r_c + 0.5 * dr, r_c - 0.5 * dr  # each cell's own outer and inner radius
    exact = 0.5 * (r_out**2 - r_in**2) * np.sin(dtheta)
    np.testing.assert_allclose(grid.area_cell, exact, rtol=ROUND_OFF)


def test_inverse_jacobian_equals_cell_area():
    # For any quadrilateral the central-difference determinant x_xi y_eta - x_eta y_xi is half the
    # cross product of the diagonals, i.e. the shoelace area: 1/J is the cell area of Eq. 11 exactly.
    grid, *_ = _polar(9, 4)
    np.testing.assert_allclose(1.0 / grid.jacobian, grid.area_cell, rtol=ROUND_OFF)


def test_total_area_equals_boundary_polygon_to_round_off():
    grid, *_ = _polar(16, 6)
    boundary = np.concatenate([np.stack([grid.x_node[:, 0], grid.y_node[:, 0]], -1),
                               np.stack([grid.x_node[-1, 1:], grid.y_node[-1, 1:]], -1),
                               np.stack([grid.x_node[-2::-1, -1], grid.y_node[-2::-1, -1]], -1),
                               np.stack([grid.x_node[0, -2:0:-1], grid.y_node[0, -2:0:-1]], -1)])
    x, y = boundary.T
    polygon = 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)
    assert grid.total_area() == pytest.approx(polygon, rel=ROUND_OFF)


def test_total_area_converges_at_second_order_to_the_annulus():
    exact = 0.5 * (R_OUTER**2 - R_INNER**2) * np.deg2rad(ANGLE_DEG)
    ni = np.array([8, 16, 32, 64])
    errors = np.array([abs(annulus(R_INNER, R_OUTER, ANGLE_DEG, n, 3).total_area() - exact) for n in ni])
    # polygon chord deficit: n sin(dtheta) - Theta = -Theta dtheta^2 / 6 + O(dtheta^4)
    dtheta = np.deg2rad(ANGLE_DEG) / ni
    np.testing.assert_allclose(errors, exact * dtheta**2 / 6.0, rtol=dtheta[0] ** 2)
    orders = np.log2(errors[:-1] / errors[1:])
    assert np.all(np.abs(orders - 2.0) < 0.02)


@pytest.mark.parametrize("ni, nj", [(10, 4), (40, 16)])
def test_metrics_match_the_polar_map_within_truncation_error(ni, nj):
    grid, dtheta, dr, theta, r = _polar(ni, nj)
    exact = {
        "x_xi": -r * np.sin(theta) * dtheta, "y_xi": r * np.cos(theta) * dtheta,
        "x_eta": -np.cos(theta) * dr, "y_eta": -np.sin(theta) * dr,
        "xi_x": -np.sin(theta) / (r * dtheta), "xi_y": np.cos(theta) / (r * dtheta),
        "eta_x": -np.cos(theta) / dr, "eta_y": -np.sin(theta) / dr,
        "jacobian": 1.0 / (r * dr * dtheta),
    }
    # Across one cell the central differences are exact along r (nodes linear in r) and carry a
    # relative error along theta: 2 sin(dtheta/2)/dtheta - 1 ~ -dtheta^2/24 for the tangential
    # difference, cos(dtheta/2) - 1 ~ -dtheta^2/8 for the two-node average of a radial one, and
    # dtheta/sin(dtheta) - 1 ~ dtheta^2/6 for J; the inverse metrics inherit 1/24 and 1/8.
    leading = {"x_xi": 1 / 24, "y_xi": 1 / 24, "x_eta": 1 / 8, "y_eta": 1 / 8, "xi_x": 1 / 24, "xi_y": 1 / 24,
               "eta_x": 1 / 8, "eta_y": 1 / 8, "jacobian": 1 / 6}
    for name, value in exact.items():
        error = np.abs(getattr(grid, name) - value)
        bound = 1.01 * leading[name] * dtheta**2 * np.abs(value) + ROUND_OFF * np.max(np.abs(value))
        assert np.all(error <= bound), name
        assert np.max(error / bound) > 0.5, name  # the bound is the truncation error, not a loose one


def test_face_lengths_and_normals_match_the_circles():
    grid, dtheta, dr, _, _ = _polar(8, 3)
    theta_node = np.arange(grid.ni + 1) * dtheta
    r_node = R_OUTER - np.arange(grid.nj + 1) * dr
    # xi-faces: radial segments of length dr, normal towards +i = e_theta
    np.testing.assert_allclose(grid.length_xiface, dr, rtol=ROUND_OFF)
    e_theta = np.stack([-np.sin(theta_node), np.cos(theta_node)], -1)[:, None, :]
    np.testing.assert_allclose(grid.normal_xiface, np.broadcast_to(e_theta, grid.normal_xiface.shape), atol=ROUND_OFF)
    # eta-faces: chords 2 r sin(dtheta/2), normal towards +j = inwards, -e_r at the chord's mid-angle
    chord = 2.0 * r_node[None, :] * np.sin(0.5 * dtheta) * np.ones((grid.ni, 1))
    np.testing.assert_allclose(grid.length_etaface, chord, rtol=ROUND_OFF)
    mid = (np.arange(grid.ni) + 0.5) * dtheta
    minus_e_r = np.stack([-np.cos(mid), -np.sin(mid)], -1)[:, None, :]
    np.testing.assert_allclose(grid.normal_etaface, np.broadcast_to(minus_e_r, grid.normal_etaface.shape), atol=ROUND_OFF)
