"""Where the caught logs lie at the end of a run: for each catcher (pier k, the forest), how many logs
it holds and their centroids' distance down the centreline s and fraction across the channel.

What you should see, for ``python -m taichi_driftwood.demo forest`` (the forest spans s = 172-268 m,
the piers stand at s = 278.5 m): whether the forest's catches jam at its head (small s) or lie on its
last trunks beside the piers. A log's s is that of the cell centre nearest its centroid.

    python demos/where_logs_lodged.py out/forest/forest.h5
"""

import argparse
import sys

import h5py
import numpy as np


def lodged(path: str) -> dict[str, np.ndarray]:
    """{catcher label: (n, 2) array of (s [m], fraction across) of the logs it holds at the last row}."""
    from taichi_driftwood.build import validate
    from taichi_driftwood.config import Scene
    with h5py.File(path, "r") as f:
        scene = Scene.from_text(f.attrs["scene"])
        logs = f["logs"]
        labels = [c.decode() for c in logs.attrs["catchers"]]
        caught_by, centroid = logs["caught_by"][-1], logs["centroid"][-1]
    grid = validate(scene).grid
    cells = np.stack([grid.x_cell.ravel(), grid.y_cell.ravel()], axis=1)
    nearest = np.argmin(np.linalg.norm(cells[None, :, :] - centroid[:, None, :], axis=2), axis=1)
    i, j = np.unravel_index(nearest, grid.shape)
    where = np.stack([grid.s_cell[i], grid.eta_fraction_cell[i, j]], axis=1)
    return {label: where[caught_by == k] for k, label in enumerate(labels)}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("result", help="a result file OUT/<name>.h5 of a scene with logs")
    args = p.parse_args(argv)
    for label, where in lodged(args.result).items():
        if len(where):
            s = where[:, 0]
            print(f"{label}: {len(where)} logs, s = {s.min():.0f}-{s.max():.0f} m (median {np.median(s):.0f} m), "
                  f"across {where[:, 1].min():.2f}-{where[:, 1].max():.2f}")
        else:
            print(f"{label}: 0 logs")
    return 0


if __name__ == "__main__":
    sys.exit(main())
