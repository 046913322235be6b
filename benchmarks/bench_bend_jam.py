"""DEM throughput in the bend's own jam: the logs, obstacles and flow of a real run, frozen.

    PYTHONPATH=. python benchmarks/bench_bend_jam.py --save out/bend_jam.npz --until 170 --preset paper
    PYTHONPATH=. python benchmarks/bench_bend_jam.py --load out/bend_jam.npz --steps 130 --repeats 7 --profile

``--save`` runs the scene to ``--until`` seconds and keeps the logs' state (centroid, angle,
velocity, omega) and the flow at every element. ``--load`` rebuilds the scene, puts the logs and
the flow back, and times ``--steps`` DEM steps (one coupled step's worth) ``--repeats`` times,
each from the same saved state (the normal forces follow from the overlaps, the tangential springs
start unloaded: the same work in every repeat and in every version of the code that can read the file). Medians; ``--profile`` adds the stages of
a step (bench_dem.profile) on the state reached.
"""

import argparse
import statistics
import time

import numpy as np

from machine import machine_line
from taichi_driftwood import runtime


def build(scene_name: str, preset: str | None, duration: float):
    from taichi_driftwood.build import build_simulation
    from taichi_driftwood.config import Scene, find_scene

    overrides = {"run": {"duration": duration}}
    if preset:
        overrides["numerics"] = {"preset": preset}
    scene = Scene.from_toml(find_scene(scene_name), overrides=overrides)
    return scene, build_simulation(scene)


def save(sim, path: str) -> None:
    logs = sim.logs
    state = logs.log_state()
    np.savez(path, centroid=state["centroid"], angle=state["angle"], velocity=state["velocity"],
             omega=state["omega"], flow_velocity=logs.flow_velocity.to_numpy(),
             flow_depth=logs.flow_depth.to_numpy(), time=sim.clock.time)


def restore(logs, frozen) -> None:
    logs.set_log_state(frozen["centroid"], frozen["angle"], frozen["velocity"], frozen["omega"])
    logs.set_flow(frozen["flow_velocity"], frozen["flow_depth"])


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("scene", nargs="?", default="bend")
    p.add_argument("--preset", default="paper")
    p.add_argument("--save", help="run to --until and write the frozen jam here (.npz)")
    p.add_argument("--until", type=float, default=170.0)
    p.add_argument("--load", help="time the DEM on this frozen jam (.npz)")
    p.add_argument("--steps", type=int, default=130, help="DEM steps per timed advance")
    p.add_argument("--repeats", type=int, default=7)
    p.add_argument("--profile", action="store_true")
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--skin-fraction", type=float, help="Verlet skin / smallest element diameter (default: the package's)")
    p.add_argument("--partial-relist-max", type=float,
                   help="DemParams.partial_relist_max (default: the package's; 0: every relist rebuilds every list)")
    p.add_argument("--relist-along", type=float,
                   help="DemParams.relist_along (default: the package's; 1: relist only the logs that moved skin/2)")
    args = p.parse_args()
    if (args.save is None) == (args.load is None):
        p.error("give one of --save and --load")

    runtime.init("cpu", "f64", args.threads)
    if args.skin_fraction is not None:
        from taichi_driftwood.logs import system
        system.SKIN_FRACTION = args.skin_fraction
    relisting = {name: value for name, value in (("partial_relist_max", args.partial_relist_max),
                                                 ("relist_along", args.relist_along)) if value is not None}
    if relisting:
        import functools
        from taichi_driftwood.build import params
        params.DemParams = functools.partial(params.DemParams, **relisting)
    print(machine_line("cpu", "f64", args.threads))
    scene, sim = build(args.scene, args.preset, args.until + 1.0)
    if args.save:
        sim.run(until=args.until)
        save(sim, args.save)
        print(f"saved the logs and their flow at t = {sim.clock.time:g} s to {args.save}")
        return

    logs = sim.logs
    frozen = dict(np.load(args.load))
    restore(logs, frozen)
    logs.advance(args.steps)          # compiles
    times = []
    for _ in range(args.repeats):
        restore(logs, frozen)
        before = logs.relist_counts()
        start = time.perf_counter()
        logs.advance(args.steps)
        times.append(time.perf_counter() - start)
    relists = {k: v - before[k] for k, v in logs.relist_counts().items()}
    rate = logs.n_elements * args.steps / statistics.median(times)
    contacts = 2 * logs.contact_count() / logs.n_elements
    print(f"relists in a run: {relists['full']} full, {relists['partial']} partial of "
          f"{relists['partial_elements']} elements in all")
    print(f"t = {float(frozen['time']):g} s, {logs.n_elements} elements, {contacts:.2f} contacts per element, "
          f"{args.steps} steps x {args.repeats}: {rate:.3e} element-steps/s "
          f"({1e9 / rate:.1f} ns per element-step; runs {min(times) * 1e3:.1f}-{max(times) * 1e3:.1f} ms)")
    if args.profile:
        from bench_dem import profile
        stages = profile(logs, args.steps, args.repeats)
        print("ns per element-step: " + " ".join(f"{k} {v:.1f}" for k, v in stages.items()))


if __name__ == "__main__":
    main()
