"""The number types of the schema's fields, the base of every section, and the two ways a
field reads the domain: :func:`default_of` (a default) and :func:`one_of` (a registry)."""

from __future__ import annotations

import dataclasses
import inspect
from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, field_validator

from ..validation import NUMBER as _Number
from ..validation import FiniteFloat, NonNegFloat, PositiveFloat, bounded

Count = Annotated[int, _Number]
Ratio = bounded(ge=0, lt=1)

__all__ = ["Count", "FiniteFloat", "NonNegFloat", "PositiveFloat", "Ratio", "bounded",
           "default_of", "one_of", "_Number", "_Section"]


def size_bound(field: str, problem):
    """A validator of ``field`` (before its type check) that refuses the size with the message
    of ``problem(value)``, one of :mod:`flexwing.limits`' checks (None: within the bound)."""
    def check(cls, v):
        why = problem(v)
        if why:
            raise ValueError(why)
        return v
    return field_validator(field, mode="before")(classmethod(check))


def one_of(names) -> type:
    """``Literal[...]`` of the names of a registry (in its order)."""
    return Literal[tuple(names)]


def default_of(owner, name: str):
    """The default of ``name`` where the domain sets it: a field of the dataclass ``owner``
    or a parameter of the function ``owner``."""
    if dataclasses.is_dataclass(owner):
        return {f.name: f for f in dataclasses.fields(owner)}[name].default
    return inspect.signature(owner).parameters[name].default


class _Section(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)
