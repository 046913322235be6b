"""Hashed cell list for the element-element contact search (issue 3, "Sparse neighbour search").

Space is cut into square cells of side >= the largest contact diameter, so contacting elements lie
in neighbouring cells; cells are hashed into a power-of-two table of fixed-capacity buckets, so the
cost is linear in the number of elements and independent of the size of the river. Buckets fill in
a nondeterministic (atomic) order: the contact search sorts what it finds by element index.
Overflow of a bucket is counted and reported by the owner, never silently dropped.
"""

import numpy as np
import taichi as ti

HASH_PRIME_X = 73856093   # Teschner et al. (2003) spatial hash primes
HASH_PRIME_Y = 19349663
MIN_TABLE_SIZE = 64
NEIGHBOUR_CELLS = 9      # the 3 x 3 block of cells around an element's own
# the own cell and the 4 of the 3 x 3 block "ahead" of it: every pair of neighbouring cells once
HALF_STENCIL = ((0, 0), (1, 0), (-1, 1), (0, 1), (1, 1))


def table_size_for(n_items: int) -> int:
    """Smallest power of two >= 2 n_items: a load factor of at most one half."""
    return max(MIN_TABLE_SIZE, 1 << int(2 * max(n_items, 1) - 1).bit_length())


def cells_host(points: np.ndarray, cell_size: float) -> np.ndarray:
    """Integer cell coordinates of (n, 2) points (host twin of :func:`cell_of`)."""
    return np.floor(np.asarray(points, dtype=np.float64) / cell_size).astype(np.int64)


def buckets_host(cells: np.ndarray, mask: int) -> np.ndarray:
    """Bucket of each (n, 2) integer cell, bitwise equal to :func:`bucket_of`."""
    c = cells.astype(np.int32).astype(np.uint32)
    h = (c[:, 0] * np.uint32(HASH_PRIME_X)) ^ (c[:, 1] * np.uint32(HASH_PRIME_Y))
    return (h & np.uint32(mask)).astype(np.int64)


@ti.func
def cell_of(x, cell_size):
    """Integer cell of a point."""
    return ti.cast(ti.floor(x / cell_size), ti.i32)


@ti.func
def bucket_of(cell, mask: ti.template()):
    """Hash of a cell into a table of size mask + 1 (unsigned arithmetic wraps, as on the host)."""
    hx = ti.cast(cell[0], ti.u32) * ti.u32(HASH_PRIME_X)
    hy = ti.cast(cell[1], ti.u32) * ti.u32(HASH_PRIME_Y)
    return ti.cast((hx ^ hy) & ti.u32(mask), ti.i32)


@ti.data_oriented
class CellHash:
    """Elements binned by cell: ``items[b, :count[b]]`` are the elements hashed to bucket b."""

    def __init__(self, n_items: int, cell_size: float, capacity: int):
        self.n_items = n_items
        self.cell_size = cell_size
        self.capacity = capacity
        self.mask = table_size_for(n_items) - 1
        self.count = ti.field(ti.i32, self.mask + 1)             # elements binned per bucket
        self.items = ti.field(ti.i32, (self.mask + 1, capacity))  # element indices per bucket
        self.cell = ti.Vector.field(2, ti.i32, n_items)          # cell of each element
        self.bucket = ti.field(ti.i32, n_items)                  # bucket of each element
        self.overflow = ti.field(ti.i32, ())                     # elements that found a full bucket

    @ti.func
    def rebin(self, position: ti.template(), stale: ti.template(), skip: ti.template()):
        """Empty the buckets of the last binning, then bin every element by its cell, but those
        with ``skip[i] != 0``; only when the 0-d flag ``stale`` is set (tested inside each loop, so
        that both stay parallel)."""
        for i in range(self.n_items):
            if stale[None] != 0:
                self.count[self.bucket[i]] = 0
        for i in range(self.n_items):
            if stale[None] != 0 and skip[i] == 0:
                self.insert(i, position[i])

    @ti.func
    def insert(self, i, x):
        """Bin element i at point x (atomic: parallel loops may insert at once)."""
        c = cell_of(x, self.cell_size)
        b = bucket_of(c, self.mask)
        self.cell[i] = c
        self.bucket[i] = b
        slot = ti.atomic_add(self.count[b], 1)
        if slot < self.capacity:
            self.items[b, slot] = i
        else:
            ti.atomic_add(self.overflow[None], 1)

    @ti.func
    def remove(self, i):
        """Take element i, binned now, out of its bucket (the bucket's last item takes its slot;
        serial loops only)."""
        b = self.bucket[i]
        last = self.bucket_size(b) - 1
        for k in range(last + 1):
            if self.items[b, k] == i:
                self.items[b, k] = self.items[b, last]
                break
        self.count[b] -= 1

    @ti.func
    def bucket_size(self, b):
        """Number of elements stored in bucket b."""
        return ti.min(self.count[b], self.capacity)
