"""The command line, run as a user runs it: in a subprocess, on a shipped scene."""

import os
import re
import signal
import subprocess
import sys
import time
from importlib import metadata
from pathlib import Path

import h5py
import numpy as np

from taichi_driftwood import __version__
from taichi_driftwood.__main__ import parser
from taichi_driftwood.config import Scene, find_scene
from taichi_driftwood.output.hdf5 import STATUS, read_snapshots

ROOT = Path(__file__).resolve().parents[1]
SCENE = "straight_uniform"


def cli(*args, extra_env=None, **kwargs):
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]),
           **(extra_env or {})}
    return subprocess.run([sys.executable, "-m", "taichi_driftwood", *args], capture_output=True, text=True, env=env,
                          timeout=300, **kwargs)


def popen(*args):
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    return subprocess.Popen([sys.executable, "-m", "taichi_driftwood", *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, env=env)


def test_help_keeps_taichis_banner_off_stdout():
    done = cli("--help")
    assert done.returncode == 0 and "[Taichi]" not in done.stdout and "usage:" in done.stdout


def test_a_library_import_keeps_taichis_banner():
    env = {k: v for k, v in os.environ.items() if k != "ENABLE_TAICHI_HEADER_PRINT"}
    done = subprocess.run([sys.executable, "-c", "import taichi_driftwood.build"], capture_output=True, text=True,
                          env={**env, "PYTHONPATH": str(ROOT)}, timeout=120)
    assert done.returncode == 0 and done.stdout.startswith("[Taichi] version"), done.stderr


def test_version():
    done = cli("--version")
    assert done.returncode == 0, done.stderr
    assert done.stdout == f"taichi_driftwood {__version__} (taichi {metadata.version('taichi')})\n"


def test_the_help_names_the_command_as_it_was_invoked(monkeypatch):
    done = cli("--help")
    assert done.returncode == 0 and done.stdout.startswith("usage: python -m taichi_driftwood [-h]")
    monkeypatch.setattr(sys, "argv", [str(Path("venv", "bin", "taichi-driftwood"))])
    assert parser().prog == "taichi-driftwood"
    script = Path(sys.executable).with_name("taichi-driftwood")  # the console script, where installed
    if script.is_file():
        done = subprocess.run([str(script), "run", "--help"], capture_output=True, text=True, timeout=120)
        assert done.returncode == 0 and done.stdout.startswith("usage: taichi-driftwood run [-h]"), done.stderr


def test_run_writes_the_expected_snapshots(tmp_path):
    duration = 20.0
    scene = Scene.from_toml(find_scene(SCENE), overrides={"run": {"duration": duration}})
    done = cli("run", SCENE, "--out", str(tmp_path), "--duration", str(duration), "--threads", "2")
    assert done.returncode == 0, done.stderr
    assert "Traceback" not in done.stderr
    snaps = read_snapshots(tmp_path / f"{SCENE}.h5")
    assert len(snaps["time"]) == int(duration / scene.output.snapshot_interval) + 1
    assert (tmp_path / f"{SCENE}.xdmf").is_file()
    with h5py.File(tmp_path / f"{SCENE}.h5", "r") as f:
        assert f["run_status"][0] == STATUS["finished"]
        assert f.attrs["arch"] == "cpu" and f.attrs["precision"] == "f64"
    assert f"{len(snaps['time'])} snapshots" in done.stdout
    assert "[Taichi]" not in done.stdout  # Taichi's banner and start-up line: ours on stderr says what ran
    taichi = metadata.version("taichi")
    assert done.stderr.splitlines()[0] == f"taichi_driftwood {__version__} with taichi {taichi} on cpu, f64, 2 threads"
    progress = [line for line in done.stderr.splitlines() if line.startswith(f"{SCENE}: t = ")]  # not a terminal
    assert len(progress) == 10 and progress[-1].startswith(f"{SCENE}: t = 20 / 20 s, step "), done.stderr

    again = cli("run", SCENE, "--out", str(tmp_path), "--duration", str(duration))
    assert again.returncode == 2
    assert again.stderr.strip().splitlines() == [
        f"error: output file {str(tmp_path / (SCENE + '.h5'))!r} exists; pass --overwrite (overwrite=True) to replace it"]


def test_bad_scene_gives_one_line_and_exit_code_2(tmp_path):
    text = find_scene(SCENE).read_text().replace("width = 50.0", "widht = 50.0")
    (tmp_path / "bad.toml").write_text(text)
    done = cli("run", str(tmp_path / "bad.toml"), "--out", str(tmp_path))
    assert done.returncode == 2
    assert done.stderr.strip().splitlines() == ['error: grid.widht = 50.0: unknown key; did you mean "width"?']
    assert not list(tmp_path.glob("*.h5"))


def test_an_f32_run_of_a_log_scene_compiles_without_narrowing_warnings(tmp_path):
    """``--precision f32`` on the bend with a few logs: every real field is filled from arrays of the
    field's type, so no kernel (ours, or Taichi's own copy kernels) narrows f64 to f32 and Taichi
    prints no "may lose precision" warning. An empty offline cache makes every kernel compile."""
    text = find_scene("bend").read_text()
    for old, new in (("count = 100", "count = 4"), ("start = 60.0", "start = 1.0"), ("duration = 300.0", "duration = 2.0")):
        assert old in text
        text = text.replace(old, new)
    (tmp_path / "few_logs.toml").write_text(text)
    done = cli("run", str(tmp_path / "few_logs.toml"), "--precision", "f32", "--preset", "fast", "--threads", "1",
               "--out", str(tmp_path / "out"), "--quiet", extra_env={"TI_OFFLINE_CACHE_FILE_PATH": str(tmp_path / "cache")})
    assert done.returncode == 0, done.stderr
    assert "may lose precision" not in done.stderr, done.stderr[:2000]
    with h5py.File(tmp_path / "out" / "bend.h5", "r") as f:   # named after scene.name
        assert f.attrs["precision"] == "f32" and f["run_status"][0] == STATUS["finished"]


def test_check_and_unknown_scene():
    assert cli("check", SCENE).returncode == 0
    done = cli("check", "no_such_scene")
    assert done.returncode == 2 and "no such file, nor a shipped scene" in done.stderr and "Traceback" not in done.stderr


def test_sigkill_mid_run_leaves_a_file_with_every_snapshot_written(tmp_path):
    """Kill -9 during a long run: the file opens and holds every snapshot flushed before the kill."""
    proc = popen("run", SCENE, "--out", str(tmp_path), "--duration", "5e4", "--quiet", "--threads", "2")  # 5,001 snaps
    xdmf = tmp_path / f"{SCENE}.xdmf"
    seen = 0
    deadline = time.monotonic() + 240
    try:
        while seen < 4 and time.monotonic() < deadline and proc.poll() is None:
            time.sleep(0.05)
            if xdmf.is_file():  # rewritten after each flushed snapshot
                seen = len(re.findall(r'<Grid Name="snapshot_', xdmf.read_text()))
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    assert seen >= 4, proc.stderr.read().decode()
    snaps = read_snapshots(tmp_path / f"{SCENE}.h5")
    n = len(snaps["time"])
    assert n >= seen
    interval = Scene.from_toml(find_scene(SCENE)).output.snapshot_interval
    assert np.array_equal(snaps["time"], interval * np.arange(n))
    assert np.all(np.isfinite(snaps["h"])) and np.all(snaps["h"][:, :, :] > 0)
    with h5py.File(tmp_path / f"{SCENE}.h5", "r") as f:
        assert f["run_status"][0] == STATUS["running"]  # killed: never marked finished


def test_ctrl_c_writes_a_checkpoint_and_restart_gives_the_uninterrupted_result(tmp_path):
    """Ctrl-C: the step in progress finishes, a checkpoint is written, exit 130; ``run --restart``
    then finishes the run, and the result file is bitwise the one of a run never interrupted."""
    from test_checkpoint import SCENE as RIVER
    scene_file = tmp_path / "river.toml"
    scene_file.write_text(RIVER.replace("duration = 14.0", "duration = 120.0"))
    name = "restart_river"
    whole = cli("run", str(scene_file), "--out", str(tmp_path / "whole"), "--quiet", "--threads", "2")
    assert whole.returncode == 0, whole.stderr

    out = tmp_path / "stopped"
    proc = popen("run", str(scene_file), "--out", str(out), "--quiet", "--threads", "2")
    xdmf, seen, deadline = out / f"{name}.xdmf", 0, time.monotonic() + 240
    while seen < 4 and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.02)
        if xdmf.is_file():
            seen = len(re.findall(r'<Grid Name="snapshot_', xdmf.read_text()))
    proc.send_signal(signal.SIGINT)
    stderr = proc.communicate(timeout=120)[1].decode()
    assert proc.returncode == 130, stderr
    checkpoint = out / f"{name}.checkpoint.h5"
    assert f"add --restart {checkpoint}" in stderr and "Traceback" not in stderr
    with h5py.File(out / f"{name}.h5", "r") as f:
        assert f["run_status"][0] == STATUS["interrupted"]
        stopped_at = f["snapshots/time"][-1]
    assert stopped_at < 120.0

    resumed = cli("run", str(scene_file), "--out", str(out), "--quiet", "--threads", "2", "--restart", str(checkpoint))
    assert resumed.returncode == 0, resumed.stderr
    series = []
    for path in (tmp_path / "whole" / f"{name}.h5", out / f"{name}.h5"):
        with h5py.File(path, "r") as f:
            found = {}
            f.visititems(lambda key, obj: found.__setitem__(key, obj[()]) if isinstance(obj, h5py.Dataset) else None)
            series.append(found)
    assert sorted(series[0]) == sorted(series[1])
    assert [k for k in series[0] if not np.array_equal(series[0][k], series[1][k], equal_nan=True)] == []

    other = cli("run", SCENE, "--out", str(out), "--restart", str(checkpoint))
    assert other.returncode == 2 and other.stderr.count("\n") == 1 and "differs from the checkpoint's" in other.stderr


def test_an_output_folder_that_is_a_file_is_refused_before_anything_runs(tmp_path):
    """``run`` and the demo both refuse, in one line and before Taichi starts, an --out that is a file."""
    blocker = tmp_path / "results"
    blocker.write_text("not a folder")
    for done in (cli("run", SCENE, "--out", str(blocker)),
                 subprocess.run([sys.executable, "-m", "taichi_driftwood.demo", "bend", "--out", str(blocker)],
                                capture_output=True, text=True, timeout=120,
                                env={**os.environ, "PYTHONPATH": str(ROOT)})):
        assert done.returncode == 2, done.stderr
        assert done.stderr.strip() == f"error: output folder {str(blocker)!r} exists and is not a folder"


def test_the_result_records_the_backend_that_ran(tmp_path):
    """``--arch cuda`` where Taichi finds no GPU falls back to the cpu: the result and the start line
    say what ran and what was asked for."""
    done = cli("run", SCENE, "--out", str(tmp_path), "--quiet", "--duration", "2", "--arch", "cuda")
    assert done.returncode == 0, done.stderr
    with h5py.File(tmp_path / f"{SCENE}.h5", "r") as f:
        ran, asked = f.attrs["arch"], f.attrs["arch_requested"]
    assert asked == "cuda" and ran in ("cpu", "cuda")
    start = next(line for line in done.stderr.splitlines() if line.startswith("taichi_driftwood "))
    assert f" on {ran}" in start and (ran == "cuda" or "(cuda asked for, not available)" in start), start
