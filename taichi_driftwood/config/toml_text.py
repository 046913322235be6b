"""A small TOML writer for validated scenes (nested dicts of str, int, float, bool, lists, tables)."""

from __future__ import annotations

import json


def _scalar(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)  # a valid TOML basic string
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_scalar(v) for v in value) + "]"
    raise TypeError(f"cannot write {value!r} as TOML")


def _is_table(value) -> bool:
    return isinstance(value, dict)


def _is_table_array(value) -> bool:
    return isinstance(value, list) and bool(value) and all(isinstance(v, dict) for v in value)


def _write(table: dict, path: str, lines: list[str], array: bool = False) -> None:
    scalars = {k: v for k, v in table.items() if not (_is_table(v) or _is_table_array(v))}
    if path and (scalars or array or not table):
        lines.append(f"\n[[{path}]]" if array else f"\n[{path}]")
    for k, v in scalars.items():
        lines.append(f"{k} = {_scalar(v)}")
    for k, v in table.items():
        sub = f"{path}.{k}" if path else k
        if _is_table(v):
            _write(v, sub, lines)
        elif _is_table_array(v):
            for item in v:
                _write(item, sub, lines, array=True)


def dumps(data: dict) -> str:
    lines: list[str] = []
    _write(data, "", lines)
    return "\n".join(lines).lstrip("\n") + "\n"
