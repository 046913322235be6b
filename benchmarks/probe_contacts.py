"""Contact stiffness against overlap in a jam (issue 5/6): run a shipped scene with the paper's springs
times FACTOR (dashpots times sqrt(FACTOR), the same restitution) and report the largest element
overlap, the overlap in the settled jam, the accumulation ratio and the catch per catcher.

    PYTHONPATH=. python benchmarks/probe_contacts.py forest 4 200            # dt = 5e-4 / sqrt(4)
    PYTHONPATH=. python benchmarks/probe_contacts.py forest 4 200 5e-4       # dt given

Prints one JSON line. dt defaults to the paper's 5e-4 s divided by sqrt(FACTOR) (the step matched
to the contact time). The probe runs with dem.overlap_limit raised so that the paper's springs are
measured rather than stopped by the guard.
"""

import json
import sys
import time

import numpy as np

from taichi_driftwood import runtime
from taichi_driftwood.config import Scene, find_scene

PAPER = {"k_n": 5.0e5, "k_s": 1.5e5, "eta_n": 2.0e3, "eta_s": 6.0e2}


def main(argv):
    scene_name, factor, duration = argv[0], float(argv[1]), float(argv[2])
    dt = float(argv[3]) if len(argv) > 3 else 5e-4 / factor ** 0.5
    runtime.init("cpu", "f64", 1)
    from taichi_driftwood.build import build_simulation
    dem = {"k_n": PAPER["k_n"] * factor, "k_s": PAPER["k_s"] * factor, "eta_n": PAPER["eta_n"] * factor ** 0.5,
           "eta_s": PAPER["eta_s"] * factor ** 0.5, "dt": dt, "overlap_limit": 100.0}
    scene = Scene.from_toml(find_scene(scene_name), overrides={"run": {"duration": duration}, "dem": dem})
    sim = build_simulation(scene)
    start = time.perf_counter()
    sim.run(until=duration)
    h = sim.callbacks["logs"].func.history
    overlap = np.array(h.max_overlap)
    print(json.dumps({"scene": scene_name, "factor": factor, "dt": dt, "wall_s": time.perf_counter() - start,
                      "max_overlap_m": float(overlap.max()), "t_of_max_s": float(np.array(h.time)[overlap.argmax()]),
                      "settled_overlap_m": float(overlap[-10:].max()), "ratio": h.ratio[-1],
                      "caught": [int(c) for c in h.caught_per_catcher[-1]],
                      "lost_elements_max": int(max(h.lost_elements))}))


if __name__ == "__main__":
    main(sys.argv[1:])
