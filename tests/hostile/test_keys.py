"""Every bounded number key of a scene, given beyond each of its bounds and given as text, through
``check``: one line naming the key, the value and the allowed range read from the key's declaration
(config/spec.py), exit code 2, no traceback. The cases are derived from the declarations, so a key
added with a range is tried without a line here."""

import dataclasses
import typing

import pytest
from hostile_cli import assert_one_line_error, everything, put

from taichi_driftwood.config import Scene
from taichi_driftwood.config.errors import fmt
from taichi_driftwood.config.spec import range_text

TOML_INT_MAX = 2**63 - 1
TEXT = "text"  # a string where a number is wanted


def _scalar_type(tp):
    """float or int for a (possibly optional) number key, else None."""
    args = [a for a in typing.get_args(tp) if a is not type(None)] if typing.get_origin(tp) else [tp]
    return args[0] if len(args) == 1 and args[0] in (float, int) else None


def _section(tp):
    """(dataclass, is an array of tables) for a section annotation, else None."""
    args = [a for a in typing.get_args(tp) if a is not type(None)] if typing.get_origin(tp) else [tp]
    if len(args) == 2 and args[1] is Ellipsis and dataclasses.is_dataclass(args[0]):
        return args[0], True
    if len(args) == 1 and dataclasses.is_dataclass(args[0]):
        return args[0], False
    return None


def _keys(cls, raw: dict, dotted: str, shown: str):
    """(dotted path into raw, the key's name in messages, type, metadata) of every number key of the
    section ``cls`` the scene ``raw`` may set: a section with kinds only takes the keys it already has."""
    hints = typing.get_type_hints(cls)
    kinds = getattr(cls, "KINDS", None)
    for f in dataclasses.fields(cls):
        tp = hints[f.name]
        sub = _section(tp)
        if sub is not None:
            sub_cls, array = sub
            value = raw.get(f.name)
            if array and value:
                yield from _keys(sub_cls, value[0], f"{dotted}{f.name}.0.", f"{shown}{f.name}[1].")
            elif not array and (isinstance(value, dict) or value is None and not hasattr(sub_cls, "KINDS")):
                yield from _keys(sub_cls, value or {}, f"{dotted}{f.name}.", f"{shown}{f.name}.")
            continue
        number = _scalar_type(tp)
        if number is None or (kinds is not None and f.name not in raw):
            continue
        yield f"{dotted}{f.name}", f"{shown}{f.name}", number, f.metadata


def _cases():
    raw = everything()
    for dotted, shown, number, md in _keys(Scene, raw, "", ""):
        name = shown.rsplit(".", 1)[-1]
        below = md.get("gt") if md.get("gt") is not None else (md["ge"] - 1 if md.get("ge") is not None else None)
        above = md.get("lt") if md.get("lt") is not None else (md["le"] + 1 if md.get("le") is not None else None)
        for side, bad in (("below", below), ("above", above)):
            if bad is None or abs(bad) > TOML_INT_MAX:
                continue
            bad = number(bad)
            yield pytest.param(dotted, bad, [f"{shown} = {fmt(bad)}: out of range; allowed {range_text(name, md)}"],
                               id=f"{shown}-{side}")
        words = "an integer" if number is int else "a number"
        yield pytest.param(dotted, TEXT, [f'{shown} = "{TEXT}": expected {words}'], id=f"{shown}-text")


CASES = list(_cases())


def test_the_base_scene_is_valid(cli):
    code, out, err = cli.check(everything())
    assert code == 0 and "valid" in out, err


@pytest.mark.parametrize("dotted, value, expected", CASES)
def test_a_number_key_out_of_range_is_one_line(cli, dotted, value, expected):
    code, _, err = cli.check(put(everything(), dotted, value))
    assert_one_line_error(code, err, *expected)


def test_every_section_is_tried():
    """The walk above reaches the keys of every section of the base scene (it would silently try fewer
    if the declarations changed shape)."""
    shown = {p.id.split("-")[0].split(".")[0].split("[")[0] for p in CASES}
    assert {"runtime", "grid", "bed", "flow", "boundary", "initial", "pier", "forest", "logs", "dem", "run",
            "output"} <= shown
    assert len(CASES) >= 100
