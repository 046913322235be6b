"""taichi_driftwood: driftwood in rivers, DEM logs coupled two-way with depth-averaged flow.

Nothing here initialises Taichi: call :func:`taichi_driftwood.runtime.init` once per process
(the CLI, the demos and the test fixture do).
"""

import os

__version__ = "0.1.0"


def hide_taichi_banner() -> None:
    """Keep Taichi's banner (``[Taichi] version ...``, printed at ``import taichi`` unless
    ENABLE_TAICHI_HEADER_PRINT is false) off stdout. The command line and the demo call this before
    Taichi is imported, and child processes inherit it; a value the user set is kept."""
    os.environ.setdefault("ENABLE_TAICHI_HEADER_PRINT", "false")
