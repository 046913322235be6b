"""Grids (and optionally bed and roughness) read from node-coordinate arrays made elsewhere."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .grid import Grid, GridError

NODE_KEYS = (("x_node", "y_node"), ("x", "y"))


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
    else:
        raise GridError(f"grid file = {str(path)!r}: allowed suffixes are .npz, .h5, .hdf5")
    for name, array in arrays.items():
        if array.dtype.kind not in "iuf":
            raise GridError(f"grid file = {str(path)!r}: array {name!r} holds {array.dtype} values; numbers expected")
    return arrays


def read_grid(path: str | Path) -> Grid:
    """A grid from node arrays ``x_node, y_node`` (or ``x, y``) of shape (ni+1, nj+1)."""
    arrays = read_arrays(path)
    for kx, ky in NODE_KEYS:
        if kx in arrays and ky in arrays:
            return Grid(arrays[kx], arrays[ky])
    raise GridError(f"grid file = {str(path)!r}: needs node arrays 'x_node' and 'y_node' (or 'x' and 'y'); found {sorted(arrays)}")


def write_grid(path: str | Path, grid: Grid, **cell_arrays: np.ndarray) -> None:
    """Write a grid as .npz (nodes plus any named (ni, nj) cell arrays such as z_b, manning)."""
    np.savez(path, x_node=grid.x_node, y_node=grid.y_node, **cell_arrays)
