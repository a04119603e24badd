"""The aerodynamic outputs of a run: time series, the spanwise load, and per-cycle means.

All forces are those of one (half) wing. ``lift`` is the vertical (y) force of the air on the
wing, ``thrust`` its force along the flight direction, ``aerodynamic_power`` the power the
wing delivers to the air (``-f_air . v`` summed over the strips; its integral
``aerodynamic_work`` closes the energy balance: actuator work = change of mechanical energy +
dissipated energy + aerodynamic work). Per flapping cycle (period ``1/f_F``, full cycles
only): the means of lift and thrust, the mean positive actuator power (``max(P, 0)``: an
actuator that cannot recover energy), the mean net actuator power, and the propulsive
efficiency ``mean thrust x U / mean positive actuator power``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..forces.aero import AeroSamples, strip_array, strip_samples

#: Full cycles at the end of a run over which the run's summary means are taken.
SUMMARY_CYCLES = 2


def load_resolution(system, table: dict, t, e, ed, theta, thd, air: AeroSamples) -> float:
    """How well the sampled loads are resolved: the largest difference of ``air.lift`` from
    the lift with the accelerations taken by central differences of the sampled velocities,
    relative to the peak lift (0 for fewer than 3 samples).

    The samples' accelerations are the dense output's (smooth in time, as the motion); the
    differences of the sampled velocities follow them where the samples resolve the motion
    (Model 1 at 1 ms: 1e-2), and not where they are too far apart (10 samples a cycle: 9e-2).
    The integration is not affected."""
    if t.size < 3:
        return 0.0
    acc = np.gradient(ed, t, axis=0, edge_order=2)
    thdd = np.gradient(thd, t, edge_order=2)
    fd = aero_outputs(system, table, t, e, ed, np.ascontiguousarray(acc), theta, thd, thdd)
    inner = slice(2, -2) if t.size > 6 else slice(None)  # one-sided differences at the ends
    peak = float(np.max(np.abs(fd.lift[inner])))
    if not peak > 0:
        return 0.0
    return float(np.max(np.abs(air.lift[inner] - fd.lift[inner])) / peak)


def strip_table(system) -> dict:
    """The strips of ``system``'s wing (:meth:`~flexwing.forces.aero.AeroModel.strip_data`:
    all of them, inner first), for its flapping."""
    prog = system.program
    return system.aero.strip_data(system.wing, prog.max_frequency, prog.max_amplitude or None)


def aero_outputs(system, table: dict, t, e, ed, accs, theta, thd, thdd) -> AeroSamples:
    """:data:`~flexwing.forces.aero.AeroSamples` of a trajectory (full coordinates ``e``,
    ``ed`` and accelerations ``accs`` at the sample times ``t``; ``table``:
    :func:`strip_table`)."""
    rec = system.forces.aero
    sd = table
    inner = ~sd["outer"]
    nt = t.size
    ns = sd["y"].size
    out = AeroSamples(np.empty((nt, ns)), *(np.empty(nt) for _ in range(6)))
    cols = ("width", "chord", "twist", "dyn", "lag_f", "lag_gk")
    inner_strips = strip_array(span=sd["y"][inner], **{c: sd[c][inner] for c in cols})
    strip_samples(t, e, ed, accs, theta, thd, thdd, rec.section, inner_strips, rec.strips,
                  rec.factors, rec.starts, rec.shift, *out)
    return out


@dataclass(frozen=True)
class CycleMeans:
    """Means over full flapping cycles ``[start, start + period)``."""

    start: np.ndarray
    lift: np.ndarray
    thrust: np.ndarray
    actuator_power: np.ndarray
    net_actuator_power: np.ndarray
    propulsive_efficiency: np.ndarray


def _mean(t, y, a, b) -> float:
    """Mean of the samples ``y(t)`` over ``[a, b]`` (trapezoid, linear at the ends)."""
    inside = (t > a) & (t < b)
    tt = np.concatenate([[a], t[inside], [b]])
    yy = np.concatenate([[np.interp(a, t, y)], y[inside], [np.interp(b, t, y)]])
    return float(np.sum(0.5 * (yy[1:] + yy[:-1]) * np.diff(tt)) / (b - a))


def cycle_means(t, lift, thrust, power, period: float, speed: float) -> CycleMeans:
    """:class:`CycleMeans` of every full cycle of ``period`` in the samples."""
    if not period > 0 or not np.isfinite(period):
        n = 0
    else:
        n = int(np.floor((t[-1] - t[0]) / period + 1e-9))
    starts = t[0] + period * np.arange(n)
    rows = []
    for a in starts:
        b = a + period
        pos = _mean(t, np.maximum(power, 0.0), a, b)
        mt = _mean(t, thrust, a, b)
        rows.append((_mean(t, lift, a, b), mt, pos, _mean(t, power, a, b),
                     mt * speed / pos if pos > 0 else np.nan))
    cols = np.array(rows, dtype=float).reshape(n, 5).T
    return CycleMeans(starts, *cols)


def summary(means: CycleMeans) -> dict:
    """``mean_lift``, ``mean_thrust``, ``mean_actuator_power``, ``mean_net_actuator_power``,
    ``propulsive_efficiency`` over the last :data:`SUMMARY_CYCLES` full cycles (NaN when the
    run holds no full cycle)."""
    k = min(SUMMARY_CYCLES, means.start.size)
    if k == 0:
        return dict.fromkeys(("mean_lift", "mean_thrust", "mean_actuator_power",
                              "mean_net_actuator_power", "propulsive_efficiency"), float("nan"))
    sl = slice(-k, None)
    lift, thrust = means.lift[sl].mean(), means.thrust[sl].mean()
    pos, net = means.actuator_power[sl].mean(), means.net_actuator_power[sl].mean()
    speed_thrust = means.propulsive_efficiency[sl] * means.actuator_power[sl]
    return {"mean_lift": float(lift), "mean_thrust": float(thrust),
            "mean_actuator_power": float(pos), "mean_net_actuator_power": float(net),
            "propulsive_efficiency": float(speed_thrust.mean() / pos) if pos > 0
            else float("nan")}


def with_aero(ds, system, table: dict, air: AeroSamples):
    """``ds`` (a :class:`~flexwing.results.Result` or a Dataset) with the aerodynamic
    variables, the ``aero_cycle`` means and the summary in its
    attributes (``aero_mean_lift``, ...); ``table``: :func:`strip_table`."""
    t = ds.time.values
    dt = np.diff(t)
    work = np.concatenate([[0.0], np.cumsum(0.5 * (air.power[1:] + air.power[:-1]) * dt)])
    prog = system.program
    period = 1.0 / prog.max_frequency if prog.max_frequency > 0 else np.inf
    means = cycle_means(t, air.lift, air.thrust, ds.joint_power.values, period,
                        system.aero.forward_speed)
    sd = table
    ts = ("time",)
    out = ds.assign(
        lift=(ts, air.lift, {"units": "N", "long_name": "vertical (y) force of the air on the wing"}),
        thrust=(ts, air.thrust, {"units": "N", "long_name": "force of the air along the flight direction"}),
        side_force=(ts, air.side_force, {"units": "N", "long_name": "spanwise (x) in-plane force of the air"}),
        aerodynamic_power=(ts, air.power, {"units": "W", "long_name": "power the wing delivers to the air"}),
        aerodynamic_work=(ts, work, {"units": "J", "long_name": "cumulative work on the air (trapezoid)"}),
        aero_inner_moment=(ts, air.inner_moment, {"units": "N m", "long_name": "moment of the air on the inner wing about O"}),
        separated_fraction=(ts, air.separated, {"long_name": "fraction of the span in separated flow"}),
        normal_load=(("time", "strip"), air.normal_load, {"units": "N/m", "long_name": "in-plane normal load per unit span"}),
        cycle_mean_lift=("aero_cycle", means.lift, {"units": "N"}),
        cycle_mean_thrust=("aero_cycle", means.thrust, {"units": "N"}),
        cycle_mean_actuator_power=("aero_cycle", means.actuator_power, {"units": "W", "long_name": "mean positive actuator power"}),
        cycle_mean_net_actuator_power=("aero_cycle", means.net_actuator_power, {"units": "W"}),
        cycle_propulsive_efficiency=("aero_cycle", means.propulsive_efficiency, {"long_name": "mean thrust x U / mean positive actuator power (NaN: no positive actuator power in the cycle)"}),
    )
    out = out.assign_coords(
        strip=("strip", sd["y"], {"units": "m", "long_name": "strip midpoint, distance from O"}),
        strip_chord=("strip", sd["chord"], {"units": "m"}),
        aero_cycle_start=("aero_cycle", means.start, {"units": "s"}),
    )
    out.attrs.update({k: v for k, v in system.aero.attrs().items()})
    out.attrs["aero_load_resolution"] = load_resolution(
        system, table, t, ds.e.values, ds.e_dot.values, ds.theta.values, ds.theta_dot.values, air)
    out.attrs.update({f"aero_{k}": v for k, v in summary(means).items()})
    return out
