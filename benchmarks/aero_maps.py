"""Design maps of the strip aerodynamics (issue 10) and the paper's assumption checked.

**Maps.** The paper's Model 1 wing (the preset: L_i = 0.55 m, L_o = 1.25 m, EI = 57.36 N m^2,
n_e = 5, SHF of amplitude 25 deg with the smooth start over 1 s) with the strip model: chord
0.3 m (no taper, aspect ratio 12), a uniform incidence of 5 deg (``twist_root_deg =
twist_tip_deg = 5``), dynamic twist 10 deg at the tip leading the flapping by 90 deg (nose down
in the downstroke), 40 strips, the other ``[aero]`` settings at their defaults. For each
f_F/f1 in RATIOS and U in SPEEDS: the mean lift, mean thrust (of one wing), mean positive
actuator power and propulsive efficiency over the last 2 full cycles of a run of ramp + 5
cycles, for the flexible wing and for the rigid one: the straight wing of the paper's Eqs.
1-2 flapped by the same theta(t), its strip loads evaluated on the prescribed motion
(:func:`rigid_wing`; nothing integrated, so no stiff numerics), its actuator torque
J_O theta_ddot - M_air.

**The assumption.** Model 1 and Model R as the presets run them, with flat plates of chord
0.1 and 0.3 m (no twist, 40 strips), at U in CHECK_SPEEDS, against the same run without air:

* ``M_air``: the moment about O of the air's in-plane loads on the whole wing (inner wing:
  ``aero_inner_moment``; outer wing: sum of w P (r x n) over its strips, r and n of the
  deformed beam); ``M_air,A``: the outer wing's part about the joint A;
* ``tau_0``: the actuator torque about O of the run without air (``joint_torque``: what the
  wing's inertia and elasticity take); ``M_A,0``: the clamping moment at A without air
  (``joint_moment``: what bends the outer wing);
* ratios ``max|M_air| / max|tau_0|`` and ``max|M_air,A| / max|M_A,0|`` (peaks after the
  ramp for Model 1, over the whole run for Model R);
* the tip amplitude with and without air: Model 1 the peak-to-peak tip height after the ramp
  and the peak elastic deflection ``max|y_T - y_T,rigid|`` after the ramp; Model R the peak
  tip height over the run and the peak-to-peak of the free vibration in its last second.

Prints Markdown tables; writes docs/figures/aero_maps.png, aero_assumption.png and
aero_cycle.png (``flexwing plot --kind aero`` of the map's point f_F/f1 = 0.2, U = 8 m/s).

    python benchmarks/aero_maps.py [--part maps|assumption|pitch|all] [--quick]

``--part pitch``: the section model's pitch terms (the dynamic twist) against Theodorsen and
Garrick about the leading edge (exits 1 beyond 1e-4).

(``--quick``: 2 x 2 points, figures to /tmp; not the documented numbers.)
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from pathlib import Path

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import numpy as np  # noqa: E402

import flexwing as fw  # noqa: E402
from flexwing import analysis as an  # noqa: E402
from flexwing.simulation import prepare  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
FIGURES = ROOT / "docs" / "figures"

RATIOS = (0.1, 0.2, 0.3, 0.4, 0.5, 0.6)
SPEEDS = (2.0, 4.0, 6.0, 8.0, 10.0)
CHECK_SPEEDS = (0.0, 2.0, 4.0, 6.0, 8.0, 10.0)
CHORD = 0.3
CHECK_CHORDS = (0.1, 0.3)
MAP_AERO = ["aero.model=strip", f"aero.chord={CHORD}", "aero.twist_root_deg=5",
            "aero.twist_tip_deg=5", "aero.dynamic_twist_tip_deg=10",
            "aero.dynamic_twist_phase_deg=90", "aero.strips=40"]
CHECK_AERO = ["aero.model=strip", "aero.strips=40"]
RAMP_END = 1.0


# --- maps ---------------------------------------------------------------------------------


def rigid_wing(config, dt: float = 1e-3) -> dict:
    """The rigid flapping wing (Eqs. 1-2 of the paper: straight at theta(t)) under the same
    strip model, without integrating anything: the strips' loads from the prescribed
    positions, velocities and accelerations (``e = A cos(theta) + B sin(theta)``), the
    actuator torque ``J_O theta_ddot - M_air`` (J_O of the beam about O, the inner wing
    massless as in the presets), and the same per-cycle means as a run
    (:mod:`flexwing.aero.outputs`). Returns the summary, the samples and ``M_air``."""
    from flexwing.aero.outputs import aero_outputs, cycle_means, strip_table, summary

    prep = prepare(config)
    system, wing = prep.system, prep.system.wing
    t = np.arange(0.0, prep.t_end + 0.5 * dt, dt)
    th, thd, thdd = system.program(t)
    a, b = wing.straight(0.0), wing.straight(0.5 * math.pi)
    c, s = np.cos(th)[:, None], np.sin(th)[:, None]
    e = a * c + b * s
    ed = thd[:, None] * (b * c - a * s)
    acc = thdd[:, None] * (b * c - a * s) - (thd**2)[:, None] * e
    air = aero_outputs(system, strip_table(system), t, e, ed, acc, th, thd, thdd)
    rho_a = float(config.material.density * config.section.area)
    li, lo = wing.inner_length, wing.outer_length
    j_o = rho_a * ((li + lo) ** 3 - li**3) / 3 + float(config.wing.inner_inertia)
    span = li + lo
    m_air = air.inner_moment + _outer_moment_rigid(system, air, th, span)
    torque = j_o * thdd - m_air
    f = system.program.max_frequency
    means = cycle_means(t, air.lift, air.thrust, torque * thd, 1.0 / f,
                        system.aero.forward_speed)
    return dict(summary=summary(means), t=t, air=air, m_air=m_air, theta_dot=thd,
                theta_ddot=thdd, j_o=j_o)


def _outer_moment_rigid(system, air, theta, span) -> np.ndarray:
    """The outer strips' moment about O on the straight wing: sum w P s (n is normal to r)."""
    st = system.forces.aero.strips
    return air.normal_load[:, -st.size:] @ (st["width"] * st["span"])


def map_point(ratio: float, speed: float, f1: float, stiff: bool) -> dict:
    f = ratio * f1
    t_end = RAMP_END + 5.0 / f
    sets = MAP_AERO + [f"aero.forward_speed={speed}", f"simulation.t_end={t_end}",
                       f"flapping.frequency_hz={f}"]
    t0 = time.perf_counter()
    if stiff:
        r = rigid_wing(fw.load_config("model-1", sets))
        a = {f"aero_{k}": v for k, v in r["summary"].items()}
        return dict(ratio=ratio, speed=speed, stiff=True, lift=a["aero_mean_lift"],
                    thrust=a["aero_mean_thrust"], power=a["aero_mean_actuator_power"],
                    net_power=a["aero_mean_net_actuator_power"],
                    efficiency=a["aero_propulsive_efficiency"], tip_ptp=math.nan,
                    rigid_ptp=math.nan, separated=float(np.mean(r["air"].separated[
                        r["t"] >= r["t"][-1] - 2.0 / f])), wall=time.perf_counter() - t0)
    ds = fw.simulate("model-1", overrides=sets)
    a = ds.attrs
    return dict(ratio=ratio, speed=speed, stiff=stiff, lift=float(a["aero_mean_lift"]),
                thrust=float(a["aero_mean_thrust"]),
                power=float(a["aero_mean_actuator_power"]),
                net_power=float(a["aero_mean_net_actuator_power"]),
                efficiency=float(a["aero_propulsive_efficiency"]),
                tip_ptp=an.tip_peak_to_peak(ds), rigid_ptp=an.rigid_tip_peak_to_peak(ds),
                separated=float(ds.separated_fraction.values[
                    ds.time.values >= float(ds.time[-1]) - 2.0 / f].mean()),
                wall=time.perf_counter() - t0)


def run_maps(ratios, speeds, figure: Path, cycle_figure: Path) -> list[dict]:
    f1 = prepare(fw.load_config("model-1")).f1
    rows = []
    for stiff in (False, True):
        for ratio in ratios:
            for speed in speeds:
                r = map_point(ratio, speed, f1, stiff)
                rows.append(r)
                print(f"  {'rigid' if stiff else 'flexible':8s} f_F/f1 = {ratio:.2f} U = "
                      f"{speed:4.1f}: L = {r['lift']:8.3f} N, T = {r['thrust']:8.3f} N, "
                      f"P = {r['power']:8.2f} W, eta = {r['efficiency']:6.3f} "
                      f"({r['wall']:.1f} s)", file=sys.stderr, flush=True)
    print(f"\nModel 1 wing, chord {CHORD} m, incidence 5 deg, dynamic twist 10 deg at the tip "
          f"(lead 90 deg); f1 = {f1:.4f} Hz; one wing; last 2 full cycles of ramp + 5 cycles\n")
    print("| f_F/f1 | U [m/s] | mean lift [N] flexible / rigid | mean thrust [N] flexible / "
          "rigid | mean positive actuator power [W] flexible / rigid | mean net actuator power "
          "[W] flexible / rigid | propulsive efficiency flexible / rigid | tip peak-to-peak [m] "
          "flexible / rigid | separated span flexible / rigid |")
    print("|---|---|---|---|---|---|---|---|---|")
    flex = {(r["ratio"], r["speed"]): r for r in rows if not r["stiff"]}
    stf = {(r["ratio"], r["speed"]): r for r in rows if r["stiff"]}
    for key in sorted(flex):
        a, b = flex[key], stf[key]
        print(f"| {key[0]:.1f} | {key[1]:.0f} | {a['lift']:.2f} / {b['lift']:.2f} | "
              f"{a['thrust']:.2f} / {b['thrust']:.2f} | {a['power']:.1f} / {b['power']:.1f} | "
              f"{a['net_power']:.1f} / {b['net_power']:.1f} | "
              f"{a['efficiency']:.3f} / {b['efficiency']:.3f} | {a['tip_ptp']:.3f} / "
              f"{a['rigid_ptp']:.3f} | {100 * a['separated']:.0f} / {100 * b['separated']:.0f} % |")
    _maps_figure(flex, stf, ratios, speeds, f1, figure)
    # cross-check of the rigid path: a stiff outer wing (E x 1e3, f1 x 31.6) integrated
    f = 0.2 * f1
    sets = MAP_AERO + ["aero.forward_speed=8", f"simulation.t_end={RAMP_END + 5.0 / f}",
                       f"flapping.frequency_hz={f}", "material.youngs_modulus=7.17e13"]
    st = fw.simulate("model-1", overrides=sets).attrs
    rg = rigid_wing(fw.load_config("model-1", sets[:-1]))["summary"]
    print("\ncross-check, f_F/f1 = 0.2, U = 8 m/s: stiff outer wing (E x 1e3, integrated) / "
          "rigid wing (prescribed): " + ", ".join(
              f"{k} {float(st['aero_' + k]):.4g} / {rg[k]:.4g}"
              for k in ("mean_lift", "mean_thrust", "mean_actuator_power",
                        "propulsive_efficiency")))
    # the example of flexwing plot --kind aero
    from flexwing.plots.run import plot_aero

    f = 0.2 * f1
    ds = fw.simulate("model-1", overrides=MAP_AERO + ["aero.forward_speed=8",
                                                     f"simulation.t_end={RAMP_END + 5.0 / f}"])
    print(f"wrote {plot_aero(ds, cycle_figure)}")
    return rows


def _maps_figure(flex, stf, ratios, speeds, f1, out: Path) -> None:
    """The four maps on a 2 x 2 grid, one legend under them: drawn to be read at the width of
    a documentation page (about 700 px), where the figure is shown at half its pixels."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    from flexwing.plots.run import STYLE

    colors = plt.get_cmap("viridis")(np.linspace(0.0, 0.85, len(speeds)))
    style = {**STYLE, "font.size": 12, "axes.titlesize": 12.5, "axes.labelsize": 12,
             "legend.fontsize": 11.5, "xtick.labelsize": 11, "ytick.labelsize": 11}
    with plt.rc_context(style):
        fig, axes = plt.subplots(2, 2, figsize=(8.5, 7.6), sharex=True)
        for name, ax, label in (("lift", axes[0, 0], "mean lift [N]"),
                                ("thrust", axes[0, 1], "mean thrust [N]"),
                                ("power", axes[1, 0], "mean positive actuator power [W]"),
                                ("efficiency", axes[1, 1], "propulsive efficiency")):
            for u, c in zip(speeds, colors):
                ax.plot(ratios, [flex[(r, u)][name] for r in ratios], color=c, lw=2.0,
                        marker="o", ms=5)
                ax.plot(ratios, [stf[(r, u)][name] for r in ratios], color=c, lw=1.3,
                        ls=(0, (4, 2.5)), marker="s", ms=4.5, mfc="white")
            if name != "power":  # drawn on a log scale
                ax.axhline(0.0, color="0.5", lw=0.6)
            ax.set_title(label)
            ax.set_xticks(ratios)
        for ax in axes[1]:
            ax.set_xlabel(r"$f_F/f_1$")
        axes[1, 0].set_yscale("log")
        power_ticks = [t for t in (1, 2, 5, 10, 20, 50, 100, 200, 500, 1000, 2000)
                       if min(r["power"] for r in (*flex.values(), *stf.values())) / 1.5 <= t
                       <= 1.5 * max(r["power"] for r in (*flex.values(), *stf.values()))]
        axes[1, 0].set_yticks(power_ticks, [f"{t:g}" for t in power_ticks])
        axes[1, 0].minorticks_off()
        speed_handles = [Line2D([], [], color=c, lw=2.0, label=f"U = {u:g} m/s")
                         for u, c in zip(speeds, colors)]
        style_handles = [Line2D([], [], color="0.3", lw=2.0, marker="o", ms=5, label="flexible"),
                         Line2D([], [], color="0.3", lw=1.3, ls=(0, (4, 2.5)), marker="s",
                                ms=4.5, mfc="white", label="rigid (Eqs. 1-2)")]
        fig.suptitle(f"Model 1 wing ($f_1$ = {f1:.3f} Hz) in air, 25° flapping: chord {CHORD} m, "
                     "incidence 5°,\ndynamic twist 10° at the tip (lead 90°); one wing, means "
                     "over the last 2 cycles", fontsize=12.5)
        fig.tight_layout(rect=(0.0, 0.085, 1.0, 1.0))
        fig.legend(handles=speed_handles, loc="lower center", ncol=len(speeds), frameon=False,
                   bbox_to_anchor=(0.5, 0.035), columnspacing=1.2, handlelength=1.8)
        fig.legend(handles=style_handles, loc="lower center", ncol=2, frameon=False,
                   bbox_to_anchor=(0.5, 0.0), columnspacing=2.0, handlelength=2.6)
        out.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(out, bbox_inches="tight")
        plt.close(fig)
    print(f"wrote {out}")


# --- the assumption ------------------------------------------------------------------------


def air_moments(system, ds) -> tuple[np.ndarray, np.ndarray]:
    """``(M_air about O of the whole wing, M_air about A of the outer wing)`` [N m] from the
    Dataset's strip loads and the deformed beam (positive counter-clockwise, with theta)."""
    st = system.forces.aero.strips
    n_out = st.size
    p = ds.normal_load.values[:, -n_out:]  # (time, outer strips)
    e = ds.e.values
    mo = np.zeros(e.shape[0])
    ma = np.zeros(e.shape[0])
    xa = ds.x.sel(point="A").values
    ya = ds.y.sel(point="A").values
    for i in range(n_out):
        o = 4 * int(st['elem'][i])
        idx = o + 2 * np.arange(4)
        rx = e[:, idx] @ st['sh'][i]
        ry = e[:, idx + 1] @ st['sh'][i]
        tx = e[:, idx] @ st['dsh'][i]
        ty = e[:, idx + 1] @ st['dsh'][i]
        ell = np.hypot(tx, ty)
        nx, ny = -ty / ell, tx / ell
        f = st['width'][i] * p[:, i]
        mo += f * (rx * ny - ry * nx)
        ma += f * ((rx - xa) * ny - (ry - ya) * nx)
    return mo + ds.aero_inner_moment.values, ma


def _peak(ds, values, after_ramp: bool) -> float:
    t = ds.time.values
    sel = t >= float(ds.attrs["ramp_end"]) if after_ramp else np.ones(t.size, bool)
    return float(np.abs(values[sel]).max())


def check_model(model: str, speeds, chord: float) -> list[dict]:
    after = model == "model-1"
    plain = fw.simulate(model)
    tau0 = _peak(plain, plain.joint_torque.values, after)
    ma0 = _peak(plain, plain.joint_moment.values, after)

    def amplitudes(ds):
        if after:
            w = an.after_ramp(ds)
            return (an.tip_peak_to_peak(ds),
                    float(np.abs(w.y.sel(point="T") - w.rigid_y.sel(point="T")).max()))
        y = ds.y.sel(point="T").values
        last = y[ds.time.values >= float(ds.time[-1]) - 1.0]
        return float(np.abs(y).max()), float(last.max() - last.min())

    a0 = amplitudes(plain)
    rows = []
    for u in speeds:
        config = fw.load_config(model, CHECK_AERO + [f"aero.forward_speed={u}",
                                                     f"aero.chord={chord}"])
        ds = fw.simulate(config)
        system = prepare(config).system
        mo, ma = air_moments(system, ds)
        amp = amplitudes(ds)
        rows.append(dict(model=model, chord=chord, speed=u, ratio_o=_peak(ds, mo, after) / tau0,
                         ratio_a=_peak(ds, ma, after) / ma0,
                         m_air=_peak(ds, mo, after), tau0=tau0,
                         tau=_peak(ds, ds.joint_torque.values, after),
                         amp1=amp[0], amp2=amp[1], amp1_0=a0[0], amp2_0=a0[1],
                         separated=float(ds.separated_fraction.mean())))
        r = rows[-1]
        print(f"  {model} c = {chord} U = {u:4.1f}: M_air/tau0 = {r['ratio_o']:.3f}, at A "
              f"{r['ratio_a']:.3f}, amplitudes {amp[0]:.4f} {amp[1]:.4f} (without air "
              f"{a0[0]:.4f} {a0[1]:.4f})", file=sys.stderr, flush=True)
    return rows


def hover_check() -> float:
    """At U = 0 the flow is separated everywhere: on the rigid, untwisted wing the air's
    moment about O is, in closed form, M(t) = -[1/2 rho C_dcf c L^4/4 |w| w + 1/2 pi/4 rho
    c^2 L^3/3 w_dot] (cross-flow drag and half the apparent mass, w = theta_dot). Returns
    the largest difference over the run relative to the peak (the strips' midpoint rule)."""
    config = fw.load_config("model-1", CHECK_AERO + ["aero.forward_speed=0",
                                                     f"aero.chord={CHORD}", "aero.strips=200"])
    r = rigid_wing(config)
    am = config.aero
    span = float(config.wing.inner_length + config.wing.outer_length)
    rho, cd = am.air_density, am.cross_flow_drag_coefficient
    w, wd = r["theta_dot"], r["theta_ddot"]
    ref = -(0.5 * rho * cd * CHORD * span**4 / 4 * np.abs(w) * w
            + 0.5 * math.pi / 4 * rho * CHORD**2 * span**3 / 3 * wd)
    err = float(np.abs(r["m_air"] - ref).max() / np.abs(ref).max())
    print(f"\nhover check (rigid Model 1 wing, U = 0, chord {CHORD} m, 200 strips): peak "
          f"M_air {np.abs(r['m_air']).max():.4f} N m, closed form {np.abs(ref).max():.4f} N m, "
          f"largest difference {err:.2e} of the peak")
    amp = float(config.flapping.amplitude_deg) * math.pi / 180
    om = 2 * math.pi * prepare(config).system.program.max_frequency
    print(f"the rigid wing's inertial torque J_O a_F omega_F^2 = {r['j_o']:.4f} kg m^2 x "
          f"{amp:.4f} x ({om:.4f} 1/s)^2 = {r['j_o'] * amp * om**2:.3f} N m")
    return err


def run_assumption(speeds, figure: Path, chords=CHECK_CHORDS) -> list[dict]:
    rows = []
    for model in ("model-1", "model-R"):
        for chord in chords:
            rows += check_model(model, speeds, chord)
    err = hover_check()
    print("\nFlat plates (no twist), the presets as `flexwing run` runs them; ratios of peak "
          "moments (Model 1: after the ramp; Model R: the whole run)\n")
    print("| model | chord [m] | U [m/s] | peak M_air about O [N m] | peak tau_0 [N m] | "
          "M_air / tau_0 | M_air,A / M_A,0 | peak actuator torque with air / without | "
          "amplitude 1 with / without air [m] | amplitude 2 with / without air [m] | "
          "separated span (mean) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['model']} | {r['chord']:g} | {r['speed']:.0f} | {r['m_air']:.3f} | {r['tau0']:.3f} | "
              f"{r['ratio_o']:.3f} | {r['ratio_a']:.3f} | {r['tau'] / r['tau0']:.3f} | "
              f"{r['amp1']:.4f} / {r['amp1_0']:.4f} ({100 * (r['amp1'] / r['amp1_0'] - 1):+.1f} %) | "
              f"{r['amp2']:.4f} / {r['amp2_0']:.4f} ({100 * (r['amp2'] / r['amp2_0'] - 1):+.1f} %) | "
              f"{100 * r['separated']:.0f} % |")
    print("\namplitude 1: Model 1 the tip's peak-to-peak height after the ramp, Model R the peak "
          "|y_T| of the run; amplitude 2: Model 1 the peak elastic deflection |y_T - y_T,rigid| "
          "after the ramp, Model R the tip's peak-to-peak in the last second (free vibration)")
    _assumption_figure([r for r in rows if r["chord"] == CHORD], figure)
    if err > 1e-3:
        print(f"hover check FAILED: {err:.2e} > 1e-3", file=sys.stderr)
        raise SystemExit(1)
    return rows


def _assumption_figure(rows, out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from flexwing.plots.run import STYLE

    with plt.rc_context(STYLE):
        fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
        for model, c in (("model-1", "#1f77b4"), ("model-R", "#d62728")):
            rs = [r for r in rows if r["model"] == model]
            u = [r["speed"] for r in rs]
            axes[0].plot(u, [r["ratio_o"] for r in rs], color=c, marker="o",
                         label=f"{model}: about O, / actuator torque without air")
            axes[0].plot(u, [r["ratio_a"] for r in rs], color=c, marker="s", ls=(0, (4, 3)),
                         mfc="white", label=f"{model}: outer wing about A, / moment at A")
            axes[1].plot(u, [100 * (r["amp1"] / r["amp1_0"] - 1) for r in rs], color=c,
                         marker="o", label=f"{model}: " + ("tip peak-to-peak" if model ==
                                                           "model-1" else "peak tip height"))
            axes[1].plot(u, [100 * (r["amp2"] / r["amp2_0"] - 1) for r in rs], color=c,
                         marker="s", ls=(0, (4, 3)), mfc="white",
                         label=f"{model}: " + ("peak elastic deflection" if model == "model-1"
                                               else "free vibration, last second"))
        axes[0].axhline(1.0, color="0.4", lw=0.8, ls=":")
        axes[0].set_yscale("log")
        axes[0].set_xlabel("forward speed U [m/s]")
        axes[0].set_ylabel("peak air moment / peak structural moment")
        axes[0].legend(fontsize=8)
        axes[1].axhline(0.0, color="0.4", lw=0.8)
        axes[1].set_xlabel("forward speed U [m/s]")
        axes[1].set_ylabel("change with the air on [%]")
        axes[1].legend(fontsize=8)
        fig.suptitle(f"The paper's assumption: flat plate of chord {CHORD} m on Models 1 and R")
        fig.tight_layout()
        out.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(out, bbox_inches="tight")
        plt.close(fig)
    print(f"wrote {out}")


def pitch_check() -> float:
    """flexwing's section model (:func:`flexwing.aero.strip.section`, 2D: the exact C(k), no
    aspect-ratio factor, eta_s = 1, no friction, no stall) in small harmonic pitch about the
    leading edge, alone and with plunge, against Theodorsen's lift and Garrick's mean thrust
    (:func:`flexwing.aero.theory.harmonic_loads`, pivot -1). Prints and returns the largest
    relative difference."""
    from flexwing.aero import theory as th
    from flexwing.aero.strip import SectionConstants, section

    rho, u, c = 1.225, 10.0, 0.3
    sc = SectionConstants(rho, u, 0.0, 1.0, 0.0, 1.98, math.radians(89.0), 1.0, 0.0)
    q = 0.5 * rho * u * u * c
    worst = 0.0
    print("\n| k | h0/c | pitch amplitude [rad] | lift amplitude and phase: rel. difference | "
          "mean thrust: flexwing / Garrick - 1 |")
    print("|---|---|---|---|---|")
    for k in (0.1, 0.5, 1.0):
        cc = th.theodorsen(k)
        w = 2.0 * k * u / c
        t = np.linspace(0.0, 2.0 * math.pi / w, 800, endpoint=False)
        e = np.exp(1j * w * t)
        for h0c, a0 in ((0.0, 1e-3), (1e-3, 1e-3j)):
            hd, hdd = np.real(1j * w * h0c * c * e), np.real(-w * w * h0c * c * e)
            th_, thd, thdd = (np.real(a0 * e), np.real(1j * w * a0 * e),
                              np.real(-w * w * a0 * e))
            out = np.array([section(sc, c, cc.real, cc.imag / k, a, b, b, x, y, z, 0.0)
                            for a, b, x, y, z in zip(hd, hdd, th_, thd, thdd)])
            lift = 2.0 * np.mean(out[:, 3] * np.conj(e)) / q
            ref = th.harmonic_loads(k, h0c, a0, pivot=-1.0)
            dl = abs(lift / ref.lift - 1.0)
            dt = out[:, 4].mean() / q / ref.thrust - 1.0
            worst = max(worst, dl, abs(dt))
            print(f"| {k:g} | {h0c:g} | {a0} | {dl:.1e} | {dt:+.1e} |")
    print(f"largest difference {worst:.1e}")
    return worst


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--part", choices=("maps", "assumption", "pitch", "all"), default="all")
    ap.add_argument("--quick", action="store_true", help="2 x 2 points, figures to /tmp")
    args = ap.parse_args(argv)
    where = Path("/tmp") if args.quick else FIGURES
    t0 = time.perf_counter()
    if args.part in ("maps", "all"):
        run_maps((0.2, 0.4) if args.quick else RATIOS, (4.0, 8.0) if args.quick else SPEEDS,
                 where / "aero_maps.png", where / "aero_cycle.png")
    if args.part in ("assumption", "all"):
        run_assumption((0.0, 8.0) if args.quick else CHECK_SPEEDS,
                       where / "aero_assumption.png", (CHORD,) if args.quick else CHECK_CHORDS)
    if args.part in ("pitch", "all") and pitch_check() > 1e-4:
        print("pitch check FAILED", file=sys.stderr)
        return 1
    print(f"\n({time.perf_counter() - t0:.0f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
