"""Two-way coupling of the flow and the logs: sampling (flow -> logs) and drag reaction (logs -> flow)."""

from .coupler import FlowLogCoupler
from .locate import ElementLocator

__all__ = ["FlowLogCoupler", "ElementLocator"]
