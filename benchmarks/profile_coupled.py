"""Where the wall time of a coupled run goes: DEM substeps, flow steps, coupling, guards, output.

    PYTHONPATH=. python benchmarks/profile_coupled.py bend --until 160 --window 20 --threads 2

Runs the scene (with its result file and checkpoints, as ``run`` does) to ``--until`` seconds,
then times ``--window`` more simulated seconds with every stage wrapped in a timer that
synchronises Taichi first (``ti.sync``), so each kernel's time lands in its stage.
Prints seconds and shares per stage and the DEM throughput (element-steps per second).
"""

import argparse
import collections
import functools
import tempfile
import time

import taichi as ti

from machine import machine_line
from taichi_driftwood import runtime


def timed(totals, name, func):
    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        ti.sync()
        start = time.perf_counter()
        try:
            return func(*args, **kwargs)
        finally:
            ti.sync()
            totals[name] += time.perf_counter() - start
    return wrapper


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("scene", nargs="?", default="bend")
    p.add_argument("--until", type=float, default=200.0, help="simulated time reached before the window [s]")
    p.add_argument("--window", type=float, default=20.0, help="simulated seconds profiled")
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--preset", help="[numerics] preset (default: the scene's)")
    args = p.parse_args()

    from taichi_driftwood.config import Scene, find_scene
    overrides = {"run": {"duration": args.until + args.window}}
    if args.preset:
        overrides["numerics"] = {"preset": args.preset}
    scene = Scene.from_toml(find_scene(args.scene), overrides=overrides)
    runtime.init("cpu", scene.runtime.precision, args.threads)
    from taichi_driftwood.build import add_output, build_simulation
    print(machine_line("cpu", scene.runtime.precision, args.threads))

    out = tempfile.mkdtemp(prefix="profile_coupled_")
    sim = build_simulation(scene)
    result = add_output(sim, out)
    start = time.perf_counter()
    sim.run(until=args.until)
    print(f"reached t = {sim.clock.time:g} s in {time.perf_counter() - start:.1f} s wall")

    totals = collections.Counter()
    coupling, logs, flow = sim.coupling, sim.logs, sim.flow
    coupling.sample_flow_at_elements = timed(totals, "coupling: locate + interpolate", coupling.sample_flow_at_elements)
    coupling.hand_reaction_to_flow = timed(totals, "coupling: reaction scatter", coupling.hand_reaction_to_flow)
    logs.reset_drag_impulse = timed(totals, "coupling: reset impulses", logs.reset_drag_impulse)
    logs.advance = timed(totals, "DEM substeps (contacts, drag, rigid correction)", logs.advance)
    flow.step = timed(totals, "flow step", flow.step)
    flow.stable_dt = timed(totals, "flow CFL step", flow.stable_dt)
    for group in (sim.callbacks, sim.output_writers):
        for name, c in group.items():
            c.func = timed(totals, f"callback/writer: {name}", c.func)
    steps0, dem0 = sim.clock.iteration, logs.steps
    ti.sync()
    start = time.perf_counter()
    sim.run(until=args.until + args.window)
    ti.sync()
    wall = time.perf_counter() - start
    result.close()
    steps, dem_steps = sim.clock.iteration - steps0, logs.steps - dem0
    print(f"\nwindow t = {args.until:g} .. {sim.clock.time:g} s: {wall:.2f} s wall, {steps} flow steps, "
          f"{dem_steps} DEM steps of {logs.n_elements} elements "
          f"({dem_steps * logs.n_elements / max(totals['DEM substeps (contacts, drag, rigid correction)'], 1e-12):.3g} "
          f"element-steps/s in the DEM stage), {wall / args.window:.3f} s wall per simulated s")
    print(f"{'stage':52s} {'s':>8s} {'share':>7s}")
    for name, seconds in totals.most_common():
        print(f"{name:52s} {seconds:8.3f} {seconds / wall:7.1%}")
    rest = wall - sum(totals.values())
    print(f"{'(the rest: Python stepping, schedules)':52s} {rest:8.3f} {rest / wall:7.1%}")


if __name__ == "__main__":
    main()
