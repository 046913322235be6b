"""A dense pile-up of 100 logs driven by a strong current against a rack of piers (issue 3)."""

import math

import numpy as np

from taichi_driftwood.logs import DemParams, LogShape, LogSystem, reference_log
from taichi_driftwood.logs.shapes import A2

from log_scenes import straight_channel

WIDTH = 8.0          # channel width [m]
U = 2.0              # current [m/s]
SHAPE = LogShape(2.0, 0.2)
PIERS = [[0.0, y, 0.45] for y in 0.5 + np.arange(8)]   # 0.1 m gaps: no log fits through


def test_pile_up_against_piers():
    rng = np.random.default_rng(0)
    rows, columns = 20, 5
    centroids = np.array([[-2.0 - SHAPE.length / 2 - j * (SHAPE.length + 0.4) + rng.uniform(-0.2, 0.2), 0.3 + i * 0.38]
                          for i in range(rows) for j in range(columns)])
    n = len(centroids)
    obstacles = straight_channel(WIDTH, x0=-30.0, x1=10.0, n=9, circles=PIERS)
    system = LogSystem([SHAPE] * n, centroids, rng.uniform(-0.1, 0.1, n), np.tile([U, 0.0], (n, 1)),
                       obstacles=obstacles)
    system.set_flow([U, 0.0])
    energy = [system.kinetic_energy()]
    for _ in range(8):
        system.advance(1000)
        x = system.element_positions()
        assert np.all((x[:, 1] > 0.0) & (x[:, 1] < WIDTH))   # every element centre in the channel
        assert np.all(x[:, 0] < 0.0)                          # none got through the rack
        energy.append(system.kinetic_energy())
    assert system.contact_count() > 2 * n                     # a dense jam, not a queue
    # Energy does not grow: the jam comes to rest under the current (drag does work only on motion)
    assert max(energy[1:]) <= energy[0] and energy[-1] < 1e-2 * energy[0]
    # Overlap bound: the larger of (a) the whole jam's drag c U^2 per element shared by the piers,
    # each through a single contact, and (b) a log arriving end-on at U on a rigid jam, undamped,
    # U sqrt(M / k_n); with 20% margin. Both are ~10% of d here.
    p = DemParams()
    c = 0.5 * p.rho_w * p.C_D * A2 * SHAPE.diameter ** 2
    static = system.n_elements * c * U ** 2 / (len(PIERS) * p.k_n)
    dynamic = U * math.sqrt(reference_log(SHAPE, p).mass / p.k_n)
    bound = 1.2 * max(static, dynamic)
    assert bound < 0.15 * SHAPE.diameter
    assert system.max_overlap() < bound
