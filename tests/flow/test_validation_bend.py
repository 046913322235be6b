"""Superelevation across a bend (r = 50 m, B = 5 m, Fr = 0.16) against U^2 B / (g r).

The first version failed at order 2 (rise 17 % high at 4 cells across, 7.5 % at 8: first-order
convergence). Not the formula (U^2 B/(g r) and the free vortex differ by O((B/r)^2) = 0.1 % here), not
the start-up (order 1 was within 0.8 % on the same run), not the metric or curvature terms (the
interior cells matched the free-vortex profile to 0.01 mm): the wall cells were off by a quarter of the
level change per cell, because the slip-wall ghost was the mirror image of the wall cell, which makes
every wall cell a level extremum whose limited slope is zero. The wall ghost now extrapolates the level
(docs/flow.md); measured at order 2: 0.66 % (4 across), 0.49 % (8 across), and against the free vortex
0.54 %, 0.27 %.
"""

from taichi_driftwood.validation import cases


def test_bend_superelevation():
    outcome = cases.bend_superelevation(4, 2)
    assert outcome.error < 0.01  # 1.5 x the measured 0.66 %
    assert outcome.extra["vs free vortex"] < 0.01  # measured 0.54 %
