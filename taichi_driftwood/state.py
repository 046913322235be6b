"""Copying the Taichi fields of an object to NumPy and back, bit for bit (the checkpoint's building block).

Every model object (flow solver, log system, coupler) keeps its state in Taichi fields, as attributes
of its own or of the helper objects it owns (the neighbour hash, the element locator). A checkpoint
takes the state, not the constants: the flow's FlowState, and of the other objects every field
but those their class names in ``CONSTANT_FIELDS`` (element shapes and masses, grid nodes; the
obstacles are not saved at all). The constants are rebuilt from the scene, which the
checkpoint stores and a restart must match, by the same deterministic build, so a restored run
continues bit for bit (tests/test_checkpoint.py).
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


def _state_fields(obj) -> dict[str, Field]:
    """The Taichi fields held directly by ``obj`` that are not among its class's ``CONSTANT_FIELDS``."""
    constants = getattr(type(obj), "CONSTANT_FIELDS", ())
    return {name: value for name, value in vars(obj).items() if isinstance(value, Field) and name not in constants}


def field_arrays(obj) -> dict[str, np.ndarray]:
    """{attribute name: array} of every state field of ``obj`` (its fields less its constants)."""
    return {name: value.to_numpy() for name, value in _state_fields(obj).items()}


def load_field_arrays(obj, arrays: dict[str, np.ndarray], what: str) -> None:
    """Fill the state fields of ``obj`` from :func:`field_arrays`; refuses a field missing or of another shape."""
    for name, value in _state_fields(obj).items():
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
