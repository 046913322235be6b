"""Single logs at a narrow opening against the capture ratio formula of Shin-Sabo 42(3) p. 4.

What you should see: the share of single 5 cm logs (3 mm thick) that lodge in a flume narrowing from
0.1 m to an opening w wide, beside the published T = 1 for Fr Theta <= 0.1, log10(1 / (Fr Theta))
for 0.1 < Fr Theta < 1, 0 above, Theta = h w^2 / (d l^2), h the depth just upstream of the opening
and Fr its Froude number (docs/paper.md, "Flume scale"; the formula's own data are not published
with it).

    python demos/narrow_opening.py --out docs/figures

The flume is the smooth 3 mm-log flume of flume_forest.toml (its DEM constants, Manning n, log
density), 0.1 m wide, its walls narrowing with a cosine taper to the opening and widening again;
the grid is written to a file (boundary-fitted: the walls are the grid's banks, so the flow
contracts through the opening and the logs meet the walls). The outlet is free: the jet out of the
opening reaches it (with a normal-depth outlet the 15 mm opening's flow went unstable at 11.6 s).
One log per run, each run another release seed (another place and heading); a log lodged at the
opening is one that rests at the end of the run (below the scene's Froude-scaled
``logs.caught.rest_speed``) with its centroid between a log length upstream of the taper and the
throat's end. h and Fr are read at the end of the run, UPSTREAM before the taper.
"""

import argparse
import json
import math
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from taichi_driftwood.demo.driftwood import scene_raw

SCENE = "flume_forest"       # the source of the flume's logs, DEM constants and roughness
WIDTH = 0.1                  # flume width [m]
DISCHARGE = 5e-4             # [m3/s]: q = 5e-3 m2/s
SLOPE = 2e-4                 # bed slope: normal depth 3.4 cm in the 0.1 m flume
TAPER_START, TAPER, THROAT = 0.6, 0.05, 0.02   # where the narrowing starts, its length, the throat's [m]
LENGTH = 1.2                 # flume length [m]
CELLS = (240, 12)            # along, across
LOG_LENGTH = 0.05            # [m]
OPENINGS = (0.015, 0.025, 0.035)   # opening widths w [m]
SEEDS = tuple(range(1, 16))
START, DURATION = 5.0, 12.0  # release time (once the backwater of the opening has formed) and run length [s]
UPSTREAM = 0.05              # h and Fr are read this far upstream of the taper [m]


def wall_width(x: np.ndarray, opening: float) -> np.ndarray:
    """Flume width at x [m]: WIDTH, a cosine taper to ``opening``, the throat, the taper back."""
    up = np.clip((x - TAPER_START) / TAPER, 0.0, 1.0)
    down = np.clip((x - TAPER_START - TAPER - THROAT) / TAPER, 0.0, 1.0)
    closing = 0.5 * (1.0 - np.cos(np.pi * up)) - 0.5 * (1.0 - np.cos(np.pi * down))
    return WIDTH - (WIDTH - opening) * closing


def grid_file(folder: Path, opening: float) -> Path:
    from taichi_driftwood.grid import Grid
    from taichi_driftwood.grid.io import write_grid
    x = np.linspace(0.0, LENGTH, CELLS[0] + 1)
    y = wall_width(x, opening)[:, None] * np.linspace(-0.5, 0.5, CELLS[1] + 1)[None, :]
    path = folder / f"opening_{opening * 1000:g}mm.npz"
    write_grid(path, Grid(np.repeat(x[:, None], CELLS[1] + 1, axis=1), y))
    return path


def build(raw: dict, grid: Path, opening: float, seed: int) -> dict:
    """The flume with its opening, one log of LOG_LENGTH released at a seeded place and angle."""
    logs = {**raw["logs"], "count": 1, "lengths": [LOG_LENGTH],
            "release": {"seed": seed, "s_start": 0.2, "s_end": 0.4, "eta_from": 0.15, "eta_to": 0.85, "start": START}}
    out = {key: raw[key] for key in ("bed", "dem", "logs")}
    return {**out, "scene": {"name": f"opening_w{opening * 1000:g}mm_s{seed}"},
            "grid": {"kind": "file", "file": str(grid)}, "bed": {**raw["bed"], "slope": SLOPE},
            "boundary": {"xi_min": {"kind": "inflow_discharge", "discharge": DISCHARGE}, "xi_max": {"kind": "free"}},
            "initial": {"kind": "uniform"}, "logs": logs, "run": {"duration": DURATION}}


def formula(froude: float, depth: float, opening: float, diameter: float, length: float) -> float:
    """T of Shin-Sabo 42(3) p. 4 (the log taken as base 10: T is then continuous)."""
    x = froude * depth * opening ** 2 / (diameter * length ** 2)
    return 1.0 if x <= 0.1 else (0.0 if x >= 1.0 else math.log10(1.0 / x))


def run_member(raw: dict, opening: float) -> dict:
    from taichi_driftwood.build import build_simulation
    from taichi_driftwood.config import Scene
    start = time.perf_counter()
    scene = Scene.from_dict(raw)
    sim = build_simulation(scene)
    sim.run(until=scene.run.duration)
    latest = sim.callbacks["logs"].func.latest
    x = float(latest["centroid"][0, 0])
    throat_end = TAPER_START + TAPER + THROAT
    lodged = bool(latest["speed"][0] < scene.logs.caught.rest_speed and TAPER_START - LOG_LENGTH < x < throat_end)
    grid, h = sim.site.grid, sim.flow.get_state()["h"]
    i = int(np.argmin(np.abs(grid.s_cell - (TAPER_START - UPSTREAM))))
    depth = float(h[i].mean())
    froude = DISCHARGE / (WIDTH * depth) / math.sqrt(9.81 * depth)
    return {"opening": opening, "seed": scene.logs.release.seed, "lodged": lodged, "x_end": x, "depth": depth,
            "froude": froude, "wall_s": time.perf_counter() - start}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--out", default="out/narrow_opening", help="folder of narrow_opening.json and .md")
    p.add_argument("--openings", type=float, nargs="+", default=OPENINGS)
    p.add_argument("--seeds", type=int, nargs="+", default=SEEDS)
    p.add_argument("--threads", type=int, default=1, help="CPU threads")
    args = p.parse_args(argv)
    from taichi_driftwood import runtime
    runtime.init("cpu", "f64", args.threads, quiet=True)
    raw, _ = scene_raw(SCENE)
    d = raw["logs"]["diameter"]
    members, rows = [], []
    with tempfile.TemporaryDirectory() as folder:
        for opening in args.openings:
            grid = grid_file(Path(folder), opening)
            group = [run_member(build(raw, grid, opening, seed), opening) for seed in args.seeds]
            members += group
            depth, froude = np.mean([m["depth"] for m in group]), np.mean([m["froude"] for m in group])
            rows.append({"opening": opening, "l_over_w": LOG_LENGTH / opening, "depth": float(depth),
                         "froude": float(froude), "fr_theta": float(froude * depth * opening ** 2 / (d * LOG_LENGTH ** 2)),
                         "lodged": sum(m["lodged"] for m in group), "runs": len(group),
                         "T_formula": formula(froude, depth, opening, d, LOG_LENGTH),
                         "wall_s": sum(m["wall_s"] for m in group)})
            r = rows[-1]
            print(f"w {opening * 1000:g} mm: lodged {r['lodged']} / {r['runs']}, formula T {r['T_formula']:.2f} "
                  f"(h {depth * 100:.2f} cm, Fr {froude:.2f}, Fr Theta {r['fr_theta']:.2f}; {r['wall_s']:.0f} s wall)",
                  flush=True)
    command = "python demos/narrow_opening.py " + " ".join(argv if argv is not None else sys.argv[1:])
    lines = [f"`{command}`", "", "| w [mm] | l/w | h upstream [cm] | Fr | Fr Theta | lodged / runs | ours | T (formula) "
             "| wall [s] |", "|---|---|---|---|---|---|---|---|---|"]
    lines += [f"| {1000 * r['opening']:g} | {r['l_over_w']:.2f} | {100 * r['depth']:.2f} | {r['froude']:.2f} | "
              f"{r['fr_theta']:.2f} | {r['lodged']} / {r['runs']} | {r['lodged'] / r['runs']:.2f} | {r['T_formula']:.2f} "
              f"| {r['wall_s']:.0f} |" for r in rows]
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "narrow_opening.json").write_text(json.dumps({"command": command, "members": members, "table": rows}, indent=1))
    (out / "narrow_opening.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
