"""Scene configuration: TOML -> frozen sections, each key and section checked (docs/scenes.md documents
every key). Data only: this package imports nothing of taichi_driftwood but :mod:`taichi_driftwood.kinds`;
the rules across sections and against the channel are checked by :func:`taichi_driftwood.build.validate`.

>>> scene = Scene.from_toml(find_scene("straight_uniform"))  # doctest: +SKIP
"""

from .errors import SceneError
from .scene import SCENES_DIR, Scene, find_scene
from .sections import (BedConfig, BoundariesConfig, BoundaryConfig, CaughtConfig, DemConfig, FlowConfig,
                       ForestConfig, GridConfig, InitialConfig, LogsConfig, NumericsConfig, OutputConfig, PierConfig,
                       PointBarConfig, ReleaseConfig, RunConfig, RuntimeConfig, SceneInfo)

__all__ = ["SceneError", "Scene", "find_scene", "SCENES_DIR", "BedConfig",
           "BoundariesConfig", "BoundaryConfig", "CaughtConfig", "DemConfig", "FlowConfig", "ForestConfig",
           "GridConfig", "InitialConfig", "LogsConfig", "NumericsConfig", "OutputConfig", "PierConfig", "PointBarConfig",
           "ReleaseConfig", "RunConfig", "RuntimeConfig", "SceneInfo"]
