"""Faults during a run, through ``run`` in this process on a 20 x 4 channel: a full disk at each kind of
write, a damaged checkpoint, a second writer, SIGINT and SIGTERM, and unexpected errors anywhere in
``check``, ``run`` and the demo. Each ends in one line and an exit code that tells what happened, the
result never claims a finish it did not reach, and what was flushed before stays readable."""

import errno
import os
import signal
import subprocess
import sys
import threading
import xml.etree.ElementTree as ET
from pathlib import Path

import h5py
import numpy as np
import pytest
from hostile_cli import put, shipped

from taichi_driftwood import build as build_package
from taichi_driftwood.build import EXIT_CODES, add_output, build_simulation, run_scene
from taichi_driftwood.checkpoint import CheckpointError, read_checkpoint
from taichi_driftwood.config import Scene
from taichi_driftwood.config.toml_text import dumps
from taichi_driftwood.error_log import LOG_NAME
from taichi_driftwood.output import hdf5
from taichi_driftwood.output.hdf5 import STATUS, read_snapshots
from taichi_driftwood.output.lock import ResultLock, lock_path
from taichi_driftwood.output.xdmf import XdmfFile
from taichi_driftwood.simulation import IterationInterval

NAME = "tiny"
ENOSPC = OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))


def tiny() -> dict:
    """The shipped straight channel cut to 100 m x 4 cells (20 x 4), 2 s, a snapshot every 0.5 s."""
    raw = shipped()
    for dotted, value in (("scene.name", NAME), ("grid.length", 100.0), ("grid.nj", 4), ("run.duration", 2.0),
                          ("output.snapshot_interval", 0.5), ("output.checkpoint_interval", 1.0)):
        raw = put(raw, dotted, value)
    return raw


def run_args(scene_file, out, *extra):
    return ("run", scene_file, "--out", out, "--threads", "2", "--quiet", *extra)


def errors(err):
    """The error lines of a command's stderr, after asserting it holds no traceback."""
    assert not any("Traceback" in line for line in err), err
    return [line for line in err if line.startswith("error: ")]


def status_of(path) -> int:
    with h5py.File(path, "r") as f:
        return int(f["run_status"][0])


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    """A finished run of the tiny scene: (scene file, out folder) with its result and checkpoint."""
    from taichi_driftwood.__main__ import main
    folder = tmp_path_factory.mktemp("finished")
    scene_file = folder / "tiny.toml"
    scene_file.write_text(dumps(tiny()))
    assert main([str(a) for a in run_args(scene_file, folder / "out")]) == 0
    return scene_file, folder / "out"


# ---- disk: a write that fails mid-run -------------------------------------------------------------

def _failing_append(original, after_rows):
    def append(ds, value):
        if ds.name == "/snapshots/h" and ds.shape[0] >= after_rows:
            raise ENOSPC
        original(ds, value)
    return append


def _failing_after(original, calls):
    count = {"n": 0}

    def method(*args, **kwargs):
        count["n"] += 1
        if count["n"] > calls:
            raise ENOSPC
        return original(*args, **kwargs)
    return method


FAILURES = {  # where the disk fills: (object, attribute, replacement factory)
    "snapshot_dataset": (hdf5, "_append", lambda f: _failing_append(f, after_rows=2)),
    "xdmf_append": (XdmfFile, "append", lambda f: _failing_after(f, calls=1)),
    "checkpoint": (build_package.simulation.Checkpointer, "__call__", lambda f: _failing_after(f, calls=0)),
    "close": (XdmfFile, "rewrite", lambda f: _failing_after(f, calls=1)),  # the first is the empty file's
}


@pytest.mark.parametrize("where", list(FAILURES))
def test_a_full_disk_stops_the_run_in_one_line_and_keeps_what_was_flushed(cli, tmp_path, monkeypatch, where):
    owner, attribute, replacement = FAILURES[where]
    monkeypatch.setattr(owner, attribute, replacement(getattr(owner, attribute)))
    out = tmp_path / "out"
    code, stdout, err = cli(*run_args(cli.scene(tiny()), out))
    assert code == EXIT_CODES["failed"], err
    [line] = errors(err)
    assert line.startswith("error: writing the output failed at t = ") and "No space left on device" in line
    result = out / f"{NAME}.h5"
    assert status_of(result) == STATUS["failed"]
    assert f"{NAME}: failed at t = " in stdout
    snaps = read_snapshots(result)  # the snapshots flushed before open and are whole
    assert len(snaps["time"]) >= 1 and np.all(np.isfinite(snaps["h"]))
    assert np.array_equal(snaps["time"], 0.5 * np.arange(len(snaps["time"])))
    if where == "snapshot_dataset":
        assert len(snaps["time"]) == 2
    grids = ET.parse(result.with_suffix(".xdmf")).getroot().find("Domain/Grid").findall("Grid")
    assert len(grids) <= len(snaps["time"])  # the XDMF lists complete snapshots only


def test_a_finished_run_is_marked_finished(finished):
    _, out = finished
    assert status_of(out / f"{NAME}.h5") == STATUS["finished"]
    assert read_snapshots(out / f"{NAME}.h5")["time"].tolist() == [0.0, 0.5, 1.0, 1.5, 2.0]


# ---- checkpoints: damage is refused, not read -----------------------------------------------------

def _datasets(path):
    """The names of the checkpoint's datasets that hold data, in file order, and the largest."""
    found = {}
    with h5py.File(path, "r") as f:
        f.visititems(lambda name, obj: found.__setitem__(name, obj.size) if isinstance(obj, h5py.Dataset)
                     and obj.id.get_storage_size() else None)
    return list(found), max(found, key=found.get)


def _flip(path, dataset, target):
    with h5py.File(path, "r") as f:
        ds = f[dataset]
        offset, size = ds.id.get_offset(), ds.id.get_storage_size()
    data = bytearray(path.read_bytes())
    data[offset + size // 2] ^= 0x10
    target.write_bytes(bytes(data))
    return target


@pytest.mark.parametrize("which", ["first", "largest", "last"])
def test_a_flipped_byte_in_a_checkpoint_dataset_is_refused(finished, tmp_path, which):
    _, out = finished
    checkpoint = out / f"{NAME}.checkpoint.h5"
    names, largest = _datasets(checkpoint)
    dataset = {"first": names[0], "last": names[-1], "largest": largest}[which]
    damaged = _flip(checkpoint, dataset, tmp_path / "damaged.checkpoint.h5")
    with pytest.raises(CheckpointError, match=rf"is damaged \(dataset '/{dataset}' fails its sha256 checksum\)"):
        read_checkpoint(damaged)


def test_a_flipped_byte_in_a_checkpoint_attribute_is_refused(finished, tmp_path):
    """The clock's time is a file attribute: a flipped byte there fails a checksum (HDF5's of the
    metadata, or ours of the attributes)."""
    _, out = finished
    checkpoint = out / f"{NAME}.checkpoint.h5"
    _, attrs = read_checkpoint(checkpoint)
    data = bytearray(checkpoint.read_bytes())
    name = data.find(b"time\x00")   # an attribute named time (the file's, or the flow state's clock)
    at = data.find(np.float64(attrs["time"]).tobytes(), name)   # its value, stored after its name
    assert name > 0 and 0 < at - name < 200
    data[at] ^= 0x01
    (tmp_path / "damaged.h5").write_bytes(bytes(data))
    with pytest.raises(CheckpointError, match=r"is damaged \(.*(incorrect metadata checksum|its attributes fail)"):
        read_checkpoint(tmp_path / "damaged.h5")


def test_a_rewritten_state_attribute_is_refused(finished, tmp_path):
    """A scalar of the state changed in a well-formed file (HDF5's checksums agree with it): ours does not."""
    _, out = finished
    damaged = tmp_path / "edited.h5"
    damaged.write_bytes((out / f"{NAME}.checkpoint.h5").read_bytes())
    with h5py.File(damaged, "r+") as f:
        scalars = []
        f["state"].visititems(lambda name, obj: scalars.extend(
            (obj, key) for key, value in obj.attrs.items() if isinstance(value, (float, np.floating))))
        obj, key = scalars[0]
        obj.attrs[key] = obj.attrs[key] + 1.0
    with pytest.raises(CheckpointError, match=r"is damaged \(its attributes fail their sha256 checksum\)"):
        read_checkpoint(damaged)


@pytest.mark.parametrize("damage", ["flipped_byte", "truncated", "empty"])
def test_restart_from_a_damaged_checkpoint_is_one_line_and_touches_nothing(cli, finished, tmp_path, damage):
    scene_file, out = finished
    checkpoint = out / f"{NAME}.checkpoint.h5"
    target = tmp_path / "bad.checkpoint.h5"
    if damage == "flipped_byte":
        _flip(checkpoint, _datasets(checkpoint)[1], target)
    else:
        target.write_bytes(checkpoint.read_bytes()[:checkpoint.stat().st_size // 2 if damage == "truncated" else 0])
    result = out / f"{NAME}.h5"
    before = result.read_bytes()
    code, _, err = cli(*run_args(scene_file, out, "--duration", "3", "--restart", target))
    assert code == EXIT_CODES["bad_input"]
    [line] = errors(err)
    assert len(err) == 1 and line.startswith(f"error: checkpoint {str(target)!r}")
    assert ("is damaged" if damage == "flipped_byte" else "not a readable HDF5 file") in line
    assert result.read_bytes() == before


# ---- concurrency: one writer per result -----------------------------------------------------------

@pytest.mark.parametrize("extra", [(), ("--overwrite",)], ids=["plain", "overwrite"])
def test_a_second_run_into_the_same_output_is_refused_before_it_touches_anything(cli, finished, extra):
    scene_file, out = finished
    result = out / f"{NAME}.h5"
    before = result.read_bytes()
    with ResultLock(result):
        code, _, err = cli(*run_args(scene_file, out, *extra))
    assert code == EXIT_CODES["bad_input"]
    assert err == [f"error: output {str(result)!r} is being written by another run (pid {os.getpid()} on "
                   f"{os.uname().nodename}, lock file {str(lock_path(result))!r}); wait for it to end, or choose "
                   f"another --out"]
    assert result.read_bytes() == before


def test_the_lock_of_a_live_process_blocks_and_that_of_a_killed_one_does_not(cli, tmp_path):
    result = tmp_path / "out" / f"{NAME}.h5"
    result.parent.mkdir()
    holder = subprocess.Popen([sys.executable, "-c", "import sys, time\nfrom taichi_driftwood.output.lock import "
                               "ResultLock\nlock = ResultLock(sys.argv[1])\nprint('held', flush=True)\ntime.sleep(60)",
                               str(result)], stdout=subprocess.PIPE, text=True,
                              env={**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[2])})
    try:
        assert holder.stdout.readline() == "held\n"
        code, _, err = cli(*run_args(cli.scene(tiny()), result.parent, "--overwrite"))
        assert code == EXIT_CODES["bad_input"]
        assert f"is being written by another run (pid {holder.pid} on " in errors(err)[0]
    finally:
        holder.kill()
        holder.wait()
    assert lock_path(result).is_file()  # the stale lock file of the killed holder blocks nobody
    with ResultLock(result):
        assert lock_path(result).read_text() == f"pid {os.getpid()} on {os.uname().nodename}\n"
    assert not lock_path(result).exists()  # a run that ends removes it


def test_the_demo_refuses_an_output_another_run_writes(cli, tmp_path):
    from taichi_driftwood.demo.driftwood import main as demo
    result = tmp_path / "bend.h5"
    with ResultLock(result):
        cli.capsys.readouterr()
        code = demo(["bend", "--quick", "--out", str(tmp_path)])
        err = cli.capsys.readouterr().err.strip().splitlines()
    assert code == EXIT_CODES["bad_input"]
    assert len(errors(err)) == 1 and "is being written by another run" in err[0]
    assert not result.exists()


# ---- signals --------------------------------------------------------------------------------------

@pytest.mark.parametrize("signals", [[signal.SIGTERM], [signal.SIGINT], [signal.SIGTERM, signal.SIGTERM]],
                         ids=["sigterm", "sigint", "sigterm_twice"])
def test_a_signal_stops_the_run_as_interrupted(tmp_path, signals):
    """SIGTERM is Ctrl-C: the step in progress finishes and ``on_interrupt(sim, True)`` writes the
    checkpoint; a second one stops at once (False). The result says interrupted, not finished."""
    if threading.current_thread() is not threading.main_thread():
        pytest.skip("signals reach the main thread only (and would end this process)")
    sim = build_simulation(Scene.from_dict(tiny()))
    result = add_output(sim, tmp_path, checkpoints=False)
    sent, seen = [], []

    def send(s):
        if s.clock.iteration == 2:
            for signum in signals:
                sent.append(signum)
                os.kill(os.getpid(), signum)
    sim.add_callback("signal", send, IterationInterval(1))
    previous = signal.getsignal(signal.SIGTERM)
    status = run_scene(sim, result, 2.0, on_interrupt=lambda s, whole: seen.append((s.clock.iteration, whole)))
    assert signal.getsignal(signal.SIGTERM) == previous  # put back after the run
    assert status == "interrupted" and sent == signals
    assert seen == [(2, len(signals) == 1)]
    assert status_of(tmp_path / f"{NAME}.h5") == STATUS["interrupted"]
    assert read_snapshots(tmp_path / f"{NAME}.h5")["time"][-1] < 2.0


# ---- no traceback, ever ---------------------------------------------------------------------------

INJECTIONS = {  # an unexpected error in each stage of ``check`` and ``run``: (command, target, attribute)
    "check_parse": ("check", "taichi_driftwood.config.Scene", "from_toml"),
    "check_validate": ("check", "taichi_driftwood.build", "validate"),
    "run_parse": ("run", "taichi_driftwood.config.Scene", "from_toml"),
    "run_validate": ("run", "taichi_driftwood.build", "validate"),
    "run_lock": ("run", "taichi_driftwood.output.lock.ResultLock", "__init__"),
    "run_init": ("run", "taichi_driftwood.runtime", "init"),
    "run_build": ("run", "taichi_driftwood.build", "build_simulation"),
    "run_output": ("run", "taichi_driftwood.build", "add_output"),
    "run_loop": ("run", "taichi_driftwood.output.hdf5.HDF5Result", "write_diagnostics"),
}


@pytest.mark.parametrize("where", list(INJECTIONS))
def test_an_unexpected_error_is_one_line_naming_the_log_with_its_traceback(cli, tmp_path, monkeypatch, where):
    command, target, attribute = INJECTIONS[where]

    def broken(*args, **kwargs):
        raise ZeroDivisionError(f"injected into {where}")
    monkeypatch.setattr(f"{target}.{attribute}", broken)
    monkeypatch.setattr("tempfile.tempdir", str(tmp_path))  # where ``check``'s log goes
    out = tmp_path / "out"
    scene = cli.scene(tiny())
    code, _, err = cli(*(run_args(scene, out) if command == "run" else ("check", scene)))
    assert code == EXIT_CODES["internal"]
    [line] = errors(err)
    assert line.startswith(f"error: unexpected error: ZeroDivisionError: injected into {where} (the full traceback "
                           f"is in '") and line.endswith("'; please report it)")
    log = Path(line.split("the full traceback is in '")[1].split("'")[0])
    if command == "run" and out.is_dir():
        assert log == out / LOG_NAME
    text = log.read_text()
    assert "Traceback (most recent call last)" in text and f"ZeroDivisionError: injected into {where}" in text
    if where == "run_loop":  # the result of a run that died says so
        assert status_of(out / f"{NAME}.h5") == STATUS["failed"]


def test_ctrl_c_before_the_run_is_one_line(cli, monkeypatch):
    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt
    monkeypatch.setattr("taichi_driftwood.build.validate", interrupted)
    code, _, err = cli("check", cli.scene(tiny()))
    assert code == EXIT_CODES["interrupted"] and err == ["interrupted before the run started or after it ended"]


def test_an_unexpected_error_in_the_demo_is_one_line(cli, tmp_path, monkeypatch):
    from taichi_driftwood.demo import driftwood

    def broken(*args, **kwargs):
        raise KeyError("injected")
    monkeypatch.setattr(driftwood, "build", broken)
    cli.capsys.readouterr()
    code = driftwood.main(["bend", "--out", str(tmp_path)])
    err = cli.capsys.readouterr().err.strip().splitlines()
    assert code == EXIT_CODES["internal"]
    assert errors(err) == err and len(err) == 1
    assert err[0].startswith("error: unexpected error: KeyError: 'injected' (the full traceback is in ")
