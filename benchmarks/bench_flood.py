"""Flood scale (issue 26): the cost of the 5 km meandering reach with a bridge every km
(taichi_driftwood/scenes/flood_reach.toml) against the number of logs and of cells, with and without
multi-rate stepping, and the peak memory of each case.

    PYTHONPATH=. python benchmarks/bench_flood.py --counts 100 300 1000 --nj 25 --multirate off on
    PYTHONPATH=. python benchmarks/bench_flood.py --counts 300 --nj 25 50 100 --multirate off on
    PYTHONPATH=. python benchmarks/bench_flood.py --counts 100 --nj 25 --steps 2 --repeats 1      # smoke

Each case runs in a fresh process (so that its peak RSS, resource.getrusage, is its own): the scene
with ``logs.count`` = N released at once (interval 0) on bench_scaling's lattice from s = 20 m, which
holds up to 2,760 logs before the first bridge at 1 km (more would overlap its piers), ``grid.nj``
cells across (aspect 2.5), the flood's discharge at t = 0 (100 m3/s); then bench_scaling.measure:
two untimed steps, ``--warm`` simulated seconds untimed, ``--repeats`` blocks of ``--steps`` coupled
steps, medians, the parts of a step (and the share of the log-advances drifting in them).
``--substeps``: dem.substeps (default 'auto', 400 DEM steps per flow step at most, as balanced).
``--release reach`` places them instead at random over the whole reach (s = 20 m to 20 m before the
outlet, 2-98 % of the width, headings random, clear of each other and of the piers; the scene's seed),
all in the water at t = 0: the flood's 10,000 logs spread along the reach, more than the lattice holds.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tomllib
from pathlib import Path

from bench_scaling import START, lattice_length, measure, table
from machine import describe, machine_line

MAX_LATTICE_LOGS = 2760   # 69 rows of 40: the lattice ends before the piers at s = 1000 m


def flood_raw(count: int, nj: int, substeps, multirate: bool, lattice: bool = True) -> dict:
    from taichi_driftwood.config.scene import find_scene
    from taichi_driftwood.site.ground import centreline_length
    from taichi_driftwood.config import Scene
    raw = tomllib.loads(find_scene("flood_reach").read_text())
    raw["grid"] = {**raw["grid"], "nj": int(nj), "aspect": 2.5}
    raw["logs"] = {**raw["logs"], "count": int(count)}
    release = {**raw["logs"]["release"], "interval": 0.0, "places": "distinct"}
    if lattice:
        release.update(s_start=START, s_end=START + lattice_length(count) + 1.0)
    else:
        end = centreline_length(Scene.from_dict(raw).grid) - START
        release.update(s_start=START, s_end=end, eta_from=0.02, eta_to=0.98)
    raw["logs"]["release"] = release
    raw["dem"] = {"substeps": substeps, "multirate": bool(multirate)}
    raw.pop("output", None)
    return raw


def one_case(args) -> dict:
    from taichi_driftwood import runtime
    runtime.init(args.arch, args.precision, args.threads)
    substeps = args.substeps if args.substeps == "auto" else int(args.substeps)
    lattice = args.release == "lattice"
    row = measure(flood_raw(args.case_count, args.case_nj, substeps, args.case_multirate == "on", lattice),
                  args.steps, args.repeats, lattice=lattice, warm_s=args.warm)
    row["case"] = f"{args.case_count} logs, nj {args.case_nj}" + ("" if lattice else ", over the reach")
    return row


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--counts", type=int, nargs="+", default=[100, 300, 1000])
    p.add_argument("--nj", type=int, nargs="+", default=[25])
    p.add_argument("--multirate", nargs="+", default=["off", "on"], choices=["off", "on"])
    p.add_argument("--substeps", default="auto")
    p.add_argument("--release", default="lattice", choices=["lattice", "reach"],
                   help="where the logs start: bench_scaling's lattice, or at random over the whole reach")
    p.add_argument("--warm", type=float, default=0.0,
                   help="simulated seconds run untimed before the timed steps (the logs released at rest "
                        "take about 1 s to reach the current's speed)")
    p.add_argument("--steps", type=int, default=5)
    p.add_argument("--repeats", type=int, default=2)
    p.add_argument("--arch", default="cpu", choices=("cpu", "cuda", "vulkan", "gpu"))
    p.add_argument("--precision", default="f64", choices=("f64", "f32"))
    p.add_argument("--threads", type=int)
    p.add_argument("--json", help="also write the rows to this file")
    p.add_argument("--case-count", type=int, help=argparse.SUPPRESS)   # one case, in its own process
    p.add_argument("--case-nj", type=int, help=argparse.SUPPRESS)
    p.add_argument("--case-multirate", help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    if args.case_count is not None:
        print(json.dumps(one_case(args)))
        return 0
    if args.release == "lattice" and max(args.counts) > MAX_LATTICE_LOGS:
        p.error(f"at most {MAX_LATTICE_LOGS} logs fit the lattice before the first bridge (--release reach "
                f"places more)")
    print(machine_line(args.arch, args.precision, args.threads), flush=True)
    rows = []
    common = [a for a in (argv if argv is not None else sys.argv[1:])]
    for nj in args.nj:
        for count in args.counts:
            for mode in args.multirate:
                out = subprocess.run([sys.executable, __file__, *common, "--case-count", str(count), "--case-nj", str(nj),
                                      "--case-multirate", mode], capture_output=True, text=True)
                if out.returncode != 0:  # reported, and the other cases still run
                    last = (out.stderr.strip().splitlines() or [f"exit code {out.returncode}"])[-1]
                    print(f"  {count} logs, nj {nj}, multirate {mode}: failed: {last}", flush=True)
                    continue
                row = json.loads(out.stdout.strip().splitlines()[-1])
                rows.append(row)
                print(f"  {row['case']}, multirate {mode}: {row['wall_per_sim_s']:.3g} wall s / sim s, "
                      f"drifting {row['drifting']:.2f}, peak RSS {row['peak_rss_mb']:.0f} MB", flush=True)
    print(table(rows, "The 5 km flood reach: cost and memory against logs and cells"), flush=True)
    if args.json:
        Path(args.json).write_text(json.dumps({"machine": describe(args.arch, args.precision, args.threads),
                                               "rows": rows}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
