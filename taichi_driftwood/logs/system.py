"""LogSystem: logs as rigid rows of DEM elements (MODEL.md sections 1-2; issue 3).

What never changes (reference shapes, masses, obstacles and their bins) is set up once; what
evolves is the log state (centroid, angle, velocity, angular velocity), the element state rebuilt
from it, and the tangential contact springs (the normal spring follows from the overlap). One DEM
step is, in the order of the equations:

    drift lone logs                multi-rate only (multirate.py): the logs that cannot reach
                                   anything within the advance drift over it as rigid bodies, once,
                                   and skip its DEM steps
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

LogSystem allocates the fields and runs the step; its parts, one file each, hold the rest:
verlet.py (VerletLists: neighbour and obstacle lists, relists), element_forces.py (ElementForces:
contacts, drag, bed friction per element), motion.py (RigidMotion: the rigid correction, placing
elements, lone and retired logs), multirate.py (MultiRate: the drifting logs), readout.py (LogReadout: state in and out, diagnostics).
"""

import math

import numpy as np
import taichi as ti

from .. import runtime
from .element_forces import ElementForces
from .grounding import draft_fraction, frontal_wet_fraction
from .layout import DEEP_WATER, HISTORY_SLOTS, RECORD
from .motion import RigidMotion
from .multirate import MAX_PRUNES, MultiRate
from .neighbours import CellHash
from .obstacles import ObstacleField, Obstacles
from .params import SKIN_FRACTION, DemFeatures, DemParams
from .readout import LogReadout
from .shapes import LogShape, reference_log
from .timestep import stable_dt
from .verlet import VerletLists

BUCKET_BASE = 8            # auto bucket capacity: BUCKET_BASE (1 + (cell / smallest diameter)^2)
NEIGHBOUR_BASE = 8         # auto neighbour capacity: NEIGHBOUR_BASE (listing distance / smallest diameter)^2


class CapacityError(RuntimeError):
    """A neighbour, contact or bucket capacity was exceeded in a step: its results are incomplete."""


@ti.data_oriented
class LogSystem(VerletLists, ElementForces, RigidMotion, MultiRate, LogReadout):
    """Rigid multi-sphere logs with contacts, drag and the rigid correction.

    ``shapes[l]`` is the shape of log l, placed at ``centroids[l]`` (m) with its axis at
    ``angles[l]`` (rad, anticlockwise from +x), moving at ``velocities[l]`` (m/s, default rest) and
    ``omegas[l]`` (rad/s, anticlockwise, default 0).
    """

    # set once from the shapes; a checkpoint leaves them out (state.field_arrays)
    CONSTANT_FIELDS = ("first", "count", "log_mass", "log_inertia", "radius", "offset", "log_of", "volume",
                       "density", "draft", "afloat_wet_fraction", "log_radius")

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
        if params.multirate:
            ends = [(ref.offsets - ref.radii, ref.offsets + ref.radii) for ref in logs]
            self._allocate_multirate(np.array([ref.radii.max() for ref in logs]),
                                     max(float(np.abs(np.concatenate(e)).max()) for e in ends),
                                     min(float(high.max() - low.min()) for low, high in ends))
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
    def _drift_candidates(self, n_substeps: ti.i32):
        self.drift_candidates(n_substeps)

    @ti.kernel
    def _drift_prune(self, n_substeps: ti.i32) -> ti.i32:
        return self.drift_prune(n_substeps)

    @ti.kernel
    def _drift_none(self):
        self.drift_none()

    @ti.kernel
    def _drift_chosen(self, n_substeps: ti.i32):
        self.drift_chosen(n_substeps)

    def _drift_lone_logs(self, n_substeps: int):
        """Multi-rate: the logs that reach nothing within n DEM steps drift over them (multirate.py)."""
        self._drift_candidates(n_substeps)
        for _ in range(MAX_PRUNES):
            if self._drift_prune(n_substeps) == 0:
                break
        else:
            self._drift_none()
        self._drift_chosen(n_substeps)

    @ti.kernel
    def _check_reach(self, n_substeps: ti.i32):
        self.check_reach(n_substeps * self.params.dt)

    @ti.kernel
    def _advance_parallel(self):
        """One DEM step, each stage parallel (large systems, gpu)."""
        self.step(False)

    def advance(self, n_substeps: int = 1):
        """Run ``n_substeps`` DEM steps of ``params.dt``; raises if a capacity overflowed. The
        neighbour lists are rebuilt after :meth:`set_log_state` and whenever an element moved skin/2
        (not at every call: between calls only the flow at the elements changes)."""
        if self.params.multirate:   # the fluid factors first: the drift reads them
            self._fluid_factors()
            self._drift_lone_logs(n_substeps)
        if self.serial:
            overflows = self._advance_serial(n_substeps)
        else:
            if not self.params.multirate:
                self._fluid_factors()
            for _ in range(n_substeps):
                self._advance_parallel()
            overflows = self._read_overflows()
        if self.params.multirate:
            self._check_reach(n_substeps)
        self.steps += n_substeps
        self._check_capacity(overflows)

    # ---------------------------------------------------------------- capacities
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

