"""How far apart the flood's logs lie (issue 26): the gap from each log's surface to its nearest
neighbour's, for N logs placed at random over the whole flood reach as ``bench_flood.py --release
reach`` places them, against the distance multi-rate stepping needs a log to be clear by.

    PYTHONPATH=. python benchmarks/flood_gaps.py --count 10000

A log drifts over a coupled step only when its capsule is more than 2 rho from every other log's
(logs/multirate.py), rho = (1 + margin) s H; this prints the quantiles of the nearest gap and the
share of the logs clear by each distance, so they can be read against 2 rho of a flood step.
"""

from __future__ import annotations

import argparse
import sys

import numpy as np
from scipy.spatial import cKDTree

from bench_flood import flood_raw
from machine import machine_line

DISTANCES = (0.1, 0.2, 0.5, 1.0, 2.0, 3.0)  # [m]


def nearest_gaps(centroid: np.ndarray, angle: np.ndarray, lengths: np.ndarray, diameter: float) -> np.ndarray:
    """(n,) the surface gap [m] from each log (a capsule: its axis, widened by the radius) to its nearest."""
    from taichi_driftwood.logs.multirate import segment_gap_host
    half = (0.5 * (lengths - diameter))[:, None] * np.stack([np.cos(angle), np.sin(angle)], axis=1)
    p, q = centroid - half, centroid + half
    gap = np.full(len(centroid), np.inf)
    for i, j in cKDTree(centroid).query_pairs(float(lengths.max()) + max(DISTANCES), output_type="ndarray"):
        g = segment_gap_host(p[i], q[i], p[j], q[j]) - diameter
        gap[i], gap[j] = min(gap[i], g), min(gap[j], g)
    return gap


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--count", type=int, default=10000)
    args = p.parse_args(argv)
    from taichi_driftwood.build import validate
    from taichi_driftwood.config import Scene
    from taichi_driftwood.site import log_lengths
    print(machine_line("cpu", "f64", None), flush=True)
    scene = Scene.from_dict(flood_raw(args.count, 25, "auto", False, lattice=False))
    site = validate(scene)
    gap = nearest_gaps(site.release.centroid, site.release.angle, log_lengths(scene.logs), scene.logs.diameter)
    q = np.percentile(gap, [10, 25, 50, 75, 90])
    print(f"{args.count} logs over the reach: nearest surface gap 10/25/50/75/90 %: "
          + " / ".join(f"{x:.2f}" for x in q) + " m")
    print("share of the logs clear by: " + ", ".join(f"{d:g} m {np.mean(gap > d):.2f}" for d in DISTANCES))
    return 0


if __name__ == "__main__":
    sys.exit(main())
