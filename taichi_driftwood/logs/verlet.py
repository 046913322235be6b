"""Verlet neighbour lists of the DEM elements (LogSystem's part; docs/logs.md, Neighbour search).

Full lists gathered per element (parallel loop) or half lists scattered once per pair (serial
loop), each from the hashed cells (neighbours.py), with the tangential springs of lasting contacts
carried over; obstacle lists from their static bins; partial relists of the logs that moved half
the skin (stale), with those that moved relist_along of it.
"""

import taichi as ti

from .layout import RELIST_ALL
from .neighbours import HALF_STENCIL, NEIGHBOUR_CELLS, bucket_of


class VerletLists:
    """The neighbour-list part of :class:`~taichi_driftwood.logs.system.LogSystem` (its fields are
    allocated there)."""

    @ti.func
    def keep_springs(self, i):
        """Set aside the tangential springs of element i's listed contacts, ascending, for
        :meth:`finish_list` to carry to the new list: the non-zero ones (a zero spring carried is a
        new contact's)."""
        kept = 0
        for s in range(self.n_neighbours[i]):
            spring_s = self.neighbour_spring_s[i, s]
            if spring_s != 0.0:
                if kept < self.params.contact_capacity:
                    self.kept_partner[i, kept] = self.neighbour[i, s]
                    self.kept_spring_s[i, kept] = spring_s
                    kept += 1
                else:
                    ti.atomic_add(self.contact_overflow[None], 1)
        self.n_kept[i] = kept

    @ti.func
    def is_listed_pair(self, log_i, j, x, reach_i, c, where: ti.template()):
        """Whether element j, found in the bucket of cell c, is of another log than log_i, within
        r_i + r_j + skin of x = x_i (j at ``where[j]``, where the hash holds it) and in cell c itself
        (two cells may share a bucket; compared only for the few candidates within reach). Retired
        elements are not binned: never found."""
        gap = where[j] - x
        reach = reach_i + self.radius[j]
        listed = False
        if self.log_of[j] != log_i and gap.dot(gap) < reach * reach:
            listed = (self.hash.cell[j] == c).all()
        return listed

    @ti.func
    def append_neighbour(self, i, j):
        n = self.n_neighbours[i]
        if n < self.neighbour_capacity:
            self.neighbour[i, n] = j
            self.n_neighbours[i] = n + 1
        else:
            ti.atomic_add(self.neighbour_overflow[None], 1)

    @ti.func
    def gather_neighbours(self, i):
        """Full list of element i (gathered form): every listed partner, from the 3 x 3 cells."""
        self.n_neighbours[i] = 0
        self.search_cells(i, False)

    @ti.func
    def search_cells(self, i, stale: ti.template()):
        """The elements of other logs within r_i + r_j + skin of element i, from the 3 x 3 cells:
        all into i's list (a full relist, every element where it is now), or, for an element of a
        stale log (``stale``, partial relist), each found where it was listed and filed by
        :meth:`file_stale_pair`."""
        if ti.static(self.features.log_contacts):
            x, reach_i, home, log_i = self.position[i], self.radius[i] + self.skin, self.hash.cell[i], self.log_of[i]
            for neighbour in ti.static(range(NEIGHBOUR_CELLS)):
                c = home + ti.Vector([neighbour % 3 - 1, neighbour // 3 - 1])
                b = bucket_of(c, self.hash.mask)
                for k in range(self.hash.bucket_size(b)):
                    j = self.hash.items[b, k]
                    if ti.static(stale):
                        if self.is_listed_pair(log_i, j, x, reach_i, c, self.listed_at):
                            self.file_stale_pair(i, j)
                    elif self.is_listed_pair(log_i, j, x, reach_i, c, self.position):
                        self.append_neighbour(i, j)

    @ti.func
    def scatter_half_neighbours(self, i):
        """Half lists (pair-once form): the pairs of element i with the elements of its own cell
        above it and of the 4 cells of the half stencil, each pair met once, put into the list of
        its lower element (the lists start empty: every pair is found by exactly one of its two
        elements, so the 3 x 3 search of each is halved)."""
        if ti.static(self.features.log_contacts):
            x, reach_i, home, log_i = self.position[i], self.radius[i] + self.skin, self.hash.cell[i], self.log_of[i]
            for neighbour in ti.static(range(len(HALF_STENCIL))):
                c = home + ti.Vector(HALF_STENCIL[neighbour])
                b = bucket_of(c, self.hash.mask)
                for k in range(self.hash.bucket_size(b)):
                    j = self.hash.items[b, k]
                    if ti.static(neighbour == 0):   # the own cell: each pair from its lower element
                        if j > i and self.is_listed_pair(log_i, j, x, reach_i, c, self.position):
                            self.append_neighbour(i, j)
                    elif self.is_listed_pair(log_i, j, x, reach_i, c, self.position):
                        self.append_neighbour(ti.min(i, j), ti.max(i, j))

    @ti.func
    def finish_list(self, i):
        """Element i's new list sorted with its springs carried over; note where i was listed and
        list the obstacles it may touch before it has moved skin/2."""
        self.sort_and_carry_springs(i)
        self.listed_at[i] = self.position[i]
        if ti.static(self.obstacles.count > 0):
            self.list_obstacles(i)

    @ti.func
    def sort_and_carry_springs(self, i):
        """Sort element i's new list ascending (deterministic sums) and carry the kept springs over
        (a merge of two ascending lists; new pairs start unloaded)."""
        n = self.n_neighbours[i]
        for a in range(1, n):
            key = self.neighbour[i, a]
            b = a - 1
            while b >= 0:
                if self.neighbour[i, b] <= key:
                    break
                self.neighbour[i, b + 1] = self.neighbour[i, b]
                b -= 1
            self.neighbour[i, b + 1] = key
        kept = self.n_kept[i]
        t = 0
        for s in range(n):
            j = self.neighbour[i, s]
            while t < kept and self.kept_partner[i, t] < j:
                t += 1
            carried = 0.0
            if t < kept:
                if self.kept_partner[i, t] == j:
                    carried = self.kept_spring_s[i, t]
            self.neighbour_spring_s[i, s] = carried

    @ti.func
    def list_obstacles(self, i):
        """Element i's Verlet list of obstacles: those of its cell's static bin (ascending id) that
        it may touch before it has moved skin/2 (ObstacleField.within); the bins reach skin/2
        further than an element can touch, so none is missed."""
        x, r = self.position[i], self.radius[i]
        n = 0
        b = self.obstacles.bin_of(x)
        for k in range(self.obstacles.bin_start[b], self.obstacles.bin_start[b + 1]):
            o = self.obstacles.bin_item[k]
            if self.obstacles.within(o, x, r, 0.5 * self.skin):
                if n < self.params.contact_capacity:
                    self.obstacle_listed[i, n] = o
                    n += 1
                else:
                    ti.atomic_add(self.contact_overflow[None], 1)
        self.n_obstacles_listed[i] = n

    @ti.func
    def relist_half(self):
        """Verlet half lists of every element (pair-once form, serial loop only: the scatter writes
        other elements' lists): the elements of other logs j > i within r_i + r_j + skin, from the
        hashed cells, ascending, the springs of lasting contacts carried over."""
        for i in range(self.n_elements):
            self.keep_springs(i)
            self.n_neighbours[i] = 0
        for i in range(self.n_elements):
            if self.element_retired[i] == 0:
                self.scatter_half_neighbours(i)
        for i in range(self.n_elements):
            self.finish_list(i)

    @ti.func
    def relist_stale(self):
        """Verlet half lists rebuilt for the stale logs only (serial loop): the pairs with an element
        of a stale log are dropped from every list and listed anew, the other pairs stay as listed.

        Every element is binned where it was listed (listed_at) and each log relists on its own
        displacement, so a pair is listed when its elements' listed positions lie within
        r_i + r_j + skin: both then moved less than skin/2 since, and a pair not listed is more than
        r_i + r_j apart (docs/logs.md, Neighbour search). When every log is stale this is the full
        relist; the lists, and hence the contacts and the sums, are the same either way."""
        for i in range(self.n_elements):         # the lists that lose pairs: springs set aside
            self.open_list(i)
        for l in range(self.n_logs):              # the stale logs rebinned where they are now
            if self.stale[l] != 0:
                for i in range(self.first[l], self.first[l] + self.count[l]):
                    self.hash.remove(i)
                    if self.element_retired[i] == 0:
                        self.hash.insert(i, self.position[i])
                        self.listed_at[i] = self.position[i]
        for l in range(self.n_logs):
            if self.stale[l] != 0 and self.retired[l] == 0:
                for i in range(self.first[l], self.first[l] + self.count[l]):
                    self.search_cells(i, True)
        for i in range(self.n_elements):
            if self.list_open[i] != 0:
                self.sort_and_carry_springs(i)
                if ti.static(self.obstacles.count > 0):
                    if self.is_stale(i) and self.element_retired[i] == 0:
                        self.list_obstacles(i)
                        if self.n_obstacles_listed[i] > 0:
                            self.rejoin(self.log_of[i])

    @ti.func
    def is_stale(self, j):
        """Whether element j's log is relisted in this step."""
        return self.stale[self.log_of[j]] != 0

    @ti.func
    def open_list(self, i):
        """Before a partial relist: a stale element's list is emptied, another's loses its stale
        partners; either way the springs of its contacts are set aside first (keep_springs)."""
        n = self.n_neighbours[i]
        self.list_open[i] = ti.i8(0)
        if self.is_stale(i):
            self.list_open[i] = ti.i8(1)
        else:
            for s in range(n):
                if self.is_stale(self.neighbour[i, s]):
                    self.list_open[i] = ti.i8(1)
        if self.list_open[i] != 0:
            self.keep_springs(i)
            kept = 0
            if not self.is_stale(i):
                for s in range(n):
                    j = self.neighbour[i, s]
                    if not self.is_stale(j):
                        self.neighbour[i, kept] = j
                        kept += 1
            self.n_neighbours[i] = kept

    @ti.func
    def file_stale_pair(self, i, j):
        """A pair found by element i of a stale log: with another stale log's element j > i into
        i's list, with another log's into the lower element's list (opened first if it was not:
        its springs set aside)."""
        if j > i:
            self.list_stale_pair(i, j)
        elif not self.is_stale(j):   # a stale j lists the pair itself
            if self.list_open[j] == 0:
                self.keep_springs(j)
                self.list_open[j] = ti.i8(1)
            self.list_stale_pair(j, i)

    @ti.func
    def list_stale_pair(self, lower, upper):
        """The pair into the lower element's list; a log of it that moved alone rejoins the element loop."""
        self.append_neighbour(lower, upper)
        self.rejoin(self.log_of[lower])
        self.rejoin(self.log_of[upper])

    @ti.func
    def relist(self):
        """The serial loop's relist, when due: the stale logs, with those that moved relist_along of
        skin/2 (:meth:`stale_early`), relist alone while they hold at most partial_relist_max of
        the elements, else (and after set_log_state) every list. The elements
        of the logs that move alone are placed first (those read); after a full relist the lone
        logs are found anew, after a partial one those that got a partner rejoin the element loop."""
        if ti.static(self.params.relist_along < 1.0):
            if self.relist_now[None] != RELIST_ALL:
                self.stale_early()
        if self.relist_now[None] == RELIST_ALL or self.stale_elements[None] > ti.static(self.partial_relist_limit):
            self.place_alone_logs(False)
            self.hash.rebin(self.position, self.relist_now, self.element_retired)
            self.relist_half()
            self.mark_alone()
            self.relist_tally[0] += 1
        else:
            self.place_alone_logs(True)
            self.relist_stale()
            self.rejoin_alone_logs()
            self.relist_tally[1] += 1
            self.relist_tally[2] += self.stale_elements[None]

    @ti.func
    def stale_early(self):
        """A relist is due: the logs that moved more than relist_along x skin/2 since they were listed
        are relisted with the due ones (relisting early is always safe), so that fewer relists, each
        paying the scan of every list once, serve the logs that would go stale one by one."""
        early = (ti.static(self.params.relist_along) * 0.5 * self.skin) ** 2
        for l in range(self.n_logs):
            if self.stale[l] == 0 and self.retired[l] == 0 and self.moved_since_listed(l) > early:
                self.mark_stale(l)

    @ti.func
    def mark_stale(self, l):
        """Log l is relisted at the next relist: flagged, and its elements counted."""
        self.stale[l] = ti.i8(1)
        self.stale_elements[None] += self.count[l]

    @ti.func
    def clear_stale(self):
        """After a relist: no log is stale (but, in the parallel loop with multi-rate stepping, a drifting
        one, which was not relisted: compact_substepping)."""
        for l in range(self.n_logs):
            if self.relist_now[None] != 0:
                if ti.static(self.params.multirate and not self.serial):
                    if self.substepping(l):
                        self.stale[l] = ti.i8(0)
                else:
                    self.stale[l] = ti.i8(0)
        self.stale_elements[None] = 0

    @ti.func
    def moved_since_listed(self, l):
        """The largest squared distance of log l's elements from where they were listed [m2]. All
        were listed at once, so element k moved by dc + q_k da (centroid and axis changes), whose
        square is convex along the log: the largest is at one of the two end elements."""
        tip, butt = self.first[l], self.first[l] + self.count[l] - 1
        a, b = self.position[tip] - self.listed_at[tip], self.position[butt] - self.listed_at[butt]
        return ti.max(a.dot(a), b.dot(b))

    def relist_counts(self) -> dict[str, int]:
        """The serial loop's relists since the system was built: full ones, partial ones and the
        elements the partial ones relisted (the parallel loop rebuilds every list and counts none)."""
        full, partial, elements = (int(v) for v in self.relist_tally.to_numpy())
        return {"full": full, "partial": partial, "partial_elements": elements}
