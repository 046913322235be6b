"""Scene -> the physics' parameters. Every value comes from the scene (whose keys carry the defaults);
nothing here has a default of its own."""

from __future__ import annotations

from ..config.sections import AUTO, AUTO_MAX_SUBSTEPS
from ..flow import FlowDrag, FlowParams, initial
from ..flow.boundaries import BoundarySpec
from ..kinds import SIDES
from ..logs import DemParams, LogShape
from ..site import Site, log_diameters, log_lengths, pier_width_cell, read_cell_array, tree_density_cell



def flow_params(scene) -> FlowParams:
    f = scene.flow
    return FlowParams(order=f.order, courant=f.courant, limiter=f.limiter, h_dry=f.h_dry, turbulence=f.turbulence,
                      max_halvings=f.max_halvings, bank_friction=scene.bed.bank_friction)


def boundary_specs(scene) -> dict[str, BoundarySpec]:
    specs = {}
    for side in SIDES:
        bc = scene.boundary.side(side)
        slope = bc.slope if bc.slope is not None else (scene.bed.slope if bc.kind == "normal_depth" else None)
        specs[side] = BoundarySpec(bc.kind, discharge=bc.discharge, hydrograph=bc.hydrograph, stage=bc.stage,
                                   slope=slope)
    return specs


def flow_drag(scene, site: Site) -> FlowDrag | None:
    """Piers (F_b) and trees (F_v) on the cells; None when the site has neither (no drag code compiled)."""
    if not site.piers and not site.forest:
        return None
    # The solver has one C_D per term; the validator makes the piers (and the patches) agree.
    return FlowDrag(pier_width_cell=pier_width_cell(site.grid, site.piers) if site.piers else None,
                    C_Db=site.piers[0].config.C_D if site.piers else 1.0,
                    tree_density_cell=tree_density_cell(site.grid, site.forest) if site.forest else None,
                    C_Dv=site.forest[0].config.C_D if site.forest else 1.0)


def initial_state(scene, site: Site):
    """(h, u, v) numpy arrays (ni, nj) of the [initial] section."""
    init, grid = scene.initial, site.grid
    if init.kind == "dry":
        return initial.dry(grid)
    if init.kind == "still":
        return initial.still_water(grid, site.z_bed, init.level)
    if init.kind == "uniform":
        q = init.discharge if init.discharge is not None else scene.boundary.inflow_discharge(0.0)
        return initial.uniform_flow(grid, site.z_bed, site.manning, q, scene.bed.slope)
    return tuple(read_cell_array(init.file, (name,), "initial.file", grid.shape) for name in ("h", "u", "v"))


def dem_params(scene) -> DemParams:
    d, logs = scene.dem, scene.logs
    return DemParams(dt=d.dt, k_n=d.k_n, k_s=d.k_s, eta_n=d.eta_n, eta_s=d.eta_s, mu=d.mu, C_D=logs.C_D, C_M=logs.C_M,
                     multirate=d.multirate, multirate_margin=d.multirate_margin)


def max_substeps(scene) -> int:
    """The cap on DEM steps per coupled flow step: ``dem.substeps`` (a count N caps the flow step at
    N dem.dt; the flow's CFL step still applies below it), or AUTO_MAX_SUBSTEPS for 'auto'."""
    n = scene.dem.substeps
    return AUTO_MAX_SUBSTEPS if n == AUTO else int(n)


def log_shapes(scene) -> list[LogShape]:
    logs = scene.logs
    wad = logs.root_wad_diameter or None
    return [LogShape(length=length, diameter=diameter, spacing=logs.element_spacing or diameter, density=logs.density,
                     root_wad_diameter=wad)
            for length, diameter in zip(log_lengths(logs).tolist(), log_diameters(logs).tolist())]
