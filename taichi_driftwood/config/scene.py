"""A scene: the whole description of a run, read from TOML (or a dict) into frozen, validated sections.

Checked here, before anything is compiled: each key's type and range (spec.parse_section) and each
section's own rules (``check`` methods in sections.py). The rules across sections and against the
channel geometry need the grid: :func:`taichi_driftwood.build.validate` checks them (``check``, ``run``
and the builder call it). Every failure is a :class:`SceneError` of one line.
"""

from __future__ import annotations

import copy
import dataclasses
import sys
from dataclasses import dataclass, field
from pathlib import Path

from .errors import SceneError
from .presets import DEFAULT, LOG_DIAMETER_DEFAULT, PRESETS, Diameters
from .sections import (BedConfig, BoundariesConfig, CrsConfig, DemConfig, FlowConfig, ForestConfig, GridConfig,
                       InitialConfig, LogsConfig, NumericsConfig, OutputConfig, PierConfig, RunConfig, RuntimeConfig,
                       SceneInfo, StructuresConfig)
from .spec import key, parse_section
from .toml_text import dumps

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

SCENES_DIR = Path(__file__).resolve().parent.parent / "scenes"


@dataclass(frozen=True, kw_only=True)
class Scene:
    scene: SceneInfo = key(doc="name and description ([scene])")
    numerics: NumericsConfig = key(NumericsConfig(), doc="numerical preset ([numerics])")
    runtime: RuntimeConfig = key(RuntimeConfig(), doc="Taichi backend and precision ([runtime])")
    crs: CrsConfig | None = key(None, doc="map coordinates ([crs]); absent: the scene's coordinates are local "
                                          "and no GIS file can be read")
    grid: GridConfig = key(doc="channel geometry ([grid])")
    bed: BedConfig = key(BedConfig(), doc="bed elevation and roughness ([bed])")
    flow: FlowConfig = key(FlowConfig(), doc="flow solver numerics ([flow])")
    boundary: BoundariesConfig = key(BoundariesConfig(), doc="boundary condition per side ([boundary.SIDE])")
    initial: InitialConfig = key(InitialConfig(), doc="initial flow state ([initial])")
    pier: tuple[PierConfig, ...] = key((), doc="bridge piers ([[pier]] tables)")
    forest: tuple[ForestConfig, ...] = key((), doc="patches of emergent trees ([[forest]] tables)")
    structures: StructuresConfig = key(StructuresConfig(), doc="piers and tree patches from GIS files "
                                                               "([structures])")
    logs: LogsConfig | None = key(None, doc="driftwood ([logs]); absent: a flow-only scene")
    dem: DemConfig = key(DemConfig(), doc="DEM contact law and time step ([dem])")
    run: RunConfig = key(doc="how long to run ([run])")
    output: OutputConfig = key(OutputConfig(), doc="what is written, and how often ([output])")
    source_text: str | None = field(default=None, compare=False, repr=False)  # the TOML as written, if any
    source_path: str | None = field(default=None, compare=False, repr=False)

    @property
    def name(self) -> str:
        return self.scene.name

    @property
    def has_logs(self) -> bool:
        return self.logs is not None and self.logs.count > 0

    # ---- construction ------------------------------------------------------------------------------
    @classmethod
    def from_dict(cls, raw: dict, base_dir: str | Path | None = None, overrides: dict | None = None,
                  source_text: str | None = None, source_path: str | None = None) -> Scene:
        """A scene given as nested dicts (the TOML structure), each key and section checked. Relative file
        names are taken from ``base_dir`` (default: the working directory); ``overrides`` replace keys
        (CLI flags)."""
        raw = apply_preset(_merged(raw if isinstance(raw, dict) else {}, overrides or {}))
        scene = parse_section(cls, raw, "")
        scene = _resolve_files(scene, Path(base_dir) if base_dir is not None else Path.cwd())
        return dataclasses.replace(scene, output=_resolve_intervals(scene), source_text=source_text,
                                   source_path=source_path)

    @classmethod
    def from_toml(cls, path: str | Path, overrides: dict | None = None) -> Scene:
        """Read a scene file, each key and section checked; ``[scene] name`` defaults to the file's stem."""
        path = Path(path)
        try:
            text = path.read_text(encoding="utf-8")
        except OSError as err:
            raise SceneError("", None, f"scene file {str(path)!r}: {err.strerror or err}") from None
        except UnicodeDecodeError as err:
            raise SceneError("", None, f"scene file {str(path)!r}: not UTF-8 text (byte {err.start}); a scene is a "
                                       f"TOML text file") from None
        raw = _parsed(text, f"scene file {str(path)!r}")
        info = raw.setdefault("scene", {})
        if isinstance(info, dict):
            info.setdefault("name", path.stem)
        return cls.from_dict(raw, base_dir=path.resolve().parent, overrides=overrides, source_text=text,
                             source_path=str(path.resolve()))

    @classmethod
    def from_text(cls, text: str, base_dir: str | Path | None = None) -> Scene:
        """A scene from TOML text (e.g. the ``scene`` attribute of a result file)."""
        return cls.from_dict(_parsed(text, "scene text"), base_dir=base_dir, source_text=text)

    # ---- output ------------------------------------------------------------------------------------
    def to_dict(self) -> dict:
        """The validated scene as nested dicts, every default written out, absent keys left out."""
        return _as_dict(self)

    def to_toml_text(self) -> str:
        """The validated scene as TOML (every default explicit): ``from_text`` of it gives an equal scene."""
        header = f"# scene {self.name!r}, validated by taichi_driftwood (all defaults written out)\n"
        return header + dumps(self.to_dict())

    def replace(self, **sections) -> Scene:
        """A copy with whole sections replaced, checked again (e.g. ``scene.replace(run=RunConfig(60.0))``)."""
        return Scene.from_dict(_merged(self.to_dict(), {k: _as_dict(v) for k, v in sections.items()}))


# ---- presets: laid under the scene's own keys --------------------------------------------------

def _preset_value(value, section_raw: dict):
    if isinstance(value, Diameters):
        if "diameter_distribution" in section_raw:
            return None  # no one diameter: each log's elements are spaced by its own (LogsConfig.check)
        diameter = section_raw.get("diameter", LOG_DIAMETER_DEFAULT)
        if isinstance(diameter, bool) or not isinstance(diameter, (int, float)):
            return None  # a bad diameter is reported by the validator on logs.diameter
        return value.factor * float(diameter)
    return value


def _preset_keys(section: str, values: dict, given: dict) -> dict:
    """The preset's keys of ``section`` that apply to a scene whose section reads ``given``."""
    if section == "grid":
        kind = given.get("kind")
        keys = GridConfig.KINDS.get(kind, {}) if isinstance(kind, str) else {}
        values = {k: v for k, v in values.items() if k in keys}
        if "ds" in given:  # the scene's cell length wins over the preset's aspect
            values.pop("aspect", None)
    return values


OPTIONAL_SECTIONS = ("logs",)  # sections whose absence means something (no logs): never created by a preset


def _preset_name(raw: dict) -> str:
    """The scene's ``numerics.preset``, or the default preset (NumericsConfig.preset's default)."""
    numerics = raw.get("numerics", {})
    return numerics.get("preset", DEFAULT) if isinstance(numerics, dict) else DEFAULT


def apply_preset(raw: dict) -> dict:
    """The raw scene with its preset's values filled in under the keys it does not set itself."""
    preset = PRESETS.get(_preset_name(raw))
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
        for k, v in _preset_keys(section, values, given).items():
            v = _preset_value(v, given)
            if v is not None:
                merged[k] = v
        merged.update(given)
        out[section] = merged
    return out


def find_scene(name_or_path: str | Path) -> Path:
    """A scene file: a path, or the name of a scene shipped in taichi_driftwood/scenes/."""
    path = Path(name_or_path)
    if path.is_file():
        return path
    shipped = SCENES_DIR / f"{path.name}.toml"
    if path.suffix == "" and shipped.is_file():
        return shipped
    names = ", ".join(sorted(p.stem for p in SCENES_DIR.glob("*.toml")))
    raise SceneError("", None, f"scene {str(name_or_path)!r}: no such file, nor a shipped scene (shipped: {names})")


def _parsed(text: str, what: str) -> dict:
    """The TOML ``text`` as nested dicts; a SceneError naming ``what`` if it is not valid TOML."""
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise SceneError("", None, f"{what}: not valid TOML: {err}") from None
    except RecursionError:
        raise SceneError("", None, f"{what}: tables or arrays nested too deeply to be a scene") from None


def _as_dict(obj):
    if dataclasses.is_dataclass(obj):
        out = {}
        for f in dataclasses.fields(obj):
            if "doc" not in f.metadata:
                continue
            value = getattr(obj, f.name)
            if value is None or value == ():
                continue
            out[f.name] = _as_dict(value)
        return out
    if isinstance(obj, tuple):
        return [_as_dict(v) for v in obj]
    return obj


def _merged(base: dict, overrides: dict) -> dict:
    out = copy.deepcopy(base)
    for k, v in overrides.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = _merged(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out


_FILE_KEYS = (("grid", "file"), ("bed", "file"), ("bed", "manning_file"), ("initial", "file"))
_ARRAY_SUFFIXES = (".npz", ".h5", ".hdf5", ".csv")  # .csv: an iRIC grid CSV (taichi_driftwood.grid.io)
_GIS_FILE_KEYS = (("grid", "banks"), ("bed", "raster"), ("bed", "manning_raster"), ("bed", "manning_polygons"),
                  ("structures", "piers"), ("structures", "forest"))  # formats: taichi_driftwood.gis


def _resolve_files(scene: Scene, base: Path) -> Scene:
    for section, name in _FILE_KEYS + _GIS_FILE_KEYS:
        sub = getattr(scene, section)
        value = getattr(sub, name)
        if value is None:
            continue
        path = (base / value).resolve()
        if not path.is_file():
            raise SceneError(f"{section}.{name}", value, f"no such file (looked for {str(path)!r})")
        if (section, name) in _FILE_KEYS and path.suffix not in _ARRAY_SUFFIXES:
            raise SceneError(f"{section}.{name}", value, f"allowed suffixes are {', '.join(_ARRAY_SUFFIXES)}")
        scene = dataclasses.replace(scene, **{section: dataclasses.replace(sub, **{name: str(path)})})
    return scene


def _resolve_intervals(scene: Scene) -> OutputConfig:
    out, duration = scene.output, scene.run.duration
    snap = out.snapshot_interval if out.snapshot_interval is not None else duration / 10.0
    diag = out.diagnostics_interval if out.diagnostics_interval is not None else snap
    checkpoint = out.checkpoint_interval if out.checkpoint_interval is not None else snap
    return dataclasses.replace(out, snapshot_interval=snap, diagnostics_interval=diag, checkpoint_interval=checkpoint)
