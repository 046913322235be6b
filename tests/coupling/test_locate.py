"""Element location on curved grids and the interpolation weights the reaction reuses."""

import numpy as np
import taichi as ti

from taichi_driftwood.coupling.locate import BEYOND_BANK, BEYOND_END, INSIDE, ElementLocator
from taichi_driftwood.grid import bend, perturbed, rotated, straight


def _points_in_cells(grid, n, rng):
    ci, cj = rng.integers(0, grid.ni, n), rng.integers(0, grid.nj, n)
    a, b = rng.uniform(0.01, 0.99, n), rng.uniform(0.01, 0.99, n)

    def bilinear(f):
        return (1 - a) * (1 - b) * f[ci, cj] + a * (1 - b) * f[ci + 1, cj] + a * b * f[ci + 1, cj + 1] + (1 - a) * b * f[ci, cj + 1]

    return np.stack([bilinear(grid.x_node), bilinear(grid.y_node)], axis=-1), ci, cj


def _locate(grid, points, seed_points):
    field = ti.Vector.field(2, float, shape=len(points))
    field.from_numpy(points)
    loc = ElementLocator(grid, len(points))
    loc.seed(seed_points)
    loc.locate(field, len(points))
    return loc


def test_walk_finds_the_cell_on_a_curved_grid_from_a_poor_start():
    grid = perturbed(bend(60, 60, 120, 60, 40, 4, 16), 0.1)
    rng = np.random.default_rng(1)
    p, ci, cj = _points_in_cells(grid, 3000, rng)
    loc = _locate(grid, p, p + rng.normal(0, 8.0, p.shape))  # start the walks several cells away
    cell = loc.cell.to_numpy()
    assert loc.lost[None] == 0
    np.testing.assert_array_equal(cell[:, 0], ci)
    np.testing.assert_array_equal(cell[:, 1], cj)


def test_weights_sum_to_one_and_reproduce_linear_fields_exactly():
    # On a rotated uniform grid the bilinear map is affine, so the fractional index of a point is
    # known exactly; a cell field linear in the index must be reproduced by the weights to round-off,
    # including the rows within half a cell of the banks and ends, where the stencil is clamped.
    length, width, ni, nj = 40.0, 12.0, 20, 6
    grid = rotated(straight(length, width, ni, nj), 35.0)
    rng = np.random.default_rng(2)
    p, _, _ = _points_in_cells(grid, 2000, rng)
    loc = _locate(grid, p, p)
    w = loc.weight.to_numpy()
    np.testing.assert_allclose(w.sum(axis=1), 1.0, atol=1e-14)
    st = loc.stencil.to_numpy()
    f_cell = 3.0 * np.arange(ni)[:, None] + 7.0 * np.arange(nj)[None, :]
    corners = [(0, 0), (1, 0), (0, 1), (1, 1)]
    f = sum(w[:, k] * f_cell[np.minimum(st[:, 0] + di, ni - 1), np.minimum(st[:, 1] + dj, nj - 1)]
            for k, (di, dj) in enumerate(corners))
    c, s = np.cos(np.deg2rad(-35.0)), np.sin(np.deg2rad(-35.0))
    along, across = c * p[:, 0] - s * p[:, 1], s * p[:, 0] + c * p[:, 1]
    fi = np.clip(along / (length / ni) - 0.5, 0, ni - 1)
    fj = np.clip((across + 0.5 * width) / (width / nj) - 0.5, 0, nj - 1)
    np.testing.assert_allclose(f, 3.0 * fi + 7.0 * fj, atol=1e-9)


def test_points_beyond_the_banks_and_past_the_ends_are_told_apart():
    grid = straight(50, 10, 10, 5)
    p = np.array([[25.0, 0.0], [25.0, 7.0], [25.0, -6.0], [60.0, 0.0], [-3.0, 1.0]])
    loc = _locate(grid, p, p * 0 + [25.0, 0.0])
    status = loc.status.to_numpy()
    assert loc.lost[None] == 2 and loc.past_end[None] == 2
    np.testing.assert_array_equal(status, [INSIDE, BEYOND_BANK, BEYOND_BANK, BEYOND_END, BEYOND_END])
    # the walk keeps the last cell it reached, so an element beyond the outlet is found again from
    # there (and back inside when it returns), not from the far end of the grid
    np.testing.assert_array_equal(loc.cell.to_numpy()[3], [grid.ni - 1, 2])
    field = ti.Vector.field(2, float, shape=len(p))
    field.from_numpy(np.array([[25.0, 0.0], [25.0, 0.5], [25.0, -0.5], [62.0, 0.3], [49.0, 1.0]]))
    loc.locate(field, len(p))
    np.testing.assert_array_equal(loc.status.to_numpy(), [INSIDE, INSIDE, INSIDE, BEYOND_END, INSIDE])
