"""Checks of user-given numbers, shared by the schema and the domain objects (no numba here).

:func:`is_finite_number` is the one test of "a finite number, not a bool" (Python's and TOML's
``true`` would otherwise pass as 1); :func:`finite_number` raises the usual message with it.
The pydantic types (:data:`FiniteFloat`, ...) apply the same rule to the fields of the
configuration (:mod:`flexwing.config`, :mod:`flexwing.programs`).
"""

from __future__ import annotations

import math
from typing import Annotated

from pydantic import BeforeValidator, Field

from .limits import MAX_SAMPLES  # noqa: F401 - re-exported (the sizes: flexwing.limits)


def is_finite_number(value) -> bool:
    """``value`` is an int or float (numpy's float64 included), finite, and not a bool."""
    return (isinstance(value, (int, float)) and not isinstance(value, bool)
            and math.isfinite(value))


def finite_number(name: str, value, *, gt: float | None = None,
                  ge: float | None = None) -> float:
    """``value`` as a float if it is a finite number (not a bool) ``> gt`` / ``>= ge``; else
    ``ValueError("NAME = VALUE: must be a finite number > GT")`` (``>= GE``; no bound: just
    ``a finite number``)."""
    if not is_finite_number(value) or (gt is not None and not value > gt) or (
            ge is not None and not value >= ge):
        bound = f" > {gt:g}" if gt is not None else f" >= {ge:g}" if ge is not None else ""
        raise ValueError(f"{name} = {value!r}: must be a finite number{bound}")
    return float(value)


def no_bool(value):
    """TOML ``true``/``false`` are not numbers (pydantic would read them as 1 and 0)."""
    if isinstance(value, bool):
        raise ValueError(f"expected a number, got the boolean {str(value).lower()}")
    return value


#: The before-validator of every numeric field: a bool is refused.
NUMBER = BeforeValidator(no_bool)
FiniteFloat = Annotated[float, NUMBER, Field(allow_inf_nan=False)]
PositiveFloat = Annotated[float, NUMBER, Field(gt=0, allow_inf_nan=False)]
NonNegFloat = Annotated[float, NUMBER, Field(ge=0, allow_inf_nan=False)]


def bounded(**bounds) -> type:
    """A finite float, not a bool, within ``bounds`` (``gt``, ``ge``, ``lt``, ``le``)."""
    return Annotated[float, NUMBER, Field(allow_inf_nan=False, **bounds)]
