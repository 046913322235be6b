"""Points against a grid, in NumPy: the cell holding a point, the distance to a polyline (a bank)."""

from __future__ import annotations

import numpy as np

from .grid import Grid


def cell_of_point(grid: Grid, x: float, y: float, rows: slice = slice(None)) -> tuple[int, int] | None:
    """The cell (i, j) whose quadrilateral holds (x, y), or None outside the grid (or outside the
    cell rows ``rows``, when given: a cheaper search near a known section)."""
    start = rows.start or 0
    stop = None if rows.stop is None else rows.stop + 1  # node rows: one more than cell rows
    X, Y = grid.x_node[rows.start:stop], grid.y_node[rows.start:stop]
    corners = [(X[:-1, :-1], Y[:-1, :-1]), (X[1:, :-1], Y[1:, :-1]), (X[1:, 1:], Y[1:, 1:]), (X[:-1, 1:], Y[:-1, 1:])]
    inside = np.ones((X.shape[0] - 1, X.shape[1] - 1), dtype=bool)
    for (xa, ya), (xb, yb) in zip(corners, corners[1:] + corners[:1]):  # counter-clockwise edges
        inside &= (xb - xa) * (y - ya) - (yb - ya) * (x - xa) >= -1e-12 * (np.abs(xb - xa) + np.abs(yb - ya)) ** 2
    hits = np.argwhere(inside)
    return (start + int(hits[0, 0]), int(hits[0, 1])) if len(hits) else None


def distance_to_polyline(points: np.ndarray, x: float, y: float) -> float:
    """Shortest distance [m] from (x, y) to the polyline through ``points`` (n, 2)."""
    a, b = points[:-1], points[1:]
    ab = b - a
    t = np.clip(((x - a[:, 0]) * ab[:, 0] + (y - a[:, 1]) * ab[:, 1]) / np.maximum((ab ** 2).sum(axis=1), 1e-300), 0, 1)
    px, py = a[:, 0] + t * ab[:, 0], a[:, 1] + t * ab[:, 1]
    return float(np.min(np.hypot(px - x, py - y)))


def _segments_cross(p, q, r, s) -> np.ndarray:
    """Whether segment p[k]-q[k] properly crosses or touches r[k]-s[k] (arrays (n, 2))."""
    def orient(a, b, c):
        return np.sign((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))
    return (orient(p, q, r) != orient(p, q, s)) & (orient(r, s, p) != orient(r, s, q))


def channel_crossing(grid: Grid) -> np.ndarray | None:
    """A point [m] where the channel crosses itself (a bank crosses a bank, its own or the other,
    away from its neighbouring segments), or None."""
    return polylines_crossing([grid.bank("eta_min"), grid.bank("eta_max")])


def polylines_crossing(lines, closed: bool = False) -> np.ndarray | None:
    """A point [m] where polylines (each (n, 2)) cross or touch one another or themselves, away from a
    segment's neighbours on its own line, or None; ``closed``: the one line given is a ring, its last
    segment the neighbour of its first. The segments are hashed on cells as large as the longest one,
    so only segments in neighbouring cells are compared."""
    starts = np.concatenate([b[:-1] for b in lines])
    ends = np.concatenate([b[1:] for b in lines])
    owner = np.concatenate([np.full(len(b) - 1, k) for k, b in enumerate(lines)])
    index = np.concatenate([np.arange(len(b) - 1) for b in lines])
    ring = len(starts) if closed else -1  # segments 0 and ring - 1 are neighbours on a ring
    size = max(float(np.max(np.hypot(*(ends - starts).T))), 1e-9)
    cells = np.floor(np.minimum(starts, ends) / size).astype(np.int64)
    buckets: dict[tuple[int, int], list[int]] = {}
    for k, (cx, cy) in enumerate(cells):
        buckets.setdefault((int(cx), int(cy)), []).append(k)
    pairs = []
    for (cx, cy), members in buckets.items():
        near = [m for dx in (-1, 0, 1) for dy in (-1, 0, 1) for m in buckets.get((cx + dx, cy + dy), ())]
        for a in members:
            pairs += [(a, b) for b in near if b > a and not (owner[a] == owner[b] and (
                abs(index[a] - index[b]) <= 1 or abs(index[a] - index[b]) == ring - 1))]
    if not pairs:
        return None
    a, b = np.array(pairs).T
    hit = _segments_cross(starts[a], ends[a], starts[b], ends[b])
    return None if not hit.any() else 0.5 * (starts[a[hit][0]] + ends[a[hit][0]])


def inside_polygon(polygon: np.ndarray, x, y) -> np.ndarray:
    """Whether each point (x, y) lies inside the polygon (n, 2) (even-odd rule, any orientation)."""
    x, y = np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
    inside = np.zeros(np.broadcast(x, y).shape, dtype=bool)
    for (xa, ya), (xb, yb) in zip(polygon, np.roll(polygon, -1, axis=0)):
        straddles = (ya > y) != (yb > y)
        with np.errstate(divide="ignore", invalid="ignore"):
            crossing = xa + (y - ya) * (xb - xa) / (yb - ya)
        inside ^= straddles & (x < crossing)
    return inside
