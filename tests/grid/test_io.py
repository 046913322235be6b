"""Grids written to and read from .npz and .h5 files come back bit for bit."""

import h5py
import numpy as np
import pytest

from taichi_driftwood.grid import GridError, perturbed, read_arrays, read_grid, sine_meander, write_grid


@pytest.fixture(scope="module")
def grid():
    return perturbed(sine_meander(50.0, 40.0, 2, 4.0, 1.0, 5), 0.15)


def test_npz_round_trip_with_cell_arrays(tmp_path, grid):
    z_b = np.arange(grid.ni * grid.nj, dtype=float).reshape(grid.shape)
    path = tmp_path / "grid.npz"
    write_grid(path, grid, z_b=z_b)
    back = read_grid(path)
    np.testing.assert_array_equal(back.x_node, grid.x_node)
    np.testing.assert_array_equal(back.y_node, grid.y_node)
    np.testing.assert_array_equal(back.area_cell, grid.area_cell)
    np.testing.assert_array_equal(read_arrays(path)["z_b"], z_b)


@pytest.mark.parametrize("group", ["grid", None])
def test_h5_round_trip(tmp_path, grid, group):
    path = tmp_path / "grid.h5"
    with h5py.File(path, "w") as f:
        target = f.create_group(group) if group else f
        target["x"] = grid.x_node  # the short key names are accepted too
        target["y"] = grid.y_node
    back = read_grid(path)
    np.testing.assert_array_equal(back.x_node, grid.x_node)
    np.testing.assert_array_equal(back.normal_etaface, grid.normal_etaface)


def test_missing_node_arrays_raise(tmp_path):
    path = tmp_path / "bed.npz"
    np.savez(path, z_b=np.zeros((3, 3)))
    with pytest.raises(GridError, match="x_node"):
        read_grid(path)


def test_unknown_suffix_raises(tmp_path):
    path = tmp_path / "grid.txt"
    path.write_text("0 0\n")
    with pytest.raises(GridError, match="suffix"):
        read_grid(path)
