"""Superelevation across a bend (r = 50 m, B = 5 m, Fr = 0.16) against U^2 B / (g r).

What the bound guards at order 2 is the slip-wall ghost, which extrapolates the level (docs/flow.md,
"Second-order boundary faces and walls"): a mirror-image ghost makes every wall cell a level extremum
whose limited slope is zero, the wall cells lag by a quarter of the level change per cell, and the
rise comes out 17 % high at 4 cells across (7.5 % at 8). The formula is not the limit (U^2 B/(g r) and
the free vortex differ by O((B/r)^2) = 0.1 % here), nor are the metric and curvature terms (the
interior cells match the free-vortex profile to 0.01 mm). Measured at order 2: 0.66 % (4 across),
0.49 % (8 across), and against the free vortex 0.54 %, 0.27 %.
"""

from taichi_driftwood.validation import cases


def test_bend_superelevation():
    outcome = cases.bend_superelevation(4, 2)
    assert outcome.error < 0.01  # 1.5 x the measured 0.66 %
    assert outcome.extra["vs free vortex"] < 0.01  # measured 0.54 %
