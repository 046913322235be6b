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
