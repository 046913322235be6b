"""Face normals are unit vectors and every cell is closed: the sum of length x outward normal over its
four faces vanishes (the discrete divergence of a uniform field is zero: free-stream preservation)."""

import numpy as np
import pytest

from taichi_driftwood.grid import annulus, bend, perturbed, rotated, sine_meander, straight

GRIDS = {
    "straight": lambda: straight(30.0, 4.0, 12, 5),
    "bend": lambda: bend(10.0, 12.0, 120.0, 8.0, 4.0, 1.0, 6),
    "meander": lambda: sine_meander(60.0, 50.0, 3, 5.0, 1.5, 4),
    "annulus": lambda: annulus(1.0, 3.0, 270.0, 30, 6),
    "rotated perturbed bend": lambda: perturbed(rotated(bend(5.0, 9.0, -90.0, 5.0, 3.0, 0.8, 6), 33.0), 0.2),
}


@pytest.fixture(params=sorted(GRIDS), scope="module")
def grid(request):
    return GRIDS[request.param]()


def test_normals_are_unit(grid):
    np.testing.assert_allclose(np.linalg.norm(grid.normal_xiface, axis=-1), 1.0, rtol=1e-14)
    np.testing.assert_allclose(np.linalg.norm(grid.normal_etaface, axis=-1), 1.0, rtol=1e-14)


def test_every_cell_is_closed(grid):
    ln_xi = grid.length_xiface[..., None] * grid.normal_xiface
    ln_eta = grid.length_etaface[..., None] * grid.normal_etaface
    closure = ln_xi[1:] - ln_xi[:-1] + ln_eta[:, 1:] - ln_eta[:, :-1]
    scale = max(grid.length_xiface.max(), grid.length_etaface.max())
    assert np.max(np.abs(closure)) < 1e-13 * scale


def test_normals_point_from_a_cell_to_its_plus_neighbour(grid):
    # the vector from cell (i-1, j) to (i, j) has a positive component along the xi-face normal
    d_xi = np.stack([np.diff(grid.x_cell, axis=0), np.diff(grid.y_cell, axis=0)], -1)
    assert np.all(np.sum(d_xi * grid.normal_xiface[1:-1], axis=-1) > 0)
    d_eta = np.stack([np.diff(grid.x_cell, axis=1), np.diff(grid.y_cell, axis=1)], -1)
    assert np.all(np.sum(d_eta * grid.normal_etaface[:, 1:-1], axis=-1) > 0)
