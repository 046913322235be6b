"""Results read off a run: log accumulation at piers and forests, water-surface profiles."""

from .accumulation import AccumulationTracker, Catcher

__all__ = ["AccumulationTracker", "Catcher"]
