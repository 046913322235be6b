"""The key reference of docs/scenes.md, generated from the keys' own metadata (one description per key)
and, under [numerics], the table of the presets generated from PRESETS.

``python -m taichi_driftwood.config.docs`` rewrites the part of docs/scenes.md between the markers;
a test fails when it is stale.
"""

from __future__ import annotations

import dataclasses
import sys
import typing
from pathlib import Path

from .errors import fmt
from .presets import PRESET_DOCS, PRESETS, Diameters
from .scene import Scene
from .spec import MISSING, REQUIRED, range_text, section_keys

BEGIN, END = "<!-- BEGIN KEY REFERENCE (generated) -->", "<!-- END KEY REFERENCE -->"


def _type_word(tp) -> str:
    origin = typing.get_origin(tp)
    args = [a for a in typing.get_args(tp) if a is not type(None)]
    if origin in (typing.Union, getattr(__import__("types"), "UnionType")):
        return " or ".join(_type_word(a) for a in args)
    if origin is tuple:
        return "array of " + ("pairs" if args and typing.get_origin(args[0]) is tuple else _type_word(args[0]) + "s")
    return {float: "number", int: "integer", str: "string", bool: "boolean"}.get(tp, getattr(tp, "__name__", str(tp)))


def _default(f, kinds) -> str:
    if f.name in kinds:
        return kinds[f.name]
    if f.default is MISSING:
        return "required"
    if f.default is None:
        return "—"
    return f"`{fmt(f.default)}`"


def _table(cls, title: str) -> list[str]:
    hints = typing.get_type_hints(cls)
    kinds = getattr(cls, "KINDS", None) or {}
    kind_key = getattr(cls, "KIND_KEY", "kind")
    per_key = {}
    for kind, keys in kinds.items():
        for name, default in keys.items():
            word = "required" if default is REQUIRED else f"`{fmt(default)}`" if default is not None else "optional"
            per_key.setdefault(name, []).append(f"{kind}: {word}")
    nested, rows = [], []
    for f in section_keys(cls):
        tp = hints[f.name]
        inner = [a for a in typing.get_args(tp) if dataclasses.is_dataclass(a)]
        if dataclasses.is_dataclass(tp) or inner:
            nested.append((f, tp if dataclasses.is_dataclass(tp) else inner[0]))
            continue
        md = f.metadata
        default = "; ".join(per_key[f.name]) if f.name in per_key else _default(f, {})
        numeric = typing.get_origin(tp) is not tuple and bool({float, int} & set(typing.get_args(tp) or (tp,)))
        allowed = md.get("allowed") or (range_text(f.name, {**md, "unit": ""}) if numeric or md.get("choices") else "—")
        meaning = md["doc"].replace("|", "&#124;")  # a bare | would end the table cell
        rows.append(f"| `{f.name}` | {_type_word(tp)} | {md['unit'] or '—'} | {default} | {allowed} | {meaning} |")
    if rows:
        lines = [f"### {title}", "", "| key | type | unit | default | allowed | meaning |",
                 "| --- | --- | --- | --- | --- | --- |"] + rows
    else:
        lines = []
    if kinds:
        lines += ["", f"Keys per `{kind_key}`: " + "; ".join(
            f"`{k}`: " + (", ".join(f"`{n}`" for n in keys) or "none") for k, keys in kinds.items()) + "."]
    lines.append("")
    if not rows and nested and len({sub for _, sub in nested}) == 1:  # e.g. [boundary.SIDE]: one table for all
        names = ", ".join(f"`{f.name}`" for f, _ in nested)
        return _table(nested[0][1], f"[{title.strip('[]')}.SIDE]") + [f"SIDE is one of {names}.", ""]
    for f, sub in nested:
        array = typing.get_origin(hints[f.name]) is tuple
        name = f"{title.strip('[]')}.{f.name}"
        lines += _table(sub, f"[[{name}]]" if array else f"[{name}]")
    return lines


PRESET_EXAMPLE_WIDTH = 50.0  # [m] channel width of the shipped bend, to show the cells a preset gives


def _preset_value(value) -> str:
    if isinstance(value, Diameters):
        return str(value)
    if isinstance(value, float):
        return f"{value:g}"
    return f"`{fmt(value)}`" if isinstance(value, str) else str(value)


def preset_markdown() -> list[str]:
    """The table of the presets (one column each), generated from PRESETS, and what each is for."""
    names = list(PRESETS)
    knobs = []
    for preset in PRESETS.values():
        for section, values in preset.items():
            knobs += [(section, k) for k in values if (section, k) not in knobs]
    lines = ["#### Presets (`[numerics] preset`)", "",
             "Each preset sets every key below, laid under the scene: a key written in the scene wins. "
             "`logs` keys apply only to a scene with logs, `grid.aspect` only where the scene gives no `grid.ds`, "
             "`grid` keys not to `grid.kind = \"file\"`. `d` is `logs.diameter`.", "",
             "| key | " + " | ".join(f"`{n}`" for n in names) + " |",
             "| --- | " + " | ".join("---" for _ in names) + " |"]
    for section, k in knobs:
        cells = [_preset_value(PRESETS[n].get(section, {}).get(k, "—")) if k in PRESETS[n].get(section, {}) else "—"
                 for n in names]
        lines.append(f"| `{section}.{k}` | " + " | ".join(cells) + " |")
    cells = []
    for n in names:
        grid = PRESETS[n].get("grid", {})
        if "nj" in grid and "aspect" in grid:
            across = PRESET_EXAMPLE_WIDTH / grid["nj"]
            cells.append(f"{grid['aspect'] * across:.3g} m x {across:.3g} m")
        else:
            cells.append("—")
    lines += [f"| cells on a {PRESET_EXAMPLE_WIDTH:g} m wide channel (along x across) | " + " | ".join(cells) + " |",
              ""]
    lines += [f"- `{n}`: {PRESET_DOCS[n]}" for n in names]
    lines.append("")
    return lines


def reference_markdown() -> str:
    lines = [BEGIN, ""]
    hints = typing.get_type_hints(Scene)
    for f in section_keys(Scene):
        tp = hints[f.name]
        sub = tp if dataclasses.is_dataclass(tp) else next(a for a in typing.get_args(tp) if dataclasses.is_dataclass(a))
        array = typing.get_origin(tp) is tuple
        lines += _table(sub, f"[[{f.name}]]" if array else f"[{f.name}]")
        if f.name == "numerics":
            lines += preset_markdown()
    lines.append(END)
    return "\n".join(lines)


def update(path: Path) -> None:
    text = path.read_text(encoding="utf-8")
    head, _, rest = text.partition(BEGIN)
    _, _, tail = rest.partition(END)
    path.write_text(head + reference_markdown() + tail, encoding="utf-8")


if __name__ == "__main__":
    update(Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).resolve().parents[2] / "docs" / "scenes.md")
