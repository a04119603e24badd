"""Figures. Plot kinds are registered by name with :func:`plot_kind`.

A plot function takes ``(dataset, out)`` where ``out`` is a file path or None (then a default
name is chosen) and returns the path it wrote.
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable

import xarray as xr

PlotFunction = Callable[[xr.Dataset, "str | Path | None"], Path]
PLOT_KINDS: dict[str, PlotFunction] = {}


def plot_kind(name: str) -> Callable[[PlotFunction], PlotFunction]:
    """Register ``func`` as ``flexwing plot --kind NAME``."""

    from ..plot_kinds import KINDS

    def register(func: PlotFunction) -> PlotFunction:
        if name not in KINDS:
            raise ValueError(f"plot kind {name!r}: describe it in flexwing.plot_kinds.KINDS")
        if name in PLOT_KINDS:
            raise ValueError(f"plot kind {name!r} is registered twice")
        PLOT_KINDS[name] = func
        return func

    return register


def open_any(path: str | Path) -> xr.Dataset:
    """A run result (.nc or .zarr) or a sweep store (Zarr); anything else raises a
    :class:`flexwing.io.ResultFileError` that says what the file is."""
    from ..io import open_any as _open_any

    return _open_any(path)


def _load_kinds() -> None:
    import importlib

    for mod in ("run", "sweep"):
        try:
            importlib.import_module(f"{__name__}.{mod}")
        except ModuleNotFoundError as exc:
            if exc.name != f"{__name__}.{mod}":
                raise


_load_kinds()
