"""Guards on the logs (issue 5): a run whose contacts have failed, or whose logs have left the channel,
stops with one line saying what, where and when, instead of returning a jam that is not one.

Called on the :class:`LogMonitor`'s schedule, right after it, from what the monitor read:

- overlap: the largest element overlap since the last call (the monitor's history) above
  ``overlap_limit`` [m]. The contact law is a penalty: the overlap is how far one body is pushed into
  another. At one element diameter two equal elements sit on top of each other and a log can pass
  through another, or through a trunk; stiffer contacts (dem.k_n with a dt to match) keep it small;
- outside the channel: a log with more than half of its elements beyond a bank (an element pressed
  a little past a bank is pushed back by it and counted in /logs, but a log beyond it has escaped).
"""

import numpy as np

from ..coupling.locate import BEYOND_BANK
from ..simulation import SimulationAborted


class LogGuard:
    def __init__(self, monitor, overlap_limit: float, diameter: float):
        if not overlap_limit > 0:
            raise ValueError(f"overlap_limit = {overlap_limit}: must be > 0 m")
        self.monitor, self.overlap_limit, self.diameter = monitor, float(overlap_limit), float(diameter)

    def __call__(self, sim) -> None:
        m = self.monitor
        when = f"t = {sim.clock.time:.6g} s, iteration {sim.clock.iteration}"
        overlap = m.history.max_overlap[-1] if m.history.max_overlap else 0.0
        if overlap > self.overlap_limit:
            e = m.latest["overlap_element"]
            x, y = m.latest["overlap_position"]
            raise SimulationAborted(
                f"DEM overlap {overlap:.3g} m ({overlap / self.diameter:.2f} element diameters) above dem.overlap_limit "
                f"= {self.overlap_limit / self.diameter:g} d = {self.overlap_limit:.3g} m at element {e} of log "
                f"{int(m.element_log[e])}, x = {x:.6g} m, y = {y:.6g} m, {when}: contacts too soft for this load "
                f"(raise dem.k_n with a smaller dem.dt); the run stopped, output written before is kept")
        status = m.coupling.locator.statuses(m.logs.n_elements)
        beyond = np.bincount(m.element_log[status == BEYOND_BANK], minlength=m.logs.n_logs)
        escaped = np.flatnonzero(beyond > 0.5 * m.elements_per_log)
        if escaped.size:
            log = int(escaped[0])
            x, y = m.latest["centroid"][log]
            raise SimulationAborted(
                f"log {log} is outside the channel: {int(beyond[log])} of its {int(m.elements_per_log[log])} elements "
                f"beyond a bank, centroid x = {x:.6g} m, y = {y:.6g} m, {when} ({escaped.size} logs outside); the run "
                f"stopped, output written before is kept")
