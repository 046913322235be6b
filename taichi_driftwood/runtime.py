"""Taichi initialisation: once per process, by the entry point (CLI, demo, test fixture)."""

from __future__ import annotations

import contextlib
import io

import numpy as np
import taichi as ti

from . import __version__

ARCHS = {"cpu": ti.cpu, "cuda": ti.cuda, "vulkan": ti.vulkan, "gpu": ti.gpu}
PRECISIONS = {"f32": ti.f32, "f64": ti.f64}
NUMPY_REALS = {"f32": np.float32, "f64": np.float64}
SERIAL_MAX_ITEMS = 4096  # loops over at most this many items run serialized on the cpu: see serial_loops

_wanted: dict | None = None  # the settings asked for
_active: dict | None = None  # the settings in force: ``arch`` is the backend that runs (Taichi falls back to
                             # the cpu when the one asked for is missing), ``arch_requested`` the one asked for


def init(arch: str = "cpu", precision: str = "f64", threads: int | None = None, debug: bool = False,
         quiet: bool = False) -> dict:
    """Initialise Taichi for this process and return the settings in force.

    ``precision`` sets Taichi's default float type: every real field of the package is allocated
    with it. A second call with the same settings is a no-op; with other settings it is refused,
    since Taichi fields already allocated would silently keep the old precision. ``quiet`` drops
    the line Taichi prints on stdout (``[Taichi] Starting on arch=...``): the command line and the
    demo print :func:`describe` on stderr instead.
    """
    global _active, _wanted
    if arch not in ARCHS:
        raise ValueError(f"arch = {arch!r}: allowed values are {sorted(ARCHS)}")
    if precision not in PRECISIONS:
        raise ValueError(f"precision = {precision!r}: allowed values are {sorted(PRECISIONS)}")
    wanted = {"arch": arch, "precision": precision, "threads": threads, "debug": debug}
    if _wanted is not None:
        if _wanted != wanted:
            raise RuntimeError(f"Taichi is already initialised with {_wanted}; cannot switch to {wanted} in one process")
        return _active
    kwargs = dict(arch=ARCHS[arch], default_fp=PRECISIONS[precision], offline_cache=True,
                  debug=debug, log_level=ti.WARN, random_seed=0)
    if threads is not None and arch == "cpu":
        kwargs["cpu_max_num_threads"] = threads
    with contextlib.redirect_stdout(io.StringIO()) if quiet else contextlib.nullcontext():
        ti.init(**kwargs)
    _wanted = wanted
    _active = {**wanted, "arch": _arch_name(ti.lang.impl.current_cfg().arch), "arch_requested": arch}
    return _active


def _arch_name(arch) -> str:
    """The package's name of a Taichi backend: "cpu" for the host's (x64, arm64), else Taichi's name."""
    if arch in (ti.x64, ti.arm64):
        return "cpu"
    return getattr(arch, "name", str(arch))


def describe() -> str:
    """What runs, in one line for a run's log: e.g. ``taichi_driftwood 0.1.0 with taichi 1.7.4 on cpu,
    f64, 2 threads``."""
    if _active is None:
        raise RuntimeError("taichi_driftwood.runtime.init() has not been called")
    line = f"taichi_driftwood {__version__} with taichi {'.'.join(map(str, ti.__version__))} on {_active['arch']}"
    if _active["arch"] != _active["arch_requested"]:
        line += f" ({_active['arch_requested']} asked for, not available)"
    line += f", {_active['precision']}"
    if _active["arch"] == "cpu":
        threads = ti.lang.impl.current_cfg().cpu_max_num_threads
        line += f", {threads} thread{'s' if threads != 1 else ''}"
    return line


def active() -> dict | None:
    """The settings in force (arch: the backend that runs), or None before :func:`init`."""
    return _active


def real_array(values) -> np.ndarray:
    """``values`` as a contiguous NumPy array of the real type the fields hold (f64 before :func:`init`).
    Fields are filled from such arrays (``from_numpy``, the ndarray arguments of the loading kernels),
    so that an f32 run narrows once here, not in an assignment Taichi warns about at every compile."""
    return np.ascontiguousarray(values, dtype=NUMPY_REALS[(_active or {}).get("precision", "f64")])


def serial_loops(items: int) -> bool:
    """Whether a kernel's loops over ``items`` (cells, elements) run serialized on the calling thread:
    on the cpu, with one thread, or with loops so short that the thread pool does not earn its
    hand-off back. A parallel loop wakes a pool thread and waits for it: over 0.1 ms a loop on this
    project's 2-core VM, where an order-2 flow step of 578 cells takes 1.64 ms with parallel loops and
    0.49 ms serialized (benchmarks/bench_flow.py --serial-max; docs/performance.md, "Small loops on
    the calling thread"). Never on a gpu."""
    settings = _active or {}
    if settings.get("arch", "cpu") != "cpu":
        return False
    return settings.get("threads") == 1 or items <= SERIAL_MAX_ITEMS


def real_dtype():
    """The float type every real field uses (Taichi's default_fp)."""
    if _active is None:
        raise RuntimeError("taichi_driftwood.runtime.init() must be called before fields are allocated")
    return PRECISIONS[_active["precision"]]
