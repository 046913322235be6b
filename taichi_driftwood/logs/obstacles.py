"""Fixed obstacles for the logs: circular piers and trees, rectangular piers, and the two banks.

Obstacles act on elements with the contact law of Eq. 4 as fixed partners (MODEL.md section 1: the
paper builds piers and trees from DEM elements; the banks are our addition). Each obstacle kind has
a pointwise geometry function returning (overlap, normal from the element towards the obstacle).
Banks are one-sided walls: an element behind a bank line is pushed back into the water however
deep it got, so no log leaves the channel. All obstacles are binned once into a static spatial
hash (compressed rows), so the work per element does not depend on obstacles far away.
"""

import math
from dataclasses import dataclass, field

import numpy as np
import taichi as ti

from .. import runtime
from .neighbours import bucket_of, buckets_host, cells_host, cell_of, table_size_for

CIRCLE_COLUMNS = 3      # x, y, radius [m]
RECTANGLE_COLUMNS = 5   # x, y, half_length, half_width [m], angle of the length axis [rad]
REACH_CELLS = 2.0       # obstacles are binned this many cells deep around (and behind) their surface


def _empty(columns: int) -> np.ndarray:
    return np.zeros((0, columns))


def _padded(rows: np.ndarray, n: int) -> np.ndarray:
    """``rows`` padded with zero rows to n (fields of absent kinds keep one unused entry)."""
    out = np.zeros((n, rows.shape[1]))
    out[: len(rows)] = rows
    return out


@dataclass(frozen=True)
class Obstacles:
    """Fixed obstacles. ``left_bank`` and ``right_bank`` are (n, 2) polylines bounding the channel
    (the grid's lines eta = 0 and eta = max); the water lies between them."""

    circles: np.ndarray = field(default_factory=lambda: _empty(CIRCLE_COLUMNS))
    rectangles: np.ndarray = field(default_factory=lambda: _empty(RECTANGLE_COLUMNS))
    left_bank: np.ndarray | None = None
    right_bank: np.ndarray | None = None

    def __post_init__(self):
        for name, columns in (("circles", CIRCLE_COLUMNS), ("rectangles", RECTANGLE_COLUMNS)):
            value = np.asarray(getattr(self, name), dtype=np.float64).reshape(-1, columns)
            object.__setattr__(self, name, value)
        if (self.left_bank is None) != (self.right_bank is None):
            raise ValueError("Obstacles: give both banks or neither")
        for name in ("left_bank", "right_bank"):
            if getattr(self, name) is not None:
                line = np.asarray(getattr(self, name), dtype=np.float64)
                if line.ndim != 2 or line.shape[1] != 2 or len(line) < 2:
                    raise ValueError(f"Obstacles.{name} must be an (n >= 2, 2) polyline")
                object.__setattr__(self, name, line)
        if np.any(self.circles[:, 2] <= 0) or np.any(self.rectangles[:, 2:4] <= 0):
            raise ValueError("Obstacles: radii and half sizes must be > 0")

    def bank_segments(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Bank segments (start, end, unit normal into the water, owns-end flag), both banks.

        Each segment owns its start vertex; the last segment of a bank also owns its end, so that a
        convex corner acts once, not twice. The water side follows from the orientation of the
        channel outline left bank + reversed right bank.
        """
        if self.left_bank is None:
            return _empty(2), _empty(2), _empty(2), np.zeros(0, dtype=np.int32)
        outline = np.vstack([self.left_bank, self.right_bank[::-1]])
        x, y = outline[:, 0], outline[:, 1]
        anticlockwise = np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y) > 0
        starts, ends, normals, owns = [], [], [], []
        for line, side in ((self.left_bank, 1.0), (self.right_bank, -1.0)):
            direction = np.diff(line, axis=0)
            left = np.stack([-direction[:, 1], direction[:, 0]], axis=1)
            left /= np.linalg.norm(left, axis=1, keepdims=True)
            normals.append(left * side * (1.0 if anticlockwise else -1.0))
            starts.append(line[:-1])
            ends.append(line[1:])
            flags = np.zeros(len(direction), dtype=np.int32)
            flags[-1] = 1
            owns.append(flags)
        return np.vstack(starts), np.vstack(ends), np.vstack(normals), np.concatenate(owns)

    def kinds_and_indices(self, ids) -> tuple[np.ndarray, np.ndarray]:
        """The obstacles of the contact search's ids (bank segments, left bank first, then circles,
        then rectangles: :func:`static_bins`) as (kind: "left_bank", "right_bank", "circle" or
        "rectangle"; index within the kind: segment k joins vertices k and k + 1 of its bank, circles
        and rectangles are rows of their arrays)."""
        ids = np.asarray(ids, dtype=np.int64)
        left = 0 if self.left_bank is None else len(self.left_bank) - 1
        right = 0 if self.right_bank is None else len(self.right_bank) - 1
        starts = np.cumsum([0, left, right, len(self.circles)])   # first id of each kind
        names = np.array(["left_bank", "right_bank", "circle", "rectangle"])
        kind = np.searchsorted(starts, ids, side="right") - 1
        return names[kind], ids - starts[kind]


def _segment_distance(points, a, b):
    ab = b - a
    t = np.clip(((points - a) @ ab) / max(ab @ ab, np.finfo(float).tiny), 0.0, 1.0)
    return np.linalg.norm(points - (a + t[:, None] * ab), axis=1)


def _rectangle_sdf(points, rect):
    c, s = math.cos(rect[4]), math.sin(rect[4])
    local = (points - rect[:2]) @ np.array([[c, -s], [s, c]])
    q = np.abs(local) - rect[2:4]
    outside = np.linalg.norm(np.maximum(q, 0.0), axis=1)
    return outside + np.minimum(np.max(q, axis=1), 0.0)


def static_bins(obstacles: Obstacles, cell_size: float, margin: float) -> tuple[np.ndarray, np.ndarray, int]:
    """Bin every obstacle into the hashed cells within ``REACH_CELLS`` cells plus ``margin`` of its
    surface (and all cells inside it). Obstacle ids: bank segments, then circles, then rectangles.
    Returns the compressed rows (bucket starts, obstacle ids sorted within each bucket) and the
    hash mask."""
    a, b, _, _ = obstacles.bank_segments()
    reach = REACH_CELLS * cell_size + margin + cell_size * math.sqrt(0.5)  # + half diagonal: cell centres
    shapes = ([("segment", (a[k], b[k])) for k in range(len(a))]
              + [("circle", c) for c in obstacles.circles]
              + [("rectangle", r) for r in obstacles.rectangles])
    cell_ids, obstacle_ids = [], []
    for oid, (kind, data) in enumerate(shapes):
        if kind == "segment":
            low, high = np.minimum(*data), np.maximum(*data)
        elif kind == "circle":
            low, high = data[:2] - data[2], data[:2] + data[2]
        else:
            extent = math.hypot(data[2], data[3])
            low, high = data[:2] - extent, data[:2] + extent
        lo = cells_host((low - reach)[None], cell_size)[0]
        hi = cells_host((high + reach)[None], cell_size)[0]
        gx, gy = np.meshgrid(np.arange(lo[0], hi[0] + 1), np.arange(lo[1], hi[1] + 1), indexing="ij")
        cells = np.stack([gx.ravel(), gy.ravel()], axis=1)
        centres = (cells + 0.5) * cell_size
        if kind == "segment":
            distance = _segment_distance(centres, *data)
        elif kind == "circle":
            distance = np.linalg.norm(centres - data[:2], axis=1) - data[2]
        else:
            distance = _rectangle_sdf(centres, data)
        near = cells[distance <= reach]
        cell_ids.append(near)
        obstacle_ids.append(np.full(len(near), oid))
    n_cells = sum(len(c) for c in cell_ids)
    mask = table_size_for(n_cells) - 1
    if n_cells == 0:
        return np.zeros(mask + 2, dtype=np.int32), np.zeros(1, dtype=np.int32), mask
    buckets = buckets_host(np.vstack(cell_ids), mask)
    pairs = np.unique(np.stack([buckets, np.concatenate(obstacle_ids)], axis=1), axis=0)
    starts = np.searchsorted(pairs[:, 0], np.arange(mask + 2)).astype(np.int32)
    return starts, pairs[:, 1].astype(np.int32), mask


@ti.func
def circle_contact(x, r, centre, radius):
    """(overlap, normal) of an element (centre x, radius r) with a circular pier or tree."""
    gap = x - centre
    distance = gap.norm()
    outward = ti.Vector([1.0, 0.0])
    if distance > 0.0:
        outward = gap / distance
    return r + radius - distance, -outward


@ti.func
def rectangle_contact(x, r, centre, half, axis):
    """(overlap, normal) of an element with a rectangle (half sizes ``half`` along its unit ``axis``
    and across it). Inside, the element is pushed out through the nearest face."""
    across = ti.Vector([-axis[1], axis[0]])
    gap = x - centre
    local = ti.Vector([gap.dot(axis), gap.dot(across)])
    q = ti.abs(local) - half
    sign = ti.Vector([1.0 if local[0] >= 0.0 else -1.0, 1.0 if local[1] >= 0.0 else -1.0])
    signed_distance = 0.0
    outward_local = ti.Vector([0.0, 0.0])
    if q.max() > 0.0:
        outside = ti.max(q, 0.0)
        signed_distance = outside.norm()
        outward_local = sign * outside / signed_distance
    elif q[0] > q[1]:
        signed_distance = q[0]
        outward_local = ti.Vector([sign[0], 0.0])
    else:
        signed_distance = q[1]
        outward_local = ti.Vector([0.0, sign[1]])
    outward = outward_local[0] * axis + outward_local[1] * across
    return r - signed_distance, -outward


@ti.func
def bank_contact(x, r, a, b, water_normal, owns_end):
    """(overlap, normal) of an element with a one-sided bank segment a-b whose water side is
    ``water_normal``. Across the segment's span the signed distance counts, so behind the line the
    overlap keeps growing and pushes towards the water. Beyond the span the nearest vertex acts only
    on the water side and only for the segment that owns it (each vertex acts once)."""
    ab = b - a
    s = (x - a).dot(ab) / ab.dot(ab)
    t = ti.math.clamp(s, 0.0, 1.0)
    gap = x - (a + t * ab)
    distance = gap.norm()
    overlap = -distance
    outward = water_normal
    if s > 0.0 and s < 1.0:
        overlap = r - gap.dot(water_normal)
    elif (s <= 0.0 or owns_end) and gap.dot(water_normal) >= 0.0 and distance > 0.0:
        overlap = r - distance
        outward = gap / distance
    return overlap, -outward


@ti.func
def bank_within(x, r, a, b, water_normal, margin):
    """Whether a bank segment a-b may touch an element of radius r whose centre lies anywhere within
    ``margin`` of x (a superset test for the Verlet list of obstacles): its centre is within
    r + margin of the segment (the vertices act at most that far), or within r + margin of the
    bank line's water side or behind it, across the span widened by ``margin`` at both ends."""
    ab = b - a
    length = ab.norm()
    s = (x - a).dot(ab) / (length * length)
    t = ti.math.clamp(s, 0.0, 1.0)
    gap = x - (a + t * ab)
    widen = margin / length
    return gap.norm() < r + margin or (-widen < s < 1.0 + widen and (x - a).dot(water_normal) < r + margin)


@ti.data_oriented
class ObstacleField:
    """The obstacles on the device with their static bins; ``contact(o, x, r)`` gives the geometry
    of obstacle ``o`` (id as in :func:`static_bins`) with an element, ``within(o, x, r, margin)``
    whether it may touch one that moves at most ``margin`` from x. ``margin``: the bins hold every
    obstacle within REACH_CELLS cells plus ``margin`` of a cell, so the bin of the cell an element
    is listed in holds every obstacle it can touch before it has moved ``margin``."""

    def __init__(self, obstacles: Obstacles, cell_size: float, margin: float):
        a, b, normals, owns = obstacles.bank_segments()
        self.n_segments, self.n_circles = len(a), len(obstacles.circles)
        self.n_rectangles = len(obstacles.rectangles)
        self.count = self.n_segments + self.n_circles + self.n_rectangles
        self.cell_size = cell_size
        starts, ids, self.mask = static_bins(obstacles, cell_size, margin)
        ns, nc, nr = max(self.n_segments, 1), max(self.n_circles, 1), max(self.n_rectangles, 1)
        self.segment_start = ti.Vector.field(2, float, ns)          # [m]
        self.segment_end = ti.Vector.field(2, float, ns)            # [m]
        self.segment_water_normal = ti.Vector.field(2, float, ns)   # unit, into the water
        self.segment_owns_end = ti.field(ti.i32, ns)                # 1: the end vertex acts too
        self.circle = ti.Vector.field(3, float, nc)                 # x, y, radius [m]
        self.rectangle_centre = ti.Vector.field(2, float, nr)       # [m]
        self.rectangle_half = ti.Vector.field(2, float, nr)         # half length, half width [m]
        self.rectangle_axis = ti.Vector.field(2, float, nr)         # unit vector of the length
        self.bin_start = ti.field(ti.i32, len(starts))   # compressed rows: bucket -> first id
        self.bin_item = ti.field(ti.i32, len(ids))       # obstacle ids, sorted within a bucket
        if self.count:
            rect = obstacles.rectangles
            axis = np.stack([np.cos(rect[:, 4]), np.sin(rect[:, 4])], axis=1)
            segments = np.hstack([a, b, normals, owns[:, None]])
            self._load(runtime.real_array(_padded(segments, ns)), runtime.real_array(_padded(obstacles.circles, nc)),
                       runtime.real_array(_padded(np.hstack([rect[:, 0:4], axis]), nr)), starts, ids)

    @ti.kernel
    def _load(self, segments: ti.types.ndarray(), circles: ti.types.ndarray(), rectangles: ti.types.ndarray(),
              starts: ti.types.ndarray(), ids: ti.types.ndarray()):
        """Copy the host arrays in (one kernel: no per-field copy kernels to compile)."""
        for k in range(segments.shape[0]):
            self.segment_start[k] = ti.Vector([segments[k, 0], segments[k, 1]])
            self.segment_end[k] = ti.Vector([segments[k, 2], segments[k, 3]])
            self.segment_water_normal[k] = ti.Vector([segments[k, 4], segments[k, 5]])
            self.segment_owns_end[k] = ti.cast(segments[k, 6], ti.i32)
        for k in range(circles.shape[0]):
            self.circle[k] = ti.Vector([circles[k, 0], circles[k, 1], circles[k, 2]])
        for k in range(rectangles.shape[0]):
            self.rectangle_centre[k] = ti.Vector([rectangles[k, 0], rectangles[k, 1]])
            self.rectangle_half[k] = ti.Vector([rectangles[k, 2], rectangles[k, 3]])
            self.rectangle_axis[k] = ti.Vector([rectangles[k, 4], rectangles[k, 5]])
        for k in range(starts.shape[0]):
            self.bin_start[k] = starts[k]
        for k in range(ids.shape[0]):
            self.bin_item[k] = ids[k]

    @ti.func
    def bin_of(self, x):
        """Bucket of the static bins holding the obstacles that may touch an element at x."""
        return bucket_of(cell_of(x, self.cell_size), self.mask)

    @ti.func
    def within(self, o, x, r, margin):
        """Whether obstacle o may touch an element of radius r whose centre is anywhere within
        ``margin`` of x. Circles and rectangles: their overlap with radius r + margin at x (their
        signed distance changes no faster than the element moves); banks: :func:`bank_within`."""
        found = False
        if ti.static(self.n_segments > 0):
            if o < self.n_segments:
                found = bank_within(x, r, self.segment_start[o], self.segment_end[o],
                                    self.segment_water_normal[o], margin)
        if ti.static(self.n_circles + self.n_rectangles > 0):
            if o >= self.n_segments:
                overlap, _ = self.contact(o, x, r + margin)
                found = overlap > 0.0
        return found

    @ti.func
    def contact(self, o, x, r):
        """(overlap, normal towards the obstacle) of element (x, r) with obstacle o."""
        overlap = -1.0
        normal = ti.Vector([1.0, 0.0])
        if ti.static(self.n_segments > 0):
            if o < self.n_segments:
                overlap, normal = bank_contact(x, r, self.segment_start[o], self.segment_end[o],
                                               self.segment_water_normal[o], self.segment_owns_end[o] != 0)
        if ti.static(self.n_circles > 0):
            k = o - self.n_segments
            if 0 <= k < self.n_circles:
                c = self.circle[k]
                overlap, normal = circle_contact(x, r, ti.Vector([c[0], c[1]]), c[2])
        if ti.static(self.n_rectangles > 0):
            k = o - self.n_segments - self.n_circles
            if k >= 0:
                overlap, normal = rectangle_contact(x, r, self.rectangle_centre[k], self.rectangle_half[k],
                                                    self.rectangle_axis[k])
        return overlap, normal
