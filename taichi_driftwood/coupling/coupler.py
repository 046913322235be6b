"""Two-way coupling of the flow and the logs (MODEL.md section 4, Eqs. 1-2 and 16).

One coupled step of length dt (the flow's CFL step, at most ``max_substeps`` DEM steps):

0. the held logs whose release time has come enter the water, where their place is clear;
1. flow -> logs: every element samples the depth-averaged velocity and the depth of the flow at the
   start of the step, interpolated at its position (locate.py);
2. the DEM runs the n_sub substeps that keep the end of its steps within dt_dem / 2 of the flow's
   time (the one clock), with that velocity, each element summing its drag impulse
   J_e = sum F_D,e dt_dem (Eq. 1);
3. logs -> flow: the water in the stencil cells of element e loses exactly J_e, spread with the
   interpolation weights: F_w = -sum_e w_ec J_e / (dt A_c) per unit bed area (Eq. 16, time-averaged
   over the substeps);
4. the flow steps dt with F_w as a momentum source.

The momentum the logs gain from the water is the momentum the water loses, to round-off: the
weights of each element sum to one and the reaction is summed in a fixed (serial) order, so the
result is also reproducible bit for bit.
"""


import numpy as np
import taichi as ti

from ..state import field_arrays, load_field_arrays
from .locate import BEYOND_END, ElementLocator


@ti.data_oriented
class FlowLogCoupler:
    """Exchanges velocity (flow -> logs) and drag (logs -> flow) between a FlowSolver and a LogSystem."""

    def __init__(self, grid, flow, logs, max_substeps: int = 400, release_times=0.0):
        if max_substeps < 1:
            raise ValueError(f"coupling max_substeps = {max_substeps}: allowed range >= 1")
        self.flow = flow
        self.logs = logs
        self.max_substeps = max_substeps
        self.dt_dem = logs.params.dt
        # when each log enters the water [s] (a number: all at once); the flow runs alone before the first
        self.release_times = np.broadcast_to(np.asarray(release_times, dtype=np.float64), (logs.n_logs,)).copy()
        self.start_time = float(self.release_times.min())
        self.dem_steps = 0  # DEM steps taken since the release: they end at start_time + dem_steps dt_dem
        self.waiting = self.release_times > self.start_time   # held out of the water until their time comes
        if self.waiting.any():
            logs.hold_logs(self.waiting)
        self._element_log = logs.log_of.to_numpy()[: logs.n_elements]
        self._element_radius = logs.radius.to_numpy()[: logs.n_elements]
        self.locator = ElementLocator(grid, logs.n_elements)
        self.locator.seed(logs.element_positions())
        self.substeps_last = 0
        self.lost_elements = 0  # beyond a bank at the last sampling (0 unless a log escaped the channel)
        self.past_end_elements = 0  # beyond the inlet or outlet section (logs that left the reach)

    @property
    def released(self) -> bool:
        """The first logs are in the water."""
        return self.flow.time >= self.start_time * (1 - 1e-12)

    def released_logs(self) -> np.ndarray:
        """(n_logs,) bool: the logs in the water (or that left the reach after it)."""
        return ~self.waiting if self.released else np.zeros(self.logs.n_logs, dtype=bool)

    def stable_dt(self) -> float:
        """The flow's CFL step; before the release shortened to land on it, after it at most
        ``max_substeps`` DEM steps (the speed/accuracy knob of the coupling)."""
        dt = float(self.flow.stable_dt())
        if not self.released:
            return min(dt, self.start_time - self.flow.time)
        return min(dt, self.max_substeps * self.dt_dem)

    def step(self, dt: float) -> None:
        """Advance flow and logs together by dt [s]. The DEM takes the whole number of substeps that
        keeps the end of its steps within dt_dem / 2 of the flow's time; the water is handed exactly
        the momentum the logs took during them."""
        if not self.released:
            self.flow.step(dt)
            return
        dem_time = self.start_time + self.dem_steps * self.dt_dem
        n_sub = max(1, int(round((self.flow.time + dt - dem_time) / self.dt_dem)))
        if self.waiting.any():
            self.let_in_due_logs()
        self.sample_flow_at_elements()
        self.logs.reset_drag_impulse()
        self.logs.advance(n_sub)
        self.hand_reaction_to_flow(dt)
        self.flow.step(dt)
        self.dem_steps += n_sub
        self.substeps_last = n_sub

    def let_in_due_logs(self) -> None:
        """The held logs whose release time has come enter the water, each once its place is clear:
        no element of it within contact of an element of a log in the water (a log that drifted over
        it holds it back to a later step)."""
        due = self.waiting & (self.release_times <= self.flow.time * (1 + 1e-12))
        if not due.any():
            return
        xy = self.logs.element_positions()
        in_water = ~self.waiting[self._element_log]
        entering = np.zeros_like(due)
        for log in np.flatnonzero(due):
            mine = self._element_log == log
            reach = self._element_radius[mine][:, None] + self._element_radius[in_water][None, :]
            gap = np.linalg.norm(xy[mine][:, None, :] - xy[in_water][None, :, :], axis=-1)
            if not np.any(gap < reach):
                entering[log] = True
        if entering.any():
            self.logs.let_in_logs(entering)
            self.waiting &= ~entering

    def state_dict(self) -> dict:
        """The coupling's own state for a checkpoint (the flow and the logs save theirs)."""
        return {"fields": field_arrays(self), "locator": field_arrays(self.locator), "dem_steps": self.dem_steps,
                "waiting": self.waiting.copy(),
                "substeps_last": self.substeps_last, "lost_elements": self.lost_elements,
                "past_end_elements": self.past_end_elements}

    def load_state_dict(self, state: dict) -> None:
        load_field_arrays(self, state["fields"], "coupling")
        load_field_arrays(self.locator, state["locator"], "coupling.locator")
        self.waiting = np.asarray(state["waiting"], dtype=bool).copy()
        self.dem_steps, self.substeps_last, self.lost_elements, self.past_end_elements = (
            int(state[k]) for k in ("dem_steps", "substeps_last", "lost_elements", "past_end_elements"))

    # ---------------------------------------------------------------- flow -> logs
    def sample_flow_at_elements(self) -> None:
        """Depth-averaged velocity and depth at every element (input of the drag Eq. 1). A log wholly
        past the inlet or outlet section has left the modelled reach: it is retired from the DEM
        (it stops there, no contacts, no drag either way)."""
        lost, past_end = self.locator.locate(self.logs.position, self.logs.n_elements)
        self.lost_elements, self.past_end_elements = int(lost), int(past_end)
        if self.past_end_elements:
            self.logs.retire_logs(self.locator.status, BEYOND_END)
        self._interpolate_flow(self.flow.h, self.flow.hu, self.flow.hv, self.flow.params.h_dry)

    @ti.kernel
    def _interpolate_flow(self, h: ti.template(), hu: ti.template(), hv: ti.template(), h_dry: float):
        ti.loop_config(serialize=self.locator.serial)
        for e in range(self.logs.n_elements):
            u = ti.Vector([0.0, 0.0])
            depth = 0.0
            for k in ti.static(range(4)):
                i, j = self.locator.stencil_cell(e, k)
                w = self.locator.weight[e][k]
                hc = h[i, j]
                depth += w * hc
                if hc > h_dry:
                    u += w * ti.Vector([hu[i, j], hv[i, j]]) / hc
            self.logs.flow_velocity[e] = u
            self.logs.flow_depth[e] = depth

    # ---------------------------------------------------------------- logs -> flow
    def hand_reaction_to_flow(self, dt: float) -> None:
        """F_w of Eq. 16: the drag impulse of every element taken from its stencil cells' water."""
        self._scatter_reaction(self.flow.log_force, dt)

    @ti.kernel
    def _scatter_reaction(self, log_force: ti.template(), dt: float):
        ti.loop_config(serialize=self.flow.serial)
        for i, j in ti.ndrange(*log_force.shape):
            log_force[i, j] = ti.Vector([0.0, 0.0])
        ti.loop_config(serialize=True)  # fixed summation order: bitwise reproducible
        for e in range(self.logs.n_elements):
            impulse = self.logs.drag_impulse[e]  # [N s] given by the water to element e
            for k in ti.static(range(4)):
                i, j = self.locator.stencil_cell(e, k)
                log_force[i, j] -= self.locator.weight[e][k] * impulse / (dt * self.flow.area_cell[i, j])

    # ---------------------------------------------------------------- diagnostics
    def momentum_exchange(self, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """(momentum the logs gained, momentum the water lost) in the last step [N s]: equal."""
        gained = self.logs.drag_impulse.to_numpy()[: self.logs.n_elements].sum(axis=0)
        lost = -(self.flow.log_force.to_numpy() * self.flow.grid.area_cell[..., None]).sum(axis=(0, 1)) * dt
        return gained, lost
