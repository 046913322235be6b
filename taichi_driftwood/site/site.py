"""Site: a scene's river laid out once, in NumPy (no Taichi), by :func:`taichi_driftwood.build.validate`.

Everything downstream derives from it instead of from the scene: the flow's cells (bed, roughness,
pier and tree drag), the DEM's obstacles and the catchers (build/simulation.py), the release poses of
the logs, the outlines the renderer draws, the grid of the result file.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..grid import Grid
from .release import LogPose
from .structures import PlacedPatch, PlacedPier


@dataclass(frozen=True, eq=False)
class Site:
    grid: Grid
    z_bed: np.ndarray  # (ni, nj) bed elevation at cell centres [m]
    manning: np.ndarray  # (ni, nj) Manning n [s/m^(1/3)]
    piers: tuple[PlacedPier, ...] = ()  # in scene order (pier 1 first)
    forest: tuple[PlacedPatch, ...] = ()
    release: LogPose | None = None  # the seeded poses of the logs at release; None without [logs]
    origin: tuple[float, float] = (0.0, 0.0)  # map coordinates [m] of the local (0, 0) of every x, y here

    @property
    def trees(self) -> np.ndarray:
        """(n, 2) every trunk centre [m], patch after patch."""
        return np.concatenate([p.trees for p in self.forest]) if self.forest else np.zeros((0, 2))

    @property
    def tree_radii(self) -> np.ndarray:
        """(n,) the trunk radius [m] of each of :attr:`trees`."""
        return np.concatenate([np.full(len(p.trees), 0.5 * p.config.diameter) for p in self.forest]) if self.forest \
            else np.zeros(0)
