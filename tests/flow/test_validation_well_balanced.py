"""Lake at rest over the partly emerged Goutal bump stays at rest to round-off (well-balanced,
hydrostatic reconstruction), on the aligned and the rotated + perturbed grid, both orders."""

import pytest

from taichi_driftwood.validation import cases

ROUND_OFF = 1e-13  # [m, m/s]: a few ulps of the 0.15 m level accumulated over 50 steps


@pytest.mark.parametrize("order", [1, 2])
@pytest.mark.parametrize("grid_kind", ["aligned", "perturbed"])
def test_lake_at_rest_stays_at_rest(order, grid_kind):
    outcome = cases.lake_at_rest(25, order, grid_kind, steps=50)
    assert outcome.error < ROUND_OFF
    assert outcome.extra["dry_cells_wetted"] == 0  # the emerged crest stays dry
