"""LogSystem: logs as rigid rows of DEM elements (MODEL.md sections 1-2; issue 3).

What never changes (reference shapes, masses, obstacles and their bins) is set up once; what
evolves is the log state (centroid, angle, velocity, angular velocity), the element state rebuilt
from it, and the tangential contact springs (the normal spring follows from the overlap). One DEM
step is, in the order of the equations:

    relist neighbours              Verlet lists from the hashed cells (neighbours.py), and of the
                                   obstacles from their static bins, only for the logs that moved
                                   half the skin since they were listed or were retired, with
                                   those that moved relist_along of it (serial loop; every list
                                   once they hold more than partial_relist_max of the elements, in
                                   the parallel loop, and after set_log_state)
    contact_force_sums             Eq. 4 with other logs and obstacles, gathered per element (parallel
                                   loop) or each pair once with its reaction scattered (serial loop)
    drag, bed friction             Eq. 1 and grounding, added to the element force
    rigid_correction               Eqs. 5-8, then Eq. 9 for the log as a whole (exact shape)

In the serial loop a log with nothing listed to touch (no pair, no obstacle) and afloat *moves
alone* (mark_alone): its elements skip the force loop, the rigid correction takes their drag from
the log state in the same operations, and they are placed only where read (a relist, the end of an
advance). While the logs drift apart that is most of them.

All element arrays are packed: log l owns elements first[l] .. first[l] + count[l] - 1. A log
that left the modelled reach is retired (retire_logs): it stays where it is, out of every stage.
"""

import math

import numpy as np
import taichi as ti

from .. import runtime
from ..state import field_arrays, load_field_arrays, read_prefix
from .contacts import (contact_force_on_element, contact_record, cross, drag_factor, element_drag,
                       pair_relative_velocity, spring_dashpot)
from .grounding import bed_friction, bed_normal_force, draft_fraction, frontal_wet_fraction, wet_frontal_fraction
from .neighbours import HALF_STENCIL, NEIGHBOUR_CELLS, CellHash, bucket_of
from .obstacles import ObstacleField, Obstacles
from .params import SKIN_FRACTION, DemFeatures, DemParams
from .rigid import axis_of, rigid_velocity, wrap_angle
from .shapes import LogShape, reference_log
from .timestep import stable_dt

HISTORY_SLOTS = 2          # contact histories are double-buffered: read one parity, write the other
RECORD = 6                 # a contact of the last step (contacts.contact_record): e_s, overlap [m],
                           # f_n, f_s [N], unit normal (x, y)
DEEP_WATER = math.inf      # flow depth [m] before the coupling sets one: every element floats
BUCKET_BASE = 8            # auto bucket capacity: BUCKET_BASE (1 + (cell / smallest diameter)^2)
NEIGHBOUR_BASE = 8         # auto neighbour capacity: NEIGHBOUR_BASE (listing distance / smallest diameter)^2
RELIST_STALE = 1           # relist_now: the lists of the stale logs are rebuilt in this step
RELIST_ALL = 2             # relist_now: every list is rebuilt (after set_log_state)
REJOINING = 2              # alone: the log got a partner in this step's partial relist


def contact_table(records: np.ndarray) -> dict[str, np.ndarray]:
    """The columns of :meth:`LogSystem.contact_forces` from contact records (RECORD): the force on the
    element is -(f_n n + f_s t), t = z x n (contacts.contact_force_on_element)."""
    f_n, f_s, normal = records[:, 2], records[:, 3], records[:, 4:6]
    tangent = np.stack([-normal[:, 1], normal[:, 0]], axis=1)
    return {"overlap": records[:, 1], "normal": normal, "normal_force": f_n, "tangential_force": f_s,
            "tangential_spring": records[:, 0], "force": -(f_n[:, None] * normal + f_s[:, None] * tangent)}


class CapacityError(RuntimeError):
    """A neighbour, contact or bucket capacity was exceeded in a step: its results are incomplete."""


@ti.data_oriented
class LogSystem:
    """Rigid multi-sphere logs with contacts, drag and the rigid correction.

    ``shapes[l]`` is the shape of log l, placed at ``centroids[l]`` (m) with its axis at
    ``angles[l]`` (rad, anticlockwise from +x), moving at ``velocities[l]`` (m/s, default rest) and
    ``omegas[l]`` (rad/s, anticlockwise, default 0).
    """

    def __init__(self, shapes: list[LogShape], centroids, angles, velocities=None,
                 obstacles: Obstacles | None = None, params: DemParams = DemParams(),
                 features: DemFeatures = DemFeatures(), omegas=None):
        self.params, self.features = params, features
        self.obstacles_spec = obstacles if obstacles is not None else Obstacles()
        self.n_logs = len(shapes)
        if self.n_logs == 0:
            raise ValueError("LogSystem needs at least one log")
        bound = stable_dt(params, list(set(shapes)))
        if params.dt > bound:
            raise ValueError(f"dt = {params.dt:.3g} s exceeds the stable bound {bound:.3g} s of the contact law "
                             f"(k_n, k_s, eta_n, eta_s, smallest element mass)")
        references = {shape: reference_log(shape, params) for shape in set(shapes)}
        logs = [references[shape] for shape in shapes]
        counts = np.array([len(ref.offsets) for ref in logs])
        self.n_elements = int(counts.sum())
        radii = np.concatenate([ref.radii for ref in logs])
        smallest = 2.0 * float(radii.min())
        self.contact_diameter = 2.0 * float(radii.max())   # the largest contact distance [m]
        self.skin = SKIN_FRACTION * smallest if params.skin is None else float(params.skin)   # [m]
        self.cell_size = self.contact_diameter + self.skin  # the largest listing distance [m]
        capacity = params.bucket_capacity or BUCKET_BASE * (1 + math.ceil(self.cell_size / smallest) ** 2)
        self.neighbour_capacity = params.neighbour_capacity or NEIGHBOUR_BASE * math.ceil((self.cell_size / smallest) ** 2)
        self.partial_relist_limit = int(params.partial_relist_max * self.n_elements)   # stale elements
        self.serial = params.loop == "serial" or (
            params.loop == "auto" and (runtime.active() or {}).get("arch", "cpu") == "cpu"
            and self.n_elements <= params.serial_max_elements)

        self.obstacles = ObstacleField(self.obstacles_spec, self.contact_diameter, margin=0.5 * self.skin)
        self._allocate_logs()
        self._allocate_elements()
        self.hash = CellHash(self.n_elements, self.cell_size, capacity)
        self._log_mass_host = np.array([ref.mass for ref in logs])
        self._log_inertia_host = np.array([ref.inertia for ref in logs])
        self._log_of_host = np.repeat(np.arange(self.n_logs), counts)
        # the integer columns (log of each element; first element and count of each log) stay exact in
        # f32 up to 2^24 elements
        first = np.concatenate([[0], np.cumsum(counts)[:-1]])
        self._load_constants(runtime.real_array(self._element_table(shapes, logs)), runtime.real_array(
            np.stack([first, counts, self._log_mass_host, self._log_inertia_host], axis=1)))
        self.steps = 0
        self.set_log_state(centroids, angles, np.zeros((self.n_logs, 2)) if velocities is None else velocities,
                           np.zeros(self.n_logs) if omegas is None else omegas)

    # ---------------------------------------------------------------- fields
    def _allocate_logs(self):
        n = self.n_logs
        self.first = ti.field(ti.i32, n)                 # index of the log's first element
        self.count = ti.field(ti.i32, n)                 # number of elements of the log
        self.centroid = ti.Vector.field(2, float, n)     # mass-weighted centroid r_g [m]
        self.angle = ti.field(float, n)                  # axis angle, anticlockwise from +x [rad]
        self.log_velocity = ti.Vector.field(2, float, n)  # translational velocity T [m/s]
        self.omega = ti.field(float, n)                  # angular velocity, anticlockwise (= -R) [rad/s]
        self.log_mass = ti.field(float, n)               # sum of element masses [kg]
        self.log_inertia = ti.field(float, n)            # about the centroid, with the I_p [kg m2]
        self.retired = ti.field(ti.i8, n)                # 1: the log left the modelled reach (retire_logs)
        self.stale = ti.field(ti.i8, n)                  # 1: moved skin/2 since listed, or retired: relist it
        self.alone = ti.field(ti.i8, n)                  # 1: nothing listed to touch, afloat (serial loop:
        # moved as a whole from its log state, its elements placed only when read; see mark_alone)

    def _allocate_elements(self):
        n, cap, listed = self.n_elements, self.params.contact_capacity, self.neighbour_capacity
        held = cap if self.obstacles.count > 0 else 1      # obstacle contact slots
        self.position = ti.Vector.field(2, float, n)       # element centre [m]
        self.velocity = ti.Vector.field(2, float, n)       # element velocity, Eq. 8 [m/s]
        self.spin = ti.field(float, n)                     # element spin = the log's omega [rad/s]
        self.radius = ti.field(float, n)                   # [m]
        self.offset = ti.field(float, n)                   # reference position along the axis [m]
        self.log_of = ti.field(ti.i32, n)                  # owning log
        self.element_retired = ti.field(ti.i8, n)          # 1: its log is retired (not binned: no partner)
        self.force = ti.Vector.field(2, float, n)          # total force of the step [N]
        self.torque = ti.field(float, n)                   # contact torque about the centre [N m]
        self.flow_velocity = ti.Vector.field(2, float, n)  # depth-averaged flow at the element [m/s]
        self.flow_depth = ti.field(float, n)               # flow depth at the element [m]
        self.drag_coefficient = ti.field(float, n)         # 1/2 rho C_D A2 d^2 x wetted fraction [kg/m]
        self.bed_load = ti.field(float, n)                 # submerged weight carried by the bed [N]
        self.drag_impulse = ti.Vector.field(2, float, n)   # sum of F_D dt since the reset [N s]
        self.overlap_peak = ti.field(float, n)             # largest overlap since the reset [m]
        self.volume = ti.field(float, n)                   # A3 d^3 [m3]
        self.density = ti.field(float, n)                  # wood density sigma [kg/m3]
        self.draft = ti.field(float, n)                    # draft when afloat [m]
        self.afloat_wet_fraction = ti.field(float, n)      # wetted frontal fraction when afloat
        # Verlet lists: elements of other logs within r_i + r_j + skin when listed, ascending, each
        # with the tangential spring e_s [N] of its contact (zero while apart); the serial loop keeps
        # half lists (partners j > i only, see element_forces)
        self.neighbour = ti.field(ti.i32, (n, listed))
        self.n_neighbours = ti.field(ti.i32, n)
        self.neighbour_spring_s = ti.field(float, (n, listed))
        self.listed_at = ti.Vector.field(2, float, n)      # element centre when listed, where the hash bins it [m]
        self.list_open = ti.field(ti.i8, n)                # 1: the list is being rebuilt (springs set aside)
        # Verlet lists of obstacles: those an element may touch before it has moved skin/2 (ascending id)
        self.obstacle_listed = ti.field(ti.i32, (n, held))
        self.n_obstacles_listed = ti.field(ti.i32, n)
        self.kept_partner = ti.field(ti.i32, (n, cap))     # springs kept while a list is rebuilt
        self.kept_spring_s = ti.field(float, (n, cap))
        self.n_kept = ti.field(ti.i32, n)                  # springs kept aside for the relist in progress
        self.n_element_contacts = ti.field(ti.i32, n)      # element-element contacts of the last step
        # obstacle contacts, double-buffered (read one parity, write the other), ascending obstacle id
        self.obstacle_partner = ti.field(ti.i32, (HISTORY_SLOTS, n, held))
        self.obstacle_spring_s = ti.field(float, (HISTORY_SLOTS, n, held))  # tangential spring e_s [N]
        self.n_obstacle_contacts = ti.field(ti.i32, (HISTORY_SLOTS, n))
        # the last step's contacts, when recorded (record_contacts): element i's touching pairs from its
        # own list (ascending partner), and its obstacle contacts (as the current slot of obstacle_partner)
        self.pair_partner = ti.field(ti.i32, (n, cap))
        self.pair_record = ti.Vector.field(RECORD, float, (n, cap))
        self.n_pair_records = ti.field(ti.i32, n)
        self.obstacle_record = ti.Vector.field(RECORD, float, (n, held))
        self.recording = ti.field(ti.i8, ())               # 1: the steps record their contacts
        self.recorded = ti.field(ti.i8, ())                # 1: the last step (or set_log_state) recorded them
        self.parity = ti.field(ti.i32, ())                 # which obstacle history slot is current
        self.relist_now = ti.field(ti.i32, ())             # RELIST_STALE, RELIST_ALL: lists rebuilt in this step
        self.relist_next = ti.field(ti.i32, ())            # RELIST_STALE: a log moved skin/2 since listed
        self.stale_elements = ti.field(ti.i32, ())         # elements of the stale logs
        # serial loop (cpu): full relists, partial ones, and the elements the partial ones relisted, since
        # the system was built (relist_counts; 64-bit: a long run of 20000 elements relists 2^31 of them)
        self.relist_tally = ti.field(ti.i64 if self.serial else ti.i32, 3)
        self.contact_overflow = ti.field(ti.i32, ())       # contacts beyond contact_capacity
        self.neighbour_overflow = ti.field(ti.i32, ())     # neighbours dropped for lack of capacity

    def _element_table(self, shapes, logs) -> np.ndarray:
        """Per-element constants, one column each in the order read by :meth:`_load_constants`."""
        density = np.concatenate([np.full(len(r.offsets), s.density) for s, r in zip(shapes, logs)])
        draft = np.array([draft_fraction(sigma, self.params.rho_w) for sigma in density])
        radii = np.concatenate([ref.radii for ref in logs])
        columns = [radii, np.concatenate([ref.offsets for ref in logs]), np.concatenate([ref.volumes for ref in logs]),
                   density, draft * 2.0 * radii, np.array([frontal_wet_fraction(x) for x in draft]),
                   np.repeat(np.arange(self.n_logs), [len(r.offsets) for r in logs])]
        return np.stack(columns, axis=1)

    @ti.kernel
    def _load_constants(self, elements: ti.types.ndarray(), logs: ti.types.ndarray()):
        """Copy the constants in (one kernel: no per-field copy kernels to compile)."""
        for i in range(self.n_elements):
            self.radius[i] = elements[i, 0]
            self.offset[i] = elements[i, 1]
            self.volume[i] = elements[i, 2]
            self.density[i] = elements[i, 3]
            self.draft[i] = elements[i, 4]
            self.afloat_wet_fraction[i] = elements[i, 5]
            self.log_of[i] = ti.cast(elements[i, 6], ti.i32)
            self.flow_depth[i] = DEEP_WATER
        for l in range(self.n_logs):
            self.first[l] = ti.cast(logs[l, 0], ti.i32)
            self.count[l] = ti.cast(logs[l, 1], ti.i32)
            self.log_mass[l] = logs[l, 2]
            self.log_inertia[l] = logs[l, 3]

    # ---------------------------------------------------------------- the step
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
        """After a relist: no log is stale."""
        for l in range(self.n_logs):
            if self.relist_now[None] != 0:
                self.stale[l] = ti.i8(0)
        self.stale_elements[None] = 0

    @ti.func
    def find_obstacle_contacts(self, i, old, new):
        """Obstacles overlapping element i, from its Verlet list (ascending id), with the tangential
        springs carried from the last step: a contact that lasts keeps its spring, a new one starts
        unloaded, one that opened is forgotten (both lists ascending: a merge)."""
        x, r = self.position[i], self.radius[i]
        n = 0
        t = 0
        for k in range(self.n_obstacles_listed[i]):
            o = self.obstacle_listed[i, k]
            overlap, _ = self.obstacles.contact(o, x, r)
            if overlap > 0.0:
                if n < self.params.contact_capacity:
                    while t < self.n_obstacle_contacts[old, i] and self.obstacle_partner[old, i, t] < o:
                        t += 1
                    carried = 0.0
                    if t < self.n_obstacle_contacts[old, i]:
                        if self.obstacle_partner[old, i, t] == o:
                            carried = self.obstacle_spring_s[old, i, t]
                    self.obstacle_partner[new, i, n] = o
                    self.obstacle_spring_s[new, i, n] = carried
                    n += 1
                else:
                    ti.atomic_add(self.contact_overflow[None], 1)
        self.n_obstacle_contacts[new, i] = n

    @ti.func
    def contact_force(self, overlap, spring_s, u, w, arm, u_j, w_j, arm_j, normal):
        """Eq. 4 for one contact: (force on i as a vector, (f_n, f_s), tangential spring after the step)."""
        stiffness = ti.Vector([self.params.k_n, self.params.k_s])
        damping = ti.Vector([self.params.eta_n, self.params.eta_s])
        du = pair_relative_velocity(u, w, arm, u_j, w_j, arm_j, normal)
        f, new_spring_s = spring_dashpot(overlap, spring_s, du, stiffness, damping, self.params.mu, self.params.dt,
                                         self.params.no_tension)
        return contact_force_on_element(f, normal), f, new_spring_s

    @ti.func
    def contact_force_sums(self, i, slot, pair_once: ti.template()):
        """Eq. 4 and Eq. 3: sum over element i's contacts (listed neighbours that overlap, in
        ascending order, then obstacles) of the spring-dashpot force and of its torque about i's
        centre; tangential springs updated in place, each contact recorded (pair_record,
        obstacle_record) while the steps record them. Returns (force, torque, largest overlap).

        ``pair_once`` (serial loop, half lists): the sums start from what the lower partners
        k < i already put into force[i] and torque[i], and each pair (i, j > i) is evaluated once,
        its reaction put into force[j], torque[j]. Partners then enter every sum in ascending
        order, as in the gathered form, and the reaction is the exact negation of what j would
        compute: both forms give the same sums, bit for bit without fast-math (TI_FAST_MATH=0;
        with it the compiler may reassociate the two kernels differently, round-off apart)."""
        x, r, u, w = self.position[i], self.radius[i], self.velocity[i], self.spin[i]
        total = ti.Vector([0.0, 0.0])
        torque = 0.0
        deepest = 0.0
        touching = 0
        recorded = 0
        recording = self.recording[None] != 0
        if ti.static(pair_once):
            total, torque, touching = self.force[i], self.torque[i], self.n_element_contacts[i]
        for s in range(self.n_neighbours[i]):
            j = self.neighbour[i, s]
            gap = self.position[j] - x
            reach = r + self.radius[j]
            if gap.dot(gap) < reach * reach:
                distance = gap.norm()
                normal = ti.Vector([1.0, 0.0])
                if distance > 0.0:
                    normal = gap / distance
                overlap = reach - distance
                arm, arm_j = r - 0.5 * overlap, self.radius[j] - 0.5 * overlap
                force, f, spring_s = self.contact_force(overlap, self.neighbour_spring_s[i, s], u, w, arm,
                                                        self.velocity[j], self.spin[j], arm_j, normal)
                self.neighbour_spring_s[i, s] = spring_s
                if recording and recorded < self.params.contact_capacity:   # beyond: an overflow, counted below
                    self.pair_partner[i, recorded] = j
                    self.pair_record[i, recorded] = contact_record(spring_s, overlap, f, normal)
                    recorded += 1
                total += force
                torque -= arm * f[1]
                deepest = ti.max(deepest, overlap)
                touching += 1
                if ti.static(pair_once):   # the reaction on j (Newton's third law)
                    self.force[j] -= force
                    self.torque[j] -= arm_j * f[1]
                    self.n_element_contacts[j] += 1
                    self.overlap_peak[j] = ti.max(self.overlap_peak[j], overlap)
            else:
                self.neighbour_spring_s[i, s] = 0.0
        if ti.static(self.obstacles.count > 0):
            for s in range(self.n_obstacle_contacts[slot, i]):
                overlap, normal = self.obstacles.contact(self.obstacle_partner[slot, i, s], x, r)
                arm = r - 0.5 * overlap
                force, f, spring_s = self.contact_force(overlap, self.obstacle_spring_s[slot, i, s], u, w, arm,
                                                        ti.Vector([0.0, 0.0]), 0.0, 0.0, normal)
                self.obstacle_spring_s[slot, i, s] = spring_s
                if recording:
                    self.obstacle_record[i, s] = contact_record(spring_s, overlap, f, normal)
                total += force
                torque -= arm * f[1]
                deepest = ti.max(deepest, overlap)
            touching += self.n_obstacle_contacts[slot, i]
        self.n_element_contacts[i] = touching - self.n_obstacle_contacts[slot, i]
        self.n_pair_records[i] = recorded
        # complete: with pair_once the lower partners have counted in, and the higher ones are i's own
        if touching > self.params.contact_capacity:
            ti.atomic_add(self.contact_overflow[None], touching - self.params.contact_capacity)
        return total, torque, deepest

    @ti.func
    def fluid_factors(self, i):
        """What the drag and the bed friction of element i take from the flow at it, which is fixed
        within an advance: Eq. 1's 1/2 rho C_D A2 d^2, scaled by the wetted frontal fraction where
        grounded, and the submerged weight the bed carries (docs/logs.md, Grounding)."""
        d = 2.0 * self.radius[i]
        if ti.static(self.features.drag):
            factor = drag_factor(self.params.rho_w, self.params.C_D, d)
            if ti.static(self.features.grounding):
                if self.flow_depth[i] < self.draft[i]:
                    factor *= wet_frontal_fraction(self.flow_depth[i] / d) / self.afloat_wet_fraction[i]
            self.drag_coefficient[i] = factor
        if ti.static(self.features.grounding):
            self.bed_load[i] = bed_normal_force(self.params.g, self.params.rho_w, self.density[i], self.volume[i],
                                                self.flow_depth[i], d)

    @ti.func
    def fluid_and_bed_forces(self, i, u):
        """Eq. 1 drag from the local flow on element i moving at u, scaled by the wetted frontal
        fraction where grounded, plus Coulomb bed friction from the submerged weight (docs/logs.md,
        Grounding)."""
        total = ti.Vector([0.0, 0.0])
        if ti.static(self.features.drag):
            drag = element_drag(self.drag_coefficient[i], self.flow_velocity[i], u)
            self.drag_impulse[i] += drag * self.params.dt
            total += drag
        if ti.static(self.features.grounding):
            normal = self.bed_load[i]
            if normal > 0.0:   # afloat (most elements): no friction to compute
                total += bed_friction(u, normal, self.params.mu_bed, self.params.bed_slip_speed)
        return total

    @ti.func
    def element_forces(self, pair_once: ti.template()):
        """Per element: neighbours relisted when due (parallel loop; the serial loop relists in
        :meth:`step`), obstacle contacts found with their springs,
        Eq. 4 contact forces and Eq. 3 torques, Eq. 1 drag and bed friction. Gathered (each pair
        evaluated by both elements, no float atomics: any loop order gives the same sums) or, with
        ``pair_once`` in a serial loop, each pair once with its reaction scattered (half the
        contact work, the same sums), for the elements of the logs that do not move alone."""
        old = self.parity[None]
        new = 1 - old
        if ti.static(pair_once):   # the logs that may touch something; the others move alone
            for l in range(self.n_logs):
                if self.alone[l] == 0 and self.retired[l] == 0:
                    for i in range(self.first[l], self.first[l] + self.count[l]):
                        self.clear_sums(i)
            for l in range(self.n_logs):
                if self.alone[l] == 0 and self.retired[l] == 0:
                    for i in range(self.first[l], self.first[l] + self.count[l]):
                        self.element_force(i, old, new, pair_once)
        else:
            for i in range(self.n_elements):
                if self.element_retired[i] != 0:   # left the reach: no contacts, no forces
                    self.clear_sums(i)
                    self.n_obstacle_contacts[new, i] = 0
                else:
                    if self.relist_now[None] != 0:   # each element's full list, then its forces
                        self.keep_springs(i)
                        self.gather_neighbours(i)
                        self.finish_list(i)
                    self.element_force(i, old, new, pair_once)

    @ti.func
    def clear_sums(self, i):
        """Element i's force, torque, contact count and recorded pairs set to none."""
        self.force[i] = ti.Vector([0.0, 0.0])
        self.torque[i] = 0.0
        self.n_element_contacts[i] = 0
        self.n_pair_records[i] = 0

    @ti.func
    def element_force(self, i, old, new, pair_once: ti.template()):
        """Element i's obstacle contacts found with their springs, its Eq. 4 contact forces and
        Eq. 3 torques, its Eq. 1 drag and bed friction."""
        if ti.static(self.obstacles.count > 0):
            self.find_obstacle_contacts(i, old, new)
        contact, torque, deepest = self.contact_force_sums(i, new, pair_once)
        self.force[i] = contact + self.fluid_and_bed_forces(i, self.velocity[i])
        self.torque[i] = torque
        if deepest > 0.0:
            self.overlap_peak[i] = ti.max(self.overlap_peak[i], deepest)

    @ti.func
    def place_elements(self, l, R):
        """Elements of log l rebuilt from its reference shape (exact shape), velocities by Eq. 8."""
        axis = axis_of(self.angle[l])
        for k in range(self.first[l], self.first[l] + self.count[l]):
            q = self.offset[k] * axis
            self.position[k] = self.centroid[l] + q
            self.velocity[k] = rigid_velocity(self.log_velocity[l], q, R)
            self.spin[k] = self.omega[l]

    @ti.func
    def place_ends(self, l):
        """The end elements of log l placed (Eq. 8): all :meth:`moved_since_listed` reads."""
        axis = axis_of(self.angle[l])
        for k in ti.static(range(2)):
            e = self.first[l] + k * (self.count[l] - 1)
            self.position[e] = self.centroid[l] + self.offset[e] * axis

    @ti.func
    def place_alone_logs(self, stale_only: ti.template()):
        """The elements of the logs moving alone (``stale_only``: of those relisted now) placed where
        their logs are, before they are read."""
        for l in range(self.n_logs):
            if self.alone[l] != 0 and (not ti.static(stale_only) or self.stale[l] != 0):
                self.place_elements(l, -self.omega[l])

    @ti.func
    def rejoin(self, l):
        """A partial relist listed a partner for log l: if it moved alone, it rejoins the element loop."""
        if self.alone[l] == 1:
            self.alone[l] = ti.i8(REJOINING)

    @ti.func
    def rejoin_alone_logs(self):
        """After a partial relist: the logs that got a partner are placed and step with their elements
        again. One that lost its last partner moves alone only from the next :meth:`mark_alone` (at the
        next full relist or advance): treating a lone log as touching is only slower."""
        for l in range(self.n_logs):
            if self.alone[l] == REJOINING:
                self.place_elements(l, -self.omega[l])
                self.alone[l] = ti.i8(0)

    @ti.func
    def mark_alone(self):
        """Which logs move alone in the serial loop's steps: not retired, afloat (no bed friction),
        no obstacle listed for any element, no pair listed with any element of another log. Until
        its lists are rebuilt such a log can touch nothing (Verlet), so its forces are its drag
        alone: the rigid correction takes them from its log state, in the same operations as the
        element loop would (bit for bit without fast math), and its elements are placed only when
        read (a relist, the end of an advance). Their contact sums, and those of retired logs, are
        zeroed here once."""
        for l in range(self.n_logs):
            self.alone[l] = ti.i8(1) if self.retired[l] == 0 else ti.i8(0)
        for i in range(self.n_elements):
            touching = self.n_neighbours[i] > 0
            if ti.static(self.obstacles.count > 0):
                touching = touching or self.n_obstacles_listed[i] > 0
            if ti.static(self.features.grounding):
                touching = touching or self.bed_load[i] > 0.0
            if touching:
                self.alone[self.log_of[i]] = ti.i8(0)
            for s in range(self.n_neighbours[i]):
                self.alone[self.log_of[self.neighbour[i, s]]] = ti.i8(0)
        for l in range(self.n_logs):
            if self.alone[l] != 0 or self.retired[l] != 0:
                for i in range(self.first[l], self.first[l] + self.count[l]):
                    self.clear_sums(i)
                    for slot in ti.static(range(HISTORY_SLOTS)):
                        self.n_obstacle_contacts[slot, i] = 0

    @ti.func
    def moved_since_listed(self, l):
        """The largest squared distance of log l's elements from where they were listed [m2]. All
        were listed at once, so element k moved by dc + q_k da (centroid and axis changes), whose
        square is convex along the log: the largest is at one of the two end elements."""
        tip, butt = self.first[l], self.first[l] + self.count[l] - 1
        a, b = self.position[tip] - self.listed_at[tip], self.position[butt] - self.listed_at[butt]
        return ti.max(a.dot(a), b.dot(b))

    @ti.func
    def rigid_correction(self):
        """Eqs. 5-9 per log: element velocities advanced by their forces (Eqs. 1-3), then
        T = sum m u / M (Eq. 5) and R = sum (m u x q - I_p w) / I (Eq. 6, mass-weighted, the
        elements' own spin included), omega = -R; the log moves as a whole (Eq. 9 for the centroid
        and the angle) and its elements are rebuilt by Eq. 8.

        The sums are taken in closed form: the elements moved with their log at the last step
        (Eq. 8), so with u = u_old + F dt / m and w = -R_old + tau dt / I_p, sum m u = M T_old +
        dt sum F and sum (m u x q - I_p w) = I R_old + dt sum (F x q - tau) (sum m q = 0 about the
        centroid, I = sum m q^2 + sum I_p): only the forces are read per element."""
        dt = self.params.dt
        for l in range(self.n_logs):
            if self.retired[l] == 0:   # a retired log stays where it left the reach
                axis = axis_of(self.angle[l])
                force = ti.Vector([0.0, 0.0])
                moment = 0.0
                if self.alone[l] != 0:   # its forces are its drag alone, at the velocities of Eq. 8
                    for k in range(self.first[l], self.first[l] + self.count[l]):
                        q = self.offset[k] * axis
                        f = self.fluid_and_bed_forces(k, rigid_velocity(self.log_velocity[l], q, -self.omega[l]))
                        force += f
                        moment += cross(f, q)
                else:
                    for k in range(self.first[l], self.first[l] + self.count[l]):
                        f = self.force[k]
                        force += f
                        moment += cross(f, self.offset[k] * axis) - self.torque[k]
                T = self.log_velocity[l] + force / self.log_mass[l] * dt
                R = moment / self.log_inertia[l] * dt - self.omega[l]
                self.log_velocity[l] = T
                self.omega[l] = -R
                self.centroid[l] += T * dt
                self.angle[l] = wrap_angle(self.angle[l] - R * dt)
                if self.alone[l] != 0:   # only its two ends, for the Verlet test
                    self.place_ends(l)
                else:
                    self.place_elements(l, R)
                if self.moved_since_listed(l) > (0.5 * self.skin) ** 2:   # Verlet: a pair may now touch
                    self.relist_next[None] = RELIST_STALE                  # that was not listed
                    self.mark_stale(l)

    @ti.func
    def step(self, pair_once: ti.template()):
        """One DEM step (``pair_once``: only inside a serialized loop, see :meth:`element_forces`)."""
        if ti.static(pair_once):   # serial: no loops over the elements at all unless relisting
            if self.relist_now[None] != 0:
                self.relist()
                self.clear_stale()
            self.element_forces(pair_once)
        else:
            self.hash.rebin(self.position, self.relist_now, self.element_retired)
            self.element_forces(pair_once)
            self.clear_stale()
        self.rigid_correction()
        self.parity[None] = 1 - self.parity[None]
        self.recorded[None] = self.recording[None]
        self.relist_now[None] = self.relist_next[None]
        self.relist_next[None] = 0

    @ti.func
    def all_fluid_factors(self):
        """The drag and bed factors of every element, from the flow at it, before an advance's steps."""
        ti.loop_config(serialize=self.serial)
        for i in range(self.n_elements):
            self.fluid_factors(i)

    @ti.kernel
    def _advance_serial(self, n_substeps: ti.i32) -> ti.types.vector(3, ti.i32):
        """The fluid factors, then n DEM steps in the same launch, the steps serialized (small
        systems on the cpu); returns the overflow counters (:meth:`overflows`)."""
        self.all_fluid_factors()
        ti.loop_config(serialize=True)
        for _ in range(1):
            self.mark_alone()
        ti.loop_config(serialize=True)
        for _ in range(n_substeps):
            self.step(True)
        ti.loop_config(serialize=True)
        for _ in range(1):
            self.place_alone_logs(False)
        return self.overflows()

    @ti.kernel
    def _fluid_factors(self):
        self.all_fluid_factors()

    @ti.kernel
    def _advance_parallel(self):
        """One DEM step, each stage parallel (large systems, gpu)."""
        self.step(False)

    def advance(self, n_substeps: int = 1):
        """Run ``n_substeps`` DEM steps of ``params.dt``; raises if a capacity overflowed. The
        neighbour lists are rebuilt after :meth:`set_log_state` and whenever an element moved skin/2
        (not at every call: between calls only the flow at the elements changes)."""
        if self.serial:
            overflows = self._advance_serial(n_substeps)
        else:
            self._fluid_factors()
            for _ in range(n_substeps):
                self._advance_parallel()
            overflows = self._read_overflows()
        self.steps += n_substeps
        self._check_capacity(overflows)

    # ---------------------------------------------------------------- logs leaving the reach
    @ti.kernel
    def _retire_where(self, where: ti.template(), code: ti.i32) -> ti.i32:
        """Retire every log not yet retired whose elements all have ``where[e] == code``; returns how
        many were retired."""
        retired = 0
        ti.loop_config(serialize=self.serial)
        for l in range(self.n_logs):
            if self.retired[l] == 0:
                outside = True
                for k in range(self.first[l], self.first[l] + self.count[l]):
                    if where[k] != code:
                        outside = False
                if outside:
                    self.retired[l] = ti.i8(1)
                    self.mark_stale(l)   # the partners' lists drop its elements at the next step
                    self.log_velocity[l] = ti.Vector([0.0, 0.0])
                    self.omega[l] = 0.0
                    for k in range(self.first[l], self.first[l] + self.count[l]):
                        self.element_retired[k] = ti.i8(1)
                        self.velocity[k] = ti.Vector([0.0, 0.0])
                        self.spin[k] = 0.0
                        self.n_neighbours[k] = 0
                        self.n_element_contacts[k] = 0
                        self.n_pair_records[k] = 0
                        for slot in ti.static(range(HISTORY_SLOTS)):
                            self.n_obstacle_contacts[slot, k] = 0
                    retired += 1
        if retired > 0:
            self.relist_now[None] = ti.max(self.relist_now[None], RELIST_STALE)
        return retired

    def retire_logs(self, where, code: int) -> int:
        """Take out of the model every log whose elements all have ``where[e] == code`` (an integer
        field over the elements; the coupling passes its locator's status and BEYOND_END: the log
        left the modelled reach). A retired log stops where it is, takes no part in contacts, feels
        no drag and hands none to the water; its state stays readable. Returns how many logs were
        retired by this call."""
        return int(self._retire_where(where, code))

    def retired_logs(self) -> np.ndarray:
        """(n_logs,) bool: the logs taken out by :meth:`retire_logs`."""
        return read_prefix(self.retired, self.n_logs, np.int32, self.serial).astype(bool)

    # ---------------------------------------------------------------- state
    @ti.kernel
    def _write_log_state(self, state: ti.types.ndarray()):
        """Set every log from rows (x, y, angle, u, v, omega), rebuild its elements (Eq. 8 with
        R = -omega), every log back in play (none retired), and forget the tangential springs (the
        normal ones follow from the overlaps); the next step relists every element."""
        self.relist_now[None] = RELIST_ALL
        self.recorded[None] = self.recording[None]   # no contacts: nothing to miss
        for l in range(self.n_logs):
            self.retired[l] = ti.i8(0)
            self.centroid[l] = ti.Vector([state[l, 0], state[l, 1]])
            self.angle[l] = wrap_angle(state[l, 2])
            self.log_velocity[l] = ti.Vector([state[l, 3], state[l, 4]])
            self.omega[l] = state[l, 5]
            self.place_elements(l, -self.omega[l])
        for slot, i in self.n_obstacle_contacts:
            self.n_obstacle_contacts[slot, i] = 0
        for i in range(self.n_elements):
            self.element_retired[i] = ti.i8(0)
            self.n_neighbours[i] = 0
            self.n_element_contacts[i] = 0
            self.n_pair_records[i] = 0

    @ti.kernel
    def _read_log_state(self, state: ti.types.ndarray()):
        ti.loop_config(serialize=self.serial)
        for l in range(self.n_logs):
            state[l, 0], state[l, 1] = self.centroid[l][0], self.centroid[l][1]
            state[l, 2] = self.angle[l]
            state[l, 3], state[l, 4] = self.log_velocity[l][0], self.log_velocity[l][1]
            state[l, 5] = self.omega[l]

    @ti.kernel
    def _read_elements(self, out: ti.types.ndarray()):
        ti.loop_config(serialize=self.serial)
        for i in range(self.n_elements):
            out[i, 0], out[i, 1] = self.position[i][0], self.position[i][1]
            out[i, 2], out[i, 3] = self.velocity[i][0], self.velocity[i][1]

    @ti.kernel
    def _read_diagnostics(self, out: ti.types.ndarray()):
        """out = (contacts beyond capacity, elements not binned, peak overlap [m], element-element
        contact entries, element-obstacle contact entries, neighbours not listed)."""
        out[0] = self.contact_overflow[None]
        out[1] = self.hash.overflow[None]
        out[5] = self.neighbour_overflow[None]
        slot = self.parity[None]
        ti.loop_config(serialize=self.serial)
        for i in range(self.n_elements):
            ti.atomic_max(out[2], self.overlap_peak[i])
            out[3] += self.n_element_contacts[i]
            out[4] += self.n_obstacle_contacts[slot, i]

    def _diagnostics(self) -> np.ndarray:
        out = np.zeros(6)
        self._read_diagnostics(out)
        return out

    @ti.func
    def overflows(self):
        """(contacts beyond capacity, elements not binned, neighbours not listed): no loop, so that
        the check after every advance costs no pass over the elements."""
        return ti.Vector([self.contact_overflow[None], self.hash.overflow[None], self.neighbour_overflow[None]])

    @ti.kernel
    def _read_overflows(self) -> ti.types.vector(3, ti.i32):
        return self.overflows()

    def _check_capacity(self, overflows):
        dropped_contacts, dropped_bins, dropped_neighbours = (int(v) for v in overflows)
        if dropped_contacts:
            raise CapacityError(f"contact capacity exceeded: {dropped_contacts} contacts beyond it; raise "
                               f"DemParams.contact_capacity (now {self.params.contact_capacity})")
        if dropped_neighbours:
            raise CapacityError(f"neighbour capacity exceeded: {dropped_neighbours} neighbours not listed; raise "
                               f"DemParams.neighbour_capacity (now {self.neighbour_capacity})")
        if dropped_bins:
            raise CapacityError(f"hash bucket capacity exceeded: {dropped_bins} elements not binned; raise "
                               f"DemParams.bucket_capacity (now {self.hash.capacity})")

    def state_dict(self) -> dict:
        """The whole DEM state for a checkpoint, bit for bit: log and element state, tangential springs,
        neighbour lists and their hash (a restored run relists exactly when the saved one would), and
        the last step's contacts."""
        return {"fields": field_arrays(self), "hash": field_arrays(self.hash),
                "obstacles": field_arrays(self.obstacles), "steps": self.steps}

    def load_state_dict(self, state: dict) -> None:
        load_field_arrays(self, state["fields"], "logs")
        load_field_arrays(self.hash, state["hash"], "logs.hash")
        load_field_arrays(self.obstacles, state["obstacles"], "logs.obstacles")
        self.steps = int(state["steps"])

    def set_log_state(self, centroid, angle, velocity, omega):
        """Set every log's state (arrays (n,2), (n,), (n,2), (n,)); the tangential contact springs are
        forgotten, the normal ones follow from the overlaps (Eq. 4 from the geometry)."""
        n = self.n_logs
        state = np.hstack([np.reshape(centroid, (n, 2)), np.reshape(angle, (n, 1)),
                           np.reshape(velocity, (n, 2)), np.reshape(omega, (n, 1))])
        self._write_log_state(runtime.real_array(state))

    def log_state(self) -> dict[str, np.ndarray]:
        """The state of every log: centroid (n,2) [m], angle (n,) [rad], velocity (n,2) [m/s],
        omega (n,) [rad/s, anticlockwise]."""
        state = np.zeros((self.n_logs, 6))
        self._read_log_state(state)
        return {"centroid": state[:, 0:2], "angle": state[:, 2], "velocity": state[:, 3:5], "omega": state[:, 5]}

    def element_positions(self) -> np.ndarray:
        """(n_elements, 2) element centres [m]."""
        out = np.zeros((self.n_elements, 4))
        self._read_elements(out)
        return out[:, 0:2]

    def element_velocities(self) -> np.ndarray:
        """(n_elements, 2) element velocities [m/s]."""
        out = np.zeros((self.n_elements, 4))
        self._read_elements(out)
        return out[:, 2:4]

    @ti.kernel
    def _write_flow(self, velocity: ti.types.ndarray(), depth: ti.types.ndarray()):
        for i in range(self.n_elements):
            self.flow_velocity[i] = ti.Vector([velocity[i, 0], velocity[i, 1]])
            self.flow_depth[i] = depth[i]

    def set_flow(self, velocity, depth=None):
        """Prescribe the flow at the elements: velocity (n_elements, 2) or (2,) [m/s], depth
        (n_elements,) or scalar [m] (default: deep water). The coupling writes the fields itself."""
        n = self.n_elements
        v = runtime.real_array(np.broadcast_to(velocity, (n, 2)))   # contiguous copies in the fields' type
        h = runtime.real_array(np.broadcast_to(DEEP_WATER if depth is None else depth, (n,)))
        self._write_flow(v, h)

    def kinetic_energy(self) -> float:
        """Translational plus rotational kinetic energy of all logs, with added mass [J]."""
        state = self.log_state()
        return float(0.5 * np.sum(self._log_mass_host * np.sum(state["velocity"] ** 2, axis=1))
                     + 0.5 * np.sum(self._log_inertia_host * state["omega"] ** 2))

    def momentum(self) -> np.ndarray:
        """Total linear momentum of the logs, with added mass [kg m/s]."""
        return np.sum(self._log_mass_host[:, None] * self.log_state()["velocity"], axis=0)

    def angular_momentum(self, about=(0.0, 0.0)) -> float:
        """Total angular momentum of the logs about the point ``about`` (x, y) [m], anticlockwise, with
        added mass [kg m2/s]: the sum of M (r_g - p) x T + I omega (I about the centroid)."""
        state = self.log_state()
        arm, v = state["centroid"] - np.asarray(about, dtype=float), state["velocity"]
        orbital = self._log_mass_host * (arm[:, 0] * v[:, 1] - arm[:, 1] * v[:, 0])
        return float(np.sum(orbital + self._log_inertia_host * state["omega"]))

    def spring_energy(self) -> float:
        """Energy in the springs of the last step's contacts [J]: the normal spring 1/2 k_n overlap^2
        (Eq. 4, e_n = k_n overlap) and the tangential one 1/2 k_s xi^2 = 1/2 e_s^2 / k_s, summed over
        the contacts of :meth:`contact_forces` (element pairs and element-obstacle contacts; the
        steps must record them, :meth:`record_contacts`)."""
        total = 0.0
        for table in self.contact_forces().values():
            total += float(np.sum(0.5 * self.params.k_n * table["overlap"] ** 2
                                  + 0.5 * table["tangential_spring"] ** 2 / self.params.k_s))
        return total

    def record_contacts(self, on: bool = True) -> None:
        """Whether the steps from now on record their contacts for :meth:`contact_forces` and
        :meth:`spring_energy` (off by default: recording costs a few per cent of a step in a jam)."""
        self.recording[None] = int(on)

    def contact_forces(self) -> dict[str, dict[str, np.ndarray]]:
        """The contacts of the last step and their Eq. 4 forces, when it recorded them
        (:meth:`record_contacts`, else RuntimeError; none after :meth:`set_log_state` until the next
        step): ``"logs"``, every touching pair of elements of two logs once, and
        ``"obstacles"``, every element-obstacle contact. Each is a table of NumPy columns, one row per
        contact: ``overlap`` [m], ``normal`` (n, 2) the unit vector from the (first) element towards
        its partner, ``normal_force`` f_n and ``tangential_force`` f_s [N], ``tangential_spring`` e_s
        after the step [N], ``force`` (n, 2) the force on the (first) element, -(f_n normal + f_s
        z x normal) [N] (its partner takes minus it). Which: for ``"logs"``, ``elements`` and ``logs``
        (n, 2), the lower element first; for ``"obstacles"``, ``element``, ``log``, ``obstacle`` (the
        id of the contact search), ``kind`` ("left_bank", "right_bank", "circle", "rectangle") and
        ``index`` within its kind (:meth:`Obstacles.kinds_and_indices`)."""
        if not self.recorded.to_numpy():
            raise RuntimeError("LogSystem.contact_forces: the last step did not record its contacts; call "
                               "record_contacts() before the steps")
        return {"logs": self._pair_contacts(), "obstacles": self._obstacle_contacts()}

    def _pair_contacts(self) -> dict[str, np.ndarray]:
        """contact_forces()["logs"]: each pair once, as its lower element recorded it (the half lists of
        the serial loop hold it there alone, the gathered lists of the parallel loop in both)."""
        partner = self.pair_partner.to_numpy()
        recorded = np.arange(partner.shape[1]) < self.n_pair_records.to_numpy()[:, None]
        i, k = np.nonzero(recorded & (partner > np.arange(self.n_elements)[:, None]))
        elements = np.stack([i, partner[i, k]], axis=1)
        return {"elements": elements, "logs": self._log_of_host[elements],
                **contact_table(self.pair_record.to_numpy()[i, k])}

    def _obstacle_contacts(self) -> dict[str, np.ndarray]:
        """contact_forces()["obstacles"], by the history slot the last step wrote."""
        slot = int(self.parity.to_numpy())
        partner = self.obstacle_partner.to_numpy()[slot]
        i, k = np.nonzero(np.arange(partner.shape[1]) < self.n_obstacle_contacts.to_numpy()[slot][:, None])
        obstacle = partner[i, k]
        kind, index = self.obstacles_spec.kinds_and_indices(obstacle)
        return {"element": i, "log": self._log_of_host[i], "obstacle": obstacle, "kind": kind, "index": index,
                **contact_table(self.obstacle_record.to_numpy()[i, k])}

    def relist_counts(self) -> dict[str, int]:
        """The serial loop's relists since the system was built: full ones, partial ones and the
        elements the partial ones relisted (the parallel loop rebuilds every list and counts none)."""
        full, partial, elements = (int(v) for v in self.relist_tally.to_numpy())
        return {"full": full, "partial": partial, "partial_elements": elements}

    def contact_count(self) -> int:
        """Current contacts: element pairs counted once, element-obstacle contacts once each."""
        d = self._diagnostics()
        return int(d[3]) // 2 + int(d[4])

    def overlap_peaks(self) -> np.ndarray:
        """(n_elements,) the largest overlap of each element since :meth:`reset_max_overlap` [m]."""
        return read_prefix(self.overlap_peak, self.n_elements, np.float64, self.serial)

    def max_overlap(self) -> float:
        """Largest contact overlap [m] seen since construction or :meth:`reset_max_overlap`."""
        return float(self._diagnostics()[2])

    @ti.kernel
    def reset_max_overlap(self):
        ti.loop_config(serialize=self.serial)
        for i in range(self.n_elements):
            self.overlap_peak[i] = 0.0

    @ti.kernel
    def reset_drag_impulse(self):
        """Zero the per-element drag impulse the coupling hands back to the flow."""
        ti.loop_config(serialize=self.serial)
        for i in range(self.n_elements):
            self.drag_impulse[i] = ti.Vector([0.0, 0.0])
