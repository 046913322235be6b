"""demos/river_from_files.py writes a river that checks, whose grid is of good quality, and whose
validated scene reads back equal (the form the result file and the demo's reference run hold)."""

import importlib.util
from pathlib import Path

import numpy as np

from taichi_driftwood.build import validate
from taichi_driftwood.config import Scene
from taichi_driftwood.grid import grid_quality

DEMO = Path(__file__).resolve().parents[2] / "demos" / "river_from_files.py"


def demo():
    spec = importlib.util.spec_from_file_location("river_from_files", DEMO)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_demo_river_checks_and_its_validated_scene_reads_back(tmp_path, capsys):
    river = demo()
    assert river.main(["--out", str(tmp_path), "--files-only"]) == 0
    printed = capsys.readouterr().out
    assert "80 x 12 cells between the banks" in printed and "EPSG:32654" in printed
    scene = Scene.from_toml(tmp_path / "files" / "river.toml")
    site = validate(scene)
    quality = grid_quality(site.grid)
    assert quality.orthogonality_max_deg < 3.0 and quality.expansion_max < 1.1  # measured 1.6 deg, 1.07
    assert [pier.cell is not None for pier in site.piers] == [True, True]
    again = Scene.from_text(scene.to_toml_text())
    assert again == scene
    site_again = validate(again)
    assert np.array_equal(site_again.z_bed, site.z_bed) and site_again.origin == site.origin
    # the terrain: the bed falls down the reach with the slope, deepest at the centre of each section
    drop = site.z_bed[0].mean() - site.z_bed[-1].mean()
    assert abs(drop / (site.grid.length * river.SLOPE) - 1.0) < 0.05
    assert np.all(site.z_bed[:, site.grid.nj // 2] < site.z_bed[:, 0])
