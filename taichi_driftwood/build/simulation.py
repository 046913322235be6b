"""The one builder: a :class:`~taichi_driftwood.config.Scene` -> a ready :class:`Simulation`.

The CLI, the demos, the tests and the benchmarks all build through here, so a parameter lives in the
scene file and nowhere else. Order: the Site (validate: NumPy grid, bed, roughness, piers and trees,
release poses, every rule checked) -> flow solver with its boundaries and drag -> initial state ->
logs and coupling (when the scene has logs) -> Simulation. Output writers are added by
:func:`add_output`.
"""

from __future__ import annotations

import signal
import sys
import threading
from pathlib import Path

from ..guards import LogGuard
from ..analysis.bridges import bridges
from ..analysis.maxima import RunningMaximum
from ..analysis.monitor import LogMonitor
from ..analysis.report import BlockageWatch
from ..checkpoint import Checkpointer, checkpoint_path
from ..config import Scene
from ..coupling import CoupledModel
from ..flow import FlowSolver
from ..output.hdf5 import HDF5Result, result_path
from ..output.logs_hdf5 import LogWriter
from ..runtime import active
from ..simulation import IterationInterval, RunInterrupted, Simulation, SimulationAborted, TimeInterval
from ..site import Site, log_diameters, log_lengths
from .logs import build_logs, obstacle_catchers
from .params import boundary_specs, flow_drag, flow_params, initial_state
from .validate import validate


def build_flow(scene: Scene, site: Site) -> FlowSolver:
    flow = FlowSolver(site.grid, site.z_bed, site.manning, flow_params(scene),
                      boundaries=boundary_specs(scene), drag=flow_drag(scene, site))
    flow.set_state(*initial_state(scene, site), time=0.0)
    return flow


LOG_MONITOR_INTERVAL = 1.0  # simulated seconds between accumulation checks (and /logs rows) [s]


def build_simulation(scene: Scene, *, site: Site | None = None, with_logs: bool = True) -> Simulation:
    """Everything a scene describes, ready to run (Taichi must be initialised: runtime.init).

    ``site``: the scene's :func:`validate` result, when the caller has it already (else it is
    validated here). A scene with logs also gets the log monitor (accumulation bookkeeping) as
    ``callbacks["logs"]``; ``sim.accumulation`` is its tracker; with piers, also the watch of the bridge
    openings (``callbacks["blockage"]``, analysis.report.BlockageWatch).
    """
    site = site if site is not None else validate(scene)
    flow = build_flow(scene, site)
    logs = coupling = tracker = None
    if with_logs and scene.has_logs:
        logs, coupling, tracker = build_logs(scene, site, flow)
    sim = Simulation(CoupledModel(flow, coupling), name=scene.name, scene=scene, site=site)
    sim.accumulation = tracker
    if logs is not None:
        diameters = log_diameters(scene.logs)
        monitor = LogMonitor(logs, coupling, tracker, log_lengths(scene.logs).tolist(), diameters.tolist(),
                             catcher_of=obstacle_catchers(site) if tracker.catchers else None)
        sim.add_callback("logs", monitor, TimeInterval(LOG_MONITOR_INTERVAL))
        if site.piers:
            sim.add_callback("blockage", BlockageWatch(monitor, bridges(site)), TimeInterval(LOG_MONITOR_INTERVAL))
        thinnest = float(diameters.min())  # dem.overlap_limit is in the thinnest log's diameters
        sim.add_callback("log_guard", LogGuard(monitor, scene.dem.overlap_limit * thinnest, thinnest),
                         TimeInterval(LOG_MONITOR_INTERVAL))
    return sim


def add_output(sim: Simulation, out_dir: str | Path, *, overwrite: bool = False, xdmf: bool = True,
               resume: bool = False, checkpoints: bool = True):
    """The HDF5 result OUT/<name>.h5 (and .xdmf, .logs.xdmf with logs) on the [output] schedules, and the checkpoint
    OUT/<name>.checkpoint.h5 every output.checkpoint_interval (0: none); returns the open result.
    ``resume``: continue the existing result (a restart; the checkpoint then cuts it back)."""
    scene = sim.scene
    settings = active() or {}
    result = HDF5Result(result_path(out_dir, scene.name), sim.site, scene=scene, fields=scene.output.fields,
                        overwrite=overwrite, xdmf=xdmf, resume=resume,
                        attrs={"arch": settings.get("arch", ""), "arch_requested": settings.get("arch_requested", ""),
                               "precision": settings.get("precision", ""),
                               # the map coordinates of the result's (0, 0) and their CRS (0: none, local)
                               "local_origin": list(sim.site.origin), "crs_epsg": scene.crs.epsg if scene.crs else 0})
    maxima = RunningMaximum(sim.flow)
    sim.add_callback("maximum_depth", maxima, IterationInterval(1))
    result.track_maxima(maxima)
    sim.add_writer("hdf5_snapshots", result.snapshot_writer(), TimeInterval(scene.output.snapshot_interval))
    sim.add_writer("hdf5_diagnostics", result.diagnostics_writer(), TimeInterval(scene.output.diagnostics_interval))
    if "logs" in sim.callbacks:
        sim.add_writer("hdf5_logs", LogWriter(result, sim.callbacks["logs"].func, sim.accumulation.labels),
                       TimeInterval(LOG_MONITOR_INTERVAL))
    if checkpoints and scene.output.checkpoint_interval > 0:
        sim.add_writer("checkpoint", Checkpointer(checkpoint_path(out_dir, scene.name)),
                       TimeInterval(scene.output.checkpoint_interval, lands=False))
    return result


# A run's status -> the exit code of the CLI and the demo; "bad_input" (a one-line refusal before anything
# runs) and "internal" (an unexpected error: one line, the traceback in a log file) are theirs.
EXIT_CODES = {"finished": 0, "internal": 1, "bad_input": 2, "aborted": 3, "failed": 4, "interrupted": 130}


def run_scene(sim: Simulation, result, until: float, on_interrupt=None) -> str:
    """Run ``sim`` to ``until`` and close ``result`` with the run's status, which is returned:
    'finished' (only once every row is written and the file closed); 'aborted' (a guard stopped the
    run: its one-line message is printed on stderr, the output written before is kept); 'failed' (a
    write failed, an OSError such as a full disk: one line on stderr, the run stops, what was flushed
    before stays readable); or 'interrupted' (Ctrl-C or SIGTERM). A first Ctrl-C or SIGTERM lets the
    step in progress finish and then calls ``on_interrupt(sim, True)`` (the CLI writes a checkpoint
    there); a second stops at once, ``on_interrupt(sim, False)``. Any other exception closes the
    result as 'failed' and goes on up. The CLI and the demo both run through here."""
    status = "failed"
    previous_term = _term_as_interrupt()
    try:
        sim.run(until=until)
        status = "finished"
    except SimulationAborted as err:
        status = "aborted"
        print(f"error: {err}", file=sys.stderr)
    except RunInterrupted:
        status = "interrupted"
        if on_interrupt is not None:
            on_interrupt(sim, True)
    except KeyboardInterrupt:
        status = "interrupted"
        if on_interrupt is not None:
            on_interrupt(sim, False)
    except OSError as err:
        print(f"error: {_write_failure(err, sim)}", file=sys.stderr)
    finally:
        if previous_term is not None:
            signal.signal(signal.SIGTERM, previous_term)
        status = _close(result, status, sim)
    return status


def _write_failure(err: OSError, sim) -> str:
    """One line for a write that failed mid-run."""
    where = f" ({err.filename})" if getattr(err, "filename", None) else ""
    return (f"writing the output failed at t = {sim.clock.time:.6g} s: {' '.join(str(err.strerror or err).split())}"
            f"{where}; the run stopped, and what was written before stays readable")


def _close(result, status: str, sim) -> str:
    """Close ``result`` with ``status``; a close that fails makes the run 'failed' (said in one line,
    unless the run had failed already and said so)."""
    try:
        result.close(status)
    except OSError as err:
        if status != "failed":
            print(f"error: {_write_failure(err, sim)}", file=sys.stderr)
        return "failed"
    return status


def _term_as_interrupt():
    """SIGTERM (a scheduler's or ``kill``'s stop) handled as Ctrl-C for the run: it goes to the SIGINT
    handler in force (the Simulation's during a run). Returns the handler to put back (None off the
    main thread, where signals cannot be caught)."""
    if threading.current_thread() is not threading.main_thread():
        return None

    def on_sigterm(signum, frame):
        handler = signal.getsignal(signal.SIGINT)
        if callable(handler):
            handler(signal.SIGINT, frame)
        else:
            raise KeyboardInterrupt
    return signal.signal(signal.SIGTERM, on_sigterm)
