"""Sweep figures: ``resonance`` (tip amplitude against frequency) and ``map`` (a heat map).

Both take a sweep store opened as a Dataset (:func:`flexwing.sweep.open_sweep`, or
``flexwing.plots.open_any``); points that failed are marked with a cross, points still pending
are left blank.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import xarray as xr

from ..config import ConfigError
from . import plot_kind

_FREQ_KEYS = ("flapping.frequency_ratio", "flapping.frequency_hz")
_LABELS = {
    "flapping.frequency_ratio": "flapping frequency ratio $f_F/f_1$",
    "flapping.frequency_hz": "flapping frequency $f_F$ [Hz]",
    "flapping.amplitude_deg": "flapping amplitude $a_F$ [deg]",
}


def _axes(ds: xr.Dataset) -> list[tuple[str, str]]:
    """[(dimension, config key)] of a sweep Dataset."""
    if "sweep_dims" not in ds.attrs or "status" not in ds:
        raise ConfigError("not a sweep store (no sweep_dims attribute or status variable); "
                          "make one with flexwing sweep")
    dims = json.loads(ds.attrs["sweep_dims"])
    keys = json.loads(ds.attrs["sweep_keys"])
    return list(zip(dims, keys))


def _title(ds: xr.Dataset, what: str) -> str:
    """``MODEL: WHAT (N of M points ok)`` over the fixed overrides of the sweep (its --set,
    e.g. ``simulation.elastic=exact``), wrapped on lines of at most :data:`TITLE_WIDTH`."""
    import textwrap

    ok = f"{int((ds.status.values == 'ok').sum())} of {ds.status.size} points ok"
    head = f"{ds.attrs.get('model', '')}: {what} ({ok})"
    sets = _fixed_settings(ds)
    if not sets:
        return head
    return head + "\n" + "\n".join(textwrap.wrap(", ".join(sets), TITLE_WIDTH))


#: Characters per line of a sweep figure's title (fits its default width at 10 pt).
TITLE_WIDTH = 95


def _fixed_settings(ds: xr.Dataset) -> list[str]:
    """The fixed overrides of the sweep (its --set) as ``KEY=VALUE``."""
    try:
        from ..config import load_config
        from ..sweep import _flatten

        definition = json.loads(ds.attrs["sweep_definition"])
        base = _flatten(definition["base"])
        model = _flatten(json.loads(json.dumps(  # as stored: tuples become lists
            load_config(ds.attrs["source"]).model_dump(exclude_none=True))))
        varied = {a["key"] for a in definition["axes"]}
        skip = {"name", "description", "simulation.t_end", *varied}
        return [f"{k}={v}" for k, v in base.items() if k not in skip and model.get(k) != v]
    except Exception:  # noqa: BLE001 - a title is not worth failing for
        return []


def _variable(ds: xr.Dataset, name: str, kind: str) -> xr.DataArray:
    """The stored output ``name`` (``--var``), or a :class:`ConfigError` listing them."""
    from ..sweep_extremes import outputs

    names = outputs(ds)
    if name not in names:
        raise ConfigError(f"--var {name!r}: not an output of this sweep store (--kind {kind}); "
                          f"allowed: {', '.join(names)}")
    return ds[name]


#: Short axis labels of the outputs whose long names are long.
_SHORT = {"tip_peak_to_peak": "tip peak-to-peak height after the ramp",
          "max_tip_height": "tip maximum height after the ramp"}


def _axis_label(var: xr.DataArray, width: int = 48) -> str:
    """``long name [units]``, wrapped on lines of at most ``width`` characters."""
    import textwrap

    units = var.attrs.get("units", "")
    text = _SHORT.get(var.name, var.attrs.get("long_name", var.name))
    return "\n".join(textwrap.wrap(text + (f" [{units}]" if units else ""), width))


#: The rigid wing's counterpart of an output, drawn dashed under it.
_RIGID = {"tip_peak_to_peak": "rigid_tip_peak_to_peak", "max_tip_height": "rigid_max_tip_height"}


def _fmt(value) -> str:
    if isinstance(value, (float, np.floating)):
        return f"{float(value):g}"
    return str(value.item() if isinstance(value, np.generic) else value)


def _label(dim: str, key: str) -> str:
    return _LABELS.get(key, key)


def _default(ds: xr.Dataset, out, kind: str) -> Path:
    if out is not None:
        return Path(out)
    return Path(f"sweep-{ds.attrs.get('model', 'model')}-{kind}.png")


def _f1(ds: xr.Dataset) -> tuple[float, float]:
    f1 = float(np.nanmedian(ds.f1_hz.values)) if np.isfinite(ds.f1_hz.values).any() else math.nan
    f2 = float(np.nanmedian(ds.f2_hz.values)) if np.isfinite(ds.f2_hz.values).any() else math.nan
    return f1, f2


#: The fraction of a linear frequency plot's height kept free of data, above it, for the
#: mode labels.
HEADROOM = 0.16


def _mark_modes(ax, f1: float, f2: float, ratio: bool, xmax: float) -> list[str]:
    """Vertical lines at f_1 and f_2, labelled horizontally at the top of the axes (in the
    band that :data:`HEADROOM` keeps free of data); returns the notes of the modes beyond
    the axis (``f_2 = ... beyond the axis``), for the legend."""
    trans = ax.get_xaxis_transform()
    beyond = []
    for n, f in ((1, f1), (2, f2)):
        if not math.isfinite(f):
            continue
        x = f / f1 if ratio else f
        text = f"$f_{n}$ = {f:.2f} Hz" + (f" ({x:.2f} $f_1$)" if ratio and n > 1 else "")
        box = {"facecolor": "white", "alpha": 0.85, "edgecolor": "none", "pad": 1.5}
        if x <= xmax:
            ax.axvline(x, color="0.3", ls=":", lw=1.3, zorder=1)
            right = x > 0.5 * xmax  # the label on the side with room
            ax.text(x, 0.985, text, transform=trans, va="top", ha="right" if right else "left",
                    fontsize=8.5, color="0.2", bbox=box, zorder=5, gid=f"mode-{n}")
        else:
            beyond.append(text + r" beyond the axis $\rightarrow$")
    return beyond


def _note_handles(notes: list[str]) -> list:
    from matplotlib.lines import Line2D

    return [Line2D([], [], ls="none", label=note) for note in notes]


def _frequency_axis(ds: xr.Dataset):
    axes = _axes(ds)
    freq = [(d, k) for d, k in axes if k in _FREQ_KEYS]
    if not freq:
        raise ConfigError("--kind resonance needs a sweep that varies flapping.frequency_ratio "
                          f"or flapping.frequency_hz; this one varies "
                          f"{', '.join(k for _, k in axes)}")
    return freq[0], [(d, k) for d, k in axes if k not in _FREQ_KEYS]


def _curves(ds: xr.Dataset, others):
    """One curve per value of the other varied key (or one curve): ``(groups, colors)``,
    ``groups`` a list of ``(value, sub-Dataset)``."""
    import matplotlib as mpl

    groups = [(None, ds)] if not others else [
        (ds[others[0][0]].values[i], ds.isel({others[0][0]: i}))
        for i in range(ds.sizes[others[0][0]])]
    if len(groups) == 1:
        return groups, ["tab:blue"]
    return groups, mpl.colormaps["viridis"](np.linspace(0.0, 0.85, len(groups)))


def _figure(size=(8.5, 4.8)):
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, layout="constrained")
    return fig, fig.add_subplot()


def _failed_markers(ax, failed_x, handles, label: str) -> None:
    """A row of crosses per curve along the bottom at its failed points ``failed_x`` (pairs
    of x values and colour), and their legend entry (none if no point failed)."""
    if not any(fx.size for fx, _ in failed_x):
        return
    from matplotlib.lines import Line2D

    for k, (fx, color) in enumerate(failed_x):
        for mark in ax.plot(fx, np.full(fx.size, 0.02 + 0.035 * k), "x", color=color, ms=6,
                            mew=1.5, transform=ax.get_xaxis_transform(), clip_on=False,
                            ls="none"):
            mark.set_in_layout(False)  # (its extent is misjudged: a gap above the legend)
    handles.append(Line2D([], [], color="0.3", marker="x", ms=6, mew=1.5, ls="none",
                          label=label))


def _frequency_axes(ax, fdim: str, fkey: str, f1: float, f2: float, ylabel: str) -> list[str]:
    """The frequency plots' axes: f_1 and f_2 marked, the labels, and f_F in Hz on top when
    the sweep varies the frequency ratio (call after the limits are set); returns the notes
    of the modes beyond the axis."""
    ratio = fkey == "flapping.frequency_ratio"
    notes = _mark_modes(ax, f1, f2, ratio, ax.get_xlim()[1])
    ax.set_xlabel(_label(fdim, fkey))
    ax.set_ylabel(ylabel)
    if ratio and math.isfinite(f1):
        top = ax.secondary_xaxis("top", functions=(lambda r: r * f1, lambda f: f / f1))
        top.set_xlabel("$f_F$ [Hz]")
    return notes


@plot_kind("resonance")
def resonance(ds: xr.Dataset, out=None, variable: str = "tip_peak_to_peak") -> Path:
    """An output (``--var``, default the tip's peak-to-peak height after the ramp) against
    f_F/f_1, one curve per value of the other varied key (e.g. the amplitude), the rigid
    wing's dashed where it has one, f_1 and f_2 marked."""
    fig = resonance_figure(ds, variable)
    path = _default(ds, out, "resonance")
    fig.savefig(path, dpi=150)
    return path


def resonance_figure(ds: xr.Dataset, variable: str = "tip_peak_to_peak"):
    """The :func:`resonance` figure (a matplotlib Figure, not saved)."""
    (fdim, fkey), others = _frequency_axis(ds)
    if len(others) > 1:
        raise ConfigError("--kind resonance takes a frequency key and at most one other varied "
                          f"key; this sweep varies {', '.join(k for _, k in _axes(ds))} "
                          "(use --kind map for two keys)")
    var = _variable(ds, variable, "resonance")
    rigid = _RIGID.get(variable)
    f1, f2 = _f1(ds)
    fig, ax = _figure()

    from matplotlib.lines import Line2D

    groups, colors = _curves(ds, others)
    handles = []
    failed_x = []
    for (value, sub), color in zip(groups, colors):
        x = sub[fdim].values.astype(float)
        ok = sub.status.values == "ok"
        y = np.where(ok, sub[variable].values, np.nan)
        ax.plot(x, y, "o-", ms=3.5, lw=1.6, color=color)
        if rigid is not None:  # (frequency-independent)
            ax.plot(x[ok], sub[rigid].values[ok], "--", lw=1.2, color=color, alpha=0.85)
        if value is not None:
            unit = "°" if others[0][1] == "flapping.amplitude_deg" else ""
            name = "$a_F$" if others[0][1] == "flapping.amplitude_deg" else others[0][0]
            handles.append(Line2D([], [], color=color, marker="o", ms=3.5, lw=1.6,
                                  label=f"{name} = {_fmt(value)}{unit}"))
        failed_x.append((x[sub.status.values == "failed"], color))
    handles.append(Line2D([], [], color="k", lw=1.6, marker="o", ms=3.5,
                          label="flexible wing" if rigid is not None else variable))
    if rigid is not None:
        handles.append(Line2D([], [], color="k", lw=1.2, ls="--", label="rigid wing"))
    _failed_markers(ax, failed_x, handles, "failed (diverged)")
    x_all = ds[fdim].values.astype(float)
    ax.set_xlim(0.0, max(x_all.max() * 1.03, x_all.max() + 0.05))
    _headroom(ax, ds[variable].where(ds.status == "ok").values, ds[rigid].values if rigid else None)
    notes = _frequency_axes(ax, fdim, fkey, f1, f2, _axis_label(var))
    handles.extend(_note_handles(notes))
    what = ("frequency response of the tip" if variable == "tip_peak_to_peak"
            else f"{variable} against the frequency")
    fig.suptitle(_title(ds, what), fontsize=10)
    ax.grid(True, alpha=0.3)
    fig.legend(handles=handles, fontsize=8, loc="outside lower center",
               ncols=min(len(handles), 4))
    return fig


def _headroom(ax, *values) -> None:
    """y limits that hold the data (from 0 where it is all >= 0) and keep the top
    :data:`HEADROOM` of the axes free for the mode labels."""
    data = np.concatenate([np.ravel(np.asarray(v, float)) for v in values
                           if v is not None])
    data = data[np.isfinite(data)]
    if not data.size:
        return
    low, high = min(0.0, data.min()), data.max()
    if high <= low:
        high = low + 1.0
    if low < 0:  # a margin below negative values, as matplotlib's own
        low -= 0.05 * (high - low)
    ax.set_ylim(low, low + (high - low) / (1.0 - HEADROOM) * 1.02)


def _edges(values: np.ndarray) -> np.ndarray:
    v = values.astype(float)
    if v.size == 1:
        return np.array([v[0] - 0.5, v[0] + 0.5])
    mid = 0.5 * (v[1:] + v[:-1])
    return np.concatenate([[v[0] - (mid[0] - v[0])], mid, [v[-1] + (v[-1] - mid[-1])]])


@plot_kind("map")
def heat_map(ds: xr.Dataset, out=None, variable: str = "tip_peak_to_peak") -> Path:
    """Heat map of an output (``--var``, default the tip's peak-to-peak height) over a
    two-key sweep (frequency along x when it is one of the keys); failed points crossed,
    pending points blank."""
    axes = _axes(ds)
    if len(axes) != 2:
        raise ConfigError(f"--kind map needs a sweep over two keys; this one varies "
                          f"{', '.join(k for _, k in axes)}"
                          + (" (use --kind resonance)" if len(axes) == 1 else ""))
    if any(k in _FREQ_KEYS for _, k in axes[1:]) and axes[0][1] not in _FREQ_KEYS:
        axes = axes[::-1]
    (xd, xk), (yd, yk) = axes
    var = _variable(ds, variable, "map")
    z = var.where(ds.status == "ok").transpose(yd, xd)
    numeric = [np.issubdtype(ds[d].dtype, np.number) for d in (xd, yd)]
    xs = ds[xd].values if numeric[0] else np.arange(ds.sizes[xd])
    ys = ds[yd].values if numeric[1] else np.arange(ds.sizes[yd])
    fig, ax = _figure((7.5, 5.0))
    mesh = ax.pcolormesh(_edges(np.asarray(xs)), _edges(np.asarray(ys)), z.values,
                         cmap="magma", shading="flat")
    cb = fig.colorbar(mesh, ax=ax)
    cb.set_label(_axis_label(var), fontsize=8.5)
    failed = (ds.status == "failed").transpose(yd, xd).values
    if failed.any():
        jj, ii = np.nonzero(failed)
        ax.plot(np.asarray(xs, float)[ii], np.asarray(ys, float)[jj], "x", color="deepskyblue",
                ms=6, mew=1.5, ls="none")
    if not numeric[0]:
        ax.set_xticks(xs, [str(v) for v in ds[xd].values])
    if not numeric[1]:
        ax.set_yticks(ys, [str(v) for v in ds[yd].values])
    notes = []
    if xk in _FREQ_KEYS:
        f1, f2 = _f1(ds)
        notes = _mark_modes(ax, f1, f2, xk == "flapping.frequency_ratio", ax.get_xlim()[1])
    ax.set_xlabel(_label(xd, xk))
    ax.set_ylabel(_label(yd, yk))
    blank = failed.any() or np.isnan(z.values).any()
    ax.set_title(_title(ds, variable) + ("\n× failed; blank: no value" if blank else "")
                 + "".join(f"\n{n}" for n in notes), fontsize=9)
    path = _default(ds, out, "map")
    fig.savefig(path, dpi=150)
    return path


def _point_config(ds: xr.Dataset, overrides: dict):
    """The validated configuration of the sweep's base with ``overrides`` (config keys)."""
    from ..config import apply_overrides, validate

    definition = json.loads(ds.attrs["sweep_definition"])
    return validate(apply_overrides(definition["base"], overrides), "sweep")


@plot_kind("steady")
def steady_resonance(ds: xr.Dataset, out=None) -> Path:
    """Steady-state tip amplitude (``flexwing sweep --steady-state``) against the flapping
    frequency, one curve per value of the other varied key (e.g. ``damping.ratio``), log
    scale, the simulated points as dots over the linear frequency response of the modal model
    (:func:`flexwing.resonance.linear_tip_response` times the flapping amplitude, lines);
    points that did not settle are hollow, failed points crossed along the bottom."""
    if "steady_tip_amplitude" not in ds:
        raise ConfigError("--kind steady needs a sweep run with --steady-state (this store has "
                          "no steady_tip_amplitude)")
    (fdim, fkey), others = _frequency_axis(ds)
    if len(others) > 1:
        raise ConfigError("--kind steady takes a frequency key and at most one other varied "
                          f"key; this sweep varies {', '.join(k for _, k in _axes(ds))}")
    from matplotlib.lines import Line2D

    from ..modal import first_bending_frequency
    from ..resonance import linear_tip_response

    f1, f2 = _f1(ds)
    ratio = fkey == "flapping.frequency_ratio"
    fig, ax = _figure()
    groups, colors = _curves(ds, others)
    x_all = ds[fdim].values.astype(float)
    fine = np.linspace(x_all.min(), x_all.max(), 400)
    handles, failed_x = [], []
    for (value, sub), color in zip(groups, colors):
        x = sub[fdim].values.astype(float)
        ok = sub.status.values == "ok"
        settled = ok & sub.steady.values.astype(bool)
        y = sub.steady_tip_amplitude.values
        over = {others[0][1]: _plain(value)} if others else {}
        cfg = _point_config(ds, {**over, fkey: float(x[0])})
        wing, damping = cfg.wing_model(), cfg.damping_model()
        hz = fine * first_bending_frequency(wing) if ratio else fine
        linear = np.abs(linear_tip_response(wing, damping, hz)) * cfg.flapping_amplitude()
        ax.plot(fine, linear, "-", lw=1.1, color=color, alpha=0.9, zorder=2)
        ax.plot(x[settled], y[settled], "o", ms=4.5, color=color, zorder=3)
        ax.plot(x[ok & ~settled], y[ok & ~settled], "o", ms=5, mfc="white", color=color,
                zorder=3)
        if value is not None:
            label = (f"$\\zeta$ = {_fmt(value)}" if others[0][1] == "damping.ratio"
                     else f"{others[0][0]} = {_fmt(value)}")
            handles.append(Line2D([], [], color=color, marker="o", ms=4.5, lw=1.1, label=label))
        failed_x.append((x[sub.status.values == "failed"], color))
    handles.append(Line2D([], [], color="k", marker="o", ms=4.5, ls="none",
                          label="steady state (simulated)"))
    handles.append(Line2D([], [], color="k", lw=1.1, label="linear response (modal model)"))
    if not ds.steady.values[ds.status.values == "ok"].all():
        handles.append(Line2D([], [], color="k", marker="o", mfc="white", ms=5, ls="none",
                              label="not steady by --max-cycles"))
    _failed_markers(ax, failed_x, handles, "failed")
    ax.set_yscale("log")
    low, high = ax.get_ylim()
    ax.set_ylim(low, high * (high / low) ** 0.5)  # room for the mode labels above the peak
    span = x_all.max() - x_all.min()
    ax.set_xlim(x_all.min() - 0.02 * span, x_all.max() + 0.02 * span)
    notes = _frequency_axes(ax, fdim, fkey, f1, f2,
                            "steady tip amplitude (half peak-to-peak) [m]")
    handles.extend(_note_handles(notes))
    fig.suptitle(_title(ds, "steady-state frequency response of the tip"), fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    fig.legend(handles=handles, fontsize=8, loc="outside lower center",
               ncols=min(len(handles), 5))
    path = _default(ds, out, "steady")
    fig.savefig(path, dpi=150)
    return path


def _plain(value):
    """A coordinate value as a plain Python scalar (for a config override)."""
    return value.item() if isinstance(value, np.generic) else value
