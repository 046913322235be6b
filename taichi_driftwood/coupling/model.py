"""CoupledModel: the flow and, when the scene has them, the logs, stepped together on one clock.

The clock is the flow's time (``FlowSolver.time``): the flow advances it, the logs follow it (the
coupler counts the DEM steps taken since the release and keeps them within dt_dem / 2 of it), and
the :class:`~taichi_driftwood.simulation.Simulation` and its schedules read it.
"""

from __future__ import annotations


class CoupledModel:
    """``flow`` (a FlowSolver) alone, or with the logs of ``coupler`` (a FlowLogCoupler of that flow
    and a LogSystem): one stable step, one step, one state."""

    def __init__(self, flow, coupler=None):
        if coupler is not None and coupler.flow is not flow:
            raise ValueError("CoupledModel: the coupler couples another flow")
        self.flow, self.coupler = flow, coupler
        self.logs = coupler.logs if coupler is not None else None

    @property
    def time(self) -> float:
        """The model's time [s]: the flow's."""
        return self.flow.time

    def land(self, time: float) -> None:
        """A step that was shortened to land on ``time`` (a scheduled time) ends on it exactly: the
        sum t + dt may miss it by a rounding."""
        self.flow.time = float(time)

    def stable_dt(self) -> float:
        """The flow's CFL step; with logs, the coupler's (shortened to land on the release, capped at
        the DEM steps one flow step may take)."""
        return float((self.coupler or self.flow).stable_dt())

    def step(self, dt: float) -> None:
        """Advance by ``dt`` [s]: the flow, or the logs and the flow together."""
        (self.coupler or self.flow).step(dt)

    @property
    def split_last(self) -> int:
        """Into how many steps the flow split the last step to keep its Courant number (1: none)."""
        return getattr(self.flow, "split_last", 1)

    def state_dict(self) -> dict:
        """The state of each part, for a checkpoint (the clock is the flow's)."""
        state = {"flow": self.flow.state_dict()}
        if self.logs is not None:
            state["logs"], state["coupling"] = self.logs.state_dict(), self.coupler.state_dict()
        return state

    def load_state_dict(self, state: dict) -> None:
        """Restore :meth:`state_dict` into a model built from the same scene."""
        if (self.logs is not None) != ("logs" in state):
            raise ValueError(f"checkpoint: logs {'missing' if self.logs is not None else 'not in this scene'}")
        self.flow.load_state_dict(state["flow"])
        if self.logs is not None:
            self.logs.load_state_dict(state["logs"])
            self.coupler.load_state_dict(state["coupling"])
