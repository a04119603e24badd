"""The error of invalid user input and the one-line messages made from pydantic's errors."""

from __future__ import annotations

import difflib
import typing

from pydantic import BaseModel, ValidationError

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


def _section(annotation) -> type[BaseModel] | None:
    """The model class inside ``annotation`` (``X``, ``X | None``, ``list[X]``), or None."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    for arg in typing.get_args(annotation):
        found = _section(arg)
        if found is not None:
            return found
    return None


def closest_key(name: str, allowed) -> str | None:
    """The key of ``allowed`` nearest to the unknown ``name`` (difflib), or None."""
    close = difflib.get_close_matches(str(name), list(allowed), n=1, cutoff=0.5)
    return close[0] if close else None


def _unknown_key(parts, root: type[BaseModel] | None) -> str:
    """``unknown key 'aero.speed'; did you mean 'aero.forward_speed'?`` (difflib), or the
    allowed keys of that section where none is close."""
    loc = _location(parts)
    model = root
    for p in parts[:-1]:
        if model is None:
            break
        if not isinstance(p, int):
            info = model.model_fields.get(p)
            model = _section(info.annotation) if info is not None else None
    if model is None or isinstance(parts[-1], int):
        return f"unknown key {loc!r}"
    allowed = list(model.model_fields)
    close = closest_key(parts[-1], allowed)
    prefix = loc[: len(loc) - len(str(parts[-1]))]
    if close:
        return f"unknown key {loc!r}; did you mean {prefix + close!r}?"
    return f"unknown key {loc!r}; allowed: {', '.join(prefix + k for k in allowed)}"


def message(exc: ValidationError, label: str, root: type[BaseModel] | None = None) -> str:
    """The one-line message of a validation error: its errors, each ``LABEL: KEY = VALUE: WHY``
    (or the like), joined by ``; ``. ``root``: the validated model, whose field names an
    unknown key is matched against (``did you mean ...?``)."""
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
            lines.append(f"{label}: {_unknown_key(err['loc'], root)}")
        elif err["type"] == "missing":
            lines.append(f"{label}: {loc}: required, not given")
        elif err["type"] == "value_error" and isinstance(err.get("input"), dict):
            lines.append(f"{label}: {msg}")
        else:
            lines.append(f"{label}: {loc} = {_shown(err.get('input'))}: {msg}")
    return "; ".join(lines)

