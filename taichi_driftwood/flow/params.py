"""Flow parameters (what the scene chooses about the numerics and the fluid) and drag obstacles.

Everything here is plain Python data, frozen and validated: the solver compiles its kernels from it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..kinds import Limiter, Order, Turbulence


@dataclass(frozen=True)
class FlowParams:
    g: float = 9.81  # gravity [m/s2]
    order: Order = Order.SECOND
    courant: float = 0.45  # target Courant number of stable_dt() (sum over the xi and eta directions)
    courant_limit: float = 1.0  # step(dt) raises CourantError above this (the stability limit)
    limiter: Limiter = Limiter.MINMOD
    h_dry: float = 1e-6  # [m] below this a cell's velocity is zero (its water still counts)
    turbulence: Turbulence = Turbulence.NONE
    rho: float = 1000.0  # water density [kg/m3]
    kappa: float = 0.41  # von Karman constant of the eddy viscosity
    dt_max: float = 10.0  # [s] stable_dt() when no wave moves at all (dry or still water, no inflow)
    max_halvings: int = 4  # step(dt) above courant_limit: retry in 2, 4, ... 2^max_halvings steps (0: raise)
    bank_friction: bool = False  # Manning shear with the section's hydraulic radius A/P, P with the wall banks

    def __post_init__(self):
        object.__setattr__(self, "order", _coerce(Order, self.order, "order"))
        object.__setattr__(self, "limiter", _coerce(Limiter, self.limiter, "limiter"))
        object.__setattr__(self, "turbulence", _coerce(Turbulence, self.turbulence, "turbulence"))
        for name, low in (("g", 0.0), ("courant", 0.0), ("h_dry", 0.0), ("rho", 0.0), ("kappa", 0.0), ("dt_max", 0.0)):
            if not getattr(self, name) > low:
                raise ValueError(f"FlowParams.{name} = {getattr(self, name)}: must be > {low}")
        if not isinstance(self.bank_friction, bool):
            raise ValueError(f"FlowParams.bank_friction = {self.bank_friction!r}: allowed values are True, False")
        if not (isinstance(self.max_halvings, int) and 0 <= self.max_halvings <= 20):
            raise ValueError(f"FlowParams.max_halvings = {self.max_halvings}: allowed 0 <= max_halvings <= 20")
        if not self.courant <= self.courant_limit:
            raise ValueError(f"FlowParams.courant = {self.courant} must not exceed courant_limit = {self.courant_limit}")


@dataclass(frozen=True, eq=False)
class FlowDrag:
    """Obstacles that drag on the water (MODEL.md Eq. 17), per cell; a term is compiled in only if given.

    pier_width_cell: (ni, nj) sum of the widths D of the piers standing in the cell, facing the flow [m].
    tree_density_cell: (ni, nj) frontal area of emergent trees per unit volume lambda [1/m].
    """

    pier_width_cell: np.ndarray | None = None
    C_Db: float = 1.0  # pier drag coefficient
    tree_density_cell: np.ndarray | None = None
    C_Dv: float = 1.0  # vegetation drag coefficient

    def __post_init__(self):
        for name in ("pier_width_cell", "tree_density_cell"):
            value = getattr(self, name)
            if value is not None:
                value = np.asarray(value, dtype=np.float64)
                if np.any(value < 0) or not np.all(np.isfinite(value)):
                    raise ValueError(f"FlowDrag.{name}: values must be finite and >= 0")
                object.__setattr__(self, name, value)
        if not (self.C_Db >= 0 and self.C_Dv >= 0):
            raise ValueError("FlowDrag: drag coefficients must be >= 0")

    @property
    def has_piers(self) -> bool:
        return self.pier_width_cell is not None and bool(np.any(self.pier_width_cell > 0))

    @property
    def has_trees(self) -> bool:
        return self.tree_density_cell is not None and bool(np.any(self.tree_density_cell > 0))


def _coerce(enum, value, name):
    try:
        return enum(value)
    except ValueError:
        allowed = [m.value for m in enum]
        raise ValueError(f"FlowParams.{name} = {value!r}: allowed values are {allowed}") from None
