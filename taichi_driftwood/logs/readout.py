"""The DEM state in and out (LogSystem's part): log state, checkpoint state, the flow at the
elements, and the diagnostics users read (energies, momenta, contact forces, overlaps)."""

import numpy as np
import taichi as ti

from .. import runtime
from ..state import field_arrays, load_field_arrays, read_prefix
from .layout import DEEP_WATER, RELIST_ALL
from .rigid import wrap_angle


def contact_table(records: np.ndarray) -> dict[str, np.ndarray]:
    """The columns of :meth:`LogSystem.contact_forces` from contact records (RECORD): the force on the
    element is -(f_n n + f_s t), t = z x n (contacts.contact_force_on_element)."""
    f_n, f_s, normal = records[:, 2], records[:, 3], records[:, 4:6]
    tangent = np.stack([-normal[:, 1], normal[:, 0]], axis=1)
    return {"overlap": records[:, 1], "normal": normal, "normal_force": f_n, "tangential_force": f_s,
            "tangential_spring": records[:, 0], "force": -(f_n[:, None] * normal + f_s[:, None] * tangent)}


class LogReadout:
    """The state and diagnostics part of :class:`~taichi_driftwood.logs.system.LogSystem`."""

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

    def state_dict(self) -> dict:
        """The whole DEM state for a checkpoint, bit for bit: log and element state, tangential springs,
        neighbour lists and their hash (a restored run relists exactly when the saved one would), and
        the last step's contacts; not the constants (shapes, masses, obstacles), rebuilt from the scene."""
        return {"fields": field_arrays(self), "hash": field_arrays(self.hash), "steps": self.steps}

    def load_state_dict(self, state: dict) -> None:
        load_field_arrays(self, state["fields"], "logs")
        load_field_arrays(self.hash, state["hash"], "logs.hash")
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

    def contacts_recorded(self) -> bool:
        """Whether the last step recorded its contacts (:meth:`contact_forces` can be read)."""
        return bool(self.recorded.to_numpy())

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
        if not self.contacts_recorded():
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
