"""The progress bar as a user sees it: on an 80-column terminal, in a log file, after a restart."""

import io
import re
import time
from types import SimpleNamespace

from rich.console import Console

from taichi_driftwood.simulation import PROGRESS_LINES, Clock, ProgressBar

CONTROL = re.compile(r"\x1b\[[0-9;?]*[A-Za-z]")  # colours and cursor moves
HMS = r"\d+:\d\d:\d\d"


def run_progress(console, start: float, stop: float, steps: int = 50, iteration: int = 0) -> list[str]:
    """Drive a ProgressBar through a run of ``steps`` equal steps from ``start`` to ``stop``; the lines
    it wrote (a live display's redraws each become a line)."""
    model = SimpleNamespace(time=start)
    sim = SimpleNamespace(name="bend", stop_time=stop, clock=Clock(model, iteration=iteration))
    bar = ProgressBar(refresh=0.0, description="bend (with logs)", console=console)
    bar.initialize(sim)
    bar(sim)
    for k in range(1, steps + 1):
        time.sleep(0.01)  # wall time passes: rich estimates the ETA from it
        model.time = start + (stop - start) * k / steps
        sim.clock.iteration += 10_000
        sim.clock.last_dt = 4.7e-4
        bar(sim)
    bar.finalize(sim)
    text = CONTROL.sub("", console.file.getvalue())
    return [line for line in re.split(r"[\r\n]", text) if line.strip()]


def terminal(**options) -> Console:
    return Console(width=80, file=io.StringIO(), force_terminal=True, **options)


def test_the_bar_fits_80_columns_with_elapsed_time_and_eta():
    lines = run_progress(terminal(), 0.0, 300.0, iteration=2_000_000)
    assert all(len(line) <= 80 for line in lines)
    assert re.search(rf"t = 300 / 300 s dt 0.00047 s {HMS} ETA {HMS}$", lines[-1]), lines[-1]
    assert any(re.search(rf" {HMS} ETA {HMS}$", line) and "t = 300" not in line for line in lines)  # on the way


def test_a_log_file_gets_plain_lines():
    lines = run_progress(Console(file=io.StringIO()), 0.0, 300.0)
    assert len(lines) == PROGRESS_LINES
    assert re.fullmatch(rf"bend \(with logs\): t = 30 / 300 s, step 50000, dt = 0.00047 s, elapsed {HMS}, ETA {HMS}",
                        lines[0]), lines[0]
    assert lines[-1].startswith("bend (with logs): t = 300 / 300 s, step 500000,")


def test_a_restarted_run_shows_its_clock_over_the_stop_time():
    lines = run_progress(terminal(color_system=None), 170.0, 240.0)  # no colour: only the done part is drawn
    assert "t = 170 / 240 s" in lines[0] and "━" not in lines[0]  # the bar counts from the restart
    assert "t = 240 / 240 s" in lines[-1] and "━" * 10 in lines[-1]
    plain = run_progress(Console(file=io.StringIO()), 170.0, 240.0)
    assert plain[0].startswith("bend (with logs): t = 177 / 240 s,") and len(plain) == PROGRESS_LINES
