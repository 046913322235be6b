"""A parameter's default is the value that runs: the physics' own defaults (the Python API) are the
scene keys' defaults, so a scene that leaves a key out and a script that leaves the argument out get
the same physics. The DEM's contact constants default to the paper's (``numerics.preset = "paper"``);
the other presets choose their own, in the scene (config/presets.py)."""

import dataclasses
import inspect

from taichi_driftwood.build.params import dem_params, flow_params
from taichi_driftwood.config import Scene
from taichi_driftwood.flow import FlowParams
from taichi_driftwood.logs import DemFeatures, DemParams
from taichi_driftwood.logs.system import LogSystem

RIVER = {"scene": {"name": "defaults", "description": "a straight channel"},
         "grid": {"kind": "straight", "length": 100.0, "width": 10.0},
         "bed": {"slope": 0.01, "manning": 0.03},
         "boundary": {"xi_min": {"kind": "inflow_discharge", "discharge": 10.0}, "xi_max": {"kind": "normal_depth"}},
         "initial": {"kind": "uniform"}, "run": {"duration": 10.0}}


def test_the_flow_parameters_default_to_the_flow_keys_defaults():
    scene = Scene.from_dict(RIVER)
    assert flow_params(scene) == FlowParams()


def test_the_dem_parameters_default_to_the_paper_preset():
    scene = Scene.from_dict({**RIVER, "numerics": {"preset": "paper"}, "logs": {"count": 1, "lengths": [4.0], "release": {"s_start": 10.0, "s_end": 50.0}}})
    built = dem_params(scene)
    for field in ("dt", "k_n", "k_s", "eta_n", "eta_s", "mu", "C_D", "C_M"):
        assert getattr(built, field) == getattr(DemParams(), field), field


def test_a_scene_runs_the_default_log_features():
    """The builder leaves ``features`` out: a scene compiles drag, grounding and log contacts, as
    LogSystem does by default."""
    assert inspect.signature(LogSystem).parameters["features"].default == DemFeatures()
    assert all(dataclasses.astuple(DemFeatures()))
