"""The volume ledger: water that crossed each side, accumulated in float64 from the face fluxes the
solver actually used, so that  volume(t) - volume(0) = sum of boundary totals + clipped volume
holds to round-off (MODEL.md Eq. 11 in integral form)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .boundaries import SIDES

# Layout of the solver's per-step diagnostics field (one read-back per step).
DIAG_SIDE_FLUX = 0  # 4 entries from here: volume in through each side in SIDES order [m3]
DIAG_COURANT = 4  # max Courant number over the cells and stages of the step
DIAG_CLIPPED = 5  # volume added by setting negative depths to zero [m3] (0 for a positive scheme)
DIAG_SIZE = 6


@dataclass
class VolumeLedger:
    step_flux: np.ndarray = field(default_factory=lambda: np.zeros(len(SIDES)))  # last step, in [m3]
    total_flux: np.ndarray = field(default_factory=lambda: np.zeros(len(SIDES)))  # since set_state [m3]
    clipped: float = 0.0  # since set_state [m3]
    clip_events_steps: int = 0  # steps in which some depth had to be clipped

    def record(self, diag: np.ndarray) -> None:
        self.step_flux = np.asarray(diag[DIAG_SIDE_FLUX:DIAG_SIDE_FLUX + len(SIDES)], dtype=np.float64)
        self.total_flux = self.total_flux + self.step_flux
        clipped = float(diag[DIAG_CLIPPED])
        self.clipped += clipped
        self.clip_events_steps += int(clipped > 0.0)

    def step_by_side(self) -> dict[str, float]:
        return {side: float(q) for side, q in zip(SIDES, self.step_flux)}

    def total_by_side(self) -> dict[str, float]:
        return {side: float(q) for side, q in zip(SIDES, self.total_flux)}

    def as_dict(self) -> dict:
        return {"step_flux": self.step_flux.copy(), "total_flux": self.total_flux.copy(),
                "clipped": self.clipped, "clip_events_steps": self.clip_events_steps}

    @classmethod
    def from_dict(cls, d: dict) -> "VolumeLedger":
        return cls(np.array(d["step_flux"], dtype=np.float64), np.array(d["total_flux"], dtype=np.float64),
                   float(d["clipped"]), int(d["clip_events_steps"]))
