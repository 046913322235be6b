"""Flow solver speed: cell-updates per second, both orders, f32 and f64, grids 1e4 to 1e6 cells.

Not a test. Each precision runs in its own subprocess (Taichi's precision is per process):

    python benchmarks/bench_flow.py [--sizes 10000 100000 1000000] [--repeats 5] [--threads 2]

A cell-update is one cell advanced by one full step (order 2: both Heun stages). The grid is a straight
channel 4:1 (ni = 2 nj) with inflow, normal-depth outflow and walls, flow at normal depth; timings are
medians over repeats of a block of steps, after a warm-up step that compiles.
"""

import argparse
import json
import subprocess
import sys
import time

import numpy as np


def run_one(precision: str, sizes, repeats: int, threads: int) -> list[dict]:
    from taichi_driftwood import runtime
    runtime.init(arch="cpu", precision=precision, threads=threads)
    from taichi_driftwood.flow import BoundarySpec, FlowParams, FlowSolver, initial
    from taichi_driftwood.grid import sloping_bed, straight

    rows = []
    slope, manning, unit_discharge = 0.001, 0.03, 1.0
    for cells in sizes:
        nj = max(2, int(round(np.sqrt(cells / 2))))
        ni = 2 * nj
        grid = straight(2.0 * ni, 1.0 * nj, ni, nj)
        z = sloping_bed(grid, slope)
        discharge = unit_discharge * nj
        for order in (1, 2):
            solver = FlowSolver(grid, z, manning, FlowParams(order=order),
                                {"xi_min": BoundarySpec.inflow(discharge), "xi_max": BoundarySpec.normal_depth(slope)})
            solver.set_state(*initial.uniform_flow(grid, z, manning, discharge, slope))
            dt = solver.stable_dt()
            solver.step(dt)  # compile
            steps = max(3, int(2e6 // (ni * nj)))
            times = []
            for _ in range(repeats):
                t0 = time.perf_counter()
                for _ in range(steps):
                    solver.step(dt)
                times.append((time.perf_counter() - t0) / steps)
            per_step = float(np.median(times))
            rows.append({"precision": precision, "order": order, "cells": ni * nj, "step_s": per_step,
                         "cell_updates_per_s": ni * nj / per_step})
    return rows


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[10_000, 100_000, 1_000_000])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--precision", choices=["f32", "f64"], help="run one precision in this process (internal)")
    args = parser.parse_args(argv)
    if args.precision:
        print(json.dumps(run_one(args.precision, args.sizes, args.repeats, args.threads)))
        return
    rows = []
    for precision in ("f32", "f64"):
        out = subprocess.run([sys.executable, __file__, "--precision", precision, "--repeats", str(args.repeats),
                              "--threads", str(args.threads), "--sizes", *map(str, args.sizes)],
                             check=True, capture_output=True, text=True).stdout
        rows += json.loads(out.strip().splitlines()[-1])
    print("| precision | order | cells | step [ms] | cell-updates/s |")
    print("| --- | --- | --- | --- | --- |")
    for r in rows:
        print(f"| {r['precision']} | {r['order']} | {r['cells']} | {1e3 * r['step_s']:.3f} | {r['cell_updates_per_s']:.3g} |")


if __name__ == "__main__":
    main()
