"""The one builder: a validated :class:`~taichi_driftwood.config.Scene` -> a ready :class:`Simulation`.

The CLI, the demos, the tests and the benchmarks all build through here, so a parameter lives in the
scene file and nowhere else. Order: geometry (NumPy: grid, bed, roughness, piers and trees on the
cells) -> flow solver with its boundaries and drag -> initial state -> logs and coupling (when the
scene has logs) -> Simulation. Output writers are added by :func:`add_output`.
"""

from __future__ import annotations

from pathlib import Path

from .config import Scene, make_geometry
from .config.consistency import inflow_discharge
from .config.geometry import Geometry, _cell_array, pier_width_cell, tree_density_cell
from .flow import FlowDrag, FlowParams, FlowSolver, initial
from .flow.boundaries import SIDES, BoundarySpec
from .simulation import Simulation, TimeInterval


def flow_params(scene: Scene) -> FlowParams:
    f = scene.flow
    return FlowParams(order=f.order, courant=f.courant, limiter=f.limiter, h_dry=f.h_dry, turbulence=f.turbulence,
                      max_halvings=f.max_halvings)


def boundary_specs(scene: Scene) -> dict[str, BoundarySpec]:
    specs = {}
    for side in SIDES:
        bc = scene.boundary.side(side)
        slope = bc.slope if bc.slope is not None else (scene.bed.slope if bc.kind == "normal_depth" else None)
        specs[side] = BoundarySpec(bc.kind, discharge=bc.discharge, hydrograph=bc.hydrograph, stage=bc.stage,
                                   slope=slope)
    return specs


def flow_drag(scene: Scene, geometry: Geometry) -> FlowDrag | None:
    """Piers (F_b) and trees (F_v) on the cells; None when the scene has neither (no drag code compiled)."""
    if not scene.pier and not scene.forest:
        return None
    # The solver has one C_D per term; the validator makes the piers (and the patches) agree.
    return FlowDrag(pier_width_cell=pier_width_cell(geometry.grid, scene.pier) if scene.pier else None,
                    C_Db=scene.pier[0].C_D if scene.pier else 1.0,
                    tree_density_cell=tree_density_cell(geometry.grid, scene.forest) if scene.forest else None,
                    C_Dv=scene.forest[0].C_D if scene.forest else 1.0)


def initial_state(scene: Scene, geometry: Geometry):
    """(h, u, v) numpy arrays (ni, nj) of the [initial] section."""
    init, grid = scene.initial, geometry.grid
    if init.kind == "dry":
        return initial.dry(grid)
    if init.kind == "still":
        return initial.still_water(grid, geometry.z_bed, init.level)
    if init.kind == "uniform":
        q = init.discharge if init.discharge is not None else inflow_discharge(scene, 0.0)
        return initial.uniform_flow(grid, geometry.z_bed, geometry.manning, q, scene.bed.slope)
    return tuple(_cell_array(init.file, (name,), "initial.file", grid.shape) for name in ("h", "u", "v"))


def build_flow(scene: Scene, geometry: Geometry) -> FlowSolver:
    flow = FlowSolver(geometry.grid, geometry.z_bed, geometry.manning, flow_params(scene),
                      boundaries=boundary_specs(scene), drag=flow_drag(scene, geometry))
    flow.set_state(*initial_state(scene, geometry), time=0.0)
    return flow


LOG_MONITOR_INTERVAL = 1.0  # simulated seconds between accumulation checks (and /logs rows) [s]


def build_simulation(scene: Scene, *, geometry: Geometry | None = None, with_logs: bool = True) -> Simulation:
    """Everything a scene describes, ready to run (Taichi must be initialised: runtime.init).

    A scene with logs also gets the log monitor (accumulation bookkeeping) as ``callbacks["logs"]``;
    ``sim.accumulation`` is its tracker.
    """
    geometry = geometry if geometry is not None else make_geometry(scene)
    flow = build_flow(scene, geometry)
    logs = coupling = tracker = None
    if with_logs and scene.has_logs:
        from .build_logs import build_logs
        logs, coupling, tracker = build_logs(scene, geometry, flow)
    sim = Simulation(flow, logs=logs, coupling=coupling, name=scene.name, scene=scene, geometry=geometry)
    sim.accumulation = tracker
    if logs is not None:
        from .analysis.log_guard import LogGuard
        from .analysis.monitor import LogMonitor
        lengths = [scene.logs.length_of(k) for k in range(logs.n_logs)]
        monitor = LogMonitor(logs, coupling, tracker, lengths, [scene.logs.diameter] * logs.n_logs)
        sim.add_callback("logs", monitor, TimeInterval(LOG_MONITOR_INTERVAL))
        sim.add_callback("log_guard", LogGuard(monitor, scene.dem.overlap_limit * scene.logs.diameter,
                                               scene.logs.diameter), TimeInterval(LOG_MONITOR_INTERVAL))
    return sim


def add_output(sim: Simulation, out_dir: str | Path, *, overwrite: bool = False, xdmf: bool = True,
               resume: bool = False, checkpoints: bool = True):
    """The HDF5 result OUT/<name>.h5 (and .xdmf) on the [output] schedules, and the checkpoint
    OUT/<name>.checkpoint.h5 every output.checkpoint_interval (0: none); returns the open result.
    ``resume``: continue the existing result (a restart; the checkpoint then cuts it back)."""
    from .checkpoint import Checkpointer, checkpoint_path
    from .output.hdf5 import HDF5Result, result_path
    from .runtime import active
    scene = sim.scene
    settings = active() or {}
    result = HDF5Result(result_path(out_dir, scene.name), sim.geometry, scene=scene, fields=scene.output.fields,
                        overwrite=overwrite, xdmf=xdmf, resume=resume,
                        attrs={"arch": settings.get("arch", ""), "precision": settings.get("precision", "")})
    sim.add_writer("hdf5_snapshots", result.snapshot_writer(), TimeInterval(scene.output.snapshot_interval))
    sim.add_writer("hdf5_diagnostics", result.diagnostics_writer(), TimeInterval(scene.output.diagnostics_interval))
    if "logs" in sim.callbacks:
        from .output.logs_hdf5 import LogWriter
        sim.add_writer("hdf5_logs", LogWriter(result, sim.callbacks["logs"].func, sim.accumulation.labels),
                       TimeInterval(LOG_MONITOR_INTERVAL))
    if checkpoints and scene.output.checkpoint_interval > 0:
        sim.add_writer("checkpoint", Checkpointer(checkpoint_path(out_dir, scene.name)),
                       TimeInterval(scene.output.checkpoint_interval, lands=False))
    return result
