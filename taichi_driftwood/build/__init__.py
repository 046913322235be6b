"""Scene -> a ready Simulation: :func:`validate` lays out and checks the Site, :func:`build_simulation`
builds the flow, the logs and their coupling from it, :func:`add_output` adds the result writers,
:func:`run_scene` runs it (the CLI and the demo alike)."""

from .simulation import EXIT_CODES, LOG_MONITOR_INTERVAL, add_output, build_flow, build_simulation, run_scene
from .validate import validate

__all__ = ["validate", "build_simulation", "build_flow", "add_output", "run_scene", "EXIT_CODES", "LOG_MONITOR_INTERVAL"]
