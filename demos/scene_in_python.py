"""A scene built in Python, not read from a file: a straight 300 m flume with two circular piers
and 20 logs of 9 m, run for two minutes.

What you should see: the logs drift with the 2.6 m/s current and some lodge across the 8 m gap
between the two piers (span ratio 9/8 > 1); the summary prints how many and the water-surface rise
upstream of them. Copy this file and edit SCENE: every key is documented in docs/scenes.md.

    python demos/scene_in_python.py --out out/flume
"""

import argparse
import sys
from pathlib import Path

SCENE = {
    "scene": {"name": "flume", "description": "straight flume, two piers, 20 logs of 9 m"},
    "grid": {"kind": "straight", "length": 300.0, "width": 24.0, "ds": 3.0, "nj": 12},
    "bed": {"slope": 0.005, "manning": 0.025},
    "boundary": {"xi_min": {"kind": "inflow_discharge", "discharge": 60.0},
                 "xi_max": {"kind": "normal_depth"}},
    "initial": {"kind": "uniform"},
    "pier": [{"shape": "circle", "s": 200.0, "eta": 1 / 3, "diameter": 1.0},
             {"shape": "circle", "s": 200.0, "eta": 2 / 3, "diameter": 1.0}],
    "logs": {"count": 20, "lengths": [9.0], "diameter": 0.2,
             "release": {"seed": 7, "s_start": 20.0, "s_end": 90.0, "eta_from": 0.15, "eta_to": 0.85, "start": 20.0}},
    "run": {"duration": 140.0},
    "output": {"snapshot_interval": 10.0},
}


def build():
    from taichi_driftwood.config import Scene
    return Scene.from_dict(SCENE)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--out", default="out/flume", help="output folder; a second run replaces its files")
    args = p.parse_args(argv)
    scene = build()
    from taichi_driftwood import runtime
    runtime.init("cpu", "f64")
    from taichi_driftwood.demo.driftwood import print_summary, run_demo
    print_summary(run_demo(scene, Path(args.out)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
