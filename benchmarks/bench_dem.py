"""DEM throughput of the logs: element-steps per second, free-drifting and in a dense jam.

    python benchmarks/bench_dem.py --sizes 1e3 1e4 1e5 --loops serial parallel
    python benchmarks/bench_dem.py --sizes 5e3 --skins 0 0.02 0.05 0.1 --profile

Free drift: 4 m logs (20 elements of 0.2 m) on a sparse lattice in a 1 m/s current, no contacts.
Dense jam: the same logs side by side, 2 mm overlapping, pressed by a 1 m/s cross current against
a straight bank: about three contacts per element throughout. Medians over ``--repeats`` runs of
``--steps`` steps each, after one untimed run that compiles the kernels. ``--profile`` also times
the stages of a step one by one (each in its own serialized kernel, on the state reached), in ns per
element-step.
"""

import argparse
import math
import statistics
import time

import numpy as np

from taichi_driftwood import runtime

LOG_LENGTH = 4.0     # m
DIAMETER = 0.2       # m
CURRENT = 1.0        # m/s
JAM_SPACING = 0.198  # m between the axes of neighbouring logs in the jam: 2 mm overlap


def build(n_elements: int, scene: str, loop: str, skin: float | None = None):
    from taichi_driftwood.logs import DemParams, LogShape, LogSystem, Obstacles

    shape = LogShape(LOG_LENGTH, DIAMETER)
    n_logs = max(1, n_elements // int(round(LOG_LENGTH / DIAMETER)))
    columns = max(1, int(math.sqrt(n_logs)))
    rows = math.ceil(n_logs / columns)
    i, j = np.divmod(np.arange(n_logs), columns)
    if scene == "free":
        centroids = np.stack([j * (LOG_LENGTH + 1.0), i * 1.0], axis=1)
        obstacles, flow = None, [CURRENT, 0.0]
    else:
        centroids = np.stack([j * (LOG_LENGTH + DIAMETER / 2), DIAMETER / 2 + i * JAM_SPACING], axis=1)
        x = np.array([-1.0, columns * (LOG_LENGTH + DIAMETER) + 1.0])
        top = DIAMETER + rows * JAM_SPACING + 1.0
        obstacles = Obstacles(left_bank=np.stack([x, [0.0, 0.0]], axis=1), right_bank=np.stack([x, [top, top]], axis=1))
        flow = [0.0, -CURRENT]
    system = LogSystem([shape] * n_logs, centroids, np.zeros(n_logs), obstacles=obstacles,
                       params=DemParams(loop=loop, skin=skin))
    system.set_flow(flow)
    return system


def measure(system, steps: int, repeats: int) -> float:
    system.advance(steps)
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        system.advance(steps)
        times.append(time.perf_counter() - start)
    return system.n_elements * steps / statistics.median(times)


def profile(system, steps: int, repeats: int) -> dict[str, float]:
    """ns per element-step of each stage of LogSystem.step, each run ``steps`` times in one kernel
    (a relist: per element relisted; relist_stale: the partial relist of every 10th log, per element
    of those logs)."""
    import taichi as ti

    n = system.n_elements

    @ti.kernel
    def relist(k: ti.i32):
        ti.loop_config(serialize=True)
        for _ in range(k):
            system.relist_now[None] = 1
            system.hash.rebin(system.position, system.relist_now, system.element_retired)
            system.relist_half()

    stale_every = 10   # the partial relist: every 10th log stale

    @ti.kernel
    def relist_stale(k: ti.i32):
        ti.loop_config(serialize=True)
        for _ in range(k):
            for l in range(system.n_logs):
                if l % stale_every == 0:
                    system.stale[l] = ti.i8(1)
            system.relist_stale()
            for l in range(system.n_logs):
                system.stale[l] = ti.i8(0)

    @ti.kernel
    def obstacle_search(k: ti.i32):
        ti.loop_config(serialize=True)
        for _ in range(k):
            for i in range(n):
                if ti.static(system.obstacles.count > 0):
                    system.find_obstacle_contacts(i, 0, 1)

    @ti.kernel
    def forces(k: ti.i32):
        ti.loop_config(serialize=True)
        for _ in range(k):   # the serial loop's pair-once form, the logs that do not move alone
            system.element_forces(True)

    @ti.kernel
    def rigid(k: ti.i32):
        ti.loop_config(serialize=True)
        for _ in range(k):   # with the drag of the logs that move alone
            system.rigid_correction()

    @ti.kernel
    def alone(k: ti.i32):
        ti.loop_config(serialize=True)
        for _ in range(k):   # at every relist: the lone logs placed, then found again
            system.place_alone_logs(False)
            system.mark_alone()

    stages = {"relist": relist, "relist_stale": relist_stale, "obstacles": obstacle_search, "forces": forces,
              "rigid": rigid, "alone": alone}
    out = {}
    for name, kernel in stages.items():
        kernel(1)
        times = []
        for _ in range(repeats):
            ti.sync()
            start = time.perf_counter()
            kernel(steps)
            ti.sync()
            times.append(time.perf_counter() - start)
        out[name] = statistics.median(times) / (steps * n) * 1e9
    stale = sum(int(c) for l, c in enumerate(system.count.to_numpy()) if l % stale_every == 0)
    out["relist_stale"] *= n / stale   # per stale element
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=float, nargs="+", default=[1e3, 1e4, 1e5])
    parser.add_argument("--scenes", nargs="+", default=["free", "jam"], choices=["free", "jam"])
    parser.add_argument("--loops", nargs="+", default=["auto"], choices=["auto", "serial", "parallel"])
    parser.add_argument("--skins", type=float, nargs="+", default=[None], help="Verlet skin [m] (default: auto)")
    parser.add_argument("--profile", action="store_true", help="also time the stages of a step")
    parser.add_argument("--steps", type=int, default=100)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--arch", default="cpu")
    parser.add_argument("--precision", default="f64")
    parser.add_argument("--threads", type=int, default=None)
    args = parser.parse_args(argv)
    runtime.init(args.arch, args.precision, args.threads)
    print(f"{'elements':>9} {'scene':>5} {'loop':>8} {'skin':>6} {'contacts/elem':>13} {'listed/elem':>11} "
          f"{'element-steps/s':>16}")
    for size in args.sizes:
        for scene in args.scenes:
            for skin in args.skins:
                for loop in args.loops:
                    system = build(int(size), scene, loop, skin)
                    rate = measure(system, args.steps, args.repeats)
                    contacts = 2 * system.contact_count() / system.n_elements
                    listed = system.n_neighbours.to_numpy().mean()
                    used = "serial" if system.serial else "parallel"
                    line = (f"{system.n_elements:>9} {scene:>5} {used:>8} {system.skin:>6.3f} {contacts:>13.2f} "
                            f"{listed:>11.2f} {rate:>16.3e}")
                    if args.profile:
                        stages = profile(system, args.steps, args.repeats)
                        line += "  ns/element-step: " + " ".join(f"{k} {v:.0f}" for k, v in stages.items())
                    print(line, flush=True)


if __name__ == "__main__":
    main()
