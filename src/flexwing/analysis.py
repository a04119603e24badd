"""Post-processing of a run Dataset: normalisation, Poincare sections, per-run metrics.

Everything here is a small pure function of a result Dataset (see :mod:`flexwing.results`).

Conventions
-----------
* Normalisation, Eqs. 36-37 with the errata of docs/findings.md (omega_F = 2 pi f_F, t~ = f_F t):
  ``y~ = y / ((L_i + L_o) sin a_F)``, ``ydot~ = ydot / ((L_i + L_o) omega_F a_F cos a_F)`` and
  ``t~ = f_F t`` (one unit of normalised time is one flapping cycle).
* "After the ramp" means the samples with ``time >= ds.attrs["ramp_end"]`` (the end of the
  smooth start s(t); 0 for HF).
* "Whole cycles" is the longest window ``[t0, t0 + N T_F]`` with ``t0`` the end of the ramp,
  ``T_F = 1 / f_F``, that lies inside the run and, for a program that stops (RF), before the
  flapping stops. Metrics that need whole cycles return ``nan`` when not even one fits, and
  for a program without a flapping frequency (a table: ``flapping_frequency_hz = 0``), for
  which the period, the normalisation and the Poincare sections raise a ``ValueError``.
* :func:`phase_lag` is in degrees, wrapped into (-90, 270] so that both "in phase" (0) and
  "out of phase" (180) sit well away from the wrap.
"""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

__all__ = [
    "after_ramp",
    "cycle_window",
    "energy_drift",
    "flapping_period",
    "fundamental",
    "max_tip_height",
    "mean_power",
    "normalise",
    "normalised_time",
    "peak_energy",
    "peak_torque",
    "phase_lag",
    "poincare",
    "rigid_max_tip_height",
    "rigid_tip_peak_to_peak",
    "tip_peak_to_peak",
    "tip_summary",
    "velocity_scale",
    "whole_cycles",
    "work_per_cycle",
    "y_scale",
]


# --- scales and normalisation (Eqs. 36-37) --------------------------------------------------


def _span(ds: xr.Dataset) -> float:
    return float(ds.attrs["inner_length"]) + float(ds.attrs["outer_length"])


def _frequency(ds: xr.Dataset) -> float:
    """f_F [Hz]; a ValueError where the program has none (a table: flapping_frequency_hz = 0)."""
    f = float(ds.attrs["flapping_frequency_hz"])
    if not f > 0:
        raise ValueError(
            f"this run's flapping program has no flapping frequency (flapping_frequency_hz = "
            f"{f:g}: a table, or a composed program without a harmonic): the flapping period, "
            "normalised time and Poincare sections are not defined"
        )
    return f


def _amplitude(ds: xr.Dataset) -> float:
    a = float(ds.attrs["flapping_amplitude_rad"])
    if not a > 0:
        raise ValueError(
            f"this run's flapping program has no flapping amplitude (flapping_amplitude_rad = "
            f"{a:g}: a table, or no harmonic amplitude given as an angle): the normalised "
            "heights and velocities (Eqs. 36-37) are not defined"
        )
    return a


def y_scale(ds: xr.Dataset) -> float:
    """(L_i + L_o) sin a_F [m]: the rigid tip's height amplitude (Eq. 36)."""
    return _span(ds) * math.sin(_amplitude(ds))


def velocity_scale(ds: xr.Dataset) -> float:
    """(L_i + L_o) omega_F a_F cos a_F [m/s] (Eq. 37)."""
    a = _amplitude(ds)
    omega = 2 * math.pi * _frequency(ds)
    return _span(ds) * omega * a * math.cos(a)


def flapping_period(ds: xr.Dataset) -> float:
    """T_F = 1 / f_F [s]; a ValueError for a program without a frequency (a table)."""
    return 1.0 / _frequency(ds)


def normalised_time(ds: xr.Dataset) -> xr.DataArray:
    """t~ = f_F t (erratum 2)."""
    return ds.time * _frequency(ds)


def normalise(ds: xr.Dataset) -> xr.Dataset:
    """A Dataset with the normalised quantities of Eqs. 36-37.

    Variables ``y``, ``vy`` (flexible wing) and ``rigid_y``, ``rigid_vy`` (rigid wing, Eqs. 1-2),
    all ``(time, point)`` and dimensionless, and the coordinate ``t_norm`` = f_F t.
    """
    ys, vs = y_scale(ds), velocity_scale(ds)
    out = xr.Dataset(
        {
            "y": ds.y / ys,
            "vy": ds.vy / vs,
            "rigid_y": ds.rigid_y / ys,
            "rigid_vy": ds.rigid_vy / vs,
        },
        coords={"t_norm": ("time", normalised_time(ds).values)},
        attrs={"y_scale_m": ys, "velocity_scale_m_s": vs},
    )
    for v in out.data_vars:
        out[v].attrs = {"units": "1"}
    return out


# --- windows ---------------------------------------------------------------------------------


def _ramp_end(ds: xr.Dataset) -> float:
    return max(float(ds.attrs.get("ramp_end", 0.0)), float(ds.time[0]))


def _stops(ds: xr.Dataset) -> float:
    return float(ds.attrs.get("flapping_stops", 1e300))


def after_ramp(ds: xr.Dataset) -> xr.Dataset:
    """The samples with time >= the end of the ramp."""
    return ds.sel(time=ds.time >= _ramp_end(ds) - 1e-12)


def cycle_window(ds: xr.Dataset) -> tuple[float, float, int]:
    """``(t0, t1, n)``: the whole-cycles window after the ramp (see the module docstring)."""
    t0 = _ramp_end(ds)
    if not float(ds.attrs["flapping_frequency_hz"]) > 0:
        return t0, t0, 0  # no flapping period (a table): no whole cycle
    t_last = min(float(ds.time[-1]), _stops(ds))
    period = flapping_period(ds)
    n = int(math.floor((t_last - t0) / period + 1e-9)) if t_last > t0 else 0
    return t0, t0 + n * period, n


def whole_cycles(ds: xr.Dataset) -> xr.Dataset:
    """The samples inside the whole-cycles window (empty if no whole cycle fits)."""
    t0, t1, n = cycle_window(ds)
    if n == 0:
        return ds.isel(time=slice(0, 0))
    eps = 1e-9 * max(1.0, t1)
    return ds.sel(time=(ds.time >= t0 - eps) & (ds.time <= t1 + eps))


def _integral(t: np.ndarray, f: np.ndarray) -> float:
    return float(np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(t)))


# --- per-run metrics (kept stable: used by the sweeps) -----------------------------------------


def tip_peak_to_peak(ds: xr.Dataset) -> float:
    """Peak-to-peak height of the tip T after the ramp [m]."""
    y = after_ramp(ds).y.sel(point="T").values
    return float(y.max() - y.min()) if y.size else math.nan


def max_tip_height(ds: xr.Dataset) -> float:
    """Maximum height y of the tip T after the ramp [m]."""
    y = after_ramp(ds).y.sel(point="T").values
    return float(y.max()) if y.size else math.nan


def rigid_tip_peak_to_peak(ds: xr.Dataset) -> float:
    """Peak-to-peak height of the rigid wing's tip (Eq. 1) after the ramp [m]."""
    y = after_ramp(ds).rigid_y.sel(point="T").values
    return float(y.max() - y.min()) if y.size else math.nan


def rigid_max_tip_height(ds: xr.Dataset) -> float:
    """Maximum height of the rigid wing's tip (Eq. 1) after the ramp [m]."""
    y = after_ramp(ds).rigid_y.sel(point="T").values
    return float(y.max()) if y.size else math.nan


def peak_torque(ds: xr.Dataset) -> float:
    """Maximum |actuator torque about O| after the ramp [N m]."""
    q = after_ramp(ds).joint_torque.values
    return float(np.abs(q).max()) if q.size else math.nan


def mean_power(ds: xr.Dataset) -> float:
    """Time-averaged actuator power over the whole cycles after the ramp [W]."""
    w = whole_cycles(ds)
    if w.sizes["time"] < 2:
        return math.nan
    t = w.time.values
    return _integral(t, w.joint_power.values) / (t[-1] - t[0])


def work_per_cycle(ds: xr.Dataset) -> float:
    """Actuator work per flapping cycle, averaged over the whole cycles after the ramp [J]."""
    t0, t1, n = cycle_window(ds)
    w = whole_cycles(ds)
    if n == 0 or w.sizes["time"] < 2:
        return math.nan
    return _integral(w.time.values, w.joint_power.values) / n


def peak_energy(ds: xr.Dataset) -> float:
    """Maximum mechanical energy (Eq. 11) after the ramp [J]."""
    e = after_ramp(ds).energy.values
    return float(e.max()) if e.size else math.nan


def fundamental(ds: xr.Dataset, point: str = "T", variable: str = "y") -> complex:
    """Complex amplitude c of ``variable`` at ``point`` at f_F over the whole cycles.

    ``variable(t) ~ Re(c exp(i omega_F t))`` + other harmonics; ``nan`` if no whole cycle fits.
    """
    w = whole_cycles(ds)
    if w.sizes["time"] < 3:
        return complex(math.nan, math.nan)
    t = w.time.values
    f = w[variable].sel(point=point).values
    omega = 2 * math.pi * float(ds.attrs["flapping_frequency_hz"])
    kernel = np.exp(-1j * omega * t)
    g = f * kernel
    c = np.sum(0.5 * (g[1:] + g[:-1]) * np.diff(t))
    return complex(2 * c / (t[-1] - t[0]))


def phase_lag(ds: xr.Dataset, point: str = "T", reference: str = "A") -> float:
    """Phase lag of ``point`` behind ``reference`` [deg], from the fundamental (f_F) Fourier
    component of their heights y over the whole cycles after the ramp.

    Wrapped into (-90, 270]: about 0 in phase, about 180 out of phase; ``nan`` if no whole
    cycle fits or a signal has no component at f_F.
    """
    cp = fundamental(ds, point)
    cr = fundamental(ds, reference)
    if not (np.isfinite(cp) and np.isfinite(cr)) or abs(cp) == 0 or abs(cr) == 0:
        return math.nan
    lag = math.degrees(np.angle(cr) - np.angle(cp))
    lag = (lag + 90.0) % 360.0 - 90.0
    if lag <= -90.0:
        lag += 360.0
    return float(lag) + 0.0  # no -0.0


# --- summaries -------------------------------------------------------------------------------


def poincare(ds: xr.Dataset, variables: tuple[str, ...] = ("y", "vy", "rigid_y", "rigid_vy")) -> xr.Dataset:
    """Poincare section: the state at the multiples of the flapping period t_k = k T_F that lie
    at or after the end of the ramp (linear interpolation between output samples).

    Returns a Dataset over a new ``section`` dimension (coordinate ``time`` of each section,
    and ``k``), with the requested ``(section, point)`` variables.
    """
    period = flapping_period(ds)
    t0 = _ramp_end(ds)
    t_last = float(ds.time[-1])
    k0 = int(math.ceil(t0 / period - 1e-9))
    k1 = int(math.floor(t_last / period + 1e-9))
    ks = np.arange(k0, k1 + 1)
    ts = np.clip(ks * period, float(ds.time[0]), t_last)
    if ks.size == 0:  # the run ends before the first section
        sub = ds[list(variables)].isel(time=slice(0, 0))
    else:
        sub = ds[list(variables)].interp(time=ts)
    sub = sub.rename({"time": "section"}).assign_coords(
        section=np.arange(ks.size), time=("section", ts), k=("section", ks)
    )
    return sub


def tip_summary(ds: xr.Dataset) -> dict:
    """Tip maxima (flexible and rigid) after the ramp and the relative increase."""
    flex, rigid = max_tip_height(ds), rigid_max_tip_height(ds)
    return {
        "max_tip_height_m": flex,
        "rigid_max_tip_height_m": rigid,
        "increase_percent": 100.0 * (flex / rigid - 1.0) if rigid else math.nan,
        "tip_peak_to_peak_m": tip_peak_to_peak(ds),
        "rigid_tip_peak_to_peak_m": rigid_tip_peak_to_peak(ds),
        "time_of_max_s": float(after_ramp(ds).y.sel(point="T").idxmax("time")),
    }


def energy_drift(ds: xr.Dataset) -> dict:
    """Mechanical energy once the flapping has stopped, and its drift afterwards.

    ``energy_at_stop_J`` is the energy at the first sample at or after the stop,
    ``relative_drift`` = (E_end - E_stop) / E_stop, ``relative_spread`` = (max - min) / E_stop
    over the free motion. All ``nan`` if the program never stops within the run.
    """
    stop = _stops(ds)
    free = ds.sel(time=ds.time >= stop - 1e-12) if stop < float(ds.time[-1]) else None
    if free is None or free.sizes["time"] < 2:
        nan = math.nan
        return {"flapping_stops_s": stop if stop < 1e299 else None, "energy_at_stop_J": nan,
                "energy_end_J": nan, "relative_drift": nan, "relative_spread": nan,
                "free_seconds": 0.0}
    e = free.energy.values
    e0 = float(e[0])
    return {
        "flapping_stops_s": stop,
        "energy_at_stop_J": e0,
        "energy_end_J": float(e[-1]),
        "relative_drift": float((e[-1] - e0) / e0),
        "relative_spread": float((e.max() - e.min()) / e0),
        "free_seconds": float(free.time[-1] - free.time[0]),
    }
