"""Shared pieces of the extremes matrix (issue 5): small scenes and the checks every case makes.

Every case is a scene dict for ``Scene.from_dict`` on a small straight channel; the checks read the
flow's own volume ledger (as output/hdf5.py does for ``volume_balance_error``) and the energy of the
flow and the logs.
"""

from __future__ import annotations

import copy

import numpy as np

from taichi_driftwood.build import validate
from taichi_driftwood.config import Scene

G = 9.81        # gravity [m/s2] (FlowParams.g)
RHO = 1000.0    # water density [kg/m3] (FlowParams.rho, DemParams.rho_w)

# Relative volume balance error allowed in f64: the ledger sums the same face fluxes the cells
# receive, so what remains is round-off of a few hundred steps (measured 1e-16 .. 1e-14).
VOLUME_TOLERANCE = 1e-12


def channel(name: str, *, length: float, width: float, ds: float, nj: int, slope: float = 0.0,
            manning: float = 0.03, z_outlet: float = 0.0, boundary: dict | None = None,
            initial: dict | None = None, duration: float = 10.0, **sections) -> dict:
    """A straight-channel scene dict; ``sections`` are added as they are (logs, dem, pier, flow, ...)."""
    raw = {"scene": {"name": name},
           "grid": {"kind": "straight", "length": length, "width": width, "ds": ds, "nj": nj},
           "bed": {"slope": slope, "manning": manning, "z_outlet": z_outlet},
           "boundary": boundary or {},
           "initial": initial or {"kind": "dry"},
           "run": {"duration": duration}}
    raw.update(copy.deepcopy(sections))
    return raw


def uniform_channel(name: str, *, depth: float, slope: float, manning: float, width: float = 10.0,
                    length: float = 100.0, ds: float = 5.0, nj: int = 3, **sections) -> tuple[dict, float]:
    """Uniform flow at normal depth ``depth``: inflow of the normal discharge, normal-depth outlet.
    Returns (scene dict, unit discharge q [m2/s]). In the 2-D model friction acts on the depth, so
    with slip banks h_n = (n q / sqrt(S))^(3/5) holds exactly (the wide-channel formula)."""
    q = depth ** (5.0 / 3.0) * np.sqrt(slope) / manning
    raw = channel(name, length=length, width=width, ds=ds, nj=nj, slope=slope, manning=manning,
                  boundary={"xi_min": {"kind": "inflow_discharge", "discharge": q * width},
                            "xi_max": {"kind": "normal_depth"}},
                  initial={"kind": "uniform"}, **sections)
    return raw, q


def froude(q: float, depth: float) -> float:
    return q / (depth * np.sqrt(G * depth))


def normal_depth(q: float, slope: float, manning: float) -> float:
    """Manning normal depth of a wide channel [m]."""
    return (manning * q / np.sqrt(slope)) ** 0.6


class Ledger:
    """The flow's volume balance since it was built: stored - initial - boundary volumes - clipped."""

    def __init__(self, flow):
        self.flow = flow
        self.volume0 = flow.volume()

    def error(self) -> float:
        """Relative volume balance error (volume_balance_error of output/hdf5.py over the larger of
        the initial volume and the water that crossed the boundaries)."""
        f = self.flow
        totals = f.boundary_volume_total()
        absolute = f.volume() - self.volume0 - sum(totals.values()) - f.clipped_volume
        scale = max(self.volume0, sum(abs(v) for v in totals.values()))
        return absolute / scale if scale > 0 else absolute  # a dry channel: nothing to compare with


def flow_energy(flow) -> tuple[float, float]:
    """(kinetic, total mechanical) energy of the water [J]: rho sum A (|hu|^2 / 2h + g h (z_b + h/2))."""
    h, hu, hv = flow.h.to_numpy(), flow.hu.to_numpy(), flow.hv.to_numpy()
    area = flow.grid.area_cell
    wet = h > flow.params.h_dry
    kinetic = 0.5 * RHO * np.sum(np.where(wet, area * (hu ** 2 + hv ** 2) / np.where(wet, h, 1.0), 0.0))
    z = flow.z_bed.to_numpy()
    potential = RHO * G * np.sum(area * h * (z + 0.5 * h))
    return float(kinetic), float(kinetic + potential)


def assert_sane(flow) -> None:
    """Finite state and no negative depth (the guard's conditions, checked here directly)."""
    h, hu, hv = flow.h.to_numpy(), flow.hu.to_numpy(), flow.hv.to_numpy()
    assert np.all(np.isfinite(h)) and np.all(np.isfinite(hu)) and np.all(np.isfinite(hv))
    assert h.min() >= 0.0, h.min()


def max_flow_speed(flow) -> float:
    state = flow.get_state()
    return float(np.max(np.hypot(state["u"], state["v"])))


def checked_scene(raw: dict) -> Scene:
    """The scene of ``raw``, checked whole (each key and section, then build.validate's rules across
    sections and against the channel), as ``check`` and ``run`` check it."""
    scene = Scene.from_dict(raw)
    validate(scene)
    return scene
