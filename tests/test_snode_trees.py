"""Each subsystem allocates its fields in few SNode trees.

Taichi materialises the fields allocated between two kernel launches as one SNode tree, and a process
can hold only about 500 trees: past that it crashes (a segfault, no message). A solver that filled each
field right after allocating it would take one tree per field, and the test suite, which builds many
solvers in one process, would crash. This pins the count.
"""

import numpy as np
import taichi as ti

from taichi_driftwood.coupling import FlowLogCoupler
from taichi_driftwood.flow import FlowParams, FlowSolver
from taichi_driftwood.grid import straight
from taichi_driftwood.logs import LogShape, LogSystem, Obstacles


def _trees() -> int:
    return ti.lang.impl.get_runtime().prog.get_snode_tree_size()


def test_flow_logs_and_coupling_take_at_most_four_trees():
    grid = straight(50.0, 10.0, 10, 5)
    before = _trees()
    flow = FlowSolver(grid, np.zeros(grid.shape), 0.03, FlowParams(order=2))
    flow.set_state(np.ones(grid.shape), np.zeros(grid.shape), np.zeros(grid.shape))
    after_flow = _trees()
    logs = LogSystem([LogShape(2.0, 0.2)], np.array([[10.0, 0.0]]), np.array([0.0]),
                     obstacles=Obstacles(left_bank=grid.bank("eta_max"), right_bank=grid.bank("eta_min")))
    after_logs = _trees()
    FlowLogCoupler(grid, flow, logs).step(0.01)
    after_coupling = _trees()
    assert after_flow - before <= 1
    assert after_logs - after_flow <= 2
    assert after_coupling - after_logs <= 1
