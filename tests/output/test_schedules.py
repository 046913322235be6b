"""Schedules: time steps shortened to land exactly on scheduled times; iteration schedules; order."""

import math

import pytest

from taichi_driftwood.coupling import CoupledModel
from taichi_driftwood.simulation import IterationInterval, Simulation, TimeInterval


class SteadyFlow:
    """A stand-in flow that always allows the same step."""

    def __init__(self, dt):
        self.dt, self.time, self.steps = dt, 0.0, []

    def stable_dt(self):
        return self.dt

    def step(self, dt):
        assert 0 < dt <= self.dt * (1 + 1e-12)
        self.steps.append(dt)
        self.time += dt


def unguarded(flow):
    sim = Simulation(CoupledModel(flow))
    sim.callbacks.pop("guard")
    return sim


def test_time_interval_lands_exactly_and_never_exceeds_the_stable_step():
    flow = SteadyFlow(0.3)
    sim = unguarded(flow)
    seen = []
    sim.add_writer("out", lambda s: seen.append(s.clock.time), TimeInterval(1.0))
    sim.run(until=3.5)
    assert seen == [0.0, 1.0, 2.0, 3.0]
    assert sim.clock.time == 3.5
    assert max(flow.steps) <= 0.3 and math.isclose(sum(flow.steps), 3.5)


def test_run_continues_without_writing_twice():
    sim = unguarded(SteadyFlow(0.25))
    seen = []
    sim.add_writer("out", lambda s: seen.append(s.clock.time), TimeInterval(0.5))
    sim.run(until=1.0)
    sim.run(duration=1.0)
    assert seen == [0.0, 0.5, 1.0, 1.5, 2.0]


def test_iteration_interval_and_callbacks_before_writers():
    sim = unguarded(SteadyFlow(0.1))
    order = []
    sim.add_writer("w", lambda s: order.append(("w", s.clock.iteration)), IterationInterval(4))
    sim.add_callback("c", lambda s: order.append(("c", s.clock.iteration)), IterationInterval(4))
    sim.run(until=0.8 + 1e-12)
    assert order[:4] == [("c", 0), ("w", 0), ("c", 4), ("w", 4)]


def test_bad_schedules_and_run_arguments_are_refused():
    with pytest.raises(ValueError):
        TimeInterval(0.0)
    with pytest.raises(ValueError):
        IterationInterval(0)
    with pytest.raises(ValueError, match="exactly one"):
        unguarded(SteadyFlow(0.1)).run()
