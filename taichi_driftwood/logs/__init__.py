"""Logs: rigid multi-sphere DEM (MODEL.md sections 1-2)."""

from .obstacles import Obstacles
from .params import DemFeatures, DemParams
from .shapes import LogShape, ReferenceLog, reference_log
from .system import LogSystem
from .timestep import stable_dt

__all__ = ["DemFeatures", "DemParams", "LogShape", "LogSystem", "Obstacles", "ReferenceLog",
           "reference_log", "stable_dt"]
