"""Grids (and optionally bed and roughness) read from node-coordinate arrays made elsewhere: .npz,
.h5, and iRIC's grid CSV (the structured grids of Nays2DH and NaysDw2)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .grid import Grid, GridError

NODE_KEYS = (("x_node", "y_node"), ("x", "y"))
IRIC_ELEVATION = "N_Elevation"  # iRIC's node elevation attribute; without it, the Z column
IRIC_ROUGHNESS = "C_roughness_cell"  # iRIC's (Nays2DH) Manning n of each cell


def read_arrays(path: str | Path) -> dict[str, np.ndarray]:
    """All arrays of an .npz file, or the datasets of an .h5 file (its /grid group when present), as
    real numbers; a file that is not one of these, or that holds anything else, is a GridError."""
    path = Path(path)
    if not path.is_file():
        raise GridError(f"grid file = {str(path)!r}: no such file")
    if path.suffix == ".npz":
        try:
            with np.load(path, allow_pickle=False) as data:
                arrays = {k: np.asarray(data[k]) for k in data.files}
        except (ValueError, OSError, EOFError) as err:  # pickled objects, not a zip, truncated
            raise GridError(f"grid file = {str(path)!r}: not a readable .npz of numeric arrays ({err})") from None
    elif path.suffix in (".h5", ".hdf5"):
        import h5py
        try:
            with h5py.File(path, "r") as f:
                group = f["grid"] if "grid" in f else f
                arrays = {k: np.asarray(v) for k, v in group.items() if isinstance(v, h5py.Dataset)}
        except OSError as err:  # not an HDF5 file (bad signature), truncated
            raise GridError(f"grid file = {str(path)!r}: not a readable HDF5 file ({err})") from None
    elif path.suffix == ".csv":
        arrays = read_iric_csv(path)
    else:
        raise GridError(f"grid file = {str(path)!r}: allowed suffixes are .npz, .h5, .hdf5, .csv")
    for name, array in arrays.items():
        if array.dtype.kind not in "iuf":
            raise GridError(f"grid file = {str(path)!r}: array {name!r} holds {array.dtype} values; numbers expected")
    return arrays


def read_iric_csv(path: str | Path) -> dict[str, np.ndarray]:
    """x_node, y_node (ni+1, nj+1), z_bed (ni, nj) (the mean of its four nodes' N_Elevation, or Z) and,
    where the file has C_roughness_cell, manning (ni, nj), from an iRIC grid CSV: the lines
    ``IMAX,JMAX,KMAX``, their values, a header ``I,J,K,X,Y,Z,N_...,C_...``, then one line per node,
    I (down the channel) fastest, cell attributes on the nodes of I < IMAX-1 and J < JMAX-1. A grid whose
    J runs from the left bank (clockwise cells) is turned to run from the right bank (eta_min)."""
    where = f"grid file = {str(path)!r}"
    try:
        lines = [line.strip() for line in Path(path).read_text(encoding="utf-8-sig").splitlines() if line.strip()]
        sizes = dict(zip(lines[0].upper().split(","), (int(v) for v in lines[1].split(","))))
        ni1, nj1 = sizes["IMAX"], sizes["JMAX"]
        names = [name.strip() for name in lines[2].split(",")]
        table = np.array([[float(v) for v in line.split(",")] for line in lines[3:]])
    except (OSError, UnicodeDecodeError, IndexError, KeyError, ValueError) as err:
        raise GridError(f"{where}: not an iRIC grid CSV (lines IMAX,JMAX,KMAX, their values, a header "
                        f"I,J,K,X,Y,Z,..., one line per node): {err}") from None
    missing = [name for name in ("I", "J", "X", "Y") if name not in names]
    if missing or table.ndim != 2 or table.shape != (ni1 * nj1, len(names)) or ni1 < 2 or nj1 < 2:
        raise GridError(f"{where}: needs columns I, J, X, Y and IMAX x JMAX = {ni1} x {nj1} node lines of "
                        f"{len(names)} values; found columns {names[:6]}, {len(table)} lines")
    column = {name: table[:, k] for k, name in enumerate(names)}
    i, j = column["I"].astype(int), column["J"].astype(int)
    if not (np.array_equal(np.sort(i * nj1 + j), np.arange(ni1 * nj1)) and i.min() == 0 and j.min() == 0):
        raise GridError(f"{where}: I and J must run over 0..IMAX-1 and 0..JMAX-1, each node once")

    def nodes(values):
        out = np.empty((ni1, nj1))
        out[i, j] = values
        return out

    x, y = nodes(column["X"]), nodes(column["Y"])
    z = nodes(column[IRIC_ELEVATION] if IRIC_ELEVATION in column else column.get("Z", np.zeros(len(table))))
    arrays = {"x_node": x, "y_node": y, "z_bed": 0.25 * (z[:-1, :-1] + z[1:, :-1] + z[1:, 1:] + z[:-1, 1:])}
    if IRIC_ROUGHNESS in column:
        arrays["manning"] = nodes(column[IRIC_ROUGHNESS])[:-1, :-1]
    turn = (x[1, 0] - x[0, 0]) * (y[0, 1] - y[0, 0]) - (y[1, 0] - y[0, 0]) * (x[0, 1] - x[0, 0]) < 0
    return {name: a[:, ::-1].copy() for name, a in arrays.items()} if turn else arrays


def read_grid(path: str | Path) -> Grid:
    """A grid from node arrays ``x_node, y_node`` (or ``x, y``) of shape (ni+1, nj+1), or an iRIC grid CSV."""
    arrays = read_arrays(path)
    for kx, ky in NODE_KEYS:
        if kx in arrays and ky in arrays:
            return Grid(arrays[kx], arrays[ky])
    raise GridError(f"grid file = {str(path)!r}: needs node arrays 'x_node' and 'y_node' (or 'x' and 'y'); found {sorted(arrays)}")


def write_grid(path: str | Path, grid: Grid, **cell_arrays: np.ndarray) -> None:
    """Write a grid as .npz (nodes plus any named (ni, nj) cell arrays such as z_b, manning)."""
    np.savez(path, x_node=grid.x_node, y_node=grid.y_node, **cell_arrays)
