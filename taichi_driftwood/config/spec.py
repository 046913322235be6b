"""Declarative keys: each scene key is a dataclass field whose metadata holds its doc, unit and range.

The parser, the error messages and the reference in docs/scenes.md all read the same metadata, so a
key is described once. Types come from the annotations: ``float``, ``int``, ``str``, ``bool``, ``X |
None`` (the key may be absent: TOML has no null), ``int | str``, ``tuple[X, ...]`` (a TOML array),
``tuple[float, float]`` (a pair), a nested section dataclass (a TOML table) and ``tuple[Section, ...]``
(an array of tables).

Sections whose keys depend on a ``kind`` (grid, boundary, initial state, pier shape) declare
``KINDS = {kind: {key: default or REQUIRED}}``: a key of another kind is refused, a required one is
demanded, and an absent optional one takes the kind's default.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import types
import typing
from dataclasses import MISSING, field

from .errors import SceneError, fmt


class _Required:
    def __repr__(self):
        return "REQUIRED"


REQUIRED = _Required()


def key(default=MISSING, *, doc: str, unit: str = "", gt=None, ge=None, lt=None, le=None, choices=None,
        min_items: int | None = None, allowed: str | None = None):
    """A scene key: a dataclass field carrying its documentation, unit and allowed range (``allowed``:
    the range in words where a section's ``check`` enforces it)."""
    md = dict(doc=doc, unit=unit, gt=gt, ge=ge, lt=lt, le=le, choices=choices, min_items=min_items, allowed=allowed)
    return field(default=default, metadata=md)


def range_text(name: str, md: dict) -> str:
    """'0 < courant <= 1', 'width > 0 m', or the allowed values."""
    if md.get("choices") is not None:
        return "allowed values " + ", ".join(fmt(c) for c in md["choices"])
    lo = f"{md['gt']} < " if md.get("gt") is not None else (f"{md['ge']} <= " if md.get("ge") is not None else "")
    hi = f" < {md['lt']}" if md.get("lt") is not None else (f" <= {md['le']}" if md.get("le") is not None else "")
    unit = f" [{md['unit']}]" if md.get("unit") else ""
    if not lo and not hi:
        return f"any finite number{unit}"
    return f"{lo}{name}{hi}{unit}"


def _check_range(value, path: str, name: str, md: dict) -> None:
    choices = md.get("choices")
    if choices is not None:
        if value not in choices:
            close = difflib.get_close_matches(str(value), [str(c) for c in choices], n=1, cutoff=0.5)
            hint = f"; did you mean {fmt(close[0])}?" if close else ""
            raise SceneError(path, value, range_text(name, md) + hint)
        return
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        ok = ((md.get("gt") is None or value > md["gt"]) and (md.get("ge") is None or value >= md["ge"])
              and (md.get("lt") is None or value < md["lt"]) and (md.get("le") is None or value <= md["le"]))
        if not ok:
            raise SceneError(path, value, "out of range; allowed " + range_text(name, md))


_TYPE_WORDS = {float: "a number", int: "an integer", str: "a string", bool: "true or false"}


def _parse_scalar(value, tp, path: str):
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise SceneError(path, value, "expected a number")
        if not math.isfinite(value):
            raise SceneError(path, value, "expected a finite number")
        return float(value)
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise SceneError(path, value, "expected an integer")
        return value
    if tp is str:
        if not isinstance(value, str):
            raise SceneError(path, value, "expected a string")
        return value
    if tp is bool:
        if not isinstance(value, bool):
            raise SceneError(path, value, "expected true or false")
        return value
    raise TypeError(f"unsupported scene key type {tp!r} at {path}")


def parse_value(value, tp, path: str, name: str, md: dict):
    """Check ``value`` against the annotation ``tp`` and the key's range; return the typed value."""
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        members = [a for a in typing.get_args(tp) if a is not type(None)]
        if len(members) == 1:
            return parse_value(value, members[0], path, name, md)
        for member in members:  # e.g. int | str: the first that fits
            try:
                return parse_value(value, member, path, name, md)
            except SceneError:
                continue
        words = " or ".join(_TYPE_WORDS.get(m, str(m)) for m in members)
        raise SceneError(path, value, f"expected {words}")
    if origin is tuple:
        args = typing.get_args(tp)
        if not isinstance(value, (list, tuple)):
            raise SceneError(path, value, "expected an array [...]")
        if len(args) == 2 and args[1] is Ellipsis:
            if md.get("min_items") is not None and len(value) < md["min_items"]:
                raise SceneError(path, value, f"expected at least {md['min_items']} items")
            item_md = md if not dataclasses.is_dataclass(args[0]) else {}
            return tuple(parse_value(v, args[0], f"{path}[{k + 1}]", name, item_md) for k, v in enumerate(value))
        if len(value) != len(args):
            raise SceneError(path, value, f"expected {len(args)} items")
        return tuple(parse_value(v, a, f"{path}[{k + 1}]", name, {}) for k, (v, a) in enumerate(zip(value, args)))
    if dataclasses.is_dataclass(tp):
        return parse_section(tp, value, path)
    out = _parse_scalar(value, tp, path)
    _check_range(out, path, name, md)
    return out


def join(path: str, name: str) -> str:
    return f"{path}.{name}" if path else name


def section_keys(cls) -> list[dataclasses.Field]:
    return [f for f in dataclasses.fields(cls) if f.init and "doc" in f.metadata]


def parse_section(cls, table, path: str):
    """A validated, frozen ``cls`` from a TOML table: unknown keys refused with the closest name."""
    if not isinstance(table, dict):
        raise SceneError(path, table, f"expected a table ([{path}] or {{...}})")
    keys = section_keys(cls)
    names = [f.name for f in keys]
    for given in table:
        if given not in names:
            close = difflib.get_close_matches(given, names, n=1, cutoff=0.6)
            hint = f"did you mean {fmt(close[0])}?" if close else f"keys here: {', '.join(names)}"
            raise SceneError(join(path, given), table[given], f"unknown key; {hint}")
    hints = typing.get_type_hints(cls)
    values = {}
    for f in keys:
        sub = join(path, f.name)
        if f.name in table:
            values[f.name] = parse_value(table[f.name], hints[f.name], sub, f.name, f.metadata)
        elif f.default is MISSING:
            unit = f" [{f.metadata['unit']}]" if f.metadata.get("unit") else ""
            raise SceneError(sub, None, f"required key missing ({f.metadata['doc']}{unit})")
    obj = cls(**values)
    if getattr(cls, "KINDS", None):
        obj = _apply_kind(obj, path, set(table))
    check = getattr(obj, "check", None)
    if check is not None:
        obj = check(path, set(table)) or obj
    return obj


def _apply_kind(obj, path: str, given: set[str]):
    kind_key = getattr(obj, "KIND_KEY", "kind")
    kind = getattr(obj, kind_key)
    wanted = obj.KINDS[kind]
    specific = set().union(*(set(v) for v in obj.KINDS.values()))
    for name in sorted(given & specific):
        if name not in wanted:
            params = ", ".join(wanted) or "none"
            raise SceneError(join(path, name), getattr(obj, name),
                             f"not a key of {join(path, kind_key)} = {kind!r} (its keys: {params})")
    fill = {}
    for name, default in wanted.items():
        if getattr(obj, name) is None:
            if default is REQUIRED:
                f = next(f for f in dataclasses.fields(obj) if f.name == name)
                unit = f" [{f.metadata['unit']}]" if f.metadata.get("unit") else ""
                raise SceneError(join(path, name), None,
                                 f"required when {join(path, kind_key)} = {kind!r} ({f.metadata['doc']}{unit})")
            if default is not None:
                fill[name] = default
    return dataclasses.replace(obj, **fill) if fill else obj
