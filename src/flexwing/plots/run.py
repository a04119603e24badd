"""Figures of a single run: plot kinds ``timeseries``, ``phase``, ``xy``, ``energy`` and
``aero`` (the aerodynamic loads).

The ``draw_*`` helpers draw one panel on a given matplotlib Axes; the paper's figures
(:mod:`flexwing.reproduce`) and the plot kinds are both built from them, so a point has the
same colour in every figure (:data:`POINT_COLORS`).
"""

from __future__ import annotations

import tomllib
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402

from .. import analysis as an  # noqa: E402
from ..ancf.family import ANCF_CABLE_2D  # noqa: E402
from . import plot_kind  # noqa: E402

POINT_NAMES = ("A", "Q1", "Q2", "Q3", "Q4", "T")
#: One colour per point of interest, used in every figure (A is red as in the paper).
POINT_COLORS = {
    "A": "#d62728",
    "Q1": "#ff7f0e",
    "Q2": "#bcbd22",
    "Q3": "#2ca02c",
    "Q4": "#1f77b4",
    "T": "#9467bd",
}
WING_COLOR = "black"  # the deflected (flexible) wing in snapshots
RIGID_COLOR = "0.55"  # the equivalent rigid wing
RAMP_COLOR = "#fde9a9"  # shading of the smooth start
STYLE = {
    "font.size": 10,
    "axes.titlesize": 10.5,
    "axes.labelsize": 10,
    "legend.fontsize": 9,
    "xtick.labelsize": 9,
    "ytick.labelsize": 9,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "figure.dpi": 100,
    "savefig.dpi": 150,
    "svg.fonttype": "none",
}

LABEL_T = r"normalised time $\tilde t = f_F\,t$"
LABEL_Y = r"normalised height $\tilde y$"
LABEL_V = r"normalised vertical velocity $\dot{\tilde y}$"


# --- small helpers -------------------------------------------------------------------------


def model_label(ds: xr.Dataset) -> str:
    """A short title: the model name, and the force model / mesh if not the paper's."""
    label = str(ds.attrs.get("model", "run"))
    notes = []
    if ds.attrs.get("elastic", "paper") != "paper":
        notes.append(f"elastic = {ds.attrs['elastic']}")
    notes.append(f"$n_e$ = {element_count(ds)}")
    return f"{label} ({', '.join(notes)})"


def element_count(ds: xr.Dataset) -> int:
    return ANCF_CABLE_2D.nodes(ds.sizes["coordinate"]) - 1


def flapping_settings(ds: xr.Dataset) -> dict:
    """The ``[flapping]`` table of the run's configuration (empty if not recorded)."""
    try:
        return tomllib.loads(ds.attrs["config_toml"]).get("flapping", {})
    except (KeyError, tomllib.TOMLDecodeError):
        return {}


def ramp_interval(ds: xr.Dataset) -> tuple[float, float] | None:
    """(start, end) of the smooth start [s], or None for HF."""
    fl = flapping_settings(ds)
    end = float(ds.attrs.get("ramp_end", 0.0))
    if fl.get("strategy") == "HF" or end <= 0:
        return None
    return max(float(fl.get("ramp_start", 0.0)), 0.0), end


def stop_interval(ds: xr.Dataset) -> tuple[float, float] | None:
    """(start, end) of the smooth stop of RF [s], or None."""
    fl = flapping_settings(ds)
    if fl.get("strategy") != "RF":
        return None
    return float(fl["stop_start"]), float(fl["stop_end"])


def wing_shape(ds: xr.Dataset, index: int, samples_per_element: int = 12) -> tuple[np.ndarray, np.ndarray]:
    """(x, y) along the deflected outer wing at time index ``index`` (shape functions, Eq. 4)."""
    from ..ancf.element import shape_functions

    e = np.asarray(ds.e.isel(time=index).values)
    ne = element_count(ds)
    length = float(ds.attrs["outer_length"]) / ne
    xi = np.linspace(0.0, 1.0, samples_per_element + 1)
    s = np.array([shape_functions(float(v), length) for v in xi])  # (k, 4)
    xs, ys = [], []
    for j in range(ne):
        q = e[ANCF_CABLE_2D.element(j)]  # x, y, x', y' of nodes j and j+1
        cx = q[[0, 2, 4, 6]]
        cy = q[[1, 3, 5, 7]]
        first = 0 if j == 0 else 1
        xs.append((s @ cx)[first:])
        ys.append((s @ cy)[first:])
    return np.concatenate(xs), np.concatenate(ys)


def steady(ds: xr.Dataset) -> xr.Dataset:
    """The samples after the ramp, or the whole run if it ends before the ramp does."""
    w = an.after_ramp(ds)
    return w if w.sizes["time"] >= 2 else ds


def point_handles(points=POINT_NAMES) -> list:
    return [Line2D([], [], color=POINT_COLORS[p], lw=2, label=p) for p in points]


def _save(fig, out: str | Path) -> Path:
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, bbox_inches="tight")
    plt.close(fig)
    return out


def _default_out(ds: xr.Dataset, kind: str, out) -> Path:
    if out:
        return Path(out)
    return Path(f"{ds.attrs.get('model', 'run')}-{kind}.png")


def shade_ramp(ax, ds: xr.Dataset, normalised: bool = True, label: bool = True) -> None:
    """Shade the smooth start and, for RF, the smooth stop."""
    f = float(ds.attrs["flapping_frequency_hz"]) if normalised else 1.0
    r = ramp_interval(ds)
    if r is not None:
        ax.axvspan(r[0] * f, r[1] * f, color=RAMP_COLOR, alpha=0.8, lw=0, zorder=0,
                   label="smooth start $s(t)$" if label else None)
    s = stop_interval(ds)
    if s is not None:
        ax.axvspan(s[0] * f, s[1] * f, facecolor="none", hatch="//", edgecolor="0.8", lw=0,
                   zorder=0, label="smooth stop $1-s(t)$" if label else None)


# --- panels -----------------------------------------------------------------------------------


def draw_timeseries(ax, ds: xr.Dataset, variable: str = "y", points=POINT_NAMES) -> None:
    """Normalised height (``y``) or vertical velocity (``vy``) of the points against t~."""
    n = an.normalise(ds)
    t = n.t_norm.values
    shade_ramp(ax, ds)
    for p in points:
        ax.plot(t, n[variable].sel(point=p).values, color=POINT_COLORS[p], lw=1.1, label=p)
    ax.set_xlabel(LABEL_T)
    ax.set_ylabel(LABEL_Y if variable == "y" else LABEL_V)
    ax.set_xlim(t[0], t[-1])


def draw_phase(ax, ds: xr.Dataset, points=POINT_NAMES, poincare: bool = True) -> None:
    """Phase portrait (y~, ydot~) after the ramp; rigid-wing orbits dashed; Poincare points."""
    n = an.normalise(ds)
    n.attrs.update(ds.attrs)
    w = steady(n)
    # the rigid orbit repeats every cycle: draw one (the last), so that the dashes stay visible
    t_last = float(w.time[-1]) if w.sizes["time"] else 0.0
    periodic = float(ds.attrs.get("flapping_stops", 1e300)) > t_last
    r = w.sel(time=w.time >= t_last - an.flapping_period(ds) - 1e-9) if periodic else w
    for p in points:
        c = POINT_COLORS[p]
        ax.plot(r.rigid_y.sel(point=p), r.rigid_vy.sel(point=p), color=c, lw=1.2, ls=(0, (4, 3)),
                alpha=0.9)
        ax.plot(w.y.sel(point=p), w.vy.sel(point=p), color=c, lw=1.1)
    if poincare:
        sec = an.poincare(n)
        for p in points:
            ax.plot(sec.y.sel(point=p), sec.vy.sel(point=p), ls="none", marker="o", ms=5.5,
                    mfc=POINT_COLORS[p], mec="black", mew=0.8, zorder=5)
    ax.set_xlabel(LABEL_Y)
    ax.set_ylabel(LABEL_V)


def phase_legend_handles(points=POINT_NAMES) -> list:
    return point_handles(points) + [
        Line2D([], [], color="0.3", lw=1.2, ls=(0, (4, 3)), label="rigid wing (Eqs. 1-2)"),
        Line2D([], [], ls="none", marker="o", ms=5.5, mfc="white", mec="black",
               label=r"Poincaré section, $t = k/f_F$"),
    ]


def snapshot_indices(ds: xr.Dataset) -> tuple[int, int]:
    """Time indices (after the ramp) where the tip is highest and lowest."""
    w = steady(ds)
    offset = ds.sizes["time"] - w.sizes["time"]
    yt = w.y.sel(point="T").values
    return offset + int(np.argmax(yt)), offset + int(np.argmin(yt))


def draw_xy(ax, ds: xr.Dataset, points=POINT_NAMES, snapshots: bool = True) -> None:
    """Paths of the points in the xy plane after the ramp, and the wing at the two snapshots
    where the tip is highest and lowest against the equivalent rigid wing at the same times."""
    w = steady(ds)
    for p in points:
        ax.plot(w.x.sel(point=p), w.y.sel(point=p), color=POINT_COLORS[p], lw=1.0)
    if snapshots:
        for k, idx in enumerate(snapshot_indices(ds)):
            snap = ds.isel(time=idx)
            xa, ya = float(snap.x.sel(point="A")), float(snap.y.sel(point="A"))
            xs, ys = wing_shape(ds, idx)
            ax.plot([0.0, float(snap.rigid_x.sel(point="T"))], [0.0, float(snap.rigid_y.sel(point="T"))],
                    color=RIGID_COLOR, lw=2.2, zorder=3, solid_capstyle="round")
            ax.plot([0.0, xa], [0.0, ya], color=WING_COLOR, lw=2.4, zorder=4)
            ax.plot(xs, ys, color=WING_COLOR, lw=1.6, zorder=4)
            for p in points:
                ax.plot(float(snap.x.sel(point=p)), float(snap.y.sel(point=p)), "o", ms=5,
                        mfc=POINT_COLORS[p], mec="black", mew=0.7, zorder=6)
            ax.annotate(f"t = {float(snap.time):.2f} s", (float(snap.x.sel(point='T')),
                        float(snap.y.sel(point='T'))), textcoords="offset points",
                        xytext=(-8, 7 if k == 0 else -15), ha="right", fontsize=8.5,
                        bbox={"fc": "white", "ec": "none", "alpha": 0.8, "pad": 1.0}, zorder=7)
    ax.plot(0, 0, marker="o", color="black", ms=4, zorder=6)
    ax.annotate("O", (0, 0), textcoords="offset points", xytext=(-4, -3), ha="right", fontsize=9)
    frame_xy(ax, w.x.values, w.y.values, w.rigid_x.values, w.rigid_y.values)


def frame_xy(ax, x, y, rx, ry) -> None:
    """Equal-aspect xy axes that hold O, the flexible and the rigid wing, with labels."""
    xs_all = np.concatenate([[0.0], np.ravel(x), np.ravel(rx)])
    ys_all = np.concatenate([[0.0], np.ravel(y), np.ravel(ry)])
    pad = 0.06 * max(np.ptp(xs_all), np.ptp(ys_all))
    ax.set_xlim(min(xs_all.min(), 0.0) - pad, xs_all.max() + pad)
    ax.set_ylim(ys_all.min() - pad, ys_all.max() + pad)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")


def xy_legend_handles(points=POINT_NAMES) -> list:
    return point_handles(points) + [
        Line2D([], [], color=WING_COLOR, lw=1.8, label="flexible wing, tip highest / lowest"),
        Line2D([], [], color=RIGID_COLOR, lw=2.2, label="rigid wing at the same instants"),
    ]


def draw_energy(ax, ds: xr.Dataset, components: bool = True, label: str | None = None,
                color: str = "black", ramp: bool = True) -> None:
    """Mechanical energy (Eq. 11) against time [s]; kinetic and strain parts thin."""
    t = ds.time.values
    if ramp:
        shade_ramp(ax, ds, normalised=False)
    ax.plot(t, ds.energy.values, color=color, lw=1.5, label=label or "mechanical energy $E$")
    if components:
        ax.plot(t, ds.kinetic_energy.values, color="#17becf", lw=0.8, label="kinetic")
        ax.plot(t, ds.strain_energy.values, color="#e377c2", lw=0.8, label="strain")
    stop = float(ds.attrs.get("flapping_stops", 1e300))
    if stop < t[-1]:
        ax.axvline(stop, color="0.3", ls=":", lw=1.2, label=f"flapping stops ({stop:g} s)")
    ax.set_xlabel("time t [s]")
    ax.set_ylabel("energy [J]")
    ax.set_xlim(t[0], t[-1])


# --- plot kinds ----------------------------------------------------------------------------


@plot_kind("timeseries")
def plot_timeseries(ds: xr.Dataset, out=None) -> Path:
    """Normalised height and vertical velocity of A, Q1..Q4, T against normalised time."""
    with plt.rc_context(STYLE):
        fig, axes = plt.subplots(2, 1, figsize=(8, 6.4), sharex=True)
        draw_timeseries(axes[0], ds, "y")
        draw_timeseries(axes[1], ds, "vy")
        axes[0].set_xlabel("")
        axes[0].set_title(model_label(ds))
        axes[0].legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
        fig.tight_layout()
        return _save(fig, _default_out(ds, "timeseries", out))


@plot_kind("phase")
def plot_phase(ds: xr.Dataset, out=None) -> Path:
    """Phase portrait after the ramp with rigid-wing orbits and Poincare points."""
    with plt.rc_context(STYLE):
        fig, ax = plt.subplots(figsize=(7.6, 5.4))
        draw_phase(ax, ds)
        ax.set_title(model_label(ds) + ", after the ramp")
        ax.legend(handles=phase_legend_handles(), loc="upper left", bbox_to_anchor=(1.01, 1.0),
                  frameon=False)
        fig.tight_layout()
        return _save(fig, _default_out(ds, "phase", out))


@plot_kind("xy")
def plot_xy(ds: xr.Dataset, out=None) -> Path:
    """Paths of the points in the xy plane, and the wing when the tip is highest and lowest."""
    with plt.rc_context(STYLE):
        fig, ax = plt.subplots(figsize=(7.6, 5.6))
        draw_xy(ax, ds)
        ax.set_title(model_label(ds) + ", after the ramp")
        ax.legend(handles=xy_legend_handles(), loc="upper left", bbox_to_anchor=(1.01, 1.0),
                  frameon=False)
        fig.tight_layout()
        return _save(fig, _default_out(ds, "xy", out))


@plot_kind("energy")
def plot_energy(ds: xr.Dataset, out=None) -> Path:
    """Mechanical energy (kinetic + strain) against time."""
    with plt.rc_context(STYLE):
        fig, ax = plt.subplots(figsize=(7.6, 4.4))
        draw_energy(ax, ds)
        ax.set_title(model_label(ds))
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
        fig.tight_layout()
        return _save(fig, _default_out(ds, "energy", out))


# --- aerodynamics (plot kind ``aero``) -----------------------------------------------------

AERO_PHASES = (0.0, 0.25, 0.5, 0.75)  # t/T of the spanwise load curves


def _require_aero(ds: xr.Dataset) -> None:
    if "normal_load" not in ds or "lift" not in ds:
        from ..config import ConfigError

        raise ConfigError(f"--kind aero: {ds.attrs.get('model', 'this run')} has no aerodynamic "
                          "loads (run it with --set aero.model=strip)")


def aero_cycle_window(ds: xr.Dataset) -> tuple[float, float, bool]:
    """``(start, end, full)`` of the last full flapping cycle [s]: cycles counted from the
    run's first sample as in the per-cycle means (``aero_cycle``), ending before the
    flapping stops (RF); the whole run (``full`` false) if it holds no full cycle."""
    t = ds.time.values
    f = float(ds.attrs.get("flapping_frequency_hz", 0.0))
    period = 1.0 / f if f > 0 else np.inf  # a table program has no period: the whole run
    last = min(float(t[-1]), float(ds.attrs.get("flapping_stops", 1e300)))
    n = int(np.floor((last - t[0]) / period + 1e-9)) if np.isfinite(period) else 0
    if n < 1:
        return float(t[0]), float(t[-1]), False
    end = float(t[0]) + n * period
    return end - period, end, True


def draw_aero_forces(ax, ds: xr.Dataset, window: tuple[float, float]) -> None:
    """Lift and thrust over ``window`` against t/T (from the window's start), their means
    dashed, the downstroke (theta decreasing) shaded."""
    a, b = window
    w = ds.sel(time=(ds.time >= a - 1e-9) & (ds.time <= b + 1e-9))
    t = w.time.values
    phase = (t - a) / (b - a)
    down = w.theta_dot.values < 0
    ax.fill_between(phase, 0, 1, where=down, transform=ax.get_xaxis_transform(), color="0.93",
                    lw=0, zorder=0, label="downstroke")
    for var, color, name in (("lift", "#1f77b4", "lift"), ("thrust", "#d62728", "thrust")):
        y = w[var].values
        mean = float(np.trapezoid(y, t) / (t[-1] - t[0])) if t.size > 1 else float(y[0])
        ax.plot(phase, y, color=color, lw=1.5, label=name)
        ax.axhline(mean, color=color, lw=1.0, ls=(0, (4, 3)), label=f"mean {name} {mean:.3g} N")
    ax.axhline(0.0, color="0.5", lw=0.6)
    ax.set_xlim(phase[0], phase[-1])
    ax.set_xlabel(r"phase of the cycle $(t - t_0)/T$")
    ax.set_ylabel("force of the air on one wing [N]")


def draw_aero_load(ax, ds: xr.Dataset, window: tuple[float, float], phases=AERO_PHASES) -> None:
    """The spanwise normal load at the phases ``phases`` (t/T) of ``window``; the joint A
    dotted."""
    a, b = window
    t = ds.time.values
    colors = plt.get_cmap("viridis")(np.linspace(0.0, 0.85, len(phases)))
    for ph, c in zip(phases, colors):
        k = int(np.argmin(np.abs(t - (a + ph * (b - a)))))
        ax.plot(ds.strip.values, ds.normal_load.isel(time=k).values, color=c, lw=1.4,
                marker=".", ms=3, label=f"t/T = {ph:g}")
    ax.axhline(0.0, color="0.5", lw=0.6)
    ax.axvline(float(ds.attrs["inner_length"]), color="0.3", ls=":", lw=1.0, label="joint A")
    ax.set_xlabel("span position s (from O along the wing) [m]")
    ax.set_ylabel("normal load per unit span [N/m]")


def draw_aero_map(ax, ds: xr.Dataset, window: tuple[float, float]):
    """Colour map of the normal load over span and phase of ``window``; returns the mesh."""
    a, b = window
    w = ds.sel(time=(ds.time >= a - 1e-9) & (ds.time <= b + 1e-9))
    phase = (w.time.values - a) / (b - a)
    q = w.normal_load.values
    lim = float(np.abs(q).max()) or 1.0
    mesh = ax.pcolormesh(ds.strip.values, phase, q, cmap="RdBu_r", vmin=-lim, vmax=lim,
                         shading="nearest", rasterized=True)
    ax.axvline(float(ds.attrs["inner_length"]), color="0.2", ls=":", lw=1.0)
    ax.set_xlabel("span position s [m]")
    ax.set_ylabel(r"phase $(t - t_0)/T$")
    ax.grid(False)
    return mesh


def _aero_title(ds: xr.Dataset, window: tuple[float, float], full: bool) -> str:
    u = ds.attrs.get("aero_forward_speed")
    c = ds.attrs.get("aero_chord")
    head = model_label(ds)
    bits = [f"U = {float(u):g} m/s" if u is not None else "", f"chord {float(c):g} m" if c else ""]
    what = (f"last full cycle, t = {window[0]:.3g} .. {window[1]:.3g} s" if full else
            f"the whole run, t = {window[0]:.3g} .. {window[1]:.3g} s (no full cycle)")
    return f"{head}, {', '.join(b for b in bits if b)}: {what}"


@plot_kind("aero")
def plot_aero(ds: xr.Dataset, out=None) -> Path:
    """Lift and thrust of one wing over the last full flapping cycle, and the spanwise
    normal load (at four phases, and as a colour map over span and phase)."""
    _require_aero(ds)
    a, b, full = aero_cycle_window(ds)
    with plt.rc_context(STYLE):
        fig = plt.figure(figsize=(10, 7.6))
        grid = fig.add_gridspec(2, 2, height_ratios=(1.0, 1.1))
        ax0 = fig.add_subplot(grid[0, :])
        draw_aero_forces(ax0, ds, (a, b))
        ax0.set_title(_aero_title(ds, (a, b), full))
        ax0.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
        ax1 = fig.add_subplot(grid[1, 0])
        draw_aero_load(ax1, ds, (a, b))
        ax1.set_title("spanwise normal load (in the flapping plane)")
        ax1.legend(loc="best", fontsize=8)
        ax2 = fig.add_subplot(grid[1, 1])
        mesh = draw_aero_map(ax2, ds, (a, b))
        ax2.set_title("normal load over span and phase")
        fig.colorbar(mesh, ax=ax2, label="[N/m]")
        if not full:  # t/T stands for the fraction of the run
            ax0.set_xlabel(r"fraction of the run $(t - t_0)/(t_1 - t_0)$")
            ax2.set_ylabel(r"fraction of the run")
            for line in ax1.get_lines():
                if line.get_label().startswith("t/T"):
                    line.set_label(line.get_label().replace("t/T", "fraction"))
            ax1.legend(loc="best", fontsize=8)
        fig.tight_layout()
        return _save(fig, _default_out(ds, "aero", out))


__all__ = [
    "POINT_COLORS",
    "aero_cycle_window",
    "draw_aero_forces",
    "draw_aero_load",
    "draw_aero_map",
    "draw_energy",
    "draw_phase",
    "draw_timeseries",
    "draw_xy",
    "model_label",
    "phase_legend_handles",
    "plot_aero",
    "plot_energy",
    "plot_phase",
    "plot_timeseries",
    "plot_xy",
    "point_handles",
    "snapshot_indices",
    "wing_shape",
    "xy_legend_handles",
]
