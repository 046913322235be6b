"""Copying the Taichi fields of an object to NumPy and back, bit for bit (the checkpoint's building block).

Every model object (flow solver, log system, coupler) keeps its state in Taichi fields, as attributes
of its own or of the helper objects it owns (the neighbour hash, the element locator). A checkpoint
takes all of them, constants included, so a restored run cannot differ from the saved one by a
constant rebuilt differently; fields are a few MB even for the paper's scene.
"""

import numpy as np
import taichi as ti
from taichi.lang.field import Field


def read_prefix(field: Field, n: int, dtype, serial: bool) -> np.ndarray:
    """The first ``n`` entries of a scalar field as an array of ``dtype``. ``serial``: on the calling
    thread, for the small reads of a run's monitors (``to_numpy`` is a parallel loop, a hand-off to the
    cpu thread pool that costs more than a small read: docs/performance.md, "Small loops on the
    calling thread")."""
    out = np.zeros(n, dtype=dtype)
    _copy_prefix(field, out, n, serial)
    return out


@ti.kernel
def _copy_prefix(field: ti.template(), out: ti.types.ndarray(), n: ti.i32, serial: ti.template()):
    ti.loop_config(serialize=serial)
    for i in range(n):
        out[i] = field[i]


def field_arrays(obj) -> dict[str, np.ndarray]:
    """{attribute name: array} of every Taichi field held directly by ``obj``."""
    return {name: value.to_numpy() for name, value in vars(obj).items() if isinstance(value, Field)}


def load_field_arrays(obj, arrays: dict[str, np.ndarray], what: str) -> None:
    """Fill the fields of ``obj`` from :func:`field_arrays`; refuses a field missing or of another shape."""
    for name, value in vars(obj).items():
        if not isinstance(value, Field):
            continue
        if name not in arrays:
            raise ValueError(f"checkpoint: {what}.{name} is missing (the checkpoint was written by another scene "
                             f"or package version)")
        array = np.asarray(arrays[name])
        shape = _numpy_shape(value)
        if tuple(array.shape) != shape:
            raise ValueError(f"checkpoint: {what}.{name} has shape {array.shape}, the scene builds {shape}")
        value.from_numpy(array)


def _numpy_shape(f: Field) -> tuple[int, ...]:
    """The shape ``f.to_numpy()`` has, without copying: the field's shape, then its vector or matrix shape."""
    if not hasattr(f, "n"):
        return tuple(f.shape)
    return tuple(f.shape) + ((f.n,) if f.ndim == 1 else (f.n, f.m))
