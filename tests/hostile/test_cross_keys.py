"""Keys that are each valid but not together, and the command line's own values: the number of rows a
run would write (a resource: each row also shortens the steps to land on its time), the run's
duration against the release, the runtime keys ``run`` takes as flags. Refused in one line naming
the key and the allowed range before anything is compiled or written."""

from pathlib import Path

import pytest
from hostile_cli import LOGS, assert_one_line_error, put, shipped

from taichi_driftwood.output.hdf5 import MAX_DIAGNOSTICS_ROWS, MAX_SNAPSHOTS

DURATION = 120.0  # [s] run.duration of the shipped straight channel


@pytest.mark.parametrize("key, limit, what", [("snapshot_interval", MAX_SNAPSHOTS, "snapshots"),
                                              ("diagnostics_interval", MAX_DIAGNOSTICS_ROWS, "diagnostics rows")])
@pytest.mark.parametrize("excess", [1, 10, 1000])
def test_too_many_output_rows_are_refused_naming_the_key_and_the_least_interval(cli, key, limit, what, excess):
    interval = DURATION / (limit - 1 + excess)  # an exact divisor: rows = limit + excess (t = 0 and each interval)
    code, _, err = cli.check(put(shipped(), f"output.{key}", interval))
    assert_one_line_error(code, err, f"error: output.{key} = {interval!r}: ", f" {what} over run.duration = 120 s; "
                                     f"allowed at most {limit}: {key} >= ")
    rows = int(err[0].split(": ")[2].split()[0])
    assert abs(rows - (limit + excess)) <= 1  # the count said is the count a run would write


@pytest.mark.parametrize("key, limit", [("snapshot_interval", MAX_SNAPSHOTS),
                                        ("diagnostics_interval", MAX_DIAGNOSTICS_ROWS)])
def test_the_least_interval_the_refusal_names_is_accepted(cli, key, limit):
    _, _, err = cli.check(put(shipped(), f"output.{key}", DURATION / (limit + 5)))
    least = float(err[0].rsplit(">= ", 1)[1].removesuffix(" s"))
    code, out, err = cli.check(put(shipped(), f"output.{key}", least))
    assert code == 0 and "valid" in out, err


def test_the_default_snapshot_interval_of_a_billion_second_run_is_accepted(cli):
    raw = put(shipped(), "run.duration", 1e9)
    del raw["output"]["snapshot_interval"]
    code, out, err = cli.check(raw)
    assert code == 0 and "valid" in out, err


RUN_FLAGS = {  # flag: (value, expected substrings)
    "threads_zero": ("--threads", "0", ["runtime.threads = 0: out of range; allowed 1 <= threads <= 1024"]),
    "threads_negative": ("--threads", "-3", ["runtime.threads = -3: out of range; allowed 1 <= threads <= 1024"]),
    "threads_huge": ("--threads", "100000", ["runtime.threads = 100000: out of range; allowed 1 <= threads <= 1024"]),
    "duration_negative": ("--duration", "-1",
                          ["run.duration = -1.0: out of range; allowed 0 < duration <= 1000000000.0"]),
    "duration_nan": ("--duration", "nan", ["run.duration = nan: expected a finite number"]),
    "duration_inf": ("--duration", "inf", ["run.duration = inf: expected a finite number"]),
    "duration_of_too_many_snapshots": ("--duration", "1e6", ["output.snapshot_interval = 10.0: 100001 snapshots over "
                                                             "run.duration = 1e+06 s; allowed at most"]),
    "duration_before_the_release": ("--duration", "0.5", ["logs.release.start = 1.0: at or after the end of the run"]),
    "restart_missing": ("--restart", "no_such.checkpoint.h5", ["checkpoint 'no_such.checkpoint.h5': no such file"]),
}


@pytest.mark.parametrize("name", list(RUN_FLAGS))
def test_a_bad_run_flag_is_one_line_before_anything_is_written(cli, tmp_path, name):
    flag, value, expected = RUN_FLAGS[name]
    raw = put(put(shipped(), "output.snapshot_interval", 10.0), "logs", dict(LOGS))
    out = tmp_path / "out"
    code, _, err = cli("run", cli.scene(raw), "--out", out, flag, value)
    assert_one_line_error(code, err, *expected)
    assert not list(out.glob("*.h5"))


def test_the_docs_state_the_bounds_in_force():
    promises = (Path(__file__).resolve().parents[2] / "docs" / "output.md").read_text()
    assert f"at most {MAX_SNAPSHOTS:,} snapshots and {MAX_DIAGNOSTICS_ROWS:,} diagnostics rows" in promises
