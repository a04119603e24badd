"""The error of invalid user input and the one-line messages made from pydantic's errors."""

from __future__ import annotations

from pydantic import ValidationError

from .. import programs as pg


class ConfigError(ValueError):
    """Invalid user input: a message that names the field, the value and what is allowed."""


def _location(parts) -> str:
    """``flapping.terms[0].factors[1].end`` from a pydantic location (the tag of a
    discriminated union, the factor's kind, is dropped)."""
    out = ""
    previous = None
    for p in parts:
        if isinstance(p, int):
            out += f"[{p}]"
        elif not (isinstance(previous, int) and p in pg.FACTOR_KINDS):
            out += f".{p}" if out else str(p)
        previous = p
    return out


def _shown(value) -> str:
    text = repr(value)
    return text if len(text) <= 80 else text[:60] + f"... ({len(text)} characters)"


def message(exc: ValidationError, label: str) -> str:
    """The one-line message of a validation error: its errors, each ``LABEL: KEY = VALUE: WHY``
    (or the like), joined by ``; ``."""
    lines = []
    for err in exc.errors():
        loc = _location(err["loc"])
        msg = err["msg"].removeprefix("Value error, ")
        if isinstance((err.get("ctx") or {}).get("error"), pg.NestedError):
            lines.append(f"{label}: {loc}.{msg}" if loc else f"{label}: {msg}")
        elif err["type"] == "union_tag_invalid":
            lines.append(f"{label}: {loc}.kind = {err['ctx']['tag']!r}: not a factor kind; "
                         f"allowed: {', '.join(pg.FACTOR_KINDS)}")
        elif err["type"] == "union_tag_not_found":
            lines.append(f"{label}: {loc} = {_shown(err.get('input'))}: a factor needs a kind; "
                         f"allowed: {', '.join(pg.FACTOR_KINDS)}")
        elif err["type"] == "extra_forbidden":
            lines.append(f"{label}: unknown key {loc!r}")
        elif err["type"] == "missing":
            lines.append(f"{label}: {loc}: required, not given")
        elif err["type"] == "value_error" and isinstance(err.get("input"), dict):
            lines.append(f"{label}: {msg}")
        else:
            lines.append(f"{label}: {loc} = {_shown(err.get('input'))}: {msg}")
    return "; ".join(lines)

