"""Scenes: TOML <-> validated sections round trip; the shipped scenes are valid."""

import dataclasses
import sys

import pytest

from taichi_driftwood.config import SCENES_DIR, Scene, SceneError, find_scene
from taichi_driftwood.config.spec import section_keys
from taichi_driftwood.flow.boundaries import BoundaryKind
from taichi_driftwood.config.sections import BoundaryConfig

if sys.version_info >= (3, 11):
    import tomllib
else:
    import tomli as tomllib

SHIPPED = sorted(p.stem for p in SCENES_DIR.glob("*.toml"))


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_scene_round_trips_through_toml_and_dict(name):
    path = find_scene(name)
    scene = Scene.from_toml(path)
    assert scene.name == name
    again = Scene.from_text(scene.to_toml_text())
    assert again == scene
    raw = tomllib.loads(path.read_text())
    assert Scene.from_dict(raw) == scene
    assert scene.source_text == path.read_text()


def test_defaults_are_filled_and_written_out():
    scene = Scene.from_toml(find_scene("straight_uniform"))
    assert scene.boundary.eta_min.kind == "wall" and scene.boundary.eta_max.kind == "wall"
    assert scene.grid.heading_deg == 0.0  # the kind's default
    assert scene.logs is None and not scene.has_logs
    assert scene.output.diagnostics_interval == scene.output.snapshot_interval
    text = scene.to_toml_text()
    assert "[boundary.eta_min]" in text and 'limiter = "minmod"' in text


def test_overrides_replace_keys_before_validation():
    scene = Scene.from_toml(find_scene("straight_uniform"), overrides={"run": {"duration": 7.0}})
    assert scene.run.duration == 7.0
    with pytest.raises(SceneError, match=r"^run.duration = -1.0: out of range"):
        Scene.from_toml(find_scene("straight_uniform"), overrides={"run": {"duration": -1.0}})


def test_scene_name_defaults_to_the_file_stem(tmp_path):
    text = find_scene("straight_uniform").read_text().replace('name = "straight_uniform"', "")
    path = tmp_path / "my_river.toml"
    path.write_text(text)
    assert Scene.from_toml(path).name == "my_river"


def test_boundary_kinds_match_the_solver():
    assert set(BoundaryConfig.KINDS) == {k.value for k in BoundaryKind}


def test_every_key_is_documented():
    from taichi_driftwood.config import sections
    classes = [c for c in vars(sections).values() if dataclasses.is_dataclass(c)] + [Scene]
    for cls in classes:
        for f in section_keys(cls):
            assert f.metadata["doc"].strip(), f"{cls.__name__}.{f.name} has no doc"


def test_scenes_reference_in_docs_is_current():
    from pathlib import Path
    from taichi_driftwood.config.docs import reference_markdown
    doc = (Path(__file__).resolve().parents[2] / "docs" / "scenes.md").read_text()
    assert reference_markdown() in doc, "docs/scenes.md is stale: run python -m taichi_driftwood.config.docs"
