"""Demos of the paper's scenes (``python -m taichi_driftwood.demo bend``)."""
