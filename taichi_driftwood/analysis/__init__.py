"""Results read off a run: log accumulation at piers and forests, water-surface profiles."""

from .accumulation import AccumulationTracker, Catcher, Loads
from .profiles import dam_up, longitudinal_profile, transverse_profile

__all__ = ["AccumulationTracker", "Catcher", "Loads", "dam_up", "longitudinal_profile", "transverse_profile"]
