"""taichi_driftwood: driftwood in rivers, DEM logs coupled two-way with depth-averaged flow.

Nothing here initialises Taichi: call :func:`taichi_driftwood.runtime.init` once per process
(the CLI, the demos and the test fixture do).
"""

__version__ = "0.1.0"
