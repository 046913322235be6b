"""The boundary-fitted structured grid: what never changes about the river's geometry.

Computational coordinates: ``i`` runs along xi (down the channel), ``j`` along eta (across it, from
the ``eta_min`` bank to the ``eta_max`` bank). Physical coordinates are ``x, y`` [m]. Nodes are
``x_node[i, j]`` with shape (ni + 1, nj + 1); cell (i, j) is the quadrilateral of nodes
(i, j), (i+1, j), (i+1, j+1), (i, j+1).

Face names carry their staggered location:

- a *xi-face* ``(i, j)`` separates cells (i-1, j) and (i, j); arrays of shape (ni + 1, nj); its unit
  normal points towards +i;
- an *eta-face* ``(i, j)`` separates cells (i, j-1) and (i, j); shape (ni, nj + 1); normal towards +j.

In the finite-volume form of MODEL.md Eq. 11 the cell area is 1/J and the contravariant flux through a
xi-face is the face-normal flux times the face length, so the solver needs only the areas, face
lengths and normals below; the metrics xi_x, xi_y, eta_x, eta_y and J at cell centres are kept for
interpolation, the contravariant diagnostics of Eq. 10, and tests.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np


class GridError(ValueError):
    """A grid that cannot carry a finite-volume solution (inverted or degenerate cells)."""


@dataclass(frozen=True, eq=False)
class Grid:
    x_node: np.ndarray  # (ni+1, nj+1) node x [m]
    y_node: np.ndarray  # (ni+1, nj+1) node y [m]
    # Derived once in __post_init__ (read-only arrays):
    x_cell: np.ndarray = field(init=False)  # (ni, nj) cell centroid x [m]
    y_cell: np.ndarray = field(init=False)  # (ni, nj) cell centroid y [m]
    area_cell: np.ndarray = field(init=False)  # (ni, nj) cell area [m2] (= 1/J in Eq. 11)
    length_xiface: np.ndarray = field(init=False)  # (ni+1, nj) xi-face length [m]
    normal_xiface: np.ndarray = field(init=False)  # (ni+1, nj, 2) unit normal towards +i
    length_etaface: np.ndarray = field(init=False)  # (ni, nj+1) eta-face length [m]
    normal_etaface: np.ndarray = field(init=False)  # (ni, nj+1, 2) unit normal towards +j
    x_xi: np.ndarray = field(init=False)  # (ni, nj) dx/dxi at cell centres [m] (dxi = 1 per cell)
    y_xi: np.ndarray = field(init=False)
    x_eta: np.ndarray = field(init=False)
    y_eta: np.ndarray = field(init=False)
    xi_x: np.ndarray = field(init=False)  # (ni, nj) dxi/dx [1/m]
    xi_y: np.ndarray = field(init=False)
    eta_x: np.ndarray = field(init=False)
    eta_y: np.ndarray = field(init=False)
    jacobian: np.ndarray = field(init=False)  # (ni, nj) J = 1/(x_xi y_eta - x_eta y_xi) [1/m2]
    s_cell: np.ndarray = field(init=False)  # (ni,) distance down the centre eta-line at cell centres [m]

    def __post_init__(self):
        x = np.ascontiguousarray(self.x_node, dtype=np.float64)
        y = np.ascontiguousarray(self.y_node, dtype=np.float64)
        if x.ndim != 2 or x.shape != y.shape or x.shape[0] < 2 or x.shape[1] < 2:
            raise GridError(f"grid nodes: x and y must be 2-D arrays of the same shape (>= 2 x 2), got {x.shape} and {y.shape}")
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
            raise GridError("grid nodes: coordinates must be finite numbers")
        put = lambda name, value: object.__setattr__(self, name, _readonly(value))
        put("x_node", x)
        put("y_node", y)

        # Cell areas by the shoelace formula on the quadrilateral (exact for straight edges).
        x00, x10, x11, x01 = x[:-1, :-1], x[1:, :-1], x[1:, 1:], x[:-1, 1:]
        y00, y10, y11, y01 = y[:-1, :-1], y[1:, :-1], y[1:, 1:], y[:-1, 1:]
        area = 0.5 * ((x11 - x00) * (y01 - y10) - (x01 - x10) * (y11 - y00))
        bad = ~(area > 0.0)
        if np.any(bad):
            i, j = np.argwhere(bad)[0]
            raise GridError(
                f"grid nodes: {int(bad.sum())} inverted or degenerate cells (area <= 0), first at cell (i={i}, j={j}); "
                "nodes must run counter-clockwise: i down the channel, j from the eta_min to the eta_max bank")
        put("area_cell", area)
        # Polygon centroid of each quadrilateral (split into two triangles).
        a1 = 0.5 * ((x10 - x00) * (y11 - y00) - (x11 - x00) * (y10 - y00))
        a2 = area - a1
        put("x_cell", (a1 * (x00 + x10 + x11) + a2 * (x00 + x11 + x01)) / (3.0 * area))
        put("y_cell", (a1 * (y00 + y10 + y11) + a2 * (y00 + y11 + y01)) / (3.0 * area))

        # xi-faces: the edge from node (i, j) to (i, j+1); normal = edge rotated clockwise -> +i.
        dx, dy = x[:, 1:] - x[:, :-1], y[:, 1:] - y[:, :-1]
        length = np.hypot(dx, dy)
        put("length_xiface", length)
        put("normal_xiface", np.stack([dy / length, -dx / length], axis=-1))
        # eta-faces: the edge from node (i, j) to (i+1, j); normal = edge rotated anticlockwise -> +j.
        dx, dy = x[1:, :] - x[:-1, :], y[1:, :] - y[:-1, :]
        length = np.hypot(dx, dy)
        put("length_etaface", length)
        put("normal_etaface", np.stack([-dy / length, dx / length], axis=-1))

        # Metrics at cell centres: central differences of the nodes in index space (d xi = d eta = 1).
        x_xi = 0.5 * ((x10 - x00) + (x11 - x01))
        y_xi = 0.5 * ((y10 - y00) + (y11 - y01))
        x_eta = 0.5 * ((x01 - x00) + (x11 - x10))
        y_eta = 0.5 * ((y01 - y00) + (y11 - y10))
        det = x_xi * y_eta - x_eta * y_xi
        put("x_xi", x_xi)
        put("y_xi", y_xi)
        put("x_eta", x_eta)
        put("y_eta", y_eta)
        put("xi_x", y_eta / det)
        put("xi_y", -x_eta / det)
        put("eta_x", -y_xi / det)
        put("eta_y", x_xi / det)
        put("jacobian", 1.0 / det)

        xm, ym = self.centre_line()
        seg = np.hypot(np.diff(xm), np.diff(ym))
        s_node = np.concatenate([[0.0], np.cumsum(seg)])
        put("s_cell", 0.5 * (s_node[1:] + s_node[:-1]))

    @property
    def ni(self) -> int:
        """Number of cells along xi (down the channel)."""
        return self.x_node.shape[0] - 1

    @property
    def nj(self) -> int:
        """Number of cells along eta (across the channel)."""
        return self.x_node.shape[1] - 1

    @property
    def shape(self) -> tuple[int, int]:
        return (self.ni, self.nj)

    def centre_line(self) -> tuple[np.ndarray, np.ndarray]:
        """Node coordinates (ni+1,) of the middle eta-line (averaged when nj is odd)."""
        x, y = self.x_node, self.y_node
        if self.nj % 2 == 0:
            return x[:, self.nj // 2].copy(), y[:, self.nj // 2].copy()
        a, b = self.nj // 2, self.nj // 2 + 1
        return 0.5 * (x[:, a] + x[:, b]), 0.5 * (y[:, a] + y[:, b])

    def bank(self, side: str) -> np.ndarray:
        """The boundary line of one bank as an (ni+1, 2) polyline: side 'eta_min' or 'eta_max'."""
        if side == "eta_min":
            return np.stack([self.x_node[:, 0], self.y_node[:, 0]], axis=-1)
        if side == "eta_max":
            return np.stack([self.x_node[:, -1], self.y_node[:, -1]], axis=-1)
        raise ValueError(f"bank side = {side!r}: allowed values are 'eta_min', 'eta_max'")

    def section(self, side: str) -> np.ndarray:
        """The inlet ('xi_min') or outlet ('xi_max') cross-section line as an (nj+1, 2) polyline."""
        k = {"xi_min": 0, "xi_max": -1}.get(side)
        if k is None:
            raise ValueError(f"section side = {side!r}: allowed values are 'xi_min', 'xi_max'")
        return np.stack([self.x_node[k, :], self.y_node[k, :]], axis=-1)

    @property
    def eta_fraction_cell(self) -> np.ndarray:
        """(ni, nj) position across the channel at cell centres, 0 at eta_min to 1 at eta_max."""
        return np.broadcast_to((np.arange(self.nj) + 0.5) / self.nj, self.shape).copy()

    def point_at(self, s, eta_fraction):
        """Physical point(s) [m] at centreline distance ``s`` [m] and fraction ``eta_fraction`` across
        (0 at the eta_min bank, 1 at eta_max), interpolating the nodes linearly in (s, eta)."""
        s = np.asarray(s, dtype=np.float64)
        f = np.asarray(eta_fraction, dtype=np.float64)
        fi = np.clip(np.interp(s, self.s_node_centre, np.arange(self.ni + 1)), 0.0, self.ni)
        fj = np.clip(f * self.nj, 0.0, self.nj)
        i0 = np.minimum(np.floor(fi).astype(int), self.ni - 1)
        j0 = np.minimum(np.floor(fj).astype(int), self.nj - 1)
        a, b = fi - i0, fj - j0

        def bilinear(q):
            return ((1 - a) * (1 - b) * q[i0, j0] + a * (1 - b) * q[i0 + 1, j0]
                    + a * b * q[i0 + 1, j0 + 1] + (1 - a) * b * q[i0, j0 + 1])

        return np.stack([bilinear(self.x_node), bilinear(self.y_node)], axis=-1)

    @cached_property
    def s_node_centre(self) -> np.ndarray:
        """(ni+1,) distance down the centre eta-line at its nodes [m] (point_at interpolates in it)."""
        xm, ym = self.centre_line()
        return np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(xm), np.diff(ym)))])

    @cached_property
    def _tangent_offset(self) -> float:
        """Half the mean cell length [m]: tangent_at differences the centreline over it."""
        return 0.5 * float(np.mean(np.diff(self.s_cell))) if self.ni > 1 else 1.0

    def tangent_at(self, s) -> np.ndarray:
        """Unit vector(s) down the channel at centreline distance ``s`` [m]."""
        ds = self._tangent_offset
        p = self.point_at(np.asarray(s) + ds, 0.5) - self.point_at(np.asarray(s) - ds, 0.5)
        return p / np.linalg.norm(p, axis=-1, keepdims=True)

    @property
    def length(self) -> float:
        """Length of the centre eta-line [m]."""
        xm, ym = self.centre_line()
        return float(np.hypot(np.diff(xm), np.diff(ym)).sum())

    def total_area(self) -> float:
        return float(self.area_cell.sum())


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=np.float64)
    a.setflags(write=False)
    return a
