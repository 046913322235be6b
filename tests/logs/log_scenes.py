"""Small log scenes shared by the tests of taichi_driftwood.logs."""

import numpy as np

from taichi_driftwood.logs import DemFeatures, DemParams, LogShape, LogSystem, Obstacles

NO_DRAG = DemFeatures(drag=False)
PAPER_LOG = LogShape(length=2.0, diameter=0.2)   # 10 elements of the paper's diameter


def straight_channel(width: float, x0: float = -50.0, x1: float = 50.0, n: int = 21, **kwargs) -> Obstacles:
    """A straight channel along x with banks at y = 0 and y = width."""
    x = np.linspace(x0, x1, n)
    return Obstacles(left_bank=np.stack([x, np.zeros(n)], axis=1),
                     right_bank=np.stack([x, np.full(n, width)], axis=1), **kwargs)


def pair(shape: LogShape, gap: float, speed: float, params: DemParams = DemParams(),
         features: DemFeatures = NO_DRAG) -> LogSystem:
    """Two identical logs along x, end to end ``gap`` apart, approaching each other at ``speed`` each."""
    half = shape.length / 2.0 + gap / 2.0
    return LogSystem([shape, shape], [[-half, 0.0], [half, 0.0]], [0.0, 0.0],
                     [[speed, 0.0], [-speed, 0.0]], params=params, features=features)


def run_until_apart(system: LogSystem, max_steps: int) -> int:
    """Step one at a time through a contact; return the number of steps in contact."""
    in_contact = 0
    for _ in range(max_steps):
        system.advance(1)
        if system.contact_count():
            in_contact += 1
        elif in_contact:
            return in_contact
    raise AssertionError(f"the contact did not end within {max_steps} steps")
