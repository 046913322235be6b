"""Hostile input and faults, as a user meets them: through the command line (in process, so that a
case costs milliseconds), each asserting one line naming the key or file, the allowed range where
there is one, and never a traceback."""

import copy
import sys

from taichi_driftwood.__main__ import main
from taichi_driftwood.config import find_scene
from taichi_driftwood.config.toml_text import dumps

if sys.version_info >= (3, 11):
    import tomllib
else:
    import tomli as tomllib

PIER = {"shape": "circle", "s": 250.0, "eta": 0.5, "diameter": 1.0}
FOREST = {"s_start": 300.0, "s_end": 400.0, "eta_from": 0.6, "eta_to": 1.0, "diameter": 0.3, "spacing": 2.0}
LOGS = {"count": 10, "lengths": [8.0, 10.0], "release": {"s_start": 20.0, "s_end": 120.0, "start": 1.0}}


def shipped(name="straight_uniform") -> dict:
    return tomllib.loads(find_scene(name).read_text())


def everything() -> dict:
    """The shipped straight channel with a pier, a forest patch and logs: every section a scene can have."""
    raw = shipped()
    raw.update(pier=[dict(PIER)], forest=[dict(FOREST)], logs=copy.deepcopy(LOGS))
    raw["initial"]["discharge"] = raw["boundary"]["xi_min"]["discharge"]
    return raw


def put(raw: dict, dotted: str, value) -> dict:
    """A copy of ``raw`` with the key at a dotted path (``pier.0.s`` for an array of tables) set."""
    raw = copy.deepcopy(raw)
    *parents, last = dotted.split(".")
    node = raw
    for p in parents:
        node = node[int(p)] if isinstance(node, list) else node.setdefault(p, {})
    node[last] = value
    return raw


class Cli:
    """``python -m taichi_driftwood ...`` in this process: (exit code, stdout, stderr lines)."""

    def __init__(self, capsys, tmp_path):
        self.capsys, self.tmp_path = capsys, tmp_path

    def __call__(self, *args):
        self.capsys.readouterr()
        code = main([str(a) for a in args])
        out, err = self.capsys.readouterr()
        return code, out, err.strip().splitlines()

    def scene(self, raw: dict, name="hostile.toml"):
        path = self.tmp_path / name
        path.write_text(dumps(raw))
        return path

    def check(self, raw: dict):
        return self("check", self.scene(raw))


def assert_one_line_error(code, err, *expected, exit_code=2):
    """Refused with ``exit_code`` and one line holding every ``expected`` substring, no traceback."""
    assert code == exit_code, err
    assert len(err) == 1 and err[0].startswith("error: "), err
    for text in expected:
        assert text in err[0], (text, err[0])
    assert "Traceback" not in err[0]
