"""Water-surface profiles read off a flow state (the paper's Figs. 4-5 and 7-8) and the dam-up."""

from __future__ import annotations

import numpy as np


def longitudinal_profile(grid, z_s: np.ndarray, eta_fraction: float, s_range=None):
    """(s [m], z_s [m]) down the channel along the cell row nearest ``eta_fraction`` (0..1 across)."""
    if not 0.0 <= eta_fraction <= 1.0:
        raise ValueError(f"profile eta_fraction = {eta_fraction}: allowed range [0, 1]")
    j = min(int(eta_fraction * grid.nj), grid.nj - 1)
    s, z = grid.s_cell, z_s[:, j]
    if s_range is not None:
        keep = (s >= s_range[0]) & (s <= s_range[1])
        s, z = s[keep], z[keep]
    return s, z


def transverse_profile(grid, z_s: np.ndarray, s: float):
    """(distance across from the eta_min bank [m], z_s [m]) in the cell column nearest ``s``."""
    i = int(np.argmin(np.abs(grid.s_cell - s)))
    across = np.concatenate([[0.0], np.cumsum(grid.length_xiface[i])])
    return 0.5 * (across[1:] + across[:-1]), z_s[i, :]


def dam_up(grid, z_s_with: np.ndarray, z_s_without: np.ndarray, s_obstacle: float, upstream: float = 50.0,
           wet: np.ndarray | None = None) -> dict:
    """Rise of the water surface caused by the logs upstream of ``s_obstacle`` [m].

    ``max``: the largest rise in any wet cell within ``upstream`` metres upstream of the obstacle;
    ``section_mean``: the width-averaged rise in the cell column nearest ``s_obstacle - 10 m``.
    """
    rise = z_s_with - z_s_without
    if wet is not None:
        rise = np.where(wet, rise, np.nan)
    s = grid.s_cell
    window = (s >= s_obstacle - upstream) & (s <= s_obstacle)
    i = int(np.argmin(np.abs(s - (s_obstacle - 10.0))))
    return {"max": float(np.nanmax(rise[window])), "section_mean": float(np.nanmean(rise[i])),
            "section_s": float(s[i])}
