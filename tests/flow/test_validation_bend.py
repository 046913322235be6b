"""Superelevation across a bend (r = 50 m, B = 5 m, Fr = 0.16) against U^2 B / (g r)."""

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parents[2] / "benchmarks"))
import convergence as cases  # noqa: E402  (the case set-ups shared with the convergence study)


def test_bend_superelevation():
    outcome = cases.bend_superelevation(4, 2)
    # the formula itself is good to O((B/r)^2): free vortex and uniform velocity differ by 0.2 %;
    # measured 0.1 % at 8 cells across (order 1); bound 2 % at 4 cells
    assert outcome.error < 0.02
