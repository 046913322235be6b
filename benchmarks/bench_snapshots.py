"""The cost of many snapshots: wall time of a run on a 20 x 4 straight channel whose every step lands
on a snapshot, for a few snapshot counts. Writing a snapshot must cost the same whatever the number
written before (the result grows by appending; so does the XDMF), so the time grows linearly.

Not a test. Runs in process, checkpoints off, diagnostics on the snapshot schedule:

    python benchmarks/bench_snapshots.py [--counts 500 1000 2000] [--threads 1]
"""

import argparse
import sys
import tempfile
import time
from pathlib import Path

from machine import machine_line

SCENE = """
[scene]
name = "many_snapshots"
[grid]
kind = "straight"
length = 100.0
width = 20.0
ds = 5.0
nj = 4
[bed]
slope = 0.01
[boundary.xi_min]
kind = "inflow_discharge"
discharge = 40.0
[boundary.xi_max]
kind = "normal_depth"
[initial]
kind = "uniform"
[run]
duration = {duration}
[output]
snapshot_interval = {interval}
checkpoint_interval = 0.0
"""
INTERVAL = 0.1  # [s] below the CFL step of the 5 m cells: every step lands on a snapshot


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--counts", type=int, nargs="+", default=[500, 1000, 2000])
    p.add_argument("--threads", type=int, default=1)
    args = p.parse_args(argv)
    from taichi_driftwood import runtime
    runtime.init("cpu", "f64", args.threads, quiet=True)
    from taichi_driftwood.build import add_output, build_simulation
    from taichi_driftwood.config import Scene
    print(machine_line(), file=sys.stderr)
    print(runtime.describe(), file=sys.stderr)
    print("snapshots  steps  wall [s]  per snapshot [ms]")
    for count in args.counts:
        scene = Scene.from_text(SCENE.format(duration=INTERVAL * (count - 1), interval=INTERVAL))
        with tempfile.TemporaryDirectory() as out:
            sim = build_simulation(scene)
            result = add_output(sim, Path(out))
            start = time.perf_counter()
            sim.run(until=scene.run.duration)
            result.close()
            wall = time.perf_counter() - start
            print(f"{result.snapshot_count:9d}  {sim.clock.iteration:5d}  {wall:8.2f}  {1000 * wall / count:17.2f}",
                  flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
