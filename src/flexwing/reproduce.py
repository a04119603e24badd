"""Reproduce the paper's Results section: ``flexwing reproduce``.

Runs the preset models (Table 2) for one or both stiffness variants (PAPER_NOTES finding 3),
draws Figs. 3-6, and writes ``summary.json``, ``comparison.md`` and a self-contained
``report.html`` that puts every headline number next to the value the paper printed.

A run that diverges is never drawn as if it were a result: it is recorded with the time and
the reason it stopped, rerun up to just before that time (so its energy can be shown up to
the point where it fails), and the figures use a clearly labelled alternative that stays
bounded (the conservative ``exact`` force model on the same mesh, or n_e = 12).
"""

from __future__ import annotations

import base64
import datetime as _dt
import html
import json
import math
import os
import platform
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np
import xarray as xr

from . import __version__
from . import analysis as an
from .config import load_config
from .integrate import SimulationError

MODELS = ("0", "1", "2", "R", "3")
VARIANTS = ("published", "printed")
VARIANT_TEXT = {
    "published": "published stiffness, I = 8.0e-10 m^4 (EI = 57.36 N m^2)",
    "printed": "Table 1 as printed, I = 5.12e-10 m^4 (EI = 36.71 N m^2)",
}
#: Bounded alternatives for a run whose faithful version diverges (key, overrides, label).
ALTERNATIVES = (
    ("exact", ["simulation.elastic=exact"], "exact (conservative) force model, same mesh"),
    ("ne12", ["mesh.elements=12"], "paper's force model (Eqs. 13-16) with n_e = 12"),
)
SHORT_LABEL = {"exact": "exact force model, same mesh", "ne12": "paper's force model, n_e = 12"}
#: Extra settings of the faithful runs that do not change the model: Model 0's impulsive start
#: excites modes up to ~730 Hz (an axial mode), so it is sampled every 0.25 ms (no aliasing).
OUTPUT_SETTINGS = {"0": ["simulation.output_interval=0.00025"]}
#: The numbers printed in the paper (Section 4).
PAPER = {
    "f1": 5.222, "f2": 32.728, "f3": 91.650,
    "tip1": 0.804, "tip2": 1.163, "rigid": 0.760,
    "inc1": 5.69, "inc2": 52.88, "inc12": 44.65,
}
PAPER_TEXT = {"tip1": "0.804 m", "tip2": "1.163 m", "rigid": "0.760 m", "inc1": "5.69 %",
              "inc2": "52.88 %", "inc12": "44.65 %"}
FREQ_ELEMENTS = 12  # the paper's modal analysis uses n_e = 12 (finding 3)


def preset_name(model: str, variant: str) -> str:
    return f"model-{model}" + ("-printed" if variant == "printed" else "")


def parse_models(text: str | list | tuple) -> list[str]:
    """``'0,1,R'`` -> ``['0', '1', 'R']`` (validated, order of Table 2 kept)."""
    items = text.split(",") if isinstance(text, str) else list(text)
    chosen = []
    for item in items:
        m = str(item).strip().upper()
        if not m:
            continue
        if m.startswith("MODEL-"):
            m = m[6:]
        if m not in MODELS:
            raise ValueError(f"--models: {item!r} is not a model; allowed: {', '.join(MODELS)}")
        chosen.append(m)
    if not chosen:
        raise ValueError(f"--models: no model given; allowed: {', '.join(MODELS)}")
    return [m for m in MODELS if m in chosen]


def parse_variant(variant: str) -> list[str]:
    if variant == "both":
        return list(VARIANTS)
    if variant not in VARIANTS:
        raise ValueError(f"--variant {variant!r}: allowed: published, printed, both")
    return [variant]


# --- runs -------------------------------------------------------------------------------------


@dataclass
class Run:
    """One simulation: what was asked, and either a Dataset or the divergence."""

    variant: str
    model: str
    preset: str
    key: str  # "faithful" or an ALTERNATIVES key
    overrides: list[str]
    label: str
    ds: xr.Dataset | None = None
    error: SimulationError | None = None
    seconds: float = 0.0
    partial: xr.Dataset | None = None  # a diverged run, rerun to just before it stopped

    @property
    def ok(self) -> bool:
        return self.ds is not None

    @property
    def tag(self) -> str:
        return self.preset if self.key == "faithful" else f"{self.preset}+{self.key}"

    def divergence_text(self) -> str:
        if self.error is None:
            return ""
        return f"diverged at t = {self.error.time:.3f} s ({self.error.reason})"


@dataclass
class ModelRuns:
    faithful: Run
    alternatives: list[Run] = field(default_factory=list)

    @property
    def figure_run(self) -> Run | None:
        """The faithful run, or the first bounded alternative when it diverged."""
        if self.faithful.ok:
            return self.faithful
        return next((r for r in self.alternatives if r.ok), None)


def _execute(model, variant, key, overrides, label, common) -> Run:
    from .simulate import simulate

    preset = preset_name(model, variant)
    run = Run(variant, model, preset, key, list(overrides), label)
    t0 = time.perf_counter()
    try:
        run.ds = simulate(preset, overrides=list(common) + list(overrides))
    except SimulationError as exc:
        run.error = exc
    run.seconds = time.perf_counter() - t0
    return run


def _partial(run: Run, common) -> xr.Dataset | None:
    """Rerun a diverged run up to shortly before the time it stopped."""
    from .simulate import simulate

    cfg = load_config(run.preset, list(common) + run.overrides)
    dt = cfg.simulation.output_interval
    t_end = math.floor((run.error.time - 3 * dt) / dt) * dt
    if t_end <= 2 * dt:
        return None
    try:
        return simulate(run.preset, overrides=list(common) + run.overrides + [f"simulation.t_end={t_end!r}"])
    except SimulationError:
        return None


def run_models(models, variants, common=(), log: Callable[[str], None] = print) -> dict:
    """``{(variant, model): ModelRuns}``; Model R also gets the bounded alternatives."""
    out = {}
    for variant in variants:
        for model in models:
            extra = OUTPUT_SETTINGS.get(model, [])
            faithful = _execute(model, variant, "faithful", extra, "as specified in Table 2", common)
            runs = ModelRuns(faithful)
            log(_run_line(faithful))
            if not faithful.ok:
                faithful.partial = _partial(faithful, common)
            if not faithful.ok or model == "R":
                for key, ov, label in ALTERNATIVES:
                    alt = _execute(model, variant, key, extra + ov, label, common)
                    runs.alternatives.append(alt)
                    log(_run_line(alt))
            out[(variant, model)] = runs
    return out


def _run_line(run: Run) -> str:
    head = f"  {run.tag:<26} {run.seconds:6.2f} s  "
    if not run.ok:
        return head + "STOPPED: " + run.divergence_text()
    return head + f"tip max {an.max_tip_height(run.ds):.4f} m"


def run_metrics(ds: xr.Dataset) -> dict:
    """The numbers of one run that the report and summary.json use."""
    tip = an.tip_summary(ds)
    lags = {p: an.phase_lag(ds, p, "A") for p in ("Q1", "Q2", "Q3", "Q4", "T")}
    return {
        **tip,
        "peak_torque_N_m": an.peak_torque(ds),
        "mean_power_W": an.mean_power(ds),
        "work_per_cycle_J": an.work_per_cycle(ds),
        "peak_energy_J": an.peak_energy(ds),
        "phase_lag_behind_A_deg": lags,
        "energy_after_stop": an.energy_drift(ds),
        "max_constraint_residual_m": float(ds.constraint_residual.max()),
        "f1_hz": float(ds.attrs["f1_hz"]),
        "flapping_frequency_hz": float(ds.attrs["flapping_frequency_hz"]),
        "t_end_s": float(ds.attrs["t_end"]),
        "elements": ds.sizes["coordinate"] // 4 - 1,
        "elastic": ds.attrs.get("elastic"),
        "integrator": integrator_text(ds),
        "steps": int(ds.attrs.get("stats_steps", 0)),
        "wall_seconds": float(ds.attrs.get("wall_seconds", math.nan)),
    }


def integrator_text(ds: xr.Dataset) -> str:
    a = ds.attrs
    name = a.get("integrator_integrator", "?")
    parts = [f"{k[len('integrator_'):]} = {a[k]:g}" for k in ("integrator_rtol", "integrator_atol", "integrator_dt")
             if k in a and isinstance(a[k], (int, float, np.floating))]
    return name + (f" ({', '.join(parts)})" if parts else "")


def frequencies(variants) -> dict:
    """f1..f3 (Eq. 31) with n_e = 12, and the Euler-Bernoulli values, per variant."""
    from .modal import cantilever_frequencies, modal_analysis

    out = {}
    for v in variants:
        wing = load_config(preset_name("1", v), [f"mesh.elements={FREQ_ELEMENTS}"]).wing_model()
        out[v] = {
            "ancf_hz": [float(f) for f in modal_analysis(wing).bending(3)],
            "euler_bernoulli_hz": [float(f) for f in cantilever_frequencies(wing, 3)],
            "EI_N_m2": float(wing.ei),
            "elements": FREQ_ELEMENTS,
        }
    return out


# --- the comparison table -------------------------------------------------------------------


def _num(x, digits=4) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "n/a"
    return f"{x:.{digits}g}"


def _rel(value, paper) -> str:
    if value is None or not math.isfinite(value):
        return "n/a"
    return f"{100 * (value / paper - 1):+.2f} %"


def _pp(value, paper) -> str:
    if value is None or not math.isfinite(value):
        return "n/a"
    return f"{value - paper:+.2f} pp"


def _cell(runs: dict, variant: str, model: str, getter, fmt) -> tuple[float | None, str]:
    """(number, text) for one computed cell: the faithful run, or its divergence."""
    mr = runs.get((variant, model))
    if mr is None:
        return None, "not run"
    if mr.faithful.ok:
        value = getter(mr.faithful.ds)
        return value, fmt(value)
    text = mr.faithful.divergence_text()
    alt = mr.figure_run
    if alt is not None:
        text += f"; {alt.label}: {fmt(getter(alt.ds))}"
    return None, text


def comparison_rows(runs: dict, freqs: dict, variants) -> list[dict]:
    rows: list[dict] = []

    def add(quantity, paper_text, cells, diffs, note="", paper=None):
        row = {"quantity": quantity, "paper": paper, "paper_text": paper_text, "note": note}
        for v in VARIANTS:
            value, text = cells.get(v, (None, "not run"))
            row[v] = value
            row[f"{v}_text"] = text
            row[f"diff_{v}"] = diffs.get(v, "—") if v in cells else "—"
        rows.append(row)

    # natural frequencies
    for i, key in enumerate(("f1", "f2", "f3")):
        cells, diffs = {}, {}
        for v in variants:
            f = freqs[v]["ancf_hz"][i]
            cells[v] = (f, f"{f:.3f} Hz")
            diffs[v] = _rel(f, PAPER[key])
        eb = ", ".join(f"{v}: {freqs[v]['euler_bernoulli_hz'][i]:.3f} Hz" for v in variants)
        add(f"f{i + 1}, bending mode {i + 1} (Eq. 31, n_e = {FREQ_ELEMENTS})", f"{PAPER[key]:.3f} Hz",
            cells, diffs, note=f"Euler-Bernoulli cantilever: {eb}", paper=PAPER[key])

    m = lambda ds: an.max_tip_height(ds)  # noqa: E731
    r = lambda ds: an.rigid_max_tip_height(ds)  # noqa: E731
    inc = lambda ds: 100 * (an.max_tip_height(ds) / an.rigid_max_tip_height(ds) - 1)  # noqa: E731
    fm = lambda x: f"{x:.4f} m"  # noqa: E731
    fp = lambda x: f"{x:.2f} %"  # noqa: E731

    def model_row(model, quantity, key, getter, fmt, diff, note=""):
        cells, diffs = {}, {}
        for v in variants:
            value, text = _cell(runs, v, model, getter, fmt)
            if (v, model) in runs:
                cells[v] = (value, text)
                diffs[v] = diff(value, PAPER[key]) if value is not None else "n/a"
        if cells:
            paper = PAPER[key]
            add(quantity, PAPER_TEXT[key], cells, diffs, note=note, paper=paper)

    model_row("1", "Model 1: maximum tip height (after the ramp)", "tip1", m, lambda x: f"{x:.4f} m",
              _rel, "Fig. 4b")
    model_row("2", "Model 2: maximum tip height (after the ramp)", "tip2", m, lambda x: f"{x:.4f} m",
              _rel, "Fig. 4d")
    model_row("1", "Rigid wing: maximum tip height, (L_i+L_o) sin a_F", "rigid", r, fm, _rel,
              "Eq. 1; analytically 1.8 sin 25° = 0.7607 m")
    model_row("1", "Model 1: tip height increase over the rigid wing", "inc1", inc, fp, _pp,
              "paper: 0.804 / 0.7607 - 1")
    model_row("2", "Model 2: tip height increase over the rigid wing", "inc2", inc, fp, _pp,
              "paper: 1.163 / 0.7607 - 1")

    # Model 1 -> Model 2 increase
    cells, diffs = {}, {}
    for v in variants:
        a, b = runs.get((v, "1")), runs.get((v, "2"))
        if a and b and a.faithful.ok and b.faithful.ok:
            x = 100 * (an.max_tip_height(b.faithful.ds) / an.max_tip_height(a.faithful.ds) - 1)
            cells[v], diffs[v] = (x, fp(x)), _pp(x, PAPER["inc12"])
    if cells:
        add("Model 2 over Model 1: tip height increase", "44.65 %", cells, diffs, paper=PAPER["inc12"])

    # Model 0 (no printed number; the HF transient)
    model_row_text(rows, runs, variants, "0", "Model 0 (HF, no ramp): maximum tip height",
                   "not printed (Fig. 3a: higher-frequency oscillations)", m, fm)

    # Model 3 phase lag
    if any((v, "3") in runs for v in variants):
        cells, diffs = {}, {}
        for v in variants:
            value, text = _cell(runs, v, "3", lambda ds: an.phase_lag(ds, "T", "A"), lambda x: f"{x:.1f}°")
            if (v, "3") in runs:
                cells[v] = (value, text)
                diffs[v] = f"{round(value - 180, 1) + 0.0:+.1f}° from 180°" if value is not None and math.isfinite(value) else "n/a"
        add("Model 3: phase lag of T behind A (fundamental, whole cycles after the ramp)",
            "out of phase (≈ 180°)", cells, diffs, paper=180.0)
        cells = {}
        for v in variants:
            mr = runs.get((v, "3"))
            if mr is not None:
                if mr.faithful.ok:
                    out_pts = [p for p in ("Q1", "Q2", "Q3", "Q4", "T")
                               if abs(an.phase_lag(mr.faithful.ds, p, "A") - 180) < 90]
                    cells[v] = (None, ", ".join(out_pts) or "none")
                else:
                    cells[v] = (None, mr.faithful.divergence_text())
        add("Model 3: points out of phase with A (lag within 90° of 180°)", "Q3, Q4, T", cells,
            {v: "—" for v in cells})

    # Model R energy
    if any((v, "R") in runs for v in variants):
        _model_r_rows(add, runs, variants)

    # integrators and run times
    for model in MODELS:
        cells = {}
        for v in variants:
            mr = runs.get((v, model))
            if mr is None:
                continue
            parts = []
            for run in [mr.faithful] + mr.alternatives:
                if run.ok:
                    d = run.ds.attrs
                    parts.append(f"{'' if run.key == 'faithful' else run.key + ': '}{integrator_text(run.ds)}, "
                                 f"{int(d.get('stats_steps', 0))} steps, {float(d['wall_seconds']):.2f} s")
                else:
                    parts.append(f"{'' if run.key == 'faithful' else run.key + ': '}stopped after "
                                 f"{run.seconds:.2f} s, {run.divergence_text()}")
            cells[v] = (sum(r.seconds for r in [mr.faithful] + mr.alternatives), "; ".join(parts))
        if cells:
            add(f"Model {model}: integrator and run time (integration only)",
                "RK6, fixed Δt = 1e-6 s (run time not printed)", cells, {v: "—" for v in cells})
    return rows


def model_row_text(rows, runs, variants, model, quantity, paper_text, getter, fmt):
    """A row without a printed paper value."""
    cells = {}
    for v in variants:
        if (v, model) in runs:
            cells[v] = _cell(runs, v, model, getter, fmt)
    if not cells:
        return
    row = {"quantity": quantity, "paper": None, "paper_text": paper_text, "note": ""}
    for v in VARIANTS:
        value, text = cells.get(v, (None, "not run"))
        row[v], row[f"{v}_text"], row[f"diff_{v}"] = value, text, "—"
    rows.append(row)


def _model_r_rows(add, runs, variants) -> None:
    def energy_cells(pick):
        cells = {}
        for v in variants:
            mr = runs.get((v, "R"))
            if mr is not None:
                cells[v] = pick(mr)
        return cells

    def faithful_stop(mr):
        f = mr.faithful
        src = f.ds if f.ok else f.partial
        if src is None:
            return None, f.divergence_text()
        d = an.energy_drift(src)
        e = d["energy_at_stop_J"]
        if not math.isfinite(e):
            if f.ok:
                return None, "the run ends before the flapping stops"
            return None, (f"{f.divergence_text()}, before the flapping stopped; E = "
                          f"{float(src.energy[-1]):.2f} J at t = {float(src.time[-1]):.3f} s")
        text = f"{e:.2f} J"
        if not f.ok:
            text += f" (before it {f.divergence_text()})"
        return e, text

    def faithful_drift(mr):
        f = mr.faithful
        if not f.ok:
            return None, f.divergence_text()
        d = an.energy_drift(f.ds)
        x = d["relative_drift"]
        return (None, "the run ends before the flapping stops") if not math.isfinite(x) else (
            100 * x, f"{100 * x:+.3f} % over {d['free_seconds']:.2f} s (spread {100 * d['relative_spread']:.3f} %)")

    add("Model R: mechanical energy when the flapping stops (t = 1.4 s), as specified (n_e = 5)",
        "not printed (Fig. 6b: grows while flapping)", energy_cells(faithful_stop), {})
    add("Model R: energy drift after the flapping stops, as specified (n_e = 5)",
        "0 (conserved: no dissipation)", energy_cells(faithful_drift), {})
    for key, _, label in ALTERNATIVES:
        def alt(mr, key=key):
            run = next((r for r in mr.alternatives if r.key == key), None)
            if run is None:
                return None, "not run"
            if not run.ok:
                return None, run.divergence_text()
            d = an.energy_drift(run.ds)
            if not math.isfinite(d["energy_at_stop_J"]):
                return None, "the run ends before the flapping stops"
            return d["relative_drift"] * 100, (
                f"E = {d['energy_at_stop_J']:.2f} J at the stop; drift {100 * d['relative_drift']:+.3f} % "
                f"over {d['free_seconds']:.2f} s (spread {100 * d['relative_spread']:.3f} %)")
        add(f"Model R, alternative ({label}): energy at the stop and drift afterwards",
            "0 drift (conserved)", energy_cells(alt), {})


# --- figures ----------------------------------------------------------------------------------


def _title(letter: str, mr: ModelRuns, what: str) -> str:
    run = mr.figure_run
    head = f"({letter}) Model {mr.faithful.model}: {what}"
    if run is None or run.key == "faithful":
        return head
    return (f"{head}\nALTERNATIVE: {SHORT_LABEL.get(run.key, run.label)} (as specified, "
            f"it diverged at t = {mr.faithful.error.time:.3f} s)")


def make_figures(runs: dict, variants, outdir: Path, vector: str | None,
                 log: Callable[[str], None] = print) -> list[dict]:
    """Figs. 3-6 per variant; returns ``[{"name", "files", "caption", "variant"}]``."""
    import matplotlib.pyplot as plt

    from .plots import run as pr

    figures = []

    def save(fig, name, caption, variant):
        files = []
        for ext in ["png"] + ([vector] if vector else []):
            path = outdir / f"{name}.{ext}"
            fig.savefig(path, bbox_inches="tight", dpi=150 if ext == "png" else None)
            files.append(path.name)
        plt.close(fig)
        figures.append({"name": name, "files": files, "caption": caption, "variant": variant})
        log(f"  wrote {', '.join(files)}")

    for v in variants:
        tag = f"{v} stiffness" if v == "published" else "printed stiffness"
        with plt.rc_context(pr.STYLE):
            # Fig. 3: time series of Models 0 and 1
            rows = [m for m in ("0", "1") if (v, m) in runs and runs[(v, m)].figure_run]
            if rows:
                fig, axes = plt.subplots(len(rows), 2, figsize=(13, 4.3 * len(rows)), squeeze=False)
                letters = iter("abcd")
                for i, m in enumerate(rows):
                    mr = runs[(v, m)]
                    ds = mr.figure_run.ds
                    for j, var in enumerate(("y", "vy")):
                        ax = axes[i, j]
                        pr.draw_timeseries(ax, ds, var)
                        ax.set_title(_title(next(letters), mr, "normalised height" if var == "y" else
                                            "normalised vertical velocity"), loc="left")
                h, lab = axes[-1, 0].get_legend_handles_labels()
                fig.legend(h, lab, loc="upper center", ncol=len(lab), frameon=False,
                           bbox_to_anchor=(0.5, 1.0))
                fig.suptitle(f"Fig. 3 ({tag}): HF (Model 0) and SHF (Model 1)", y=1.03)
                fig.tight_layout(rect=(0, 0, 1, 0.965))
                save(fig, f"fig3_{v}", "Normalised height and vertical velocity (Eqs. 36-37) of "
                     "A, Q1..Q4 and T against normalised time t~ = f_F t; the smooth start is shaded.", v)

            # Fig. 4: phase portraits and xy paths of Models 1, 2, 3
            rows = [m for m in ("1", "2", "3") if (v, m) in runs and runs[(v, m)].figure_run]
            if rows:
                fig4(runs, v, rows, tag, save, "4", "Phase portraits after the ramp (rigid-wing "
                     "orbits dashed, Poincaré points at t = k/f_F) and paths in the xy plane with the "
                     "wing when the tip is highest and lowest, against the rigid wing.")
            # Fig. 5: Model R
            if (v, "R") in runs and runs[(v, "R")].figure_run:
                fig4(runs, v, ["R"], tag, save, "5", "Model R: phase portrait after the ramp and xy "
                     "paths, as Fig. 4.")
            # Fig. 6: energy
            non_res = next((m for m in ("2", "1", "3", "0") if (v, m) in runs and runs[(v, m)].figure_run), None)
            has_r = (v, "R") in runs and runs[(v, "R")].figure_run
            panels = [p for p in (non_res, "R" if has_r else None) if p]
            if panels:
                fig, axes = plt.subplots(1, len(panels), figsize=(6.8 * len(panels), 5.2), squeeze=False)
                for ax, m, letter in zip(axes[0], panels, "ab"):
                    mr = runs[(v, m)]
                    fr = mr.figure_run
                    pr.draw_energy(ax, fr.ds, label=(
                        "E, " + SHORT_LABEL.get(fr.key, fr.label) if fr.key != "faithful" else None))
                    what = "mechanical energy" + (" (non-resonant)" if m != "R" else " (resonant, intermittent)")
                    ax.set_title(_title(letter, mr, what), loc="left")
                    f = mr.faithful
                    if not f.ok and f.partial is not None:
                        p = f.partial
                        top = 1.3 * float(fr.ds.energy.max())
                        ax.plot(p.time, p.energy, color="#d62728", lw=1.4,
                                label=f"E as specified (paper force, n_e = {p.sizes['coordinate'] // 4 - 1})")
                        ax.set_ylim(top=top)
                        ax.annotate(f"as specified: E grows,\nrun stopped at t = {f.error.time:.3f} s",
                                    (f.error.time, top), xytext=(f.error.time + 0.12 * float(p.time[-1]), 0.9 * top),
                                    color="#d62728", fontsize=9, va="top",
                                    arrowprops={"arrowstyle": "->", "color": "#d62728"})
                    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=3, fontsize=8.5,
                              frameon=False)
                fig.suptitle(f"Fig. 6 ({tag}): mechanical energy (Eq. 11)", y=1.0)
                fig.tight_layout()
                save(fig, f"fig6_{v}", "Mechanical energy (kinetic + strain) against time: (a) a "
                     "non-resonant model, (b) Model R (flapping stops at 1.4 s).", v)
    return figures


def fig4(runs, v, rows, tag, save, number, caption):
    import matplotlib.pyplot as plt

    from .plots import run as pr

    fig, axes = plt.subplots(len(rows), 2, figsize=(13, 5.2 * len(rows) + (0.8 if len(rows) == 1 else 0)),
                             squeeze=False, gridspec_kw={"width_ratios": [1, 1.15]})
    letters = iter("abcdef")
    for i, m in enumerate(rows):
        mr = runs[(v, m)]
        ds = mr.figure_run.ds
        pr.draw_phase(axes[i, 0], ds)
        axes[i, 0].set_title(_title(next(letters), mr, "phase portrait"), loc="left")
        pr.draw_xy(axes[i, 1], ds)
        axes[i, 1].set_title(_title(next(letters), mr, "xy plane"), loc="left")
    handles = pr.phase_legend_handles() + pr.xy_legend_handles()[6:]
    fig.legend(handles=handles, loc="upper center", ncol=5, frameon=False, bbox_to_anchor=(0.5, 1.0))
    title = "Models " + ", ".join(rows) if len(rows) > 1 else f"Model {rows[0]}"
    fig.suptitle(f"Fig. {number} ({tag}): {title}", y=1.025 if len(rows) > 1 else 1.06)
    fig.tight_layout(rect=(0, 0, 1, 0.975 if len(rows) > 1 else 0.91))
    save(fig, f"fig{number}_{v}", caption, v)


# --- outputs ----------------------------------------------------------------------------------


def _clean(obj):
    """JSON-safe: NaN/inf -> None, numpy scalars -> Python."""
    if isinstance(obj, dict):
        return {str(k): _clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
    if isinstance(obj, (np.floating, float)):
        x = float(obj)
        return x if math.isfinite(x) else None
    if isinstance(obj, np.integer):
        return int(obj)
    return obj


def scaled_ramp_check(runs: dict, common=()) -> dict:
    """Printed-stiffness Models 1, 2 with the smooth start scaled by the frequency ratio:
    ``{model: (tip max, published tip max)}`` (they agree if the response depends on EI only
    through the ramp). Run only when both variants of the model ran bounded."""
    from .simulate import simulate

    out = {}
    for m in ("1", "2"):
        pub, pri = runs.get(("published", m)), runs.get(("printed", m))
        if not (pub and pri and pub.faithful.ok and pri.faithful.ok):
            continue
        ratio = float(pub.faithful.ds.attrs["f1_hz"]) / float(pri.faithful.ds.attrs["f1_hz"])
        cfg = load_config(preset_name(m, "printed"), list(common))
        ov = [f"flapping.ramp_start={cfg.flapping.ramp_start * ratio!r}",
              f"flapping.ramp_end={cfg.flapping.ramp_end * ratio!r}",
              f"simulation.t_end={float(pub.faithful.ds.attrs['t_end']) * ratio!r}"]
        try:
            ds = simulate(cfg, overrides=ov)
        except SimulationError:
            continue
        out[m] = (an.max_tip_height(ds), an.max_tip_height(pub.faithful.ds))
    return out


def stiffness_finding(freqs: dict, runs: dict, scaled: dict | None = None) -> str:
    lines = [
        "Table 1 of the paper prints I = 5.12e-10 m^4. With that value the modal analysis of "
        "Eq. 31 (n_e = 12) gives f1..f3 = "
    ]
    if "printed" in freqs:
        lines.append(", ".join(f"{f:.3f}" for f in freqs["printed"]["ancf_hz"]) + " Hz, which agree "
                     "with the analytical Euler-Bernoulli cantilever ("
                     + ", ".join(f"{f:.3f}" for f in freqs["printed"]["euler_bernoulli_hz"]) + " Hz)")
    else:
        lines.append("4.178, 26.18, 73.32 Hz (run --variant printed to recompute)")
    lines.append(", but not with the printed 5.222, 32.728, 91.650 Hz. Those are reproduced to every "
                 "printed digit by I = 8.0e-10 m^4 (EI = 57.36 N m^2)")
    if "published" in freqs:
        lines.append(" (computed here: " + ", ".join(f"{f:.3f}" for f in freqs["published"]["ancf_hz"]) + " Hz)")
    lines.append(". The frequencies scale with sqrt(EI) exactly: 5.222/4.178 = 1.250 = sqrt(8.0/5.12). ")
    tips = []
    for v in ("published", "printed"):
        got = []
        for m, key in (("1", "tip1"), ("2", "tip2")):
            mr = runs.get((v, m))
            if mr is not None and mr.faithful.ok:
                x = an.max_tip_height(mr.faithful.ds)
                got.append(f"Model {m} {x:.4f} m ({100 * (x / PAPER[key] - 1):+.2f} %)")
        if got:
            tips.append(f"{v} stiffness: " + ", ".join(got))
    if tips:
        lines.append("The headline tip heights (paper: 0.804 m and 1.163 m) come out as "
                     + "; ".join(tips) + ". ")
    lines.append("They are a weak test of the stiffness: the flapping frequency is a fixed ratio of "
                 "f1, and in normalised time the wing's response then does not depend on EI, except "
                 "through the smooth start (which lasts a fixed time in seconds) and the ratio of "
                 "axial to bending stiffness. ")
    if scaled:
        lines.append("Checked here: the printed-stiffness models with their smooth start lengthened by "
                     "f1(published)/f1(printed) = 1.25 give tip heights of " + ", ".join(
                         f"Model {m} {x:.5f} m (published stiffness: {y:.5f} m)" for m, (x, y) in scaled.items())
                     + ". ")
    lines.append("The frequencies decide it: the published results were "
                 "computed with EI = 57.36 N m^2. This program offers both: presets model-N "
                 "(published stiffness) and model-N-printed (Table 1 as printed), each labelled as "
                 "what it is.")
    return "".join(lines)


def divergence_notes(runs: dict) -> list[str]:
    notes = []
    for (v, m), mr in runs.items():
        f = mr.faithful
        if f.ok:
            continue
        alt = mr.figure_run
        notes.append(
            f"{f.preset} ({VARIANT_TEXT[v]}), run as specified, {f.divergence_text()}: "
            + (f"the figures use the alternative '{alt.label}' (overrides "
               f"{', '.join(alt.overrides)}), which stays bounded." if alt else
               "no alternative stayed bounded; nothing is drawn for it.")
            + (" Its energy up to the divergence is drawn in red in Fig. 6b." if m == "R" and f.partial is not None else "")
        )
    return notes


MODEL_R_NOTE = (
    "Model R as specified (paper's force model, Eqs. 13-16, n_e = 5) and the integrator: the "
    "converged solution of these equations diverges soon after the flapping stops (PAPER_NOTES "
    "finding 7: an explicit dopri5 run at rtol 1e-10 stops at t = 1.58 s, sdirk4 at its default "
    "tolerance at 1.36 s, both with the divergence error). The default radau5 damps the stiff "
    "modes that carry the instability and the run stays bounded, but its energy after the stop "
    "is not conserved (the force of Eq. 16 is not the gradient of an energy); the exact "
    "(conservative) force model conserves it to the integrator tolerance. Use the alternatives "
    "in the table for physics; the as-specified row shows what the paper's model gives."
)


def docs_page(summary: dict, rows: list[dict], figure_dir: str = "figures") -> str:
    """The Markdown page ``docs/reproduction.md``, generated from one run's summary."""
    runs_md = ["| run | status | integrator | steps | wall [s] |", "|---|---|---|---|---|"]
    for rec in summary["runs"]:
        m = rec.get("metrics", {})
        runs_md.append(f"| {rec['run']} | {rec['status_text']} | {m.get('integrator', '—')} | "
                       f"{m.get('steps', '—')} | {m.get('wall_seconds', rec['seconds']):.2f} |")
    figs = [f for f in summary["figures"] if f["variant"] == "published"]
    fig_md = [f"![{f['name']}]({figure_dir}/{f['name']}.png)\n\n*{f['caption']}*\n" for f in figs]
    div = summary.get("divergences") or ["none"]
    sec = summary["seconds"]
    return "\n".join([
        "# Reproducing the paper",
        "",
        "Generated by `flexwing reproduce --docs docs` (flexwing "
        f"{summary['flexwing_version']}, {summary['machine']}); do not edit by hand.",
        "",
        "```sh",
        "flexwing reproduce                      # all models, both variants, into reproduction/",
        "flexwing reproduce --models 1,2 --variant published --out quick/",
        "flexwing reproduce --docs docs          # also refresh this page and its figures",
        "```",
        "",
        "Outputs: `fig3_*` ... `fig6_*` (PNG and SVG, one set per variant), `report.html` "
        "(self-contained), `summary.json`, `comparison.md` and `runs/*.nc` (each run, for "
        "`flexwing plot` and `flexwing animate`). This run took "
        f"{summary['total_seconds']:.0f} s ({sec['runs']:.0f} s simulating, "
        f"{sec['figures']:.0f} s drawing).",
        "",
        "## The stiffness finding",
        "",
        summary["stiffness_finding"],
        "",
        "## Runs that diverged",
        "",
        *[f"* {d}" for d in div],
        "",
        MODEL_R_NOTE,
        "",
        "## Comparison with the paper",
        "",
        "Differences are relative for values and in percentage points (pp) for percentages; tip "
        "heights use the samples after the smooth start.",
        "",
        markdown_table(rows, summary["variants"]),
        "Runs (the paper used RK6 with a fixed step of 1e-6 s and printed no run times):",
        "",
        *runs_md,
        "",
        "## Figures (published stiffness)",
        "",
        *fig_md,
    ]) + "\n"


def markdown_table(rows: list[dict], variants) -> str:
    head = "| quantity | paper | computed (published stiffness) | computed (printed stiffness) | difference (published) | difference (printed) |"
    out = [head, "|---|---|---|---|---|---|"]
    for r in rows:
        cells = [r["quantity"], r["paper_text"], r["published_text"], r["printed_text"],
                 r["diff_published"], r["diff_printed"]]
        out.append("| " + " | ".join(str(c).replace("|", "/") for c in cells) + " |")
    return "\n".join(out) + "\n"


_CSS = """
body{font-family:system-ui,-apple-system,Segoe UI,Helvetica,Arial,sans-serif;max-width:1280px;margin:2em auto;padding:0 1em;color:#222;line-height:1.45}
table{border-collapse:collapse;font-size:0.9em;margin:1em 0}
th,td{border:1px solid #bbb;padding:0.3em 0.55em;vertical-align:top;text-align:left}
th{background:#eee}
td.num{white-space:nowrap}
tr.diverged td{background:#fff1f0}
figure{margin:2em 0}
figure img{max-width:100%;height:auto;border:1px solid #ddd}
figcaption{font-size:0.92em;color:#444}
code{background:#f4f4f4;padding:0 0.2em}
.warn{background:#fff1f0;border-left:4px solid #d62728;padding:0.5em 1em}
"""


def write_report(path: Path, summary: dict, rows: list[dict], figures: list[dict], outdir: Path) -> None:
    e = html.escape
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en">',
        "<head>",
        '<meta charset="utf-8"/>',
        "<title>flexwing: reproduction of Silva &amp; Bueno, Drones 2024</title>",
        f"<style>{_CSS}</style>",
        "</head>",
        "<body>",
        "<h1>Reproduction of the Results section of Silva &amp; Bueno, <i>Drones</i> 8(2):56, 2024</h1>",
        f"<p>Generated by flexwing {e(summary['flexwing_version'])} on {e(summary['generated'])} with "
        f"<code>{e(summary['command'])}</code> in {summary['total_seconds']:.1f} s "
        f"({e(summary['machine'])}). Models: {e(', '.join(summary['models']))}; variants: "
        f"{e(', '.join(summary['variants']))}.</p>",
    ]
    if summary.get("common_overrides"):
        parts.append(f'<p class="warn">Reduced setting: every run used <code>{e(" ".join(summary["common_overrides"]))}'
                     "</code>, so the numbers are not the paper's.</p>")
    parts += ["<h2>The stiffness finding</h2>", f"<p>{e(summary['stiffness_finding'])}</p>",
              "<p>How it was established: the natural frequencies of the clamped outer wing (Eq. 31) "
              "were computed for both second moments of area with the paper's n_e = 12 and compared "
              "with the printed values and with the analytical Euler-Bernoulli cantilever; then both "
              "variants of every model were simulated and their tip heights compared with the "
              "printed 0.804 m and 1.163 m (the table below).</p>"]
    notes = summary.get("divergences", [])
    if notes:
        parts.append("<h2>Runs that diverged</h2>")
        parts.append('<div class="warn"><ul>' + "".join(f"<li>{e(n)}</li>" for n in notes) + "</ul>"
                     "<p>The paper's chord-based axial strain (Eq. 13) makes its elastic force not the "
                     "gradient of the strain energy, and at the large deflections of Model R the n_e = 5 "
                     "run gains energy and blows up (PAPER_NOTES finding 7). The program stops such a run "
                     "and says so; the alternatives are labelled on every panel that uses them.</p></div>")
    parts.append("<h2>Comparison with the paper</h2>")
    parts.append("<table><thead><tr><th>quantity</th><th>paper</th><th>computed (published stiffness)</th>"
                 "<th>computed (printed stiffness)</th><th>difference (published)</th>"
                 "<th>difference (printed)</th><th>note</th></tr></thead><tbody>")
    for r in rows:
        cls = ' class="diverged"' if "diverged" in (r["published_text"] + r["printed_text"]) else ""
        parts.append(
            f"<tr{cls}><td>{e(r['quantity'])}</td><td class=\"num\">{e(r['paper_text'])}</td>"
            f"<td>{e(r['published_text'])}</td><td>{e(r['printed_text'])}</td>"
            f"<td class=\"num\">{e(r['diff_published'])}</td><td class=\"num\">{e(r['diff_printed'])}</td>"
            f"<td>{e(r['note'])}</td></tr>")
    parts.append("</tbody></table>")
    parts.append("<p>Differences are relative (%) for values, in percentage points (pp) for "
                 "percentages. Tip heights use the samples after the smooth start; the paper's "
                 "integrator is RK6 with a fixed step of 1e-6 s, this program's default an adaptive "
                 "SDIRK4 (tolerances as listed), converged to the digits shown.</p>")
    parts.append("<h2>Runs</h2><table><thead><tr><th>run</th><th>overrides</th><th>status</th>"
                 "<th>tip max [m]</th><th>rigid tip max [m]</th><th>peak |torque| [N m]</th>"
                 "<th>work per cycle [J]</th><th>peak energy [J]</th><th>integrator</th><th>steps</th>"
                 "<th>wall [s]</th></tr></thead><tbody>")
    for run in summary["runs"]:
        mt = run.get("metrics") or {}
        fmtv = lambda k, d=4: _num(mt.get(k), d) if mt else "—"  # noqa: E731
        cls = ' class="diverged"' if run["status"] != "ok" else ""
        parts.append(
            f"<tr{cls}><td>{e(run['run'])}</td>"
            f"<td>{e(' '.join(run['overrides']) or '—')}</td><td>{e(run['status_text'])}</td>"
            f"<td>{fmtv('max_tip_height_m')}</td><td>{fmtv('rigid_max_tip_height_m')}</td>"
            f"<td>{fmtv('peak_torque_N_m')}</td><td>{fmtv('work_per_cycle_J')}</td>"
            f"<td>{fmtv('peak_energy_J')}</td><td>{e(str(mt.get('integrator', '—')))}</td>"
            f"<td>{e(str(mt.get('steps', '—')))}</td><td>{run['seconds']:.2f}</td></tr>")
    parts.append("</tbody></table>")
    parts.append("<h2>Figures</h2>")
    for fig in figures:
        png = next(f for f in fig["files"] if f.endswith(".png"))
        data = base64.b64encode((outdir / png).read_bytes()).decode("ascii")
        links = ", ".join(f'<a href="{e(f)}">{e(f)}</a>' for f in fig["files"])
        parts.append(f'<figure id="{e(fig["name"])}"><img src="data:image/png;base64,{data}" '
                     f'alt="{e(png)}"/><figcaption><b>{e(fig["name"])}</b> '
                     f"({e(VARIANT_TEXT[fig['variant']])}): {e(fig['caption'])} Files: {links}."
                     "</figcaption></figure>")
    parts.append("</body></html>")
    path.write_text("\n".join(parts) + "\n", encoding="utf-8")


def reproduce(
    out: str | Path = "reproduction",
    models=MODELS,
    variant: str = "both",
    vector: str | None = "svg",
    save_runs: bool = True,
    overrides: list[str] | tuple = (),
    command: str = "flexwing reproduce",
    log: Callable[[str], None] = print,
) -> dict:
    """Run the pipeline; returns the summary (also written to ``OUT/summary.json``)."""
    t_start = time.perf_counter()
    models = parse_models(models)
    variants = parse_variant(variant)
    if vector not in (None, "none", "svg", "pdf"):
        raise ValueError(f"--vector {vector!r}: allowed: svg, pdf, none")
    vector = None if vector in (None, "none") else vector
    outdir = Path(out)
    outdir.mkdir(parents=True, exist_ok=True)

    log(f"running Models {', '.join(models)} ({', '.join(variants)})")
    runs = run_models(models, variants, overrides, log)
    t_runs = time.perf_counter() - t_start
    freqs = frequencies(variants)
    scaled = scaled_ramp_check(runs, overrides)

    run_records = []
    for mr in runs.values():
        for run in [mr.faithful] + mr.alternatives:
            rec = {"run": run.tag, "preset": run.preset, "model": run.model, "variant": run.variant,
                   "kind": run.key, "label": run.label, "overrides": list(overrides) + run.overrides,
                   "status": "ok" if run.ok else "diverged", "seconds": run.seconds,
                   "status_text": "ok" if run.ok else run.divergence_text(),
                   "used_for_figures": mr.figure_run is run}
            if run.ok:
                rec["metrics"] = run_metrics(run.ds)
                if save_runs:
                    from .results import save

                    rec["file"] = str(Path("runs") / f"{run.tag}.nc")
                    save(run.ds, outdir / rec["file"])
            else:
                rec["divergence"] = {"time_s": run.error.time, "reason": run.error.reason,
                                     "message": str(run.error)}
                if run.partial is not None:
                    rec["partial"] = {"t_end_s": float(run.partial.time[-1]),
                                      "energy_after_stop": an.energy_drift(run.partial)}
            run_records.append(rec)

    log("drawing the figures")
    t_fig = time.perf_counter()
    figures = make_figures(runs, variants, outdir, vector, log)
    t_figs = time.perf_counter() - t_fig
    rows = comparison_rows(runs, freqs, variants)

    summary = {
        "flexwing_version": __version__,
        "generated": _dt.datetime.now().isoformat(timespec="seconds"),
        "command": command,
        "machine": f"{platform.machine()}, {os.cpu_count()} CPUs, Python {platform.python_version()}",
        "models": models,
        "variants": variants,
        "variant_text": {v: VARIANT_TEXT[v] for v in variants},
        "common_overrides": list(overrides),
        "paper": PAPER,
        "frequencies": freqs,
        "scaled_ramp_check": {m: {"printed_scaled_ramp_tip_m": a, "published_tip_m": b}
                              for m, (a, b) in scaled.items()},
        "stiffness_finding": stiffness_finding(freqs, runs, scaled),
        "divergences": divergence_notes(runs),
        "rows": rows,
        "runs": run_records,
        "figures": figures,
        "seconds": {"runs": t_runs, "figures": t_figs},
    }
    (outdir / "comparison.md").write_text(markdown_table(rows, variants), encoding="utf-8")
    summary["total_seconds"] = time.perf_counter() - t_start
    (outdir / "reproduction.md").write_text(docs_page(summary, rows), encoding="utf-8")
    write_report(outdir / "report.html", summary, rows, figures, outdir)
    summary["total_seconds"] = time.perf_counter() - t_start
    text = json.dumps(_clean(summary), indent=1, allow_nan=False)
    (outdir / "summary.json").write_text(text + "\n", encoding="utf-8")
    log(f"wrote {outdir / 'report.html'}, {outdir / 'summary.json'} in {summary['total_seconds']:.1f} s")
    return summary
