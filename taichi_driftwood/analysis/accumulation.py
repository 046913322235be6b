"""Which logs are caught, and by what (the accumulation ratio of the paper's Fig. 3).

Definitions (our choice; the paper gives none):

- a log *rests* when its centroid speed has stayed below ``rest_speed`` [m/s] for at least
  ``rest_time`` [s] (checked at every call of :meth:`AccumulationTracker.update`);
- a resting log is *caught at catcher k* (a pier, or the forest) when k holds it: when the
  contact forces of the last DEM step (:class:`Loads`) carry load from it to k, pressing on k
  directly or through a chain of resting logs pressed together. A log with load paths to several
  catchers belongs to the one of its strongest path: the path whose weakest contact force is the
  largest (direct: the catcher it presses on hardest; ties: the lower catcher index). So a log in a
  pier jam that brushes a tree is the pier's;
- a resting log that no load path reaches (or every log, without :class:`Loads`) is caught at k
  when one of its elements touches k (surface gap below ``touch_gap`` [m]) or when it touches a
  resting log caught at k, reached in the fewest links (ties: the lower catcher index);
- accumulation ratio = logs caught / logs released.
"""

from __future__ import annotations

import heapq
from collections import deque
from dataclasses import dataclass

import numpy as np

from ..logs.neighbours import HALF_STENCIL, buckets_host, cells_host, table_size_for

NOT_CAUGHT = -1


@dataclass(frozen=True)
class Catcher:
    """A fixed obstacle that can hold logs: circles (one pier, or all the trees of a forest) or a
    rotated rectangle (a pier); ``label`` names it in outputs ('pier 1', 'forest')."""

    label: str
    centres: np.ndarray  # (n, 2) [m]
    radii: np.ndarray | None = None  # (n,) circles [m]
    half_size: tuple[float, float] | None = None  # rectangle half-length (along angle), half-width [m]
    angle_deg: float = 0.0

    def gap(self, points: np.ndarray, point_radii: np.ndarray) -> np.ndarray:
        """Surface gap [m] between each sphere (points, radii) and the nearest part of the catcher."""
        if self.half_size is not None:
            c, s = np.cos(np.deg2rad(self.angle_deg)), np.sin(np.deg2rad(self.angle_deg))
            d = points - self.centres[0]
            local = np.stack([c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1]], axis=-1)
            outside = np.maximum(np.abs(local) - np.asarray(self.half_size), 0.0)
            return np.hypot(outside[:, 0], outside[:, 1]) - point_radii
        best = np.full(len(points), np.inf)
        lo, hi = points.min(axis=0) - 1.0, points.max(axis=0) + 1.0
        near = np.all((self.centres + self.radii[:, None] >= lo) & (self.centres - self.radii[:, None] <= hi), axis=1)
        for centre, radius in zip(self.centres[near], self.radii[near]):
            best = np.minimum(best, np.hypot(*(points - centre).T) - radius - point_radii)
        return best


@dataclass(frozen=True)
class Loads:
    """The normal contact forces of the last DEM step, summed per log: ``held`` (n, 3) rows
    (log, catcher index, force [N]) of a log pressed on a catcher, ``pairs`` (m, 3) rows
    (log a, log b, force [N]) of two logs pressed together."""

    held: np.ndarray
    pairs: np.ndarray


class AccumulationTracker:
    """Rest clocks per log and the caught-by bookkeeping, updated on an output schedule."""

    def __init__(self, catchers: list[Catcher], n_logs: int, *, rest_speed: float, rest_time: float,
                 touch_gap: float):
        for name, value in (("rest_speed", rest_speed), ("rest_time", rest_time), ("touch_gap", touch_gap)):
            if not value >= 0:
                raise ValueError(f"accumulation {name} = {value}: allowed range >= 0")
        self.catchers = list(catchers)
        self.rest_speed, self.rest_time, self.touch_gap = rest_speed, rest_time, touch_gap
        self.still_since = np.full(n_logs, np.nan)  # time the log last became slow [s]
        self.caught_by = np.full(n_logs, NOT_CAUGHT, dtype=np.int32)
        self.released = np.zeros(n_logs, dtype=bool)

    @property
    def labels(self) -> list[str]:
        return [c.label for c in self.catchers]

    def update(self, time: float, speed: np.ndarray, released: np.ndarray, element_xy: np.ndarray,
               element_radius: np.ndarray, element_log: np.ndarray, loads: Loads | None = None) -> np.ndarray:
        """Refresh the rest clocks and the catch graph; returns caught_by (catcher index or -1)."""
        self.released = np.asarray(released, dtype=bool)
        slow = (np.asarray(speed) < self.rest_speed) & self.released
        self.still_since = np.where(slow, np.where(np.isnan(self.still_since), time, self.still_since), np.nan)
        resting = slow & (time - self.still_since >= self.rest_time)
        self.caught_by[:] = NOT_CAUGHT
        if not resting.any():
            return self.caught_by.copy()
        frontier = deque(self._held_by_load(resting, loads) if loads is not None else ())
        on = resting[element_log]
        xy, rad, owner = element_xy[on], element_radius[on], element_log[on]
        for k, catcher in enumerate(self.catchers):
            touching = np.unique(owner[catcher.gap(xy, rad) < self.touch_gap])
            for log in touching:
                if self.caught_by[log] == NOT_CAUGHT:
                    self.caught_by[log] = k
                    frontier.append(log)
        neighbours = _touching_logs(xy, rad, owner, self.touch_gap)
        while frontier:  # breadth first: fewest links wins, ties to the lower catcher index
            log = frontier.popleft()
            for other in neighbours.get(log, ()):
                if self.caught_by[other] == NOT_CAUGHT:
                    self.caught_by[other] = self.caught_by[log]
                    frontier.append(other)
        return self.caught_by.copy()

    def _held_by_load(self, resting: np.ndarray, loads: Loads) -> list[int]:
        """Set caught_by of the resting logs a load path reaches, by their strongest path (a widest
        path search from the catchers; ties to the lower catcher index); returns them, strongest first."""
        pressed: dict[tuple[int, int], float] = {}
        for log, k, force in loads.held:
            if resting[int(log)] and force > 0:
                pressed[int(log), int(k)] = pressed.get((int(log), int(k)), 0.0) + float(force)
        partners: dict[int, list[tuple[float, int]]] = {}
        for a, b, force in loads.pairs:
            a, b = int(a), int(b)
            if resting[a] and resting[b] and force > 0:
                partners.setdefault(a, []).append((float(force), b))
                partners.setdefault(b, []).append((float(force), a))
        strength = np.zeros(len(resting))   # the weakest force of the best path found so far [N]
        heap = []
        for (log, k), force in sorted(pressed.items()):
            if force > strength[log]:
                strength[log], self.caught_by[log] = force, k
        for log in np.flatnonzero(self.caught_by >= 0):
            heapq.heappush(heap, (-strength[log], int(self.caught_by[log]), int(log)))
        order: list[int] = []
        done: set[int] = set()
        while heap:
            weakest, k, log = heapq.heappop(heap)
            if log in done or (-weakest, k) != (strength[log], self.caught_by[log]):
                continue   # reached by a stronger path since it was pushed
            done.add(log)
            order.append(log)
            for force, other in partners.get(log, ()):
                path = min(-weakest, force)
                if other not in done and (path > strength[other] or (path == strength[other] and k < self.caught_by[other])):
                    strength[other], self.caught_by[other] = path, k
                    heapq.heappush(heap, (-path, k, other))
        return order

    def state_dict(self) -> dict:
        return {"still_since": self.still_since.copy(), "caught_by": self.caught_by.copy(),
                "released": self.released.copy()}

    def load_state_dict(self, state: dict) -> None:
        self.still_since = np.array(state["still_since"], dtype=np.float64)
        self.caught_by = np.array(state["caught_by"], dtype=np.int32)
        self.released = np.array(state["released"], dtype=bool)

    def counts(self) -> np.ndarray:
        """Logs caught at each catcher."""
        return np.bincount(self.caught_by[self.caught_by >= 0], minlength=len(self.catchers))

    def ratio(self) -> float:
        """Accumulation ratio: caught / released (0 before any release)."""
        n = int(self.released.sum())
        return float((self.caught_by >= 0).sum()) / n if n else 0.0



def _touching_logs(xy, rad, owner, gap) -> dict[int, set[int]]:
    """Pairs of different logs whose elements touch (surface gap below ``gap``), all in NumPy and
    linear in the number of elements: the elements are hashed by their cell, of the largest contact
    distance, into the DEM's host buckets (a bucket may hold several cells), and each element meets
    the elements of the buckets of its own cell and of the four cells of the half stencil. Elements
    of cells that are not neighbours are farther apart than a cell: the gap test drops them, and a
    pair met twice through a shared bucket counts once."""
    cells = cells_host(xy, 2.0 * float(rad.max()) + gap)
    mask = table_size_for(len(xy)) - 1
    bucket = buckets_host(cells, mask)
    order = np.argsort(bucket, kind="stable")
    in_bucket = np.bincount(bucket, minlength=mask + 1)
    first = np.cumsum(in_bucket) - in_bucket
    pairs_a, pairs_b = [], []
    for dx, dy in HALF_STENCIL:
        target = bucket if (dx, dy) == (0, 0) else buckets_host(cells + (dx, dy), mask)
        counts = in_bucket[target]
        a = np.repeat(np.arange(len(xy)), counts)
        b = order[np.repeat(first[target] - np.cumsum(counts) + counts, counts) + np.arange(counts.sum())]
        if (dx, dy) == (0, 0):
            keep = a < b                     # the same bucket: each pair once
            a, b = a[keep], b[keep]
        pairs_a.append(a)
        pairs_b.append(b)
    a, b = np.concatenate(pairs_a), np.concatenate(pairs_b)
    touching = (owner[a] != owner[b]) & (np.hypot(*(xy[a] - xy[b]).T) - rad[a] - rad[b] < gap)
    la, lb = owner[a][touching].astype(np.int64), owner[b][touching].astype(np.int64)
    n_logs = int(owner.max()) + 1
    codes = np.unique(np.minimum(la, lb) * n_logs + np.maximum(la, lb))
    pairs: dict[int, set[int]] = {}
    for low, high in zip(*(v.tolist() for v in np.divmod(codes, n_logs))):
        pairs.setdefault(low, set()).add(high)
        pairs.setdefault(high, set()).add(low)
    return pairs
