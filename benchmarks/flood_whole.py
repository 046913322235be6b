"""The flood reach run whole (issue 26): the hour's hydrograph with N logs supplied over its rising
limb, through the command line, output included; its wall time and peak memory.

    PYTHONPATH=. python benchmarks/flood_whole.py --count 100 --out out/flood_whole --threads 1

The scene is taichi_driftwood/scenes/flood_reach.toml with ``logs.count`` = N and
``logs.release.interval`` = 1800 s / N, so the logs enter one after another over the rising limb as
the scene's 10,000 do (the last at 30 min); everything else is the scene's (balanced, 25 cells
across, snapshots every 300 s, checkpoints). It is written to OUT/flood_reach_N.toml and run by
``python -m taichi_driftwood run`` in a child process, whose wall time (Taichi's start and compile,
validation, the run, every output file) and peak RSS are what this prints, after the run's own
report of the logs (caught per pier, loads, blocked openings).
"""

from __future__ import annotations

import argparse
import resource
import subprocess
import sys
import time
import tomllib
from pathlib import Path

from machine import machine_line

RISING_LIMB = 1800.0  # [s] the hydrograph's peak: the scene's last log enters then


def scene_text(count: int) -> str:
    """flood_reach.toml with ``count`` logs supplied over the rising limb."""
    from taichi_driftwood.config import Scene
    from taichi_driftwood.config.scene import find_scene
    raw = tomllib.loads(find_scene("flood_reach").read_text())
    raw["scene"] = {**raw["scene"], "name": f"flood_reach_{count}"}
    raw["logs"] = {**raw["logs"], "count": int(count),
                   "release": {**raw["logs"]["release"], "interval": RISING_LIMB / count}}
    return Scene.from_dict(raw).to_toml_text()


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--count", type=int, default=100, help="logs supplied over the rising limb")
    p.add_argument("--out", default="out/flood_whole")
    p.add_argument("--threads", type=int)
    p.add_argument("--duration", type=float, help="simulated seconds (default: the scene's hour)")
    args = p.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    scene = out / f"flood_reach_{args.count}.toml"
    scene.write_text(scene_text(args.count))
    print(machine_line("cpu", "f64", args.threads), flush=True)
    command = [sys.executable, "-m", "taichi_driftwood", "run", str(scene), "--out", str(out), "--overwrite", "--quiet"]
    command += ["--threads", str(args.threads)] if args.threads else []
    command += ["--duration", str(args.duration)] if args.duration else []
    print("+ " + " ".join(command), flush=True)
    start = time.perf_counter()
    status = subprocess.run(command).returncode
    wall = time.perf_counter() - start
    peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024.0
    files = sorted(out.glob(f"flood_reach_{args.count}*"))
    size = sum(f.stat().st_size for f in files) / 1e6
    print(f"flood reach, {args.count} logs over the rising limb: exit {status}, wall {wall:.0f} s "
          f"({wall / 60:.1f} min), peak RSS {peak:.0f} MB, output {size:.0f} MB in {len(files)} files", flush=True)
    return status


if __name__ == "__main__":
    sys.exit(main())
