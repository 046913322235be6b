"""What README.md and docs/scenes.md tell a new user to type, and what they list, is true."""

import os
import re
import subprocess
import sys
from pathlib import Path

from taichi_driftwood.config.scene import SCENES_DIR

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()


def blocks(text: str, language: str) -> list[str]:
    return re.findall(rf"```{language}\n(.*?)```", text, flags=re.S)


def test_the_set_up_commands_make_a_virtual_environment_first():
    setup = README.split("## Set-up on a fresh machine")[1].split("\n## ")[0]
    assert [b.strip() for b in blocks(setup, "bash")] == [
        "python3 -m venv .venv && . .venv/bin/activate && pip install . && python -m taichi_driftwood.demo bend",
        "python3 -m venv .venv && . .venv/bin/activate && pip install '.[test]' && python -m pytest"]


def test_the_python_snippet_runs_from_any_folder(tmp_path):
    """Run in an empty folder, 2 s of its scene instead of the whole run."""
    (snippet,) = blocks(README, "python")
    assert "until=scene.run.duration" in snippet
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    done = subprocess.run([sys.executable, "-c", snippet.replace("until=scene.run.duration", "until=2.0")],
                          cwd=tmp_path, capture_output=True, text=True, env=env, timeout=300)
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "results" / "straight_uniform.h5").is_file()


def test_every_shipped_scene_is_in_the_scenes_table():
    table = (ROOT / "docs" / "scenes.md").read_text().split("Shipped scenes")[1].split("\n\n")[1]
    listed = re.findall(r"^\| `(\w+)` \|", table, flags=re.M)
    assert sorted(listed) == sorted(p.stem for p in SCENES_DIR.glob("*.toml"))
