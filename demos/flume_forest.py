"""A flume-scale forest of cylinders against the capture rates measured by Sato et al. (2018).

What you should see: the share of the logs the forest holds, for logs of 3, 4 and 5 cm, forests 0.1,
0.2 and 0.4 m along and two flow depths for the same discharge, beside the measured share (JSCE B1
74(4) I_1213; docs/paper.md, "Flume scale"): none of the 3 cm logs, 7-14 % of the 4 cm logs and
46-58 % of the 5 cm logs were caught in the experiment.

    python demos/flume_forest.py --out docs/figures          # the table of docs/paper.md
    python demos/flume_forest.py --lengths 0.05 --widths 0.4 --depths 0.05 --seeds 1   # one member

Each member runs taichi_driftwood/scenes/flume_forest.toml with one log length, one forest width
(streamwise, from s = 1 m), one depth (the slope giving that normal depth to q = 0.01 m2/s in the
smooth 0.5 m flume) and one release seed, one member after another in this process. The capture rate
is the logs caught at the forest (analysis/accumulation.py) over the logs released, at the end of the
run, when every free log has had time to pass the forest. The scene's thresholds of that
bookkeeping (``[logs.caught]``) are the defaults for 0.2 m logs Froude-scaled to its 3 mm logs, like
its DEM constants. The table also counts where the logs are at the end (downstream of the forest, in
it, upstream), a check that needs no threshold.
"""

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

from taichi_driftwood.demo.driftwood import scene_raw

SCENE = "flume_forest"
LENGTHS = (0.03, 0.04, 0.05)       # log lengths [m]
WIDTHS = (0.1, 0.2, 0.4)           # forest widths along the flume [m]
DEPTHS = (0.05, 0.03)              # normal depths [m] for Q = 5e-3 m3/s (not published: our two guesses)
SEEDS = (1, 2)
MEASURED = {0.03: (0.0, 0.0, 0.0), 0.04: (0.074, 0.111, 0.141), 0.05: (0.456, 0.457, 0.581)}  # per WIDTHS
PASS_TIME = 8.0                    # [s] run on after the last log enters: > 1.4 m / 0.2 m/s plus the rest time


def normal_slope(raw: dict, depth: float) -> float:
    """Bed slope whose Manning normal depth (wide channel, R = h) carries the inflow at ``depth``."""
    q = raw["boundary"]["xi_min"]["discharge"] / raw["grid"]["width"]
    return (q * raw["bed"]["manning"] / depth ** (5.0 / 3.0)) ** 2


def build(raw: dict, length: float, width: float, depth: float, seed: int, spread: float | None = None) -> dict:
    """The flume scene with one log length, a forest ``width`` long, the slope of ``depth``, a seed and
    (if given) the release's heading spread [deg]."""
    forest = {**raw["forest"][0], "s_end": raw["forest"][0]["s_start"] + width}
    release = {**raw["logs"]["release"], "seed": seed}
    if spread is not None:
        release["heading_spread_deg"] = spread
    logs = {**raw["logs"], "lengths": [length], "release": release}
    last = release["start"] + release["interval"] * (logs["count"] - 1)
    name = f"{SCENE}_L{length * 100:g}cm_W{width * 100:g}cm_h{depth * 100:g}cm_s{seed}"
    return {**raw, "scene": {**raw["scene"], "name": name}, "forest": [forest], "logs": logs,
            "bed": {**raw["bed"], "slope": normal_slope(raw, depth)}, "run": {"duration": last + PASS_TIME}}


def run_member(raw: dict) -> dict:
    from taichi_driftwood.build import build_simulation
    from taichi_driftwood.config import Scene
    start = time.perf_counter()
    scene = Scene.from_dict(raw)
    sim = build_simulation(scene)
    sim.run(until=scene.run.duration)
    monitor = sim.callbacks["logs"].func
    latest = monitor.latest
    released = latest["released"]
    forest = sim.accumulation.labels.index("forest")
    patch = scene.forest[0]
    s = latest["centroid"][released, 0]     # the straight flume: x is s
    length = float(scene.logs.lengths[0])  # every log of a member has one length
    half = 0.5 * length
    return {"scene": scene.name, "length": length, "seed": scene.logs.release.seed,
            "released": int(released.sum()),
            "caught": int(sim.accumulation.counts()[forest]),
            "downstream": int((s - half > patch.s_end).sum()), "upstream": int((s + half < patch.s_start).sum()),
            "max_overlap_d": max(monitor.history.max_overlap) / scene.logs.diameter, "sim_s": scene.run.duration,
            "wall_s": time.perf_counter() - start}


def table(results: list[dict]) -> list[dict]:
    rows = []
    for depth in sorted({r["depth"] for r in results}, reverse=True):
        for length in sorted({r["length"] for r in results}):
            for width in sorted({r["width"] for r in results}):
                group = [r for r in results if (r["depth"], r["length"], r["width"]) == (depth, length, width)]
                if not group:
                    continue
                rates = np.array([r["caught"] / r["released"] for r in group])
                measured = MEASURED.get(length)
                rows.append({"depth": depth, "length": length, "width": width, "seeds": len(group),
                             "released": sum(r["released"] for r in group), "caught": sum(r["caught"] for r in group),
                             "rate": float(rates.mean()), "min": float(rates.min()), "max": float(rates.max()),
                             "measured": measured[WIDTHS.index(width)] if measured and width in WIDTHS else None,
                             "downstream": sum(r["downstream"] for r in group),
                             "upstream": sum(r["upstream"] for r in group),
                             "max_overlap_d": max(r["max_overlap_d"] for r in group),
                             "wall_s": sum(r["wall_s"] for r in group)})
    return rows


def markdown(rows: list[dict], command: str) -> str:
    lines = [f"`{command}`", "",
             "| depth [m] | Fr | log [cm] | forest [m] | seeds | caught / released | ours [%] (range) | measured [%] "
             "| downstream / upstream at end | wall [s] |", "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        fr = 0.01 / r["depth"] / math.sqrt(9.81 * r["depth"])
        measured = "—" if r["measured"] is None else f"{100 * r['measured']:.1f}"
        lines.append(f"| {r['depth']:g} | {fr:.2f} | {100 * r['length']:g} | {r['width']:g} | {r['seeds']} | "
                     f"{r['caught']} / {r['released']} | {100 * r['rate']:.1f} ({100 * r['min']:.0f}-{100 * r['max']:.0f}) "
                     f"| {measured} | {r['downstream']} / {r['upstream']} | {r['wall_s']:.0f} |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--out", default="out/flume_forest", help="folder of flume_forest.json and flume_forest.md")
    p.add_argument("--lengths", type=float, nargs="+", default=LENGTHS)
    p.add_argument("--widths", type=float, nargs="+", default=WIDTHS)
    p.add_argument("--depths", type=float, nargs="+", default=DEPTHS)
    p.add_argument("--seeds", type=int, nargs="+", default=SEEDS)
    p.add_argument("--heading-spread", type=float, help="logs.release.heading_spread_deg (default: the scene's, "
                                                        "any heading)")
    p.add_argument("--threads", type=int, default=1, help="CPU threads")
    args = p.parse_args(argv)
    from taichi_driftwood import runtime
    runtime.init("cpu", "f64", args.threads, quiet=True)
    raw, _ = scene_raw(SCENE)
    results = []
    for depth in args.depths:
        for length in args.lengths:
            for width in args.widths:
                for seed in args.seeds:
                    r = {"depth": depth, "width": width, **run_member(build(raw, length, width, depth, seed, args.heading_spread))}
                    results.append(r)
                    print(f"h {depth:g} m  L {100 * length:g} cm  forest {width:g} m  seed {seed}: caught "
                          f"{r['caught']} / {r['released']}, downstream {r['downstream']}, upstream {r['upstream']} "
                          f"({r['wall_s']:.0f} s wall for {r['sim_s']:g} s)", flush=True)
    rows = table(results)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    command = "python demos/flume_forest.py " + " ".join(argv if argv is not None else sys.argv[1:])
    (out / "flume_forest.json").write_text(json.dumps({"command": command, "members": results, "table": rows}, indent=1))
    (out / "flume_forest.md").write_text(markdown(rows, command))
    print(markdown(rows, command))
    return 0


if __name__ == "__main__":
    sys.exit(main())
