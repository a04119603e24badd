"""The number types of the schema's fields and the base of every section."""

from __future__ import annotations

import dataclasses
import inspect
from typing import Annotated, Literal

from pydantic import BaseModel, BeforeValidator, ConfigDict, Field


def _no_bool(value):
    """TOML ``true``/``false`` are not numbers (pydantic would read them as 1 and 0)."""
    if isinstance(value, bool):
        raise ValueError(f"expected a number, got the boolean {str(value).lower()}")
    return value


_Number = BeforeValidator(_no_bool)
PositiveFloat = Annotated[float, _Number, Field(gt=0, allow_inf_nan=False)]
NonNegFloat = Annotated[float, _Number, Field(ge=0, allow_inf_nan=False)]
FiniteFloat = Annotated[float, _Number, Field(allow_inf_nan=False)]
Count = Annotated[int, _Number]
Ratio = Annotated[float, _Number, Field(ge=0, lt=1, allow_inf_nan=False)]


def bounded(**bounds) -> type:
    """A finite float, not a bool, within ``bounds`` (``gt``, ``ge``, ``lt``, ``le``)."""
    return Annotated[float, _Number, Field(allow_inf_nan=False, **bounds)]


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
