"""iRIC grid CSV: the shipped straight channel written as Nays2DH users export it (node elevations,
cell roughness) lays out the analytic channel, whichever bank its J starts from; bad files refused."""

import numpy as np
import pytest

from taichi_driftwood.build import validate
from taichi_driftwood.config import Scene, SceneError
from taichi_driftwood.grid import GridError, read_grid
from rivers import shipped

ROUGHNESS = 0.035  # n written in the file's cells, other than the scene's


def write_iric(path, x, y, z, n_cell, left_first=False):
    """An iRIC grid CSV of nodes (ni+1, nj+1), I fastest; ``left_first``: J from the left bank."""
    if left_first:
        x, y, z, n_cell = x[:, ::-1], y[:, ::-1], z[:, ::-1], n_cell[:, ::-1]
    ni1, nj1 = x.shape
    rows = ["IMAX,JMAX,KMAX", f"{ni1},{nj1},1", "I,J,K,X,Y,Z,N_Elevation,C_roughness_cell"]
    for j in range(nj1):
        for i in range(ni1):
            n = n_cell[i, j] if i < ni1 - 1 and j < nj1 - 1 else 0.0  # iRIC's dummy on the last nodes
            rows.append(f"{i},{j},0," + ",".join(repr(float(v)) for v in (x[i, j], y[i, j], 0, z[i, j], n)))
    path.write_text("\n".join(rows) + "\n")


@pytest.fixture(scope="module")
def analytic():
    return validate(Scene.from_dict(shipped()))


@pytest.mark.parametrize("left_first", [False, True])
def test_an_iric_grid_csv_lays_out_the_analytic_channel(tmp_path, analytic, left_first):
    grid = analytic.grid
    raw = shipped()
    slope = raw["bed"]["slope"]
    z_node = slope * (grid.x_cell[-1, 0] - grid.x_node)  # the plane the analytic bed samples
    write_iric(tmp_path / "grid.csv", grid.x_node, grid.y_node, z_node, np.full(grid.shape, ROUGHNESS), left_first)
    raw["grid"] = {"kind": "file", "file": "grid.csv"}
    raw["bed"] = {"file": "grid.csv", "manning_file": "grid.csv", "slope": slope}
    site = validate(Scene.from_dict(raw, base_dir=tmp_path))
    assert np.array_equal(site.grid.x_node, grid.x_node) and np.array_equal(site.grid.y_node, grid.y_node)
    assert np.max(np.abs(site.z_bed - analytic.z_bed)) < 1e-12
    assert np.all(site.manning == ROUGHNESS)


@pytest.mark.parametrize("text, message", [
    ("IMAX,JMAX,KMAX\n3,2,1\nI,J,K,X,Y,Z\n0,0,0,0,0,0\n", r"needs columns I, J, X, Y and IMAX x JMAX = 3 x 2 node lines"),
    ("IMAX,JMAX,KMAX\n2,2,1\nI,J,K,X,Y,Z\n0,0,0,0,0,0\n1,0,0,1,0,0\n1,0,0,1,0,0\n0,1,0,0,1,0\n",
     r"I and J must run over 0\.\.IMAX-1 and 0\.\.JMAX-1, each node once"),
    ("x,y\n1,2\n", r"not an iRIC grid CSV"),
])
def test_bad_iric_files_are_refused_in_one_line(tmp_path, text, message):
    (tmp_path / "grid.csv").write_text(text)
    with pytest.raises(GridError, match=r"grid file = .*grid\.csv.*: " + message) as err:
        read_grid(tmp_path / "grid.csv")
    assert "\n" not in str(err.value)
    raw = {**shipped(), "grid": {"kind": "file", "file": "grid.csv"}}
    with pytest.raises(SceneError, match=r'^grid\.file = ".*grid\.csv": '):
        validate(Scene.from_dict(raw, base_dir=tmp_path))
