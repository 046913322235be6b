"""Multi-rate stepping (LogSystem's part; docs/logs.md "Multi-rate stepping", issue 26): a log that
cannot reach anything within an advance's horizon drifts over it as one rigid body.

At the start of an advance of horizon H = n dt (the coupled flow step) every element may travel at
most the reach

    rho = (1 + margin) s H,    s = the largest speed of any element or of the flow at any element,

(the drag pulls each element's velocity towards the flow's, contacts exchange speed between logs;
``margin`` covers what exceeds s). Two logs carried by the same current close their gap far slower
than that, so the clearance between logs is also measured in the frame of each log's translation
V_l: every element of log l moves at V_l within its spread w_l (the largest speed of its elements,
or of the flow at them, relative to V_l), and a log that contacts may push (a neighbour within 2 rho,
an obstacle within rho, the bed) can move it by more: its pull x_l, the largest |V_m - V_l| + w_m +
x_m of those neighbours (|V_l| + w_l for an obstacle or the bed; followed along chains of
PULL_PASSES logs, each at most 2 s). A log is a *candidate* when it is in the water, afloat, no
element is within min(rho, (1 + margin) (|V_l| + w_l) H) of touching an obstacle (pier, tree,
bank: ObstacleField.within), and its capsule (the segment through its end elements, widened by its
largest radius) is clear of every other log m's by more than

    min(2 rho, max(skin, (1 + margin) (|V_l - V_m| + w_l + w_m) H)),

which is enough while both drift. A drifting log is placed where it ends the advance before the DEM
steps, so against a log m that substeps the clearance is the fixed frame's,

    min(2 rho, (1 + margin) (|V_l| + w_l + |V_m| + w_m + x_m) H),

x_m the pull on m from logs other than l: the candidates that fail it are dropped, again until
none is (drift_prune; if candidates are still dropped after MAX_PRUNES passes, none drifts), and
the rest *drift* over the advance. Nothing can then touch it before the advance ends, nor it
anything: it skips the DEM steps and advances once by the exact solution of its linearised drag
(drift.py), split where the drag's relaxation is fast, rotation included. The drag impulse of each
element is summed into drag_impulse as in the DEM steps, and the log's momentum changes by exactly
their sum, so the water loses what the log gains as before. A drifting log that moved skin/2 is
relisted at the advance's first DEM step, where it now is.

Safety is checked after the advance and counted (drift_counts()["beyond_reach"]; zero in the tests'
worst cases): a log that substepped and whose end elements moved further than rho, or strayed from
the straight translation V_l H by more than (1 + margin) (w_l + x_l) H; a drifting log that ended
faster than rho / H, or whose ends' velocity left V_l by more than (1 + margin) w_l. The logs are
hashed by centroid into cells of 2 e + 2 rho_cap (e the largest half extent of a log, rho_cap =
REACH_CAP x e), so every capsule within 2 rho lies in the 3 x 3 cells; an advance whose rho exceeds
rho_cap, or whose hash bucket overflowed, lets no log drift.
"""

import math

import numpy as np
import taichi as ti

from .contacts import cross
from .drift import SERIES_NORM, drag_tangent, element_jacobian, inf_norm, linear_drift
from .layout import HISTORY_SLOTS, RELIST_STALE
from .neighbours import NEIGHBOUR_CELLS, CellHash, bucket_of, cell_of
from .obstacles import ObstacleField
from .rigid import axis_of, rigid_velocity, wrap_angle

REACH_CAP = 1.0          # largest reach rho that lets logs drift, x the largest half extent of a log
MAX_DRIFT_SPLITS = 64    # a drift over H is split into at most this many exact linearised steps
BUCKET_FLOOR = 8         # least capacity of a log-hash bucket
TALLIES = ("drifting", "in_water", "closed", "beyond_reach")   # drift_tally's counters (drift_counts)
NO_PULLER = -1           # drift_pull_from: no log pulls (or an obstacle, the bed)
OBSTACLE = -2
PULL_PASSES = 4          # the pulls follow chains of this many logs pressing on each other
MAX_PRUNES = 8           # drift_prune passes; one that still drops a candidate lets no log drift


def segment_gap_host(a0, a1, b0, b1) -> float:
    """NumPy twin of :func:`segment_gap` (tests)."""
    a0, a1, b0, b1 = (np.asarray(p, dtype=np.float64) for p in (a0, a1, b0, b1))

    def point(p, s0, s1):
        d = s1 - s0
        t = np.clip((p - s0) @ d / max(d @ d, np.finfo(float).tiny), 0.0, 1.0)
        return np.linalg.norm(p - (s0 + t * d))

    def side(p, q, r):
        return (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])

    if side(a0, a1, b0) * side(a0, a1, b1) < 0 and side(b0, b1, a0) * side(b0, b1, a1) < 0:
        return 0.0
    return min(point(a0, b0, b1), point(a1, b0, b1), point(b0, a0, a1), point(b1, a0, a1))


@ti.func
def point_segment_distance(p, s0, s1):
    d = s1 - s0
    t = ti.math.clamp((p - s0).dot(d) / ti.max(d.dot(d), 1e-30), 0.0, 1.0)
    return (p - (s0 + t * d)).norm()


@ti.func
def segment_gap(a0, a1, b0, b1):
    """Distance between segments a0-a1 and b0-b1 (0 where they cross)."""
    gap = ti.min(ti.min(point_segment_distance(a0, b0, b1), point_segment_distance(a1, b0, b1)),
                 ti.min(point_segment_distance(b0, a0, a1), point_segment_distance(b1, a0, a1)))
    if cross(a1 - a0, b0 - a0) * cross(a1 - a0, b1 - a0) < 0.0 and cross(b1 - b0, a0 - b0) * cross(b1 - b0, a1 - b0) < 0.0:
        gap = 0.0
    return gap


class MultiRate:
    """The multi-rate part of :class:`~taichi_driftwood.logs.system.LogSystem` (compiled in only with
    ``DemParams.multirate``)."""

    def _allocate_multirate(self, log_radius: np.ndarray, extent: float, shortest: float):
        """``log_radius`` (n_logs,) largest element radius of each log, ``extent`` the largest half
        extent of a log from its centroid, ``shortest`` the shortest log [m]."""
        n = self.n_logs
        self.reach_cap = REACH_CAP * extent                  # [m]
        cell = 2.0 * extent + 2.0 * self.reach_cap           # log hash cell [m]
        smallest = 2.0 * float(log_radius.min())
        capacity = max(BUCKET_FLOOR, math.ceil(cell * cell / (shortest * smallest)))   # logs side by side
        self.log_hash = CellHash(n, cell, capacity)
        self.coarse_obstacles = (ObstacleField(self.obstacles_spec, cell, margin=0.0) if self.obstacles.count > 0
                                 else None)
        self.log_radius = ti.field(float, n)                 # largest element radius of the log [m]
        self.log_radius.from_numpy(log_radius)
        self.drifting = ti.field(ti.i8, n)                   # 1: drifts over this advance (no DEM steps)
        self.drift_from = ti.Vector.field(3, float, n)       # centroid [m] and angle [rad] when the advance began
        self.drift_frame = ti.Vector.field(2, float, n)      # V_l: the log's velocity when the advance began [m/s]
        self.drift_spread = ti.field(float, n)               # w_l: its elements' and flow's speed relative to V_l
        self.drift_pull = ti.Vector.field(2, float, n)       # x_l: the largest and second pull on it [m/s]
        self.drift_pull_from = ti.field(ti.i32, n)           # the log of the largest pull (NO_PULLER, OBSTACLE)
        self.drift_pull_next = ti.Vector.field(2, float, n)  # the pass being computed (find_pulls)
        self.drift_held = ti.field(ti.i8, n)                 # 1: on the bed, or within rho of an obstacle
        if not self.serial:
            self.active = ti.field(ti.i32, self.n_elements)  # the elements that substep (compact_substepping)
            self.n_active = ti.field(ti.i32, ())
        self.drift_pull_from_next = ti.field(ti.i32, n)
        self.drift_speed = ti.field(float, ())               # s: fastest element or flow at an element [m/s]
        self.drift_reach = ti.field(float, ())               # rho: how far an element may go in the advance [m]
        self.drift_open = ti.field(ti.i32, ())               # 1: rho <= reach_cap, the logs hashed
        self.drift_tally = ti.field(ti.i64, len(TALLIES))    # since built: see TALLIES and drift_counts
        self.drift_dropped = ti.field(ti.i32, ())            # candidates dropped by the last drift_prune

    # ---------------------------------------------------------------- who drifts
    @ti.func
    def drift_candidates(self, n_substeps):
        """Before an advance of n DEM steps: rho, each log's frame, spread and pulls, and the candidates,
        the logs clear of everything in their frame (module docstring)."""
        horizon = n_substeps * self.params.dt
        self.drift_speed[None] = 0.0
        for l in range(self.n_logs):
            self.drift_from[l] = ti.Vector([self.centroid[l][0], self.centroid[l][1], self.angle[l]])
            self.drift_frame[l] = self.log_velocity[l]
            if self.retired[l] == 0:
                ti.atomic_max(self.drift_speed[None], self.fastest_element(l))
                self.drift_spread[l] = self.spread(l)
        reach = (1.0 + ti.static(self.params.multirate_margin)) * self.drift_speed[None] * horizon
        self.drift_reach[None] = reach
        self.drift_open[None] = ti.cast(reach <= ti.static(self.reach_cap), ti.i32)
        self.log_hash.overflow[None] = 0
        self.log_hash.rebin(self.centroid, self.drift_open, self.retired)
        for l in range(self.n_logs):
            self.drift_pull[l] = ti.Vector([0.0, 0.0])
            self.drift_pull_from[l] = NO_PULLER
            self.drift_held[l] = ti.i8(0)
            if self.retired[l] == 0 and self.drift_open[None] != 0 and self.log_hash.overflow[None] == 0:
                if self.grounded(l):
                    self.drift_held[l] = ti.i8(1)
                elif self.near_obstacle(l, reach):
                    self.drift_held[l] = ti.i8(1)
        for _ in ti.static(range(PULL_PASSES)):   # double-buffered: each pass reads the last one's pulls
            for l in range(self.n_logs):
                if self.retired[l] == 0 and self.drift_open[None] != 0 and self.log_hash.overflow[None] == 0:
                    self.find_pulls(l, reach)
            for l in range(self.n_logs):
                if self.retired[l] == 0 and self.drift_open[None] != 0 and self.log_hash.overflow[None] == 0:
                    self.drift_pull[l] = self.drift_pull_next[l]
                    self.drift_pull_from[l] = self.drift_pull_from_next[l]
        for l in range(self.n_logs):
            self.drifting[l] = ti.i8(0)
            if self.retired[l] == 0:
                self.drift_tally[1] += 1
                if self.drift_open[None] != 0 and self.log_hash.overflow[None] == 0:
                    if self.clear_of_everything(l, reach, horizon):
                        self.drifting[l] = ti.i8(1)
        if self.drift_open[None] == 0 or self.log_hash.overflow[None] != 0:
            self.drift_tally[2] += 1

    @ti.func
    def drift_prune(self, n_substeps):
        """Drop the candidates that a log staying behind could touch: a drifting log is placed where
        it ends the advance before the DEM steps, so a substepping log m is cleared in the fixed frame,
        by min(2 rho, (1 + margin) (|V_l| + w_l + |V_m| + w_m + x_m) H). Returns how many were dropped
        (the advance drifts the candidates once none is)."""
        grow = (1.0 + ti.static(self.params.multirate_margin)) * n_substeps * self.params.dt
        reach = self.drift_reach[None]
        self.drift_dropped[None] = 0
        if ti.static(self.features.log_contacts):
            for l in range(self.n_logs):
                if self.drifting[l] != 0:
                    a0, a1 = self.log_ends(l)
                    home = cell_of(self.centroid[l], self.log_hash.cell_size)
                    own = self.drift_frame[l].norm() + self.drift_spread[l]
                    stays = False
                    for neighbour in range(NEIGHBOUR_CELLS):
                        b = bucket_of(home + ti.Vector([neighbour % 3 - 1, neighbour // 3 - 1]), self.log_hash.mask)
                        for s in range(self.log_hash.bucket_size(b)):
                            m = self.log_hash.items[b, s]
                            if m != l and not stays and self.drifting[m] == 0:
                                moves = self.drift_frame[m].norm() + self.drift_spread[m] + self.pull_but(m, l)
                                need = ti.min(2.0 * reach, grow * (own + moves))
                                if self.capsule_gap(a0, a1, l, m) <= need:
                                    stays = True
                    if stays:
                        self.drifting[l] = ti.i8(0)
                        ti.atomic_add(self.drift_dropped[None], 1)
        return self.drift_dropped[None]

    @ti.func
    def drift_none(self):
        """The pruning did not settle within MAX_PRUNES passes (a crowd): no log drifts this advance."""
        for l in range(self.n_logs):
            self.drifting[l] = ti.i8(0)
        self.drift_tally[2] += 1

    @ti.func
    def drift_chosen(self, n_substeps):
        """Drift the logs that stayed candidates; for the parallel loop, list the elements that substep."""
        horizon = n_substeps * self.params.dt
        for l in range(self.n_logs):
            if self.drifting[l] != 0:
                self.drift_tally[0] += 1
                self.drift(l, horizon, self.drift_reach[None])
        if ti.static(not self.serial):
            self.compact_substepping()

    @ti.func
    def compact_substepping(self):
        """The parallel loop's elements for this advance: those of the logs that substep, in any order
        (each element's sums are gathered alone). The others' sums and obstacle contacts are cleared
        once, as the element loop did at every step; they are not relisted, so a log stays stale while
        it drifts and is relisted at the first step of an advance in which it substeps again."""
        self.n_active[None] = 0
        for l in range(self.n_logs):
            if self.substepping(l):
                slot = ti.atomic_add(self.n_active[None], self.count[l])
                for c in range(self.count[l]):
                    self.active[slot + c] = self.first[l] + c
                if self.stale[l] != 0:
                    ti.atomic_max(self.relist_now[None], RELIST_STALE)
            else:
                for k in range(self.first[l], self.first[l] + self.count[l]):
                    self.clear_sums(k)
                    for h in ti.static(range(HISTORY_SLOTS)):
                        self.n_obstacle_contacts[h, k] = 0

    @ti.func
    def fastest_element(self, l):
        """The largest speed of log l's elements (at an end: speed is convex along the log) and of
        the flow at any of them [m/s]."""
        axis = axis_of(self.angle[l])
        fastest = 0.0
        for k in range(self.first[l], self.first[l] + self.count[l]):
            fastest = ti.max(fastest, self.flow_velocity[k].norm())
        for e in ti.static(range(2)):
            k = self.first[l] + e * (self.count[l] - 1)
            fastest = ti.max(fastest, rigid_velocity(self.log_velocity[l], self.offset[k] * axis, -self.omega[l]).norm())
        return fastest

    @ti.func
    def spread(self, l):
        """w_l: the largest speed of log l's elements (at an end: speed is convex along the log) and of
        the flow at any of them, relative to the log's velocity V_l [m/s]."""
        fastest = 0.0
        for k in range(self.first[l], self.first[l] + self.count[l]):
            fastest = ti.max(fastest, (self.flow_velocity[k] - self.log_velocity[l]).norm())
        for e in ti.static(range(2)):
            k = self.first[l] + e * (self.count[l] - 1)
            fastest = ti.max(fastest, ti.abs(self.omega[l] * self.offset[k]))
        return fastest

    @ti.func
    def near_obstacle(self, l, reach):
        """Whether an element of log l is within ``reach`` of touching an obstacle of its centroid's coarse bin."""
        near = False
        if ti.static(self.obstacles.count > 0):
            axis = axis_of(self.angle[l])
            b = self.coarse_obstacles.bin_of(self.centroid[l])
            for s in range(self.coarse_obstacles.bin_start[b], self.coarse_obstacles.bin_start[b + 1]):
                o = self.coarse_obstacles.bin_item[s]
                for k in range(self.first[l], self.first[l] + self.count[l]):
                    x = self.centroid[l] + self.offset[k] * axis
                    if not near and self.coarse_obstacles.within(o, x, self.radius[k], reach):
                        near = True
        return near

    @ti.func
    def grounded(self, l):
        on_bed = False
        if ti.static(self.features.grounding):
            for k in range(self.first[l], self.first[l] + self.count[l]):
                if self.bed_load[k] > 0.0:
                    on_bed = True
        return on_bed

    @ti.func
    def find_pulls(self, l, reach):
        """One pass of x_l, the largest two pulls on log l, into drift_pull_next: |V_l| + w_l of an obstacle
        within rho or of the bed, and |V_m - V_l| + w_m + x_m of a log m within 2 rho (x_m without l's own
        pull, from the last pass: a chain of PULL_PASSES logs is followed), each at most 2 s; and the log
        of the largest."""
        first, second, source = 0.0, 0.0, NO_PULLER
        if self.drift_held[l] != 0:
            first, source = self.drift_frame[l].norm() + self.drift_spread[l], OBSTACLE
        if ti.static(self.features.log_contacts):
            a0, a1 = self.log_ends(l)
            home = cell_of(self.centroid[l], self.log_hash.cell_size)
            for neighbour in range(NEIGHBOUR_CELLS):
                b = bucket_of(home + ti.Vector([neighbour % 3 - 1, neighbour // 3 - 1]), self.log_hash.mask)
                for s in range(self.log_hash.bucket_size(b)):
                    m = self.log_hash.items[b, s]
                    if m != l:
                        if self.capsule_gap(a0, a1, l, m) <= 2.0 * reach:
                            pull = ti.min((self.drift_frame[m] - self.drift_frame[l]).norm() + self.drift_spread[m]
                                          + self.pull_but(m, l), 2.0 * self.drift_speed[None])
                            if pull > first:
                                second = first
                                first = pull
                                source = m
                            elif pull > second:
                                second = pull
        self.drift_pull_next[l] = ti.Vector([first, second])
        self.drift_pull_from_next[l] = source

    @ti.func
    def pull_but(self, m, l):
        """x_m without log l's own pull."""
        return self.drift_pull[m][1] if self.drift_pull_from[m] == l else self.drift_pull[m][0]

    @ti.func
    def capsule_gap(self, a0, a1, l, m):
        """The surface gap between log l's capsule (its end elements' centres a0, a1) and log m's [m]."""
        b0, b1 = self.log_ends(m)
        return segment_gap(a0, a1, b0, b1) - self.log_radius[l] - self.log_radius[m]

    @ti.func
    def log_ends(self, l):
        """Centres of log l's two end elements [m] (from its state: a lone log's are placed only when read)."""
        axis = axis_of(self.angle[l])
        tip, butt = self.first[l], self.first[l] + self.count[l] - 1
        return self.centroid[l] + self.offset[tip] * axis, self.centroid[l] + self.offset[butt] * axis

    @ti.func
    def clear_of_everything(self, l, reach, horizon):
        """Whether log l is afloat, clear of every other log in the water by min(2 rho, their relative
        reach) (enough if both drift: drift_prune drops it when the other stays) and more than min(rho,
        its own reach) from touching any obstacle (module docstring)."""
        grow = (1.0 + ti.static(self.params.multirate_margin)) * horizon
        own = self.drift_frame[l].norm() + self.drift_spread[l]
        clear = True
        if self.drift_held[l] != 0:   # on the bed, or within rho of an obstacle: within its own reach?
            if self.grounded(l):
                clear = False
            elif self.near_obstacle(l, ti.min(reach, grow * own)):
                clear = False
        if ti.static(self.features.log_contacts):
            a0, a1 = self.log_ends(l)
            home = cell_of(self.centroid[l], self.log_hash.cell_size)
            for neighbour in range(NEIGHBOUR_CELLS):
                b = bucket_of(home + ti.Vector([neighbour % 3 - 1, neighbour // 3 - 1]), self.log_hash.mask)
                for s in range(self.log_hash.bucket_size(b)):
                    m = self.log_hash.items[b, s]
                    if m != l and clear:
                        closing = (self.drift_frame[l] - self.drift_frame[m]).norm() + self.drift_spread[l] \
                            + self.drift_spread[m]
                        need = ti.min(2.0 * reach, ti.max(ti.static(self.skin), grow * closing))
                        if self.capsule_gap(a0, a1, l, m) <= need:
                            clear = False
        return clear

    # ---------------------------------------------------------------- the drift
    @ti.func
    def drag_system(self, l, V, angle):
        """(B, g) of the drag on log l linearised at V = (T, omega) with its axis at ``angle``
        (drift.py): B = M^-1 sum J_k^T D_k J_k, g = M^-1 sum J_k^T (D_k u_k + f_k)."""
        axis = axis_of(angle)
        A = ti.Matrix.zero(float, 3, 3)
        b = ti.Vector([0.0, 0.0, 0.0])
        if ti.static(self.features.drag):
            for k in range(self.first[l], self.first[l] + self.count[l]):
                J = element_jacobian(self.offset[k] * axis)
                u = self.flow_velocity[k]
                D, f = drag_tangent(self.drag_coefficient[k], u - J @ V)
                A += J.transpose() @ D @ J
                b += J.transpose() @ (D @ u + f)
        inverse_mass = ti.Vector([1.0 / self.log_mass[l], 1.0 / self.log_mass[l], 1.0 / self.log_inertia[l]])
        B = ti.Matrix.zero(float, 3, 3)
        for r in ti.static(range(3)):
            for c in ti.static(range(3)):
                B[r, c] = inverse_mass[r] * A[r, c]
        return B, inverse_mass * b

    @ti.func
    def drift(self, l, horizon, reach):
        """Log l over the horizon as one rigid body under Eq. 1: in splits short enough for the
        series (||B h|| <= SERIES_NORM), each the exact linear step linearised at its midpoint (a
        predictor from the start state), the elements' impulses (drift.py) summed into drag_impulse and into the log's momentum; then its elements placed (Eq. 8).
        The state is carried in locals and written once (a field read back in the same parallel
        iteration after an update may give the value before it)."""
        V = ti.Vector([self.log_velocity[l][0], self.log_velocity[l][1], self.omega[l]])
        angle = self.angle[l]
        centroid = self.centroid[l]
        V_lin, angle_lin = V, angle
        splits = 1
        h = horizon
        step = 0   # even: the predictor, linearised at the split's start; odd: the midpoint's
        while step < 2 * splits:
            B, g = self.drag_system(l, V_lin, angle_lin)
            if step == 0:   # the splits from the drag at the start
                splits = ti.min(ti.max(1, ti.cast(ti.ceil(inf_norm(B) * horizon / SERIES_NORM), ti.i32)),
                                MAX_DRIFT_SPLITS)
                h = horizon / splits
            end, travel = linear_drift(B, g, V, h)
            if step % 2 == 0:
                V_lin, angle_lin = 0.5 * (V + end), angle + 0.25 * h * (V[2] + end[2])
            else:
                V += self.drift_impulses(l, V_lin, angle_lin, travel, h)
                centroid += ti.Vector([travel[0], travel[1]])
                angle = wrap_angle(angle + travel[2])
                V_lin, angle_lin = V, angle
            step += 1
        self.log_velocity[l] = ti.Vector([V[0], V[1]])
        self.omega[l] = V[2]
        self.centroid[l] = centroid
        self.angle[l] = angle
        self.place_elements(l, -V[2])
        spread = (1.0 + ti.static(self.params.multirate_margin)) * self.drift_spread[l]
        for e in ti.static(range(2)):   # the reach held at the end too (speed is convex along the log)
            k = self.first[l] + e * (self.count[l] - 1)
            if self.velocity[k].norm() * horizon > reach or (self.velocity[k] - self.drift_frame[l]).norm() > spread:
                self.drift_tally[3] += 1
        if self.moved_since_listed(l) > (0.5 * self.skin) ** 2:
            self.mark_stale(l)
            ti.atomic_max(self.relist_now[None], RELIST_STALE)

    @ti.func
    def drift_impulses(self, l, V_lin, angle, travel, h):
        """Each element's drag impulse over h, D_k (u_k h - J_k travel) + f_k h (linearised at V_lin,
        ``angle``; drift.py), added to drag_impulse; returns the change of (T, omega): their sum / M and
        their moment / I."""
        axis = axis_of(angle)
        momentum = ti.Vector([0.0, 0.0])
        moment = 0.0
        if ti.static(self.features.drag):
            for k in range(self.first[l], self.first[l] + self.count[l]):
                q = self.offset[k] * axis
                J = element_jacobian(q)
                u = self.flow_velocity[k]
                D, f = drag_tangent(self.drag_coefficient[k], u - J @ V_lin)
                impulse = D @ (u * h - J @ travel) + f * h
                self.drag_impulse[k] += impulse
                momentum += impulse
                moment += cross(q, impulse)
        return ti.Vector([momentum[0] / self.log_mass[l], momentum[1] / self.log_mass[l], moment / self.log_inertia[l]])

    # ---------------------------------------------------------------- after the advance
    @ti.func
    def check_reach(self, horizon):
        """After an advance: a log in the water that substepped and whose end elements moved further
        than rho, or strayed from V_l H by more than (1 + margin) (w_l + x_l) H, is counted (drift_tally
        beyond_reach; a drifting log's end speed is checked in :meth:`drift`)."""
        reach = self.drift_reach[None]
        grow = (1.0 + ti.static(self.params.multirate_margin)) * horizon
        for l in range(self.n_logs):
            if self.retired[l] == 0 and self.drifting[l] == 0:
                start = self.drift_from[l]
                before, after = axis_of(start[2]), axis_of(self.angle[l])
                moved, strayed = 0.0, 0.0
                for e in ti.static(range(2)):
                    k = self.first[l] + e * (self.count[l] - 1)
                    shift = self.centroid[l] + self.offset[k] * after - ti.Vector([start[0], start[1]]) - self.offset[k] * before
                    moved = ti.max(moved, shift.norm())
                    strayed = ti.max(strayed, (shift - self.drift_frame[l] * horizon).norm())
                pulled = self.drift_open[None] != 0 and self.log_hash.overflow[None] == 0
                if moved > reach or (pulled and strayed > grow * (self.drift_spread[l] + self.drift_pull[l][0])):
                    self.drift_tally[3] += 1

    def drift_counts(self) -> dict[str, int]:
        """Since the system was built: log-advances drifting and in the water, advances that let no
        log drift (rho above the cap, a full hash bucket, or a pruning that did not settle), and logs that
        went beyond their reach."""
        return dict(zip(TALLIES, (int(v) for v in self.drift_tally.to_numpy())))
