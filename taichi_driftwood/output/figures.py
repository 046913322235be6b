"""PNG figures of a driftwood run: accumulation over time, water-surface profiles with and without
logs (the paper's Figs. 4-5, 7-8). Headless (Agg)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..analysis import longitudinal_profile, transverse_profile  # noqa: E402


def accumulation_figure(path: str | Path, history, labels: list[str], n_logs: int) -> Path:
    """Logs caught at each catcher, and the accumulation ratio, against time."""
    t = np.asarray(history.time) / 60.0
    counts = np.asarray(history.caught_per_catcher).reshape(len(t), -1)
    fig, (ax, ax2) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    for k, label in enumerate(labels):
        ax.plot(t, counts[:, k], label=label)
    ax.set_ylabel("logs caught")
    ax.legend(loc="upper left", fontsize=8)
    ax.grid(alpha=0.3)
    ax2.plot(t, history.ratio, "k-")
    ax2.set_ylabel(f"accumulation ratio (of {n_logs})")
    ax2.set_xlabel("time [min]")
    ax2.set_ylim(0, 1)
    ax2.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return Path(path)


def profile_figure(path: str | Path, grid, z_s_with, z_s_without, eta_fraction: float, s_section: float,
                   s_range, label_line: str) -> Path:
    """Longitudinal profile along ``eta_fraction`` and transverse profile at ``s_section``, with and
    without logs (the water-surface rise upstream of the jam is the dam-up)."""
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(12, 4.5))
    for z, style, label in ((z_s_without, "b--", "without logs"), (z_s_with, "r-", "with logs")):
        s, zl = longitudinal_profile(grid, z, eta_fraction, s_range)
        ax.plot(s, zl, style, label=label)
        across, zt = transverse_profile(grid, z, s_section)
        ax2.plot(across, zt, style, label=label)
    ax.set_xlabel("distance down the centreline s [m]")
    ax.set_ylabel("water surface z_s [m]")
    ax.set_title(f"longitudinal profile {label_line}")
    ax.legend()
    ax.grid(alpha=0.3)
    ax2.set_xlabel("distance across from the outer (eta_min) bank [m]")
    ax2.set_ylabel("water surface z_s [m]")
    ax2.set_title(f"transverse profile at s = {s_section:.0f} m")
    ax2.legend()
    ax2.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return Path(path)
