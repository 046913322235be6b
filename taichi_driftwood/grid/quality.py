"""How good a grid is for the finite volumes: orthogonality, aspect ratio and smoothness per cell.

- orthogonality deviation: |90 deg - the angle between the xi and eta grid lines| at a cell centre
  (from x_xi and x_eta); it is what the face-normal fluxes of a non-orthogonal cell get wrong;
- aspect ratio: cell length along / cell width across, |x_xi| / |x_eta|;
- expansion ratio (smoothness): the larger over smaller of the lengths (along) and widths (across) of
  neighbouring cells; near 1 for a smooth grid.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .grid import Grid


@dataclass(frozen=True)
class GridQuality:
    orthogonality_max_deg: float
    orthogonality_mean_deg: float
    aspect_min: float
    aspect_max: float
    expansion_max: float

    def __str__(self) -> str:
        return (f"orthogonality deviation max {self.orthogonality_max_deg:.2f} deg, mean "
                f"{self.orthogonality_mean_deg:.2f} deg; aspect {self.aspect_min:.2f} to {self.aspect_max:.2f}; "
                f"expansion ratio max {self.expansion_max:.3f}")


def _expansion(lengths: np.ndarray, axis: int) -> float:
    if lengths.shape[axis] < 2:
        return 1.0
    a, b = np.moveaxis(lengths, axis, 0)[1:], np.moveaxis(lengths, axis, 0)[:-1]
    return float(np.max(np.maximum(a / b, b / a)))


def grid_quality(grid: Grid) -> GridQuality:
    along = np.hypot(grid.x_xi, grid.y_xi)
    across = np.hypot(grid.x_eta, grid.y_eta)
    cos = (grid.x_xi * grid.x_eta + grid.y_xi * grid.y_eta) / (along * across)
    deviation = np.degrees(np.abs(np.arcsin(np.clip(cos, -1.0, 1.0))))
    aspect = along / across
    return GridQuality(float(deviation.max()), float(deviation.mean()), float(aspect.min()), float(aspect.max()),
                       max(_expansion(along, 0), _expansion(across, 1)))
