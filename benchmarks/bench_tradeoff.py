"""Speed against accuracy on the paper's bend (issue 6): every preset, and every knob swept one at a
time around ``balanced``, over several release seeds; errors relative to the ``fine`` preset.

    PYTHONPATH=. python benchmarks/bench_tradeoff.py --out out/tradeoff            # everything (hours)
    PYTHONPATH=. python benchmarks/bench_tradeoff.py --duration 180 --jobs 2 --threads 1   # 91 runs, 38 min here
    PYTHONPATH=. python benchmarks/bench_tradeoff.py --knobs none --seeds 1 2 3     # the presets only
    PYTHONPATH=. python benchmarks/bench_tradeoff.py --presets fine --knobs dem.dt flow.courant=0.3,0.6
    PYTHONPATH=. python benchmarks/bench_tradeoff.py --duration 8 --release 4 --count 6 --seeds 1 \\
        --presets fast fine --knobs dem.dt=0.001 --out out/tradeoff_smoke          # a smoke run (minutes)

A *config* is a preset, or ``balanced`` with one knob changed (``--knobs NAME`` takes the default
values of KNOB_SWEEP, ``NAME=v1,v2`` others). Knobs: the scene keys of the presets (``grid.nj``,
``grid.aspect``, ``flow.order``, ``flow.courant``, ``dem.dt``, ``dem.substeps``,
``runtime.precision``), ``logs.element_spacing`` in log diameters, ``contacts`` (a factor on the
springs k_n, k_s; the dashpots scaled by its square root, keeping the damping ratio) and
``contacts_dt`` (the same, with dem.dt scaled by 1/sqrt(factor): softer springs, a proportionally
larger step). Every config runs once per seed with logs, and once without logs (the flow does not
depend on the seed: one run per distinct flow set-up), each in a worker process of a pool (one
pool per precision; each worker calls runtime.init once, as taichi_driftwood/sweep.py does).

What is measured, per config (mean and standard deviation over the seeds, and the difference of
the mean from fine's):

- cost: wall seconds per simulated second once the logs are in the water, from a time stamp per
  step, leaving out the first 2 simulated seconds after the start and after the release (kernel
  compilation); also the spin-up (flow alone) rate and the whole run's wall time;
- the accumulation ratio at the end (its seed spread is the noise a difference must exceed);
- the dam-up at the piers, as analysis.dam_up defines it: the largest rise of z_s over the run
  without logs in the 50 m upstream of the piers, and the width-averaged rise 10 m upstream;
- the logs' arrival at the bridge: the first time after the release that any element of any log
  reaches the line of the piers' upstream faces (one log diameter ahead of it);
- the water-surface field after spin-up (z_s at the release time): the area-weighted L2 distance
  from fine's z_s interpolated (bilinear in centreline distance s and fraction across) to the
  config's cell centres.

Writes OUT/tradeoff.json, OUT/tradeoff.md (the table) and OUT/pareto.png (wall time per simulated
second against each error, one marker per config). Timings with ``--jobs`` > 1 share the cores:
compare costs only from runs with the same ``--jobs``; for the reported figures use ``--jobs 1``.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from pathlib import Path

import numpy as np

from machine import describe, machine_line

from taichi_driftwood.validation.tradeoff import PRESET_ORDER, REFERENCE, bend_raw, config_raw, parse_knobs

WARM_SIM_S = 2.0  # simulated seconds after the start and after the release left out of the rates (compile)
WET_DEPTH = 0.01  # [m] cells counted in the dam-up


def label_of(preset: str, knob) -> str:
    return preset if knob is None else f"{knob[0]}={knob[1]:g}" if isinstance(knob[1], float) else f"{knob[0]}={knob[1]}"


def flow_key(scene) -> str:
    d = scene.to_dict()
    return json.dumps({k: d.get(k) for k in ("grid", "bed", "flow", "boundary", "initial", "pier", "forest", "runtime")},
                      sort_keys=True)


# ---------------------------------------------------------------------------------------------- worker

def _init_worker(arch: str, precision: str, threads: int | None) -> None:
    from taichi_driftwood import runtime
    runtime.init(arch, precision, threads)


class Probe:
    """Called every step: (simulated time, wall time) stamps, z_s at the release time, and the first
    time an element reaches the line of the piers' upstream faces."""

    def __init__(self, sim, scene):
        self.sim, self.scene = sim, scene
        self.release = scene.logs.release.start
        self.stamps: list[tuple[float, float]] = []
        self.z_spinup = None
        self.arrival = math.nan
        grid = sim.site.grid
        centres = np.array([pier.centre for pier in sim.site.piers])
        s_piers = float(np.mean([p.s for p in scene.pier]))
        self.tangent = np.asarray(grid.tangent_at(s_piers))
        self.normal = np.array([-self.tangent[1], self.tangent[0]])
        half = max((0.5 * p.length if p.shape == "rectangle" else 0.5 * p.diameter) for p in scene.pier)
        self.origin = centres.mean(axis=0) - (half + scene.logs.diameter) * self.tangent
        self.half_width = 0.5 * scene.grid.width + 5.0

    def __call__(self, sim) -> None:
        t = sim.clock.time
        self.stamps.append((t, time.perf_counter()))
        if self.z_spinup is None and t >= self.release - 1e-9 * max(1.0, self.release):
            self.z_spinup = sim.flow.get_state()["z_s"]
        if sim.logs is not None and math.isnan(self.arrival) and sim.coupling.released:
            rel = sim.logs.element_positions() - self.origin
            ahead = (rel @ self.tangent >= 0.0) & (np.abs(rel @ self.normal) <= self.half_width)
            if ahead.any():
                self.arrival = t - self.release

    def rate(self, t_from: float, t_to: float) -> float:
        """Wall seconds per simulated second between the stamps nearest t_from and t_to."""
        stamps = np.array(self.stamps)
        if len(stamps) < 2:
            return math.nan
        a = int(np.searchsorted(stamps[:, 0], t_from - 1e-9))
        b = int(np.searchsorted(stamps[:, 0], t_to + 1e-9)) - 1
        if b <= a or stamps[b, 0] <= stamps[a, 0]:
            return math.nan
        return float((stamps[b, 1] - stamps[a, 1]) / (stamps[b, 0] - stamps[a, 0]))


def run_member(spec: dict) -> dict:
    """One run (in a pool worker): the scene of ``spec["raw"]``, with or without logs."""
    from taichi_driftwood.build import build_simulation
    from taichi_driftwood.config import Scene
    from taichi_driftwood.simulation import IterationInterval
    scene = Scene.from_dict(spec["raw"])
    start = time.perf_counter()
    sim = build_simulation(scene, with_logs=spec["with_logs"])
    probe = Probe(sim, scene)
    sim.add_callback("bench_probe", probe, IterationInterval(1))
    built = time.perf_counter()
    status = "finished"
    try:
        sim.run(until=scene.run.duration)
    except Exception as err:  # a config that goes unstable is a result, not a crash of the benchmark
        status = f"failed: {err}"
    end = time.perf_counter()
    duration, release = sim.clock.time, scene.logs.release.start
    state = sim.flow.get_state()
    out = {"label": spec["label"], "seed": spec["seed"], "with_logs": spec["with_logs"], "status": status,
           "simulated_s": duration, "build_s": built - start, "run_wall_s": end - built,
           "steps": sim.clock.iteration, "cells": int(np.prod(sim.site.grid.shape)),
           "grid_shape": list(sim.site.grid.shape),
           "wall_per_sim_s_flow": probe.rate(min(WARM_SIM_S, 0.25 * release), release),
           "wall_per_sim_s_logs": math.nan, "z_s_end": state["z_s"], "h_end": state["h"],
           "z_s_spinup": probe.z_spinup}
    if spec["with_logs"] and sim.logs is not None:
        warm = min(WARM_SIM_S, 0.25 * max(duration - release, 0.0))
        out.update(wall_per_sim_s_logs=probe.rate(release + warm, duration), ratio=sim.accumulation.ratio(),
                   caught=sim.accumulation.counts().tolist(), arrival_s=probe.arrival,
                   elements=sim.logs.n_elements, dem_dt=scene.dem.dt)
    return out


# ---------------------------------------------------------------------------------------------- analysis

def interpolate_field(grid_from, field, grid_to) -> np.ndarray:
    """``field`` on grid_from's cells, bilinear in (s, fraction across), at grid_to's cell centres."""
    s_from = grid_from.s_cell
    eta_from = (np.arange(grid_from.nj) + 0.5) / grid_from.nj
    eta_to = (np.arange(grid_to.nj) + 0.5) / grid_to.nj
    across = np.stack([np.interp(eta_to, eta_from, row) for row in field])  # (ni_from, nj_to)
    return np.stack([np.interp(grid_to.s_cell, s_from, across[:, j]) for j in range(grid_to.nj)], axis=1)


def _stats(values) -> dict:
    a = np.asarray([v for v in values if v is not None and not (isinstance(v, float) and math.isnan(v))], float)
    if not len(a):
        return {"mean": math.nan, "sd": math.nan, "min": math.nan, "max": math.nan, "n": 0}
    return {"mean": float(a.mean()), "sd": float(a.std(ddof=1)) if len(a) > 1 else 0.0, "min": float(a.min()),
            "max": float(a.max()), "n": int(len(a))}


def summarise(configs: list[dict], results: list[dict]) -> list[dict]:
    from taichi_driftwood.analysis import dam_up
    from taichi_driftwood.build import validate
    from taichi_driftwood.config import Scene
    flow_runs = {r["flow_key"]: r for r in results if not r["with_logs"]}
    rows, grids = [], {}
    for cfg in configs:
        runs = sorted((r for r in results if r["with_logs"] and r["label"] == cfg["label"]), key=lambda r: r["seed"])
        scene = Scene.from_dict(cfg["raw"])
        grid = validate(scene).grid
        grids[cfg["label"]] = grid
        s_piers = float(np.mean([p.s for p in scene.pier]))
        base = flow_runs.get(cfg["flow_key"])
        rises = [dam_up(grid, r["z_s_end"], base["z_s_end"], s_piers, wet=r["h_end"] > WET_DEPTH)
                 if base is not None and base["status"] == "finished" and r["status"] == "finished" else {"max": math.nan, "section_mean": math.nan}
                 for r in runs]
        ok = [r for r in runs if r["status"] == "finished"]
        rows.append({
            "label": cfg["label"], "preset": cfg["preset"], "knob": cfg["knob"], "seeds": [r["seed"] for r in runs],
            "failed": [r["status"] for r in runs if r["status"] != "finished"],
            "grid_shape": runs[0]["grid_shape"] if runs else None, "elements": runs[0].get("elements") if runs else None,
            "wall_per_sim_s_logs": float(np.median([r["wall_per_sim_s_logs"] for r in ok])) if ok else math.nan,
            "wall_per_sim_s_flow": float(np.median([r["wall_per_sim_s_flow"] for r in ok])) if ok else math.nan,
            "wall_per_sim_s_flow_only_run": (base["run_wall_s"] / base["simulated_s"]
                                             if base and base["simulated_s"] > 0 else math.nan),
            "run_wall_s": float(np.median([r["run_wall_s"] for r in ok])) if ok else math.nan,
            "ratio": _stats([r.get("ratio") for r in ok]),
            "dam_up_max_cm": _stats([100 * d["max"] for d in rises]),
            "dam_up_section_cm": _stats([100 * d["section_mean"] for d in rises]),
            "arrival_s": _stats([r.get("arrival_s") for r in ok]),
            "_z_spinup": ok[0]["z_s_spinup"] if ok else None,
        })
    ref = next((r for r in rows if r["label"] == REFERENCE), None)
    z_ref = ref["_z_spinup"] if ref else None
    for row in rows:
        for metric in ("ratio", "dam_up_max_cm", "dam_up_section_cm", "arrival_s"):
            row[metric]["error"] = (row[metric]["mean"] - ref[metric]["mean"]) if ref else math.nan
        z = row.pop("_z_spinup")
        if z is None or z_ref is None:
            row["z_s_spinup_l2_mm"] = math.nan
            continue
        grid = grids[row["label"]]
        diff = z - interpolate_field(grids[REFERENCE], z_ref, grid)
        row["z_s_spinup_l2_mm"] = 1e3 * float(np.sqrt(np.sum(grid.area_cell * diff ** 2) / grid.total_area()))
    return rows


# ---------------------------------------------------------------------------------------------- output

def _pm(stats: dict, digits: int = 2) -> str:
    if stats["n"] == 0:
        return "—"
    text = f"{stats['mean']:.{digits}f}"
    if stats["n"] > 1:
        text += f" ± {stats['sd']:.{digits}f}"
    return text


def _err(stats: dict, digits: int = 2) -> str:
    e = stats.get("error", math.nan)
    return "—" if e is None or math.isnan(e) else f"{e:+.{digits}f}"


def markdown_table(rows: list[dict]) -> str:
    lines = ["| config | cells | wall s / sim s (logs) | x real time | spin-up wall s / sim s | accumulation ratio "
             "(± sd over seeds) | Δ ratio | dam-up 10 m upstream [cm] | Δ | largest dam-up [cm] | Δ | arrival [s] | Δ | "
             "z_s after spin-up, L2 vs fine [mm] |",
             "| --- | --- | ---: | ---: | ---: | --- | ---: | --- | ---: | --- | ---: | --- | ---: | ---: |"]
    for r in rows:
        w = r["wall_per_sim_s_logs"]
        shape = "x".join(map(str, r["grid_shape"])) if r["grid_shape"] else "—"
        name = f"**{r['label']}**" if r["knob"] is None else r["label"]
        if r["failed"]:
            name += f" ({len(r['failed'])} failed)"
        lines.append(f"| {name} | {shape} | {w:.3g} | {1 / w if w > 0 else math.nan:.3g} | "
                     f"{r['wall_per_sim_s_flow']:.3g} | {_pm(r['ratio'])} | {_err(r['ratio'])} | "
                     f"{_pm(r['dam_up_section_cm'], 1)} | {_err(r['dam_up_section_cm'], 1)} | "
                     f"{_pm(r['dam_up_max_cm'], 1)} | {_err(r['dam_up_max_cm'], 1)} | {_pm(r['arrival_s'], 1)} | "
                     f"{_err(r['arrival_s'], 1)} | {r['z_s_spinup_l2_mm']:.3g} |")
    return "\n".join(lines)


def pareto_figure(path: Path, rows: list[dict]) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    panels = [("ratio", "|Δ accumulation ratio|"), ("dam_up_section_cm", "|Δ dam-up 10 m upstream| [cm]"),
              ("arrival_s", "|Δ arrival at the bridge| [s]"), ("z_s_spinup_l2_mm", "z_s after spin-up: L2 vs fine [mm]")]
    fig, axes = plt.subplots(2, 2, figsize=(11, 8.5))
    knobs = sorted({r["knob"][0] for r in rows if r["knob"]})
    colours = {k: plt.cm.tab10(i % 10) for i, k in enumerate(knobs)}
    ref = next((r for r in rows if r["label"] == REFERENCE), None)
    for ax, (metric, title) in zip(axes.ravel(), panels):
        for r in rows:
            x = r["wall_per_sim_s_logs"]
            y = r[metric] if metric == "z_s_spinup_l2_mm" else abs(r[metric].get("error", math.nan))
            if not (x > 0 and np.isfinite(y)):
                continue
            if r["knob"] is None:
                ax.plot(x, y, "ks", ms=8)
                ax.annotate(r["label"], (x, y), xytext=(4, 4), textcoords="offset points", fontsize=9, weight="bold")
            else:
                ax.plot(x, y, "o", color=colours[r["knob"][0]], ms=5)
                ax.annotate(r["label"], (x, y), xytext=(3, -8), textcoords="offset points", fontsize=6)
        if ref is not None and metric != "z_s_spinup_l2_mm" and ref[metric]["n"] > 1:
            ax.axhline(ref[metric]["sd"], color="0.5", ls="--", lw=1, label="fine: sd over seeds (noise)")
            ax.legend(fontsize=7, loc="upper right")
        ax.set_xscale("log")
        ax.set_xlabel("wall seconds per simulated second (with logs)")
        ax.set_ylabel(title)
        ax.grid(alpha=0.3)
    fig.suptitle("bend: cost against error relative to the fine preset (squares: presets; dots: one knob changed)")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _jsonable(obj):
    if isinstance(obj, dict):
        return {k: _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if isinstance(obj, np.generic):
        return obj.item()
    return obj


# ---------------------------------------------------------------------------------------------- main

def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--duration", type=float, default=300.0, help="simulated seconds per run (the demo's 300)")
    p.add_argument("--release", type=float, help="release time [s] (default: the scene's 60 s spin-up)")
    p.add_argument("--count", type=int, help="number of logs (default: the scene's 100)")
    p.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    p.add_argument("--reference-seeds", type=int, nargs="+", help="seeds of the reference (default: --seeds)")
    p.add_argument("--knob-seeds", type=int, nargs="+", help="seeds of the knob configs (default: --seeds)")
    p.add_argument("--presets", nargs="+", default=list(PRESET_ORDER), choices=PRESET_ORDER)
    p.add_argument("--knobs", nargs="*", default=[], help="NAME or NAME=v1,v2 (default: all of KNOB_SWEEP; 'none')")
    p.add_argument("--jobs", type=int, default=1, help="worker processes per precision")
    p.add_argument("--threads", type=int, help="Taichi threads per worker (default: cores / jobs)")
    p.add_argument("--arch", default="cpu", choices=("cpu", "cuda", "vulkan", "gpu"))
    p.add_argument("--out", default="out/tradeoff")
    args = p.parse_args(argv)
    import os
    threads = args.threads or max(1, (os.cpu_count() or 1) // args.jobs)
    print(machine_line(args.arch, "per config (f64 unless runtime.precision)", threads), flush=True)

    from taichi_driftwood.config import Scene
    try:
        knobs = parse_knobs(args.knobs)
    except ValueError as err:
        raise SystemExit(f"--knobs: {err}") from None
    base = bend_raw()
    presets = list(args.presets)
    if REFERENCE not in presets:
        presets.append(REFERENCE)  # the errors need it
    wanted = [(pr, None) for pr in PRESET_ORDER if pr in presets] + [("balanced", k) for k in knobs]
    configs, specs, flow_seen = [], [], set()
    for preset, knob in wanted:
        label = label_of(preset, knob)
        raw = config_raw(base, preset, knob, args.seeds[0], args.duration, args.release, args.count)
        scene = Scene.from_dict(raw)  # refuse a bad config before anything runs
        key = flow_key(scene)
        configs.append({"label": label, "preset": preset, "knob": list(knob) if knob else None, "raw": raw,
                        "flow_key": key})
        precision = scene.runtime.precision
        if knob is not None:
            seeds = args.knob_seeds or args.seeds
        else:
            seeds = (args.reference_seeds or args.seeds) if preset == REFERENCE else args.seeds
        for seed in seeds:
            specs.append({"label": label, "seed": seed, "with_logs": True, "precision": precision, "flow_key": key,
                          "raw": config_raw(base, preset, knob, seed, args.duration, args.release, args.count)})
        if key not in flow_seen:
            flow_seen.add(key)
            specs.append({"label": label, "seed": None, "with_logs": False, "precision": precision, "flow_key": key,
                          "raw": raw})
    print(f"{len(configs)} configs, {len(specs)} runs ({len(args.seeds)} seeds + one flow-only run per flow set-up), "
          f"{args.duration:g} s simulated each", flush=True)

    # Each finished run is kept in OUT/runs/ (pickle) and not run again by a later call with the same
    # --out and --duration: a long benchmark can be stopped, extended or resumed.
    import pickle
    out = Path(args.out)
    cache = out / "runs"
    cache.mkdir(parents=True, exist_ok=True)

    def cached(spec) -> Path:
        what = f"seed{spec['seed']}" if spec["with_logs"] else "nologs"
        return cache / f"{spec['label'].replace('/', '_')}__{what}__{args.duration:g}s.pkl"

    results = [pickle.loads(cached(s).read_bytes()) for s in specs if cached(s).is_file()]
    todo = [s for s in specs if not cached(s).is_file()]
    print(f"{len(specs) - len(todo)} runs from {cache}, {len(todo)} to run", flush=True)
    start = time.perf_counter()
    for precision in sorted({s["precision"] for s in todo}):
        group = [s for s in todo if s["precision"] == precision]
        with ProcessPoolExecutor(max_workers=args.jobs, mp_context=get_context("spawn"), initializer=_init_worker,
                                 initargs=(args.arch, precision, threads)) as pool:
            for spec, result in zip(group, pool.map(run_member, group)):
                result["flow_key"] = spec["flow_key"]
                results.append(result)
                if result["status"] == "finished":
                    cached(spec).write_bytes(pickle.dumps(result))
                what = f"seed {spec['seed']}" if spec["with_logs"] else "no logs"
                extra = (f", ratio {result['ratio']:.2f}, {result['wall_per_sim_s_logs']:.3g} s/s"
                         if spec["with_logs"] and "ratio" in result else "")
                print(f"  {spec['label']:<28} {what:<8} {result['status']}: {result['run_wall_s']:.0f} s wall{extra}",
                      flush=True)
    rows = summarise(configs, results)
    table = markdown_table(rows)
    meta = {"machine": describe(args.arch, "per config", threads), "args": vars(args),
            "wall_s": time.perf_counter() - start, "reference": REFERENCE}
    (out / "tradeoff.json").write_text(json.dumps(_jsonable({"meta": meta, "configs": rows}), indent=1))
    (out / "tradeoff.md").write_text(machine_line(args.arch, "per config", threads) + "\n\n" + table + "\n")
    pareto_figure(out / "pareto.png", rows)
    print(table)
    print(f"-> {out / 'tradeoff.json'}, {out / 'tradeoff.md'}, {out / 'pareto.png'} "
          f"({time.perf_counter() - start:.0f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
