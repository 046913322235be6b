"""The configurations of the speed/accuracy trade-off sweep on the paper's bend
(benchmarks/bench_tradeoff.py runs them; a test checks that every default one is a valid scene).

A *config* is a preset, or ``balanced`` with one knob changed: the scene keys of the presets
(``grid.nj``, ``grid.aspect``, ``flow.order``, ``flow.courant``, ``dem.dt``, ``dem.substeps``,
``runtime.precision``), ``logs.element_spacing`` in log diameters, ``contacts`` (a factor on the
springs k_n, k_s; the dashpots scaled by its square root, keeping the damping ratio) and
``contacts_dt`` (the same, with dem.dt scaled by 1/sqrt(factor)).
"""

from __future__ import annotations

import copy
import math

from ..config import find_scene
from ..config.presets import PRESETS
from ..config.scene import tomllib

PRESET_ORDER = ("fast", "balanced", "paper", "fine")
REFERENCE = "fine"
# One knob at a time around balanced (grid.nj keeps balanced's aspect, so it refines both directions).
KNOB_SWEEP = {
    "grid.nj": [12, 18, 35, 50],
    "grid.aspect": [1.25, 5.0],
    "flow.order": [1],
    "flow.courant": [0.3, 0.7],
    "dem.dt": [2.5e-4, 3.5e-4, 5.75e-4],   # balanced's contacts: a jam is stable up to 5.79e-4 s
    "dem.substeps": [50, 100, 200],
    "contacts": [0.25, 0.5],   # stiffer at balanced's dt: above a jam's stable step (contacts_dt=4 matches it)
    "contacts_dt": [0.25, 4.0],
    "logs.element_spacing": [0.5, 0.75],
    "runtime.precision": ["f32"],
}


def bend_raw() -> dict:
    """The shipped bend scene as its raw TOML dict."""
    return tomllib.loads(find_scene("bend").read_text())


def _parse_value(text: str):
    for cast in (int, float):
        try:
            return cast(text)
        except ValueError:
            pass
    return text


def parse_knobs(items: list[str]) -> list[tuple[str, object]]:
    """(knob, value) pairs of ``NAME`` (KNOB_SWEEP's values) or ``NAME=v1,v2`` items; [] for ["none"],
    every knob of KNOB_SWEEP for []."""
    if items == ["none"]:
        return []
    names = items or list(KNOB_SWEEP)
    out = []
    for item in names:
        name, _, values = item.partition("=")
        if name not in KNOB_SWEEP:
            raise ValueError(f"knob {name!r}: unknown; allowed: {', '.join(KNOB_SWEEP)}")
        out += [(name, v) for v in ([_parse_value(v) for v in values.split(",")] if values else KNOB_SWEEP[name])]
    return out


def knob_changes(name: str, value, raw: dict) -> dict:
    """The raw-scene sections that set knob ``name`` to ``value`` on top of balanced."""
    balanced = PRESETS["balanced"]
    if name == "logs.element_spacing":
        return {"logs": {"element_spacing": float(value) * raw["logs"].get("diameter", 0.2)}}
    if name in ("contacts", "contacts_dt"):
        f = float(value)
        dem = balanced["dem"]
        changes = {"k_n": dem["k_n"] * f, "k_s": dem["k_s"] * f, "eta_n": dem["eta_n"] * math.sqrt(f),
                   "eta_s": dem["eta_s"] * math.sqrt(f)}
        if name == "contacts_dt":
            changes["dt"] = dem["dt"] / math.sqrt(f)
        return {"dem": changes}
    section, key = name.split(".")
    return {section: {key: value}}


def config_raw(base: dict, preset: str, knob: tuple[str, object] | None, seed: int, duration: float,
               release: float | None = None, count: int | None = None) -> dict:
    """The raw scene of one run: ``base`` with ``preset``, the knob (or None), the release seed, the
    duration [s], and optionally the release start [s] and the log count; no output writers."""
    raw = copy.deepcopy(base)
    raw["numerics"] = {"preset": preset}
    if knob is not None:
        for section, values in knob_changes(*knob, raw).items():
            raw[section] = {**raw.get(section, {}), **values}
    raw["run"] = {**raw.get("run", {}), "duration": float(duration)}
    release_table = {**raw["logs"]["release"], "seed": int(seed)}
    if release is not None:
        release_table["start"] = float(release)
    raw["logs"] = {**raw["logs"], "release": release_table}
    if count is not None:
        raw["logs"]["count"] = int(count)
    raw.pop("output", None)  # no writers: the intervals only matter to add_output
    return raw
