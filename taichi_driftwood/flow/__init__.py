"""Depth-averaged shallow-water flow on boundary-fitted grids (MODEL.md sections 3-4): FlowSolver."""

from . import initial
from .boundaries import SIDES, BoundaryKind, BoundarySpec
from .params import FlowDrag, FlowParams, Limiter, Order, Turbulence
from .solver import CourantError, FlowSolver

__all__ = ["FlowSolver", "FlowParams", "FlowDrag", "BoundaryKind", "BoundarySpec", "SIDES", "Order", "Limiter",
           "Turbulence", "CourantError", "initial"]
