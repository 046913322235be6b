"""Structures in map coordinates: a rectangular pier's heading on the map, a tree patch as a polygon;
each lands as its channel-coordinate twin does on the analytic channel."""

import numpy as np
import pytest

from taichi_driftwood.build import validate
from taichi_driftwood.config import Scene, SceneError
from taichi_driftwood.site import pier_width_cell, tree_density_cell
from rivers import UTM, on_files, shipped

RECTANGLE = {"shape": "rectangle", "length": 4.0, "width": 1.5}
TREES = {"diameter": 0.3, "spacing": 2.0}
PATCH = {"s_start": 100.0, "s_end": 160.0, "eta_from": 0.2, "eta_to": 0.5}  # on the 500 m x 50 m channel


def turned(degrees):
    """The shipped straight channel turned ``degrees`` from +x, as a raw scene."""
    raw = shipped()
    raw["grid"]["heading_deg"] = degrees
    return raw


def test_a_pier_heading_on_the_map_is_its_angle_from_the_channel_plus_the_channels_heading():
    raw = turned(30.0)
    at = {"s": 250.0, "eta": 0.5}
    by_angle = validate(Scene.from_dict({**raw, "pier": [{**RECTANGLE, **at, "angle_deg": 15.0}]}))
    by_heading = validate(Scene.from_dict({**raw, "pier": [{**RECTANGLE, **at, "heading_deg": 45.0}]}))
    (a,), (b,) = by_angle.piers, by_heading.piers
    assert b.heading == pytest.approx(np.radians(45.0), abs=1e-12)
    assert a.heading == pytest.approx(b.heading, abs=1e-9) and a.skew == pytest.approx(b.skew, abs=1e-9)
    widths = pier_width_cell(by_angle.grid, by_angle.piers), pier_width_cell(by_heading.grid, by_heading.piers)
    d = 4.0 * np.sin(np.radians(15.0)) + 1.5 * np.cos(np.radians(15.0))  # the width facing the flow
    assert widths[0].sum() == pytest.approx(d, rel=1e-12)
    assert np.allclose(widths[0], widths[1], rtol=0, atol=1e-9)


def test_a_pier_cannot_have_both_an_angle_and_a_heading():
    raw = turned(0.0)
    with pytest.raises(SceneError, match=r"^pier\[1\]\.heading_deg = 10\.0: give angle_deg \(from the channel\) or "
                                         r"heading_deg \(on the map\), not both$"):
        Scene.from_dict({**raw, "pier": [{**RECTANGLE, "s": 250.0, "eta": 0.5, "angle_deg": 5.0, "heading_deg": 10.0}]})


def test_a_tree_polygon_in_map_coordinates_is_the_patch_along_the_channel(tmp_path):
    raw, analytic = on_files(tmp_path, UTM)
    grid = validate(analytic).grid  # along +x from (0, 0), 50 m wide: s = x, across = y + 25 m
    width = grid.length_xiface[0].sum()
    x0, x1 = PATCH["s_start"], PATCH["s_end"]
    y0, y1 = (PATCH["eta_from"] - 0.5) * width, (PATCH["eta_to"] - 0.5) * width
    polygon = [[x + UTM[0], y + UTM[1]] for x, y in ((x0, y0), (x1, y0), (x1, y1), (x0, y1))]
    on_map = validate(Scene.from_dict({**raw, "forest": [{**TREES, "polygon": polygon}]}, base_dir=tmp_path))
    along = validate(Scene.from_dict({**analytic.to_dict(), "forest": [{**TREES, **PATCH}]}))
    trees = on_map.forest[0].trees + on_map.origin - UTM
    assert trees.shape == along.forest[0].trees.shape and len(trees) == 30 * 7
    assert np.max(np.abs(trees - along.forest[0].trees)) < 1e-9
    density = tree_density_cell(on_map.grid, on_map.forest)
    assert np.array_equal(density, tree_density_cell(along.grid, along.forest))
    assert density.max() == pytest.approx(TREES["diameter"] / TREES["spacing"] ** 2)


@pytest.mark.parametrize("patch, message", [
    ({**TREES, **PATCH, "polygon": [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]},
     r"^forest\[1\]\.s_start = 100\.0: give the patch as s_start, s_end, eta_from, eta_to or as a polygon, not both$"),
    ({**TREES, "s_start": 100.0, "s_end": 160.0},
     r"^forest\[1\]\.eta_from: required: a patch needs s_start, s_end, eta_from and eta_to, or a polygon$"),
    ({**TREES, "polygon": [[0.0, 0.0], [1.0, 0.0]]}, r"^forest\[1\]\.polygon = .*: expected at least 3 items$"),
])
def test_a_patch_is_given_one_way(patch, message):
    with pytest.raises(SceneError, match=message):
        Scene.from_dict({**shipped(), "forest": [patch]})


def test_a_tree_polygon_over_the_bank_keeps_only_the_trunks_in_the_channel():
    raw = shipped()  # 50 m wide along +x: the left bank at y = 25 m
    polygon = [[100.0, 10.5], [120.0, 10.5], [120.0, 40.0], [100.0, 40.0]]
    site = validate(Scene.from_dict({**raw, "forest": [{**TREES, "polygon": polygon}]}))
    trees = site.forest[0].trees
    assert len(trees) == 10 * 7  # x = 101..119, y = 11.5..23.5 of the lattice 11.5..39.5
    assert np.all(trees[:, 1] < 25.0) and np.all(trees[:, 1] > 10.5)
