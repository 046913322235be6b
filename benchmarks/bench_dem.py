"""DEM throughput of the logs: element-steps per second, free-drifting and in a dense jam.

    python benchmarks/bench_dem.py --sizes 1e3 1e4 1e5 --loops serial parallel

Free drift: 4 m logs (20 elements of 0.2 m) on a sparse lattice in a 1 m/s current, no contacts.
Dense jam: the same logs side by side, 2 mm overlapping, pressed by a 1 m/s cross current against
a straight bank: about three contacts per element throughout. Medians over ``--repeats`` runs of
``--steps`` steps each, after one untimed run that compiles the kernels.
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


def build(n_elements: int, scene: str, loop: str):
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
                       params=DemParams(loop=loop))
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


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=float, nargs="+", default=[1e3, 1e4, 1e5])
    parser.add_argument("--scenes", nargs="+", default=["free", "jam"], choices=["free", "jam"])
    parser.add_argument("--loops", nargs="+", default=["auto"], choices=["auto", "serial", "parallel"])
    parser.add_argument("--steps", type=int, default=100)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--arch", default="cpu")
    parser.add_argument("--precision", default="f64")
    parser.add_argument("--threads", type=int, default=None)
    args = parser.parse_args(argv)
    runtime.init(args.arch, args.precision, args.threads)
    print(f"{'elements':>9} {'scene':>5} {'loop':>8} {'contacts/elem':>13} {'element-steps/s':>16}")
    for size in args.sizes:
        for scene in args.scenes:
            for loop in args.loops:
                system = build(int(size), scene, loop)
                rate = measure(system, args.steps, args.repeats)
                contacts = 2 * system.contact_count() / system.n_elements
                used = "serial" if system.serial else "parallel"
                print(f"{system.n_elements:>9} {scene:>5} {used:>8} {contacts:>13.2f} {rate:>16.3e}", flush=True)


if __name__ == "__main__":
    main()
