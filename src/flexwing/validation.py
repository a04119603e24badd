"""Checks of user-given numbers shared by the schema and the domain objects (no numba here).

:func:`is_finite_number` is the one test of "a finite number, not a bool" (TOML's and Python's
``true`` would otherwise pass as 1); :func:`finite_number` raises the usual message with it.
"""

from __future__ import annotations

import math

#: Most output samples a run may ask for (each holds the nodal coordinates and velocities).
MAX_SAMPLES = 10_000_000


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
