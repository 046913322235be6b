"""A scene's river laid out once in NumPy: grid, bed, roughness, placed piers and tree patches, the
seeded release (:class:`Site`, built and checked by :func:`taichi_driftwood.build.validate`)."""

from .ground import ground, make_grid, read_cell_array
from .release import LogPose, ReleaseError, random_cluster
from .site import Site
from .structure_files import file_forest, file_piers
from .supply import log_diameters, log_lengths, log_volumes, release_times
from .structures import PlacedPatch, PlacedPier, pier_width_cell, place_patch, place_pier, tree_density_cell

__all__ = ["Site", "ground", "make_grid", "read_cell_array", "LogPose", "ReleaseError", "random_cluster",
           "file_forest", "file_piers", "log_diameters", "log_lengths", "log_volumes", "release_times", "PlacedPatch", "PlacedPier", "pier_width_cell",
           "place_patch", "place_pier", "tree_density_cell"]
