"""Cost against the number of logs and against the number of grid cells (issue 6), coupled runs.

    PYTHONPATH=. python benchmarks/bench_scaling.py                                   # both sweeps
    PYTHONPATH=. python benchmarks/bench_scaling.py --sweep logs --counts 100 300 1000 3000 10000
    PYTHONPATH=. python benchmarks/bench_scaling.py --sweep cells --nj 10 25 50 100 200
    PYTHONPATH=. python benchmarks/bench_scaling.py --counts 100 --nj 10 --steps 2 --repeats 1   # smoke
    PYTHONPATH=. python benchmarks/bench_scaling.py --sweep logs --multirate off on --counts 100 300 1000

The channel: straight, 50 m wide, slope 1/100, Q = 200 m3/s, started at the normal depth (the
bend's flow: 1.12 m deep, 3.6 m/s), built by build_simulation from a scene dict (preset balanced
for everything not given). Logs of 8, 10 and 12 m (0.2 m elements: 40-60 each) are released at
t = 0 on a staggered lattice aligned with the flow (taichi_driftwood.site.random_cluster places
logs one by one against all placed before, O(n^2) in Python: far too slow at 10,000 logs, so this
benchmark swaps in the lattice, for the validator's placement check as well); they drift almost
freely, with few contacts (the dense jam is bench_dem.py's).

*logs* sweep: one grid (25 cells across, 5 m x 2 m, long enough for the largest count) and
``--counts`` logs; each coupled step is ``--substeps`` DEM steps (dem.substeps caps it; the CFL
step is longer). *cells* sweep: ``--nj`` cells across at aspect 2.5 on a 1 km reach, flow alone and
coupled with ``--cells-logs`` logs. Each case: two untimed steps (compiling), then ``--repeats``
blocks of ``--steps`` steps (sim.time_step(): no callbacks, no output); medians over the blocks.
The time of the parts of a step (flow step, CFL step, DEM advance, the coupling's exchange) is
taken with wrappers around them (ti.sync() first), summed over the timed blocks. ``--multirate off
on`` runs every case without and with ``dem.multirate`` (issue 26; "drifting": the share of
log-advances that drifted). Peak RSS is the process's (resource.getrusage) after the case: the
cases run in one process in the order given, so it bounds the case's own peak from above.
"""

from __future__ import annotations

import argparse
import json
import math
import resource
import statistics
import sys
import time
from pathlib import Path

import numpy as np

from machine import describe, machine_line

WIDTH = 50.0  # [m]
LOG_LENGTHS = (8.0, 10.0, 12.0)  # [m]
DIAMETER = 0.2  # [m]
ACROSS_SPACING = 1.0  # [m] between log axes across the channel in the lattice
ALONG_GAP = 2.0  # [m] between log tips along it
START = 20.0  # [m] the lattice starts this far from the inlet


def lattice_rows(count: int) -> tuple[int, int]:
    per_row = int(0.8 * WIDTH / ACROSS_SPACING)
    return per_row, math.ceil(count / per_row)


def lattice_length(count: int) -> float:
    """Length of channel the lattice of ``count`` logs covers [m]."""
    return lattice_rows(count)[1] * (max(LOG_LENGTHS) + ALONG_GAP)


def lattice_release(grid, lengths, diameter, s_range, eta_range, seed=0, **_):
    """random_cluster's stand-in: logs along the channel, rows across, alternate rows staggered."""
    from taichi_driftwood.site import LogPose
    n = len(lengths)
    per_row, _rows = lattice_rows(n)
    k = np.arange(n)
    row, col = np.divmod(k, per_row)
    s = s_range[0] + 0.5 * (max(LOG_LENGTHS) + ALONG_GAP) + row * (max(LOG_LENGTHS) + ALONG_GAP)
    eta = 0.1 + (col + 0.5 + 0.25 * (row % 2)) * ACROSS_SPACING / WIDTH
    centroid = np.asarray(grid.point_at(s, eta)).reshape(-1, 2)
    t = np.asarray(grid.tangent_at(s)).reshape(-1, 2)
    return LogPose(centroid=centroid, angle=np.arctan2(t[:, 1], t[:, 0]), length=np.asarray(lengths, float))


def channel_raw(length: float, nj: int, count: int, substeps: int | str, multirate: bool = False) -> dict:
    raw = {"scene": {"name": f"scaling_{count}_{nj}"}, "numerics": {"preset": "balanced"},
           "grid": {"kind": "straight", "length": float(length), "width": WIDTH, "nj": int(nj), "aspect": 2.5},
           "bed": {"slope": 0.01, "manning": 0.03},
           "boundary": {"xi_min": {"kind": "inflow_discharge", "discharge": 200.0}, "xi_max": {"kind": "normal_depth"}},
           "initial": {"kind": "uniform"}, "run": {"duration": 1.0e6},
           "dem": {"substeps": substeps, "multirate": bool(multirate)}}
    if count:
        raw["logs"] = {"count": int(count), "lengths": list(LOG_LENGTHS), "diameter": DIAMETER,
                       "release": {"seed": 1, "s_start": START, "s_end": START + lattice_length(count) + 1.0,
                                   "eta_from": 0.05, "eta_to": 0.95, "start": 0.0}}
    return raw


class Timers:
    """Wall time of named callables, summed while ``on``."""

    def __init__(self):
        self.total: dict[str, float] = {}
        self.on = False

    def wrap(self, obj, name: str, label: str) -> None:
        import taichi as ti
        if not hasattr(obj, name):
            return
        func = getattr(obj, name)

        def timed(*a, **kw):
            if not self.on:
                return func(*a, **kw)
            ti.sync()
            t0 = time.perf_counter()
            out = func(*a, **kw)
            ti.sync()
            self.total[label] = self.total.get(label, 0.0) + time.perf_counter() - t0
            return out

        setattr(obj, name, timed)


def measure(raw: dict, steps: int, repeats: int, with_logs: bool = True, lattice: bool = True,
            warm_s: float = 0.0) -> dict:
    """The cost of a step of ``raw``'s simulation: compiled by two steps, run untimed to ``warm_s``
    simulated seconds, then ``repeats`` blocks of ``steps`` timed steps."""
    import importlib

    import taichi as ti
    from taichi_driftwood.build import build_simulation
    validation = importlib.import_module("taichi_driftwood.build.validate")   # the module (the package's
    # name validate is its function)
    from taichi_driftwood.config import Scene
    placer = validation.random_cluster
    if lattice:  # the build's placement (else the scene's own seeded release)
        validation.random_cluster = lattice_release
    try:
        scene = Scene.from_dict(raw)
        t0 = time.perf_counter()
        sim = build_simulation(scene, with_logs=with_logs)
        build_s = time.perf_counter() - t0
    finally:
        validation.random_cluster = placer
    sim.callbacks.clear()  # no guard, no monitor: the engine alone
    sim.stop_time = 1.0e12  # time_step() outside run(): nothing to land on
    timers = Timers()
    timers.wrap(sim.flow, "step", "flow step")
    timers.wrap(sim.flow, "stable_dt", "CFL step")
    if sim.coupling is not None:
        timers.wrap(sim.logs, "advance", "DEM advance")
        timers.wrap(sim.coupling, "sample_flow_at_elements", "flow -> logs")
        timers.wrap(sim.coupling, "hand_reaction_to_flow", "logs -> flow")
    t0 = time.perf_counter()
    for _ in range(2):  # compile
        sim.time_step()
    ti.sync()
    compile_s = time.perf_counter() - t0
    while sim.clock.time < warm_s:
        sim.time_step()
    multirate = sim.logs is not None and sim.logs.params.multirate
    before = sim.logs.drift_counts() if multirate else None
    blocks, sim_time, dem_steps = [], [], 0
    timers.on = True
    for _ in range(repeats):
        t_start, s_start = time.perf_counter(), sim.clock.time
        steps_before = sim.logs.steps if sim.logs is not None else 0
        for _ in range(steps):
            sim.time_step()
        ti.sync()
        blocks.append((time.perf_counter() - t_start) / steps)
        sim_time.append((sim.clock.time - s_start) / steps)
        dem_steps += (sim.logs.steps - steps_before) if sim.logs is not None else 0
    timers.on = False
    per_step = statistics.median(blocks)
    total = sum(blocks) * steps
    n_elements = sim.logs.n_elements if sim.logs is not None else 0
    cells = int(np.prod(sim.site.grid.shape))
    drifting = math.nan
    if multirate:  # over the timed steps
        counts = {k: v - before[k] for k, v in sim.logs.drift_counts().items()}
        drifting = counts["drifting"] / max(counts["in_water"], 1)
    return {"logs": sim.logs.n_logs if sim.logs is not None else 0, "elements": n_elements, "cells": cells,
            "grid_shape": list(sim.site.grid.shape), "build_s": build_s, "compile_s": compile_s,
            "step_ms": 1e3 * per_step, "dt_s": statistics.median(sim_time),
            "wall_per_sim_s": per_step / statistics.median(sim_time),
            "dem_steps_per_step": dem_steps / (steps * repeats),
            "element_steps_per_s": n_elements * dem_steps / total if total > 0 else math.nan,
            "cell_updates_per_s": cells * steps * repeats / total if total > 0 else math.nan,
            "parts": {k: v / total for k, v in timers.total.items()}, "drifting": drifting,
            "multirate": bool(sim.logs is not None and sim.logs.params.multirate),
            "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0}


def _parts(row) -> str:
    return ", ".join(f"{k} {100 * v:.0f}%" for k, v in row["parts"].items())


def table(rows: list[dict], title: str) -> str:
    lines = [f"### {title}", "",
             "| case | multirate | drifting | logs | elements | cells | DEM steps / step | step [ms] | dt [s] | "
             "wall s / sim s | element-steps/s | cell-updates/s | where the time goes | compile [s] | peak RSS [MB] |",
             "| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | --- | ---: | ---: |"]
    for r in rows:
        es = f"{r['element_steps_per_s']:.3g}" if r["elements"] else "—"
        drift = "—" if math.isnan(r["drifting"]) else f"{r['drifting']:.2f}"
        lines.append(f"| {r['case']} | {'on' if r['multirate'] else 'off'} | {drift} | {r['logs']} | {r['elements']} | "
                     f"{r['cells']} | {r['dem_steps_per_step']:.0f} | {r['step_ms']:.3g} | {r['dt_s']:.3g} | "
                     f"{r['wall_per_sim_s']:.3g} | {es} | {r['cell_updates_per_s']:.3g} | {_parts(r)} | "
                     f"{r['compile_s']:.1f} | {r['peak_rss_mb']:.0f} |")
    return "\n".join(lines)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--sweep", nargs="+", default=["logs", "cells"], choices=["logs", "cells"])
    p.add_argument("--counts", type=int, nargs="+", default=[100, 300, 1000, 3000, 10000])
    p.add_argument("--nj", type=int, nargs="+", default=[10, 25, 50, 100, 200], help="cells across (aspect 2.5)")
    p.add_argument("--cells-logs", type=int, default=100, help="logs in the coupled runs of the cells sweep")
    p.add_argument("--substeps", type=int, default=100, help="dem.substeps: DEM steps per coupled step at most")
    p.add_argument("--steps", type=int, default=10)
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--arch", default="cpu", choices=("cpu", "cuda", "vulkan", "gpu"))
    p.add_argument("--precision", default="f64", choices=("f64", "f32"))
    p.add_argument("--threads", type=int)
    p.add_argument("--multirate", nargs="+", default=["off"], choices=["off", "on"], help="dem.multirate, each case")
    p.add_argument("--json", help="also write the rows to this file")
    args = p.parse_args(argv)
    from taichi_driftwood import runtime
    runtime.init(args.arch, args.precision, args.threads)
    print(machine_line(args.arch, args.precision, args.threads), flush=True)
    out = {"machine": describe(args.arch, args.precision, args.threads), "logs": [], "cells": []}
    if "logs" in args.sweep:
        length = START + lattice_length(max(args.counts)) + 300.0
        for count in args.counts:
            for mode in args.multirate:
                row = measure(channel_raw(length, 25, count, args.substeps, mode == "on"), args.steps, args.repeats)
                row["case"] = f"{count} logs"
                out["logs"].append(row)
                print(f"  {row['case']}, multirate {mode}: {row['step_ms']:.3g} ms per step, "
                      f"{row['element_steps_per_s']:.3g} element-steps/s, drifting {row['drifting']:.2f}", flush=True)
        print(table(out["logs"], f"Cost against the number of logs ({length:.0f} m channel, coupled, "
                                 f"{args.substeps} DEM steps per step)"), flush=True)
    if "cells" in args.sweep:
        for nj in args.nj:
            for count, mode in [(0, "off")] + [(args.cells_logs, m) for m in args.multirate]:
                row = measure(channel_raw(1000.0, nj, count, args.substeps, mode == "on"), args.steps, args.repeats,
                              with_logs=count > 0)
                row["case"] = f"nj {nj}, " + ("flow only" if count == 0 else "coupled")
                out["cells"].append(row)
                print(f"  {row['case']}: {row['step_ms']:.3g} ms per step, {row['cell_updates_per_s']:.3g} "
                      f"cell-updates/s", flush=True)
        print(table(out["cells"], f"Cost against the number of cells (1 km channel, aspect 2.5, flow alone and "
                                  f"with {args.cells_logs} logs)"), flush=True)
    if args.json:
        Path(args.json).write_text(json.dumps(out, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
