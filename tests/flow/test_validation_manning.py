"""Uniform flow with Manning friction in a sloping straight channel (S = 1e-3, n = 0.03, q = 1 m2/s)
reaches the normal depth h_n = 0.969 m from a still start at half that depth."""

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parents[2] / "benchmarks"))
import convergence as cases  # noqa: E402  (the case set-ups shared with the convergence study)


@pytest.mark.parametrize("grid_kind", ["aligned", "perturbed"])
def test_uniform_flow_has_the_normal_depth(grid_kind):
    outcome = cases.manning_uniform(25, 2, grid_kind)
    # measured at n = 50: L1 = 6.6e-4 m (0.07 % of h_n); bound 0.2 % of h_n at n = 25
    h_n = cases.exact.normal_depth_wide(1.0, 1e-3, 0.03)
    assert outcome.error < 2e-3 * h_n
    assert outcome.extra["imbalance"] < 1e-6
