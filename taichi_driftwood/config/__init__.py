"""Scene configuration: TOML -> frozen, validated sections (docs/scenes.md documents every key).

>>> scene = Scene.from_toml("taichi_driftwood/scenes/straight_uniform.toml")  # doctest: +SKIP
"""

from .errors import SceneError
from .geometry import Geometry, make_geometry
from .scene import SCENES_DIR, Scene, find_scene
from .sections import (BedConfig, BoundariesConfig, BoundaryConfig, DemConfig, FlowConfig, ForestConfig, GridConfig,
                       InitialConfig, LogsConfig, NumericsConfig, OutputConfig, PierConfig, PointBarConfig,
                       ReleaseConfig, RunConfig, RuntimeConfig, SceneInfo)

__all__ = ["SceneError", "Scene", "find_scene", "SCENES_DIR", "Geometry", "make_geometry", "BedConfig",
           "BoundariesConfig", "BoundaryConfig", "DemConfig", "FlowConfig", "ForestConfig", "GridConfig",
           "InitialConfig", "LogsConfig", "NumericsConfig", "OutputConfig", "PierConfig", "PointBarConfig",
           "ReleaseConfig", "RunConfig", "RuntimeConfig", "SceneInfo"]
