"""Named sets of numerical choices (issue 6): ``[numerics] preset = NAME`` (default ``balanced``).

A preset is data: a partial scene (section -> key -> value) laid under the scene before validation,
so a key written in the scene always wins (and so does a CLI override). Every knob that trades cost
for accuracy is an ordinary scene key, and every preset sets all of them, so a preset's meaning does
not hang on the keys' defaults:

- grid spacing, scale-free: ``grid.nj`` (cells across) and ``grid.aspect`` (cell length along / cell
  width across; ds = aspect x width / nj when the scene gives no ``grid.ds``);
- ``flow.order``, ``flow.courant``;
- ``dem.dt``, ``dem.substeps`` (a count caps the coupled flow step at that many DEM steps; ``auto``:
  400), the contact law ``dem.k_n``, ``dem.k_s``, ``dem.eta_n``, ``dem.eta_s``;
- ``logs.element_spacing``, scale-free: given in log diameters (:class:`Diameters`);
- ``runtime.precision``.

Where a preset's key does not apply to a scene it is left out: no ``[logs]`` keys for a flow-only
scene, no ``nj``/``aspect`` for ``grid.kind = "file"``, no ``aspect`` where the scene gives ``ds``.
``PRESET_DOCS`` says what each preset is for and why it sets what it sets; docs/scenes.md has the
table (generated from ``PRESETS`` by :mod:`taichi_driftwood.config.docs`).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Diameters:
    """A length given in log diameters: ``factor`` x ``logs.diameter`` of the scene (its default if absent)."""

    factor: float

    def __str__(self) -> str:
        return f"{self.factor:g} d"


# The paper's contact constants (Shimizu et al. 2006, Eq. 4): springs [N/m], dashpots [N s/m].
PAPER_CONTACTS = {"k_n": 5.0e5, "k_s": 1.5e5, "eta_n": 2.0e3, "eta_s": 6.0e2}
LOG_DIAMETER_DEFAULT = 0.2  # [m] LogsConfig.diameter's default (the paper's logs)

PRESETS: dict[str, dict[str, dict]] = {
    # balanced first: the validator lists the allowed names in this order
    "balanced": {
        "grid": {"nj": 25, "aspect": 2.5},
        "flow": {"order": 2, "courant": 0.45},
        "dem": {"dt": 5.0e-4, "substeps": "auto", **PAPER_CONTACTS},
        "logs": {"element_spacing": Diameters(1.0)},
        "runtime": {"precision": "f64"},
    },
    "fast": {
        "grid": {"nj": 12, "aspect": 2.5},
        "flow": {"order": 2, "courant": 0.45},
        "dem": {"dt": 1.0e-3, "substeps": 200, **PAPER_CONTACTS},
        "logs": {"element_spacing": Diameters(1.0)},
        "runtime": {"precision": "f64"},
    },
    "paper": {
        "grid": {"nj": 50, "aspect": 5.0},
        "flow": {"order": 2, "courant": 0.45},
        "dem": {"dt": 5.0e-4, "substeps": "auto", **PAPER_CONTACTS},
        "logs": {"element_spacing": Diameters(1.0)},
        "runtime": {"precision": "f64"},
    },
    "fine": {
        "grid": {"nj": 50, "aspect": 2.5},
        "flow": {"order": 2, "courant": 0.3},
        "dem": {"dt": 2.5e-4, "substeps": "auto", **PAPER_CONTACTS},
        "logs": {"element_spacing": Diameters(1.0)},
        "runtime": {"precision": "f64"},
    },
}

PRESET_DOCS: dict[str, str] = {
    "balanced": (
        "The default: the numerics the shipped scenes and the demo figures were made with. 25 cells "
        "across, cells 2.5 times as long as wide (5 m x 2 m on the 50 m bend), second-order flow at "
        "Courant 0.45, the paper's DEM step (5e-4 s, a quarter of the contact law's stable bound "
        "2.1e-3 s for 0.2 m elements) and contact constants, the flow step capped at 400 DEM steps."),
    "fast": (
        "Screening runs. 12 cells across (10.4 m x 4.2 m on the bend: each of the four piers still "
        "in a cell of its own), second order kept because the flow is a small part of a coupled "
        "run's cost (the DEM's thousands of steps per simulated second dominate) and first order "
        "smears the dam-up; the DEM step doubled to 1e-3 s, the largest round step "
        "with a margin of 2 below the two-body stable bound (2.1e-3 s; dense jams with several "
        "contacts per element are stiffer than one pair) and below the bed-friction limit "
        "bed_slip_speed / (mu_bed g) = 1.7e-3 s; the flow step capped at 200 DEM steps, i.e. the "
        "same 0.2 s exchange interval as balanced. The paper's contacts are kept: softer springs "
        "would allow a larger step but already at k_n = 5e5 N/m a jam presses elements more than "
        "d/2 into each other (README), so softening is a measured knob, not a default. f64: on the "
        "cpu f32 gained nothing measurable in the DEM (docs/performance.md) and 500 m coordinates "
        "in f32 resolve 3e-5 m, 1 % of a step's displacement."),
    "paper": (
        "The paper's numerics: cells about 5 m x 1 m (50 across, aspect 5), dt = 5e-4 s, its contact "
        "constants; second order at Courant 0.45 (the paper does not say)."),
    "fine": (
        "The reference the benchmark measures errors against: each knob one step beyond balanced "
        "and paper. 50 cells across and aspect 2.5 (2.5 m x 1 m on the bend: 4 times balanced's "
        "cells), Courant 0.3, DEM step 2.5e-4 s (an eighth of the stable bound), the paper's "
        "contacts (the contact law is part of the model being matched, not refined here). The "
        "element spacing stays at one diameter: every element carries a whole sphere's mass, drag "
        "and buoyancy, so a spacing of d/2 is not a finer version of the same log but a log twice as "
        "heavy that takes twice the momentum from the water (benchmarks/bench_tradeoff.py measures "
        "it as a knob)."),
}

assert set(PRESET_DOCS) == set(PRESETS)


def _resolve(value, section_raw: dict):
    if isinstance(value, Diameters):
        diameter = section_raw.get("diameter", LOG_DIAMETER_DEFAULT)
        if isinstance(diameter, bool) or not isinstance(diameter, (int, float)):
            return None  # a bad diameter is reported by the validator on logs.diameter
        return value.factor * float(diameter)
    return value


def _applicable(section: str, values: dict, given: dict) -> dict:
    """The preset's keys of ``section`` that apply to a scene whose section reads ``given``."""
    if section == "grid":
        from .sections import GridConfig
        kind = given.get("kind")
        keys = GridConfig.KINDS.get(kind, {}) if isinstance(kind, str) else {}
        values = {k: v for k, v in values.items() if k in keys}
        if "ds" in given:  # the scene's cell length wins over the preset's aspect
            values.pop("aspect", None)
    return values


OPTIONAL_SECTIONS = ("logs",)  # sections whose absence means something (no logs): never created by a preset


def preset_name(raw: dict) -> str:
    numerics = raw.get("numerics", {})
    return numerics.get("preset", "balanced") if isinstance(numerics, dict) else "balanced"


def apply_preset(raw: dict) -> dict:
    """The raw scene with its preset's values filled in under the keys it does not set itself."""
    preset = PRESETS.get(preset_name(raw))
    if not preset:  # unknown names are reported by the validator with the allowed values
        return raw
    out = dict(raw)
    for section, values in preset.items():
        given = out.get(section)
        if given is None and section in OPTIONAL_SECTIONS:
            continue
        if given is not None and not isinstance(given, dict):
            continue  # not a table: the validator says so
        given = given or {}
        merged = {}
        for k, v in _applicable(section, values, given).items():
            v = _resolve(v, given)
            if v is not None:
                merged[k] = v
        merged.update(given)
        out[section] = merged
    return out
