"""Which logs of a forest run came near the trees, when, and for how long.

What you should see, for ``python -m taichi_driftwood.demo forest``: whether the logs reach the
forested bar at all, and whether those that do stay (a jam at the forest's head) or move on.

    python demos/logs_near_trees.py out/forest/forest.h5 [--scene forest]

A log is near the trees when its centroid lies within half its length and 1 m of a trunk, at a row of
/logs (every second).
"""

import argparse
import sys

import h5py
import numpy as np


def near_trees(path: str, scene_name: str) -> dict:
    from taichi_driftwood.build import validate
    from taichi_driftwood.config import Scene, find_scene
    site = validate(Scene.from_toml(find_scene(scene_name)))
    trees = np.concatenate([patch.trees for patch in site.forest])
    with h5py.File(path, "r") as f:
        centroid, time, length = f["logs/centroid"][:], f["logs/time"][:], f["logs/length"][:]
        released = f["logs/released"][:].astype(bool)
    gap = np.min(np.linalg.norm(centroid[:, :, None, :] - trees[None, None], axis=-1), axis=2)   # (rows, logs)
    near = (gap < 0.5 * length[None] + 1.0) & released
    ever = near.any(axis=0)
    first = time[np.argmax(near, axis=0)][ever]
    seconds = near.sum(axis=0)[ever] * (time[1] - time[0])
    return {"logs": len(length), "near": int(ever.sum()), "first": first, "seconds": seconds,
            "near_at_end": int(near[-1].sum())}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("result")
    p.add_argument("--scene", default="forest", help="the shipped scene the result ran")
    args = p.parse_args(argv)
    r = near_trees(args.result, args.scene)
    print(f"{r['near']} of {r['logs']} logs came near the trees", end="")
    if r["near"]:
        print(f", first between t = {r['first'].min():.0f} and {r['first'].max():.0f} s, and stayed "
              f"{r['seconds'].min():.0f}-{r['seconds'].max():.0f} s (median {np.median(r['seconds']):.0f} s); "
              f"{r['near_at_end']} are near them at the end")
    else:
        print()
    return 0


if __name__ == "__main__":
    sys.exit(main())
