"""Named sets of numerical defaults (issue 6): ``[numerics] preset = NAME``.

A preset is data: a partial scene (section -> key -> value) laid under the scene before validation,
so a key written in the scene always wins. ``balanced`` is the default and changes nothing: the
defaults documented per key in docs/scenes.md are the balanced numerics.
"""

PRESETS: dict[str, dict[str, dict]] = {
    "balanced": {},
}


def apply_preset(raw: dict) -> dict:
    """The raw scene with its preset's values filled in under the keys it does not set itself."""
    numerics = raw.get("numerics", {})
    name = numerics.get("preset", "balanced") if isinstance(numerics, dict) else "balanced"
    preset = PRESETS.get(name)
    if not preset:  # unknown names are reported by the validator with the allowed values
        return raw
    out = dict(raw)
    for section, values in preset.items():
        merged = dict(values)
        merged.update(out.get(section, {}) if isinstance(out.get(section), dict) else {})
        out[section] = merged
    return out
