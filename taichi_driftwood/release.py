"""Release patterns: where and how the logs enter the river.

Logs are placed as a cluster in a region of the channel given in channel coordinates
(centreline distance s [m], fraction across eta 0..1): centroids drawn uniformly, headings drawn
uniformly, each log accepted only if it keeps a clear gap to every log already placed and to both
banks. The generator is seeded, so a seed fixes the release exactly and ensembles vary it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .config.geometry import cell_of_point, distance_to_polyline

MAX_TRIES_PER_LOG = 2000


class ReleaseError(ValueError):
    """The requested logs do not fit in the release region."""


@dataclass(frozen=True)
class LogPose:
    centroid: np.ndarray  # (n, 2) [m]
    angle: np.ndarray  # (n,) heading of each log's axis [rad]
    length: np.ndarray  # (n,) [m]


def _segment_gap(p1, q1, p2, q2) -> float:
    """Shortest distance between segments p1-q1 and p2-q2 (2-D)."""
    def point_segment(p, a, b):
        ab = b - a
        t = np.clip(np.dot(p - a, ab) / max(np.dot(ab, ab), 1e-300), 0.0, 1.0)
        return np.linalg.norm(p - (a + t * ab))

    d1, d2 = q1 - p1, q2 - p2
    den = d1[0] * d2[1] - d1[1] * d2[0]
    if abs(den) > 1e-14:
        r = p2 - p1
        t = (r[0] * d2[1] - r[1] * d2[0]) / den
        u = (r[0] * d1[1] - r[1] * d1[0]) / den
        if 0.0 <= t <= 1.0 and 0.0 <= u <= 1.0:
            return 0.0
    return min(point_segment(p1, p2, q2), point_segment(q1, p2, q2), point_segment(p2, p1, q1), point_segment(q2, p1, q1))


def random_cluster(grid, lengths, diameter: float, s_range, eta_range, seed: int, gap: float | None = None,
                   heading_spread_deg: float = 180.0) -> LogPose:
    """Place ``len(lengths)`` logs of the given lengths without overlap in the region, each wholly in
    the channel (clear of the banks, neither end past the inlet or the outlet section).

    ``heading_spread_deg``: headings are drawn within +-spread/2 of the channel direction (180 =
    any heading). ``gap`` is the clear distance kept between logs and to the banks (default: one
    diameter).
    """
    rng = np.random.default_rng(seed)
    gap = diameter if gap is None else gap
    lengths = np.asarray(lengths, dtype=np.float64)
    banks = [grid.bank("eta_min"), grid.bank("eta_max")]
    placed: list[tuple[np.ndarray, np.ndarray]] = []
    centroids, angles = [], []
    for k, length in enumerate(lengths):
        for _ in range(MAX_TRIES_PER_LOG):
            s = rng.uniform(*s_range)
            c = grid.point_at(s, rng.uniform(*eta_range))
            t = grid.tangent_at(s)
            a = np.arctan2(t[1], t[0]) + np.deg2rad(heading_spread_deg) * (rng.random() - 0.5)
            half = 0.5 * length * np.array([np.cos(a), np.sin(a)])
            p, q = c - half, c + half
            clear = 0.5 * diameter + gap
            if any(distance_to_polyline(bank, *e) < clear for e in (p, q, c) for bank in banks):
                continue
            if cell_of_point(grid, *p) is None or cell_of_point(grid, *q) is None:  # past the inlet or outlet
                continue
            if any(_segment_gap(p, q, p2, q2) < diameter + gap for p2, q2 in placed):
                continue
            placed.append((p, q))
            centroids.append(c)
            angles.append(a)
            break
        else:
            raise ReleaseError(
                f"logs.release: could not place log {k + 1} of {len(lengths)} ({length:g} m) clear of the others and wholly "
                f"in the channel with its centre in "
                f"s = {list(s_range)} m, eta = {list(eta_range)}; enlarge the region or release fewer logs")
    return LogPose(np.array(centroids), np.array(angles), lengths)
