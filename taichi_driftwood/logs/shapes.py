"""Log shapes: a straight row of spherical elements, optionally with a root wad (MODEL.md section 1).

A shape is built once into its reference layout: element offsets along the log axis measured from
the mass-weighted centroid, radii, added-mass element masses, and the log's mass and moment of
inertia about the centroid.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .params import DemParams

A2 = math.pi / 4.0   # frontal-area shape factor of a sphere: area = A2 d^2
A3 = math.pi / 6.0   # volume shape factor of a sphere: volume = A3 d^3
SPHERE_INERTIA_FACTOR = 1.0 / 10.0  # I_p = m d^2 / 10 for a solid sphere about its centre
SPACING_TOLERANCE = 1e-9            # relative slack when the row length is a multiple of the spacing


@dataclass(frozen=True)
class LogShape:
    """A straight log: ``length`` tip to tip [m], element ``diameter`` [m], centre ``spacing`` [m]
    (default: the diameter, the paper's row of touching spheres), wood ``density`` [kg/m3], and an
    optional ``root_wad_diameter`` [m]: a larger element whose outer edge is the log's butt end."""

    length: float
    diameter: float
    spacing: float | None = None
    density: float = 830.0
    root_wad_diameter: float | None = None

    def __post_init__(self):
        if self.spacing is None:
            object.__setattr__(self, "spacing", self.diameter)
        if not self.diameter > 0 or not self.spacing > 0 or not self.density > 0:
            raise ValueError(f"{self}: diameter, spacing and density must be > 0")
        if self.length < self.diameter:
            raise ValueError(f"{self}: length must be >= diameter")
        if self.root_wad_diameter is not None and not self.diameter < self.root_wad_diameter <= self.length:
            raise ValueError(f"{self}: root_wad_diameter must lie in (diameter, length]")


@dataclass(frozen=True)
class ReferenceLog:
    """The reference layout of one log; arrays have one entry per element, tip first."""

    offsets: np.ndarray        # position along the axis from the centroid [m]
    radii: np.ndarray          # [m]
    masses: np.ndarray         # added-mass element mass m_e [kg]
    volumes: np.ndarray        # element volume A3 d^3 [m3]
    spin_inertias: np.ndarray  # I_p = m_e d^2 / 10 [kg m2]
    mass: float                # log mass, sum of m_e [kg]
    inertia: float             # sum m_e q^2 + sum I_p about the centroid [kg m2]


def element_mass(diameter: float, density: float, params: DemParams) -> float:
    """m_e = rho_w (sigma/rho_w + C_M) A3 d^3, the element mass with added mass (MODEL.md Eq. 1)."""
    return params.rho_w * (density / params.rho_w + params.C_M) * A3 * diameter ** 3


def element_diameters(shape: LogShape) -> tuple[np.ndarray, np.ndarray]:
    """Centres along the axis measured from the tip, and diameters, of the elements of ``shape``.

    The trunk row spans the whole length; the number of gaps is rounded up, so the actual spacing
    is at most ``shape.spacing``. A root wad replaces the butt element.
    """
    row = shape.length - shape.diameter
    gaps = math.ceil(row / shape.spacing - SPACING_TOLERANCE) if row > 0 else 0
    centres = shape.diameter / 2.0 + (np.linspace(0.0, row, gaps + 1) if gaps > 0 else np.zeros(1))
    diameters = np.full(centres.shape, shape.diameter)
    if shape.root_wad_diameter is not None:
        diameters[-1] = shape.root_wad_diameter
        centres[-1] = shape.length - shape.root_wad_diameter / 2.0
    return centres, diameters


def reference_log(shape: LogShape, params: DemParams) -> ReferenceLog:
    """Build the reference layout of ``shape``: offsets from the mass-weighted centroid, masses,
    and the mass-weighted moment of inertia including the spheres' own I_p (so that the elements'
    spin and the contact torques about their centres, Eq. 3, reach the log, and a one-element log
    has a finite inertia)."""
    centres, diameters = element_diameters(shape)
    masses = np.array([element_mass(d, shape.density, params) for d in diameters])
    centroid = float(np.sum(masses * centres) / np.sum(masses))
    offsets = centres - centroid
    spin = SPHERE_INERTIA_FACTOR * masses * diameters ** 2
    return ReferenceLog(offsets=offsets, radii=diameters / 2.0, masses=masses,
                        volumes=A3 * diameters ** 3, spin_inertias=spin,
                        mass=float(masses.sum()),
                        inertia=float(np.sum(masses * offsets ** 2) + spin.sum()))
