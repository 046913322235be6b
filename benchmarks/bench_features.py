"""A scene pays only for what it has (issue 6): the same channel with and without piers, trees,
turbulence and logs; compile time and time per step, medians over fresh processes.

    PYTHONPATH=. python benchmarks/bench_features.py                       # every variant, 3 processes each
    PYTHONPATH=. python benchmarks/bench_features.py --variants bare piers logs --repeats 5
    PYTHONPATH=. python benchmarks/bench_features.py --variants bare piers --repeats 1 --steps 3   # smoke

Terms a scene does not have are not compiled: piers and trees (F_b, F_v of Eq. 17) and the
zero-equation turbulence enter FlowSolver's kernels through ``ti.static`` switches, the DEM and the
coupling exist only for a scene with logs, and the DEM looks obstacles up only where there are
some. Each variant runs in its own process with an empty Taichi offline cache (a directory of its
own, TI_OFFLINE_CACHE_FILE_PATH), so the first step pays the real compilation; ``--warm-cache``
shares one cache instead (what a user sees from the second run on).

The channel: straight, 500 m x 50 m, 25 cells across at aspect 2.5 (5 m x 2 m), slope 1/100,
Q = 200 m3/s, from the normal depth. *piers*: the bend's four 4 m x 1 m piers across s = 300 m;
*trees*: 0.3 m trunks at 3 m over s = 150-250 m, the inner 30 % of the width; *turbulence*:
``flow.turbulence = "zero_equation"``; *logs*: the bend's 100 logs of 8, 10, 12 m released at
t = 0 in s = 20-120 m; *all*: everything at once. Measured: building the simulation (NumPy +
field allocation), the first ``sim.time_step()`` (compilation + one step), and the median of
``--steps`` further steps (no callbacks, no output), also per simulated second.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from machine import machine_line

PIERS = [{"shape": "rectangle", "s": 300.0, "eta": eta, "length": 4.0, "width": 1.0} for eta in (0.2, 0.4, 0.6, 0.8)]
FOREST = [{"s_start": 150.0, "s_end": 250.0, "eta_from": 0.7, "eta_to": 1.0, "diameter": 0.3, "spacing": 3.0}]
LOGS = {"count": 100, "lengths": [8.0, 10.0, 12.0], "diameter": 0.2,
        "release": {"seed": 1, "s_start": 20.0, "s_end": 120.0, "eta_from": 0.1, "eta_to": 0.9, "start": 0.0}}
VARIANTS = {"bare": set(), "piers": {"piers"}, "trees": {"trees"}, "turbulence": {"turbulence"}, "logs": {"logs"},
            "all": {"piers", "trees", "turbulence", "logs"}}


def variant_raw(features: set[str]) -> dict:
    raw = {"scene": {"name": "features"}, "numerics": {"preset": "balanced"},
           "grid": {"kind": "straight", "length": 500.0, "width": 50.0, "nj": 25, "aspect": 2.5},
           "bed": {"slope": 0.01, "manning": 0.03},
           "boundary": {"xi_min": {"kind": "inflow_discharge", "discharge": 200.0}, "xi_max": {"kind": "normal_depth"}},
           "initial": {"kind": "uniform"}, "run": {"duration": 1.0e6}}
    if "piers" in features:
        raw["pier"] = PIERS
    if "trees" in features:
        raw["forest"] = FOREST
    if "turbulence" in features:
        raw["flow"] = {"turbulence": "zero_equation"}
    if "logs" in features:
        raw["logs"] = LOGS
    return raw


def run_variant(name: str, steps: int, arch: str, precision: str, threads: int | None) -> dict:
    """In a fresh process: build, first step (compile), then ``steps`` timed steps."""
    from taichi_driftwood import runtime
    runtime.init(arch, precision, threads)
    import taichi as ti
    from taichi_driftwood.build import build_simulation
    from taichi_driftwood.config import Scene
    scene = Scene.from_dict(variant_raw(VARIANTS[name]))
    t0 = time.perf_counter()
    sim = build_simulation(scene)
    build_s = time.perf_counter() - t0
    sim.callbacks.clear()
    sim.stop_time = 1.0e12
    t0 = time.perf_counter()
    sim.time_step()
    ti.sync()
    first_s = time.perf_counter() - t0
    times, dts = [], []
    for _ in range(steps):
        t0, s0 = time.perf_counter(), sim.clock.time
        sim.time_step()
        ti.sync()
        times.append(time.perf_counter() - t0)
        dts.append(sim.clock.time - s0)
    step = statistics.median(times)
    return {"variant": name, "build_s": build_s, "first_step_s": first_s, "step_ms": 1e3 * step,
            "dt_s": statistics.median(dts), "wall_per_sim_s": step / statistics.median(dts),
            "elements": sim.logs.n_elements if sim.logs is not None else 0}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=list(VARIANTS))
    p.add_argument("--repeats", type=int, default=3, help="fresh processes per variant")
    p.add_argument("--steps", type=int, default=20)
    p.add_argument("--warm-cache", action="store_true", help="share one offline cache (compile once)")
    p.add_argument("--arch", default="cpu", choices=("cpu", "cuda", "vulkan", "gpu"))
    p.add_argument("--precision", default="f64", choices=("f64", "f32"))
    p.add_argument("--threads", type=int)
    p.add_argument("--one", help=argparse.SUPPRESS)  # internal: run one variant in this process
    p.add_argument("--json", help="also write the medians to this file")
    args = p.parse_args(argv)
    if args.one:
        print(json.dumps(run_variant(args.one, args.steps, args.arch, args.precision, args.threads)))
        return 0
    print(machine_line(args.arch, args.precision, args.threads), flush=True)
    shared = tempfile.mkdtemp(prefix="ti_cache_shared_") if args.warm_cache else None
    runs: dict[str, list[dict]] = {v: [] for v in args.variants}
    for r in range(args.repeats):
        for name in args.variants:  # interleaved: a slow spell of a shared machine hits every variant
            cache = shared or tempfile.mkdtemp(prefix=f"ti_cache_{name}_")
            env = {**os.environ, "TI_OFFLINE_CACHE_FILE_PATH": cache}
            cmd = [sys.executable, __file__, "--one", name, "--steps", str(args.steps), "--arch", args.arch,
                   "--precision", args.precision] + (["--threads", str(args.threads)] if args.threads else [])
            out = subprocess.run(cmd, check=True, capture_output=True, text=True, env=env).stdout
            row = json.loads(out.strip().splitlines()[-1])
            runs[name].append(row)
            print(f"  {name} (run {r + 1}): first step {row['first_step_s']:.2f} s, step {row['step_ms']:.3g} ms",
                  flush=True)
    med = {}
    for name, rows in runs.items():
        med[name] = {k: statistics.median(row[k] for row in rows)
                     for k in ("build_s", "first_step_s", "step_ms", "dt_s", "wall_per_sim_s")}
        med[name]["elements"] = rows[0]["elements"]
    base = med.get("bare")
    print(f"\nmedians over {args.repeats} processes ({'warm' if args.warm_cache else 'empty'} offline cache), "
          f"{args.steps} steps each\n")
    print("| variant | build [s] | first step, compiling [s] | step [ms] | dt [s] | wall s / sim s | "
          "compile vs bare [s] | step vs bare |")
    print("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
    for name, m in med.items():
        extra = (f"{m['first_step_s'] - base['first_step_s']:+.2f} | {m['step_ms'] / base['step_ms']:.2f}x"
                 if base else "— | —")
        print(f"| {name} | {m['build_s']:.2f} | {m['first_step_s']:.2f} | {m['step_ms']:.3g} | {m['dt_s']:.3g} | "
              f"{m['wall_per_sim_s']:.3g} | {extra} |")
    if args.json:
        Path(args.json).write_text(json.dumps({"medians": med, "runs": runs}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
