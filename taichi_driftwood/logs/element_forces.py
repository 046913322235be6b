"""The forces on each DEM element in a step (LogSystem's part): Eq. 4 contacts with other logs and
obstacles and their Eq. 3 torques, Eq. 1 drag and the bed friction of grounding."""

import taichi as ti

from .contacts import contact_force_on_element, contact_record, drag_factor, element_drag, pair_relative_velocity, spring_dashpot
from .grounding import bed_friction, bed_normal_force, wet_frontal_fraction


class ElementForces:
    """The element-force part of :class:`~taichi_driftwood.logs.system.LogSystem`."""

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
                if self.alone[l] == 0 and self.substepping(l):
                    for i in range(self.first[l], self.first[l] + self.count[l]):
                        self.clear_sums(i)
            for l in range(self.n_logs):
                if self.alone[l] == 0 and self.substepping(l):
                    for i in range(self.first[l], self.first[l] + self.count[l]):
                        self.element_force(i, old, new, pair_once)
        elif ti.static(self.params.multirate):   # the elements that substep this advance (compact_substepping)
            for j in range(self.n_active[None]):
                self.parallel_element_step(self.active[j], old, new)
        else:
            for i in range(self.n_elements):
                self.parallel_element_step(i, old, new)

    @ti.func
    def parallel_element_step(self, i, old, new):
        """Element i in the parallel loop: nothing once it has left the reach; its full list first when
        relisting, then its forces."""
        if self.element_retired[i] != 0:   # left the reach: no contacts, no forces
            self.clear_sums(i)
            self.n_obstacle_contacts[new, i] = 0
        else:
            if self.relist_now[None] != 0:
                self.keep_springs(i)
                self.gather_neighbours(i)
                self.finish_list(i)
            self.element_force(i, old, new, False)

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
    def all_fluid_factors(self):
        """The drag and bed factors of every element, from the flow at it, before an advance's steps."""
        ti.loop_config(serialize=self.serial)
        for i in range(self.n_elements):
            self.fluid_factors(i)
