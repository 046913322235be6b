"""Two-way coupling of the flow and the logs: sampling (flow -> logs) and drag reaction (logs -> flow),
and the CoupledModel that steps them on one clock."""

from .coupler import FlowLogCoupler
from .locate import ElementLocator
from .model import CoupledModel

__all__ = ["CoupledModel", "FlowLogCoupler", "ElementLocator"]
