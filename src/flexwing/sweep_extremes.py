"""Where each output of a sweep store is largest and smallest, over its ok points.

:func:`outputs` names the per-point results a store holds (:data:`flexwing.sweep.METRICS`, and
where stored the air's, the servo's and the steady-state numbers); :func:`extremes` gives,
for each, the largest and the smallest value and the coordinates of their points;
:func:`coordinate` is a coordinate as printed (``0.12``, not ``0.11999999999999998``).
"""

from __future__ import annotations

import json

import numpy as np

#: Significant digits of a printed coordinate (a linspace value's last bits are noise).
DIGITS = 12


def coordinate(value):
    """A coordinate value as a plain Python scalar, a float rounded to :data:`DIGITS`
    significant digits."""
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float):
        return float(f"{value:.{DIGITS}g}")
    return value


def point_label(point: dict) -> str:
    """``frequency_ratio=0.12, amplitude_deg=5`` from ``{name: value}``."""
    return ", ".join(f"{k}={coordinate(v)}" for k, v in point.items())


def outputs(ds) -> list[str]:
    """The per-point outputs that the sweep Dataset ``ds`` holds, in the order of the store's
    definition (metrics, air, servo, steady state)."""
    from .sweep import AERO, METRICS, SERVO, STEADY

    names = dict.fromkeys([*METRICS, *AERO, *SERVO, *STEADY])
    return [n for n in names if n in ds.data_vars]


def _at(ds, dims: list[str], index) -> dict:
    return {d: coordinate(ds[d].values[i]) for d, i in zip(dims, index)}


def extremes(ds) -> dict:
    """``{output: {"units", "max": {"value", "at"}, "min": {...}}}`` over the ok points of
    the sweep Dataset ``ds`` (``at``: ``{dimension: coordinate}``); ``max`` and ``min`` are
    None for an output that no ok point defines (e.g. no point holds a full cycle)."""
    dims = json.loads(ds.attrs["sweep_dims"])
    ok = (ds.status == "ok").transpose(*dims).values
    out = {}
    for name in outputs(ds):
        values = np.where(ok, ds[name].transpose(*dims).values.astype(float), np.nan)
        entry = {"units": ds[name].attrs.get("units", "")}
        if not np.isfinite(values).any():
            entry.update(max=None, min=None)
        else:
            for key, pick in (("max", np.nanargmax), ("min", np.nanargmin)):
                index = np.unravel_index(pick(values), values.shape)
                entry[key] = {"value": float(values[index]), "at": _at(ds, dims, index)}
        out[name] = entry
    return out


def extremes_table(table: dict) -> list[str]:
    """:func:`extremes` as lines of text: output [units], largest at, smallest at."""
    rows = [("output", "largest", "at", "smallest", "at")]
    for name, e in table.items():
        label = f"{name} [{e['units']}]" if e["units"] else name
        if e["max"] is None:
            rows.append((label, "undefined", "", "undefined", ""))
            continue
        rows.append((label, f"{e['max']['value']:.4g}", point_label(e["max"]["at"]),
                     f"{e['min']['value']:.4g}", point_label(e["min"]["at"])))
    widths = [max(len(r[i]) for r in rows) for i in range(5)]
    return ["  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip() for r in rows]
