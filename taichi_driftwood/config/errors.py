"""Scene errors: one line naming the key, the value given and what is allowed."""

from __future__ import annotations


def fmt(value) -> str:
    """A value as the user would write it in TOML, shortened to one readable line."""
    if isinstance(value, bool):
        text = "true" if value else "false"
    elif isinstance(value, str):
        text = repr(value)
    elif isinstance(value, dict):
        text = "{" + ", ".join(f"{k} = {fmt(v)}" for k, v in value.items()) + "}"
    elif isinstance(value, (list, tuple)):
        text = "[" + ", ".join(fmt(v) for v in value) + "]"
    else:
        text = repr(value)
    text = " ".join(text.split())
    return text if len(text) <= 60 else text[:57] + "..."


class SceneError(ValueError):
    """A scene that cannot be run. ``str(err)`` is one line: ``key = value: reason``."""

    def __init__(self, key: str, value, reason: str):
        self.key, self.value, self.reason = key, value, reason
        head = key if value is None else f"{key} = {fmt(value)}"
        super().__init__(f"{head}: {reason}" if key else reason)
