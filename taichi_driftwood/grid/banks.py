"""A boundary-fitted grid between two bank lines: transfinite interpolation, then elliptic smoothing
toward orthogonality.

1. The banks are checked: both digitised downstream, the left one on the left, the channel outline
   (right bank, outlet section, left bank, inlet section) a simple ring: no bank crosses itself or
   the other.
2. ni = (mean bank length) / ds cells along; each bank is cut into ni equal arc lengths and the inlet
   and outlet sections (straight lines between the banks' ends) into nj equal parts; the interior
   nodes are the transfinite interpolation of these four sides (with straight sections, the straight
   lines between matching bank nodes).
3. Elliptic smoothing (Winslow; Thompson, Warsi and Mastin 1985, ch. 6), solved by Jacobi sweeps:
   alpha x_xixi - 2 beta x_xieta + gamma x_etaeta = 0 for x and y, alpha = |x_eta|^2,
   beta = x_xi . x_eta, gamma = |x_xi|^2: the inverse of a harmonic map, which straightens the grid
   lines and turns them toward orthogonality in the bends. The nodes of the banks and of the inlet
   and outlet sections stay on them but slide along them to the foot of the perpendicular from the
   next node inward (a Newton step of the projection each sweep, at most a quarter of the gap to a
   neighbour), so the grid lines meet the sides at right angles; the four corners stay fixed.
"""

from __future__ import annotations

import numpy as np

from .grid import Grid, GridError
from .points import polylines_crossing

SMOOTHING_SWEEPS = 2000  # at most this many Jacobi sweeps
SMOOTHING_TOLERANCE = 1e-7  # stop when no node moves more than this fraction of the smallest cell side
BANK_SLIDE_LIMIT = 0.25  # a bank node moves at most this fraction of the gap to its neighbour per sweep


def _arc(line: np.ndarray) -> np.ndarray:
    return np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(line, axis=0).T))])


def _at(line: np.ndarray, arc: np.ndarray, s) -> np.ndarray:
    """Points (n, 2) at arc lengths ``s`` along ``line``."""
    return np.stack([np.interp(s, arc, line[:, 0]), np.interp(s, arc, line[:, 1])], axis=-1)


def _tangent(line: np.ndarray, arc: np.ndarray, s) -> np.ndarray:
    """Unit tangents (n, 2) of the segments holding arc lengths ``s``."""
    k = np.clip(np.searchsorted(arc, s, side="right") - 1, 0, len(line) - 2)
    d = line[k + 1] - line[k]
    return d / np.hypot(*d.T)[:, None]


def checked_banks(right, left) -> tuple[np.ndarray, np.ndarray]:
    """The banks (n, 2) without repeated points, or a GridError saying what is wrong with them."""
    out = []
    for name, line in (("right", right), ("left", left)):
        line = np.asarray(line, dtype=np.float64)
        keep = np.concatenate([[True], np.hypot(*np.diff(line, axis=0).T) > 0])
        line = line[keep]
        if len(line) < 2:
            raise GridError(f"the {name} bank has fewer than 2 distinct points")
        out.append(line)
    right, left = out
    straight = np.hypot(*(right[0] - left[0])) + np.hypot(*(right[-1] - left[-1]))
    swapped = np.hypot(*(right[0] - left[-1])) + np.hypot(*(right[-1] - left[0]))
    if swapped < straight:
        raise GridError("the banks run in opposite directions; digitise both from upstream to downstream")
    ring = np.concatenate([right, left[::-1], right[:1]])
    crossing = polylines_crossing([ring], closed=True)
    if crossing is not None:
        raise GridError(f"the bank lines cross themselves or each other near x = {crossing[0]:.3f}, "
                        f"y = {crossing[1]:.3f} (the outline right bank, outlet, left bank, inlet must not cross)")
    x, y = ring[:-1].T
    if np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y) < 0:
        raise GridError("the left bank lies to the right of the right bank looking downstream; swap their names")
    return right, left


def between_banks(right, left, ds: float, nj: int, sweeps: int = SMOOTHING_SWEEPS) -> Grid:
    """The grid between the ``right`` (eta_min, j = 0) and ``left`` (eta_max, j = nj) bank polylines
    (n, 2) [m], digitised downstream: cells about ``ds`` [m] long, ``nj`` across; ``sweeps`` = 0 gives
    the transfinite interpolation alone."""
    if not ds > 0 or nj < 1:
        raise GridError(f"ds = {ds} m and nj = {nj}: allowed ds > 0, nj >= 1")
    right, left = checked_banks(right, left)
    arcs = [_arc(right), _arc(left)]
    ni = max(1, int(round(0.5 * (arcs[0][-1] + arcs[1][-1]) / ds)))
    s = [np.linspace(0.0, a[-1], ni + 1) for a in arcs]  # bank nodes' arc lengths
    eta = np.linspace(0.0, 1.0, nj + 1)[None, :, None]
    nodes = (1.0 - eta) * _at(right, arcs[0], s[0])[:, None] + eta * _at(left, arcs[1], s[1])[:, None]
    x, y = nodes[..., 0].copy(), nodes[..., 1].copy()
    smallest = min(np.min(np.hypot(*np.diff(nodes, axis=0).reshape(-1, 2).T)),
                   np.min(np.hypot(*np.diff(nodes, axis=1).reshape(-1, 2).T)))
    sections = [np.stack([right[k], left[k]]) for k in (0, -1)]
    sides = [(x[:, 0], y[:, 0], x[:, 1], y[:, 1], right, arcs[0], s[0]),  # right bank, from j = 1
             (x[:, nj], y[:, nj], x[:, nj - 1], y[:, nj - 1], left, arcs[1], s[1])]
    if ni > 1:
        sides += [(x[k], y[k], x[inward], y[inward], line, _arc(line), np.linspace(0.0, _arc(line)[-1], nj + 1))
                  for k, inward, line in ((0, 1, sections[0]), (ni, ni - 1, sections[1]))]
    for _ in range(sweeps if ni > 1 and nj > 1 else 0):
        moved = max([_sweep(x, y)] + [_slide(*side) for side in sides])
        if moved < SMOOTHING_TOLERANCE * smallest:
            break
    return Grid(x, y)


def _sweep(x: np.ndarray, y: np.ndarray) -> float:
    """One Jacobi sweep of Winslow's equations over the interior nodes (in place); the largest move [m]."""
    xe, xw, xn, xs = x[2:, 1:-1], x[:-2, 1:-1], x[1:-1, 2:], x[1:-1, :-2]
    ye, yw, yn, ys = y[2:, 1:-1], y[:-2, 1:-1], y[1:-1, 2:], y[1:-1, :-2]
    x_xi, y_xi, x_eta, y_eta = 0.5 * (xe - xw), 0.5 * (ye - yw), 0.5 * (xn - xs), 0.5 * (yn - ys)
    alpha, beta, gamma = x_eta ** 2 + y_eta ** 2, x_xi * x_eta + y_xi * y_eta, x_xi ** 2 + y_xi ** 2
    x_cross = 0.25 * (x[2:, 2:] - x[2:, :-2] - x[:-2, 2:] + x[:-2, :-2])
    y_cross = 0.25 * (y[2:, 2:] - y[2:, :-2] - y[:-2, 2:] + y[:-2, :-2])
    den = 2.0 * (alpha + gamma)
    x_new = (alpha * (xe + xw) + gamma * (xn + xs) - 2.0 * beta * x_cross) / den
    y_new = (alpha * (ye + yw) + gamma * (yn + ys) - 2.0 * beta * y_cross) / den
    moved = float(np.max(np.hypot(x_new - x[1:-1, 1:-1], y_new - y[1:-1, 1:-1]), initial=0.0))
    x[1:-1, 1:-1], y[1:-1, 1:-1] = x_new, y_new
    return moved


def _slide(x_side, y_side, x_inward, y_inward, line, arc, s) -> float:
    """The nodes of one side (views into the node arrays, corners excluded from the move) slid along
    their ``line`` toward the foot of the perpendicular from the next nodes inward (in place, ``s``
    their arc lengths updated); the largest move [m]."""
    inner = s[1:-1]
    foot = _at(line, arc, inner)
    t = _tangent(line, arc, inner)
    step = np.sum((np.stack([x_inward[1:-1], y_inward[1:-1]], axis=-1) - foot) * t, axis=-1)
    gap = BANK_SLIDE_LIMIT * np.minimum(inner - s[:-2], s[2:] - inner)
    s[1:-1] = inner + np.clip(step, -gap, gap)
    new = _at(line, arc, s[1:-1])
    moved = float(np.max(np.hypot(new[:, 0] - x_side[1:-1], new[:, 1] - y_side[1:-1]), initial=0.0))
    x_side[1:-1], y_side[1:-1] = new[:, 0], new[:, 1]
    return moved
