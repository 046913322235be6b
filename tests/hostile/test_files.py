"""Hostile files, through ``check``: scene files that are no scene text, and the files a scene names
(grid, bed, roughness, initial state) that are missing, folders, empty or of another kind. One line
naming the file or the key, exit code 2, never a traceback."""

import os

import numpy as np
import pytest
from hostile_cli import assert_one_line_error, put, shipped

from taichi_driftwood.config.toml_text import dumps

SCENE_FILES = {  # name: (bytes of the scene file, expected substrings)
    "empty": (b"", ["required key missing"]),
    "only_comments": (b"# nothing here\n" * 3, ["required"]),
    "nul_bytes": (b"[scene]\x00name = 'x'\n", ["scene file", "TOML"]),
    "utf16": ("[scene]\nname = 'x'\n".encode("utf-16"), ["scene file", "not UTF-8 text"]),
    "duplicate_key": (b"[scene]\nname = 'a'\nname = 'b'\n", ["scene file", "TOML"]),
    "duplicate_table": (b"[scene]\nname = 'a'\n[scene]\nname = 'b'\n", ["scene file", "TOML"]),
    "a_table_where_a_number_goes": (dumps(put(shipped(), "run.duration", {"value": 3.0})).encode(),
                                    ["run.duration = {value = 3.0}: expected a number"]),
    "an_array_where_a_table_goes": (dumps(shipped()).replace("[run]\nduration = 120.0", "run = [1, 2]").encode(),
                                    ["run = [1, 2]"]),
    "infinity": (dumps(shipped()).replace("duration = 120.0", "duration = inf").encode(),
                 ["run.duration = inf: expected a finite number"]),
    "nan": (dumps(shipped()).replace("duration = 120.0", "duration = nan").encode(),
            ["run.duration = nan: expected a finite number"]),
}


@pytest.mark.parametrize("name", list(SCENE_FILES))
def test_a_scene_file_that_is_no_scene_is_one_line(cli, tmp_path, name):
    data, expected = SCENE_FILES[name]
    path = tmp_path / f"{name}.toml"
    path.write_bytes(data)
    code, _, err = cli("check", path)
    assert_one_line_error(code, err, *expected)


def test_a_scene_path_that_is_a_folder_is_one_line(cli, tmp_path):
    code, _, err = cli("check", tmp_path)
    assert_one_line_error(code, err, f"scene {str(tmp_path)!r}: no such file")


def test_a_scene_path_that_is_a_symlink_loop_is_one_line(cli, tmp_path):
    loop = tmp_path / "loop.toml"
    loop.symlink_to(loop)
    code, _, err = cli("check", loop)
    assert_one_line_error(code, err, f"scene {str(loop)!r}")


@pytest.mark.skipif(os.geteuid() == 0, reason="root reads any file")
def test_an_unreadable_scene_file_is_one_line(cli, tmp_path):
    path = cli.scene(shipped())
    path.chmod(0)
    code, _, err = cli("check", path)
    assert_one_line_error(code, err, "Permission denied")


def _named_file(kind: str, tmp_path, arrays: dict):
    """A file for one of a scene's file keys: missing, a folder, empty, or an .npz holding ``arrays``."""
    path = tmp_path / f"data_{kind}.npz"
    if kind == "folder":
        path.mkdir()
    elif kind == "empty":
        path.write_bytes(b"")
    elif kind == "text":
        path.write_text("1 2 3\n")
    elif kind == "wrong_array":
        np.savez(path, something_else=np.zeros((3, 3)))
    return path


FILE_KEYS = {  # key: the arrays a right file holds (here only named: every case below is a wrong file)
    "grid.file": ("x_node", "y_node"),
    "bed.file": ("z_bed",),
    "bed.manning_file": ("manning",),
    "initial.file": ("h", "u", "v"),
}


@pytest.mark.parametrize("kind", ["missing", "folder", "empty", "text", "wrong_array"])
@pytest.mark.parametrize("key", list(FILE_KEYS))
def test_a_named_file_that_is_wrong_is_one_line_naming_the_key(cli, tmp_path, key, kind):
    raw = shipped()
    if key == "grid.file":
        raw["grid"] = {"kind": "file"}
    if key == "initial.file":
        raw["initial"] = {"kind": "file"}
    if key == "bed.manning_file":
        del raw["bed"]["manning"]
    path = _named_file(kind, tmp_path, FILE_KEYS[key])
    code, _, err = cli.check(put(raw, key, str(path)))
    assert_one_line_error(code, err, key, path.name)
