"""Volume balance in f32 and f64: precision is per process, so each runs in a subprocess.

The relative error |V(t) - V(0) - sum of boundary totals| / V(0) after a run with inflow, normal-depth
outflow, wetting and a bed, is reported (docs/flow.md records the numbers) and bounded.
"""

import json
import subprocess
import sys
import textwrap

import pytest

SCRIPT = textwrap.dedent("""
    import json, numpy as np
    from taichi_driftwood import runtime
    runtime.init(arch="cpu", precision="{precision}", threads=2)
    from taichi_driftwood.flow import BoundarySpec, FlowParams, FlowSolver, initial
    from taichi_driftwood.grid import perturbed, sloping_bed, straight
    grid = perturbed(straight(40.0, 8.0, 20, 8), 0.1)
    z = sloping_bed(grid, 0.005)
    solver = FlowSolver(grid, z, 0.03, FlowParams(order={order}),
                        {{"xi_min": BoundarySpec.inflow(4.0), "xi_max": BoundarySpec.normal_depth(0.005)}})
    solver.set_state(*initial.still_water(grid, z, 0.3))
    v0 = solver.volume()
    for _ in range(300):
        solver.step(solver.stable_dt())
    gained = sum(solver.boundary_volume_total().values()) + solver.clipped_volume
    print(json.dumps({{"relative_error": abs(solver.volume() - v0 - gained) / v0, "clipped": solver.clipped_volume}}))
""")


def volume_balance_error(precision: str, order: int = 2) -> dict:
    out = subprocess.run([sys.executable, "-c", SCRIPT.format(precision=precision, order=order)],
                         check=True, capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


@pytest.mark.parametrize("precision, bound", [("f64", 1e-13), ("f32", 1e-4)])
def test_volume_balance_error_by_precision(precision, bound):
    result = volume_balance_error(precision)
    print(f"{precision}: relative volume balance error {result['relative_error']:.3e}")
    assert result["relative_error"] < bound and result["clipped"] == 0.0


if __name__ == "__main__":
    for p in ("f64", "f32"):
        print(p, volume_balance_error(p))
