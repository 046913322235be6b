"""Checkpoints: the whole state of a run in one HDF5 file, so that ``run --restart`` continues it and
gives, on the cpu arch with f64 and the same thread count, a result bitwise identical to a run that
was never interrupted.

A checkpoint holds :meth:`Simulation.state_dict` (every Taichi field of the flow, the logs and the
coupling, bit for bit; clocks, schedules, the accumulation bookkeeping and the log history; the row
counts of the result file, which a restart cuts back to), the validated scene and the runtime
settings. It is written to ``<path>.tmp`` and renamed over the previous one: a machine that dies
while writing leaves the last complete checkpoint in place. Files open with h5py like the results:
nested dicts are groups, arrays datasets, scalars attributes.

Damage is refused, never read: every dataset carries the SHA-256 of its bytes (attribute ``sha256``),
the file the SHA-256 of all its attributes (``attributes_sha256``: the scalars of the state, the scene,
the runtime settings), both checked as the file is read; the file's structure is checksummed by HDF5
itself (the latest file format, ``libver="latest"``). This is the file layer's business alone: it
holds for whatever the state dicts contain.
"""

import hashlib
import os
from pathlib import Path

import h5py
import numpy as np

from . import __version__

CHECKPOINT_VERSION = 6  # the layout changed at 2, 3, 4, 5 (the logs) and 6 (one clock, checksums) (CHANGELOG.md)
LIST_MARK = "python_list"   # attribute of a dataset that was a list
DIGEST = "sha256"           # attribute of every dataset: the hex SHA-256 of its bytes as written
ATTRIBUTES_DIGEST = "attributes_sha256"  # file attribute: the SHA-256 of every other attribute in the file


class CheckpointError(ValueError):
    """A checkpoint that cannot be used with this scene or package; ``str(err)`` is one line."""


def checkpoint_path(out_dir: str | Path, name: str) -> Path:
    return Path(out_dir) / f"{name}.checkpoint.h5"


def save_checkpoint(sim, path: str | Path) -> Path:
    """Write the simulation's state to ``path`` (atomically: a temporary file renamed over it)."""
    from .runtime import active
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    try:
        with h5py.File(tmp, "w", libver="latest") as f:  # the latest format checksums the metadata
            f.attrs["checkpoint_version"] = CHECKPOINT_VERSION
            f.attrs["package_version"] = __version__
            f.attrs["time"] = sim.clock.time
            f.attrs["iteration"] = sim.clock.iteration
            f.attrs["scene"] = sim.scene.to_toml_text() if sim.scene is not None else ""
            for key, value in (active() or {}).items():
                f.attrs[f"runtime_{key}"] = "" if value is None else value
            _write_tree(f.create_group("state"), sim.state_dict())
            f.attrs[ATTRIBUTES_DIGEST] = _attributes_digest(f)  # of the attributes as a reader reads them
    except BaseException:
        tmp.unlink(missing_ok=True)  # a failed write (a full disk) leaves the last checkpoint alone
        raise
    os.replace(tmp, path)
    return path


def read_checkpoint(path: str | Path, state: bool = True) -> tuple[dict | None, dict]:
    """(state, attributes) of a checkpoint file; refuses a file of another checkpoint version, and a
    damaged one (a metadata or dataset checksum that does not match). ``state=False`` reads the
    attributes only (state None)."""
    path = Path(path)
    if not path.is_file():
        raise CheckpointError(f"checkpoint {str(path)!r}: no such file")
    try:
        f = h5py.File(path, "r")
    except OSError as err:
        raise CheckpointError(f"checkpoint {str(path)!r}: not a readable HDF5 file ({err})") from None
    with f:
        try:
            version = f.attrs.get("checkpoint_version")
            if version != CHECKPOINT_VERSION:
                raise CheckpointError(f"checkpoint {str(path)!r} has checkpoint version {version}; this "
                                      f"taichi_driftwood {__version__} reads version {CHECKPOINT_VERSION}")
            if _python(f.attrs.get(ATTRIBUTES_DIGEST)) != _attributes_digest(f):
                raise OSError(f"its attributes fail their {DIGEST} checksum")
            attrs = {k: _python(v) for k, v in f.attrs.items() if k != ATTRIBUTES_DIGEST}
            return (_read_tree(f["state"]) if state else None), attrs
        except CheckpointError:
            raise
        except Exception as err:  # noqa: BLE001 -- HDF5's own checksums, ours, and what a damaged file makes of h5py
            raise CheckpointError(f"checkpoint {str(path)!r} is damaged ({_one_line(err)}); it cannot be used: "
                                  f"restart from an intact copy or run again") from None


def restore_checkpoint(sim, path: str | Path) -> dict:
    """Load a checkpoint into a simulation built from the same scene; returns its attributes.
    The scene may differ from the checkpoint's only in ``run.duration`` (to run on further)."""
    from .runtime import active
    state, attrs = read_checkpoint(path)
    if sim.scene is not None:
        check_same_scene(sim.scene, attrs["scene"], path)
    settings = {k: ("" if v is None else v) for k, v in (active() or {}).items()}
    for key in ("arch", "precision", "threads"):
        saved = attrs.get(f"runtime_{key}")
        if key in settings and saved is not None and saved != settings[key]:
            raise CheckpointError(f"checkpoint {str(path)!r} was written with runtime.{key} = {saved!r}, this run "
                                  f"has {settings[key]!r}: use the same to continue bit for bit")
    try:
        sim.load_state_dict(state)
    except (KeyError, ValueError) as err:
        raise CheckpointError(f"checkpoint {str(path)!r}: {err}") from None
    return attrs


class Checkpointer:
    """A writer for the Simulation's schedules: saves a checkpoint to ``path`` each time it is called.
    ``runs_last``: the Simulation calls it after every other writer of the same step."""

    runs_last = True

    def __init__(self, path: str | Path):
        self.path = Path(path)
        self.last_time: float | None = None

    def __call__(self, sim) -> None:
        save_checkpoint(sim, self.path)
        self.last_time = sim.clock.time


def check_same_scene(scene, saved_text: str, path) -> None:
    from .config.scene import tomllib
    mine, saved = tomllib.loads(scene.to_toml_text()), tomllib.loads(saved_text)
    for tree in (mine, saved):
        tree.get("run", {}).pop("duration", None)
    difference = _first_difference(mine, saved, "")
    if difference is not None:
        key, a, b = difference
        raise CheckpointError(f"{key} = {a!r} differs from the checkpoint's {b!r} ({str(path)!r}); a restart "
                              f"continues the same scene (only run.duration may change)")


def _first_difference(a, b, prefix):
    if isinstance(a, dict) and isinstance(b, dict):
        for key in sorted(set(a) | set(b)):
            found = _first_difference(a.get(key), b.get(key), f"{prefix}.{key}" if prefix else key)
            if found is not None:
                return found
        return None
    return None if a == b else (prefix, a, b)


def _write_tree(group, tree: dict) -> None:
    for key, value in tree.items():
        key = str(key)
        if isinstance(value, dict):
            _write_tree(group.create_group(key), value)
        elif isinstance(value, np.ndarray):
            _write_dataset(group, key, value)
        elif isinstance(value, (list, tuple)):
            _write_dataset(group, key, np.asarray(value)).attrs[LIST_MARK] = True
        elif value is None:
            group.attrs[key] = h5py.Empty("f8")
        else:
            group.attrs[key] = value


def _write_dataset(group, key: str, value: np.ndarray):
    ds = group.create_dataset(key, data=value)
    ds.attrs[DIGEST] = _digest(ds[()])  # of the bytes as stored (h5py may have converted the type)
    return ds


def _read_tree(group) -> dict:
    tree = {k: _python(v) for k, v in group.attrs.items()}
    for key, item in group.items():
        if isinstance(item, h5py.Group):
            tree[key] = _read_tree(item)
        else:
            array = item[()]
            if _digest(array) != _python(item.attrs.get(DIGEST)):
                raise OSError(f"dataset {item.name!r} fails its {DIGEST} checksum")
            tree[key] = list(array) if item.attrs.get(LIST_MARK, False) else np.asarray(array)
    return tree


def _attributes_digest(f) -> str:
    """SHA-256 over every attribute of every object in the file, by object name and key (but this one)."""
    h = hashlib.sha256()
    objects = {"/": f}
    f.visititems(lambda name, obj: objects.__setitem__(name, obj))
    for name in sorted(objects):
        for key in sorted(objects[name].attrs):
            if key != ATTRIBUTES_DIGEST:
                value = _python(objects[name].attrs[key])
                h.update(repr((name, key, value.tobytes() if isinstance(value, np.ndarray) else value)).encode())
    return h.hexdigest()


def _digest(array) -> str:
    return hashlib.sha256(np.ascontiguousarray(array).tobytes()).hexdigest()


def _one_line(err) -> str:
    return " ".join(str(err).split())


def _python(value):
    if isinstance(value, h5py.Empty):
        return None
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, bytes):
        return value.decode()
    return value
