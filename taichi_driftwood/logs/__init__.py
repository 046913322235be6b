"""Logs: rigid multi-sphere DEM (MODEL.md sections 1-2)."""

from .obstacles import Obstacles
from .params import DemFeatures, DemParams, stable_dt
from .shapes import LogShape, ReferenceLog, reference_log
from .system import LogSystem

__all__ = ["DemFeatures", "DemParams", "LogShape", "LogSystem", "Obstacles", "ReferenceLog",
           "reference_log", "stable_dt"]
