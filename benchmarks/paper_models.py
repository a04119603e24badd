#!/usr/bin/env python
"""Accuracy and speed of flexwing on the paper's models (issue 4).

For each paper model and both elastic models (``paper``, ``exact``):

* the default run (``flexwing run MODEL`` settings): median wall time over ``--repeats`` runs
  after a warm-up run (the integration alone, ``Dataset.attrs["wall_seconds"]``, and the whole
  ``fw.simulate`` call), steps, force evaluations, tangents, Newton iterations;
* the cold-start time with a warm numba cache: a fresh interpreter that imports flexwing and
  runs the model once (wall clock of the whole process);
* the error: max over the output samples of ``|y_T - y_T,ref|`` against a converged reference
  computed by flexwing itself (adaptive ``rk65`` at rtol 1e-10, atol 1e-12; for Model 3, whose
  12 elements make that about 4x dearer, ``rk6`` at dt = 1e-6: both allowed by issue 4; see
  ``--ref-method``), cached in ``benchmarks/results/ref_<model>_<elastic>[_rk6].npz`` under a
  hash of the reference's config TOML and the flexwing version (``--refresh`` recomputes).
  A second, looser run of the same method (rk65 at rtol 1e-9, atol 1e-11; rk6 at dt = 2e-6)
  gives the "ref check" column, an upper bound of the reference's own error.

Model R with the paper's force diverges at about 1.45 s (PAPER_NOTES finding 7), so its
``paper`` rows run to ``t_end = 1.4`` s (the default run's failure is recorded); its ``exact``
rows run the preset's 3.5 s.

In the same run, on Model 1 (paper force, Lagrange form): the paper's recipe (RK6, dt = 1e-6),
on ``--recipe-horizon`` simulated seconds and scaled to 6 s; the plain numpy + scipy DOP853
baseline (``_baseline_numpy.py``) on ``--baseline-horizon`` seconds, scaled to 6 s; a ladder of
flexwing settings (tighter tolerances, other integrators); and the speed-up ratios, each with
the accuracy of both sides, at equal or better accuracy where the ladder reaches it.

Prints the tables and writes ``benchmarks/results/paper_models.json``
(``paper_models_quick.json`` with ``--quick``).
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ.setdefault(_var, "1")  # one core: no BLAS or numba threads

import argparse  # noqa: E402
import hashlib  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import platform  # noqa: E402
import statistics  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

import flexwing as fw  # noqa: E402

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "results"
MODELS = ["model-0", "model-1", "model-2", "model-R", "model-3"]
ELASTIC = ["paper", "exact"]
#: reference methods allowed by issue 4, each with its self-check (a looser run of the same method)
REF_METHODS = {
    "rk65": (["simulation.integrator=rk65", "simulation.rtol=1e-10", "simulation.atol=1e-12"],
             ["simulation.integrator=rk65", "simulation.rtol=1e-9", "simulation.atol=1e-11"]),
    "rk6": (["simulation.integrator=rk6", "simulation.dt=1e-6"],
            ["simulation.integrator=rk6", "simulation.dt=2e-6"]),
}
RECIPE_SPEC = ["simulation.integrator=rk6", "simulation.dt=1e-6", "simulation.formulation=lagrange",
               "simulation.elastic=paper"]
#: rk65 at rtol 1e-10 is stability- and accuracy-bound on Model 3's 12 elements (about 4x the
#: cost of RK6 at dt = 1e-6 there); both are references allowed by issue 4.
DEFAULT_REF_METHOD = "rk65,model-3=rk6"
ERR_TARGET = 1e-4  # m
WALL_TARGET = 0.05  # s of wall per 6 s simulated (Model 1), scaled by the simulated duration
MODEL_R_PAPER_T_END = 1.4

#: flexwing settings tried on Model 1 (paper) for the equal-accuracy comparisons; "DEFAULT"
#: stands for the default integrator (whatever it is when the script runs).
LADDER = [
    [],
    ["simulation.formulation=eliminated"],
    ["simulation.rtol=1e-5", "simulation.atol=1e-7"],
    ["simulation.rtol=1e-6", "simulation.atol=1e-8"],
    ["simulation.rtol=1e-7", "simulation.atol=1e-9"],
    ["simulation.rtol=1e-8", "simulation.atol=1e-10"],
    ["simulation.integrator=sdirk4"],
    ["simulation.integrator=sdirk4", "simulation.rtol=1e-8", "simulation.atol=1e-10"],
    ["simulation.integrator=rk65", "simulation.rtol=1e-8", "simulation.atol=1e-10"],
    ["simulation.integrator=rk65", "simulation.rtol=1e-9", "simulation.atol=1e-11"],
    ["simulation.integrator=dopri5", "simulation.rtol=1e-8", "simulation.atol=1e-10"],
]


def setting_label(cfg, extra: list[str]) -> str:
    """'radau5 rtol=0.0003 (default)', 'rk65 rtol=1e-08', ... from the configured integrator."""
    d = cfg.integrator().describe()
    label = d["integrator"] + (f" rtol={d['rtol']:g}" if "rtol" in d else f" dt={d.get('dt', 0):g}")
    if cfg.simulation.formulation != "lagrange":
        label += f" {cfg.simulation.formulation}"
    return label + (" (default)" if not extra else "")


# --- shared helpers (also used by scaling.py, memory.py, profile_run.py) -------------------


def pin_cpu(cpu: int | None) -> None:
    if cpu is not None and hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {cpu})


def machine_info() -> dict:
    """Where and on what the numbers were measured."""
    cpu = platform.processor()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    try:
        commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=HERE, capture_output=True,
                                text=True).stdout.strip()
        dirty = bool(subprocess.run(["git", "status", "--porcelain", "--", "src"], cwd=HERE,
                                    capture_output=True, text=True).stdout.strip())
    except OSError:
        commit, dirty = "", None
    import numba
    import scipy

    return {
        "time": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        "host": platform.node(),
        "cpu": cpu,
        "cpus": os.cpu_count(),
        "affinity": sorted(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else None,
        "load_average": os.getloadavg(),
        "python": platform.python_version(),
        "flexwing": fw.__version__,
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "numba": numba.__version__,
        "git_commit": commit,
        "src_dirty": dirty,
        "threads_env": {v: os.environ.get(v) for v in ("OMP_NUM_THREADS", "NUMBA_NUM_THREADS")},
    }


def write_json(path: Path, obj) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)

    def default(o):
        if isinstance(o, np.generic):
            return o.item()
        if isinstance(o, np.ndarray):
            return o.tolist()
        raise TypeError(type(o))

    path.write_text(json.dumps(obj, indent=1, default=default) + "\n")


def fmt(x, spec=".3g") -> str:
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "-"
    return format(x, spec)


def print_table(rows: list[dict], columns: list[tuple[str, str, str]]) -> None:
    """``columns``: (key, header, format spec)."""
    cells = [[h for _, h, _ in columns]]
    for r in rows:
        cells.append([r[k] if isinstance(r.get(k), str) else fmt(r.get(k), f) for k, _, f in columns])
    widths = [max(len(c[i]) for c in cells) for i in range(len(columns))]
    for j, row in enumerate(cells):
        print("  ".join(c.rjust(w) if i else c.ljust(w) for i, (c, w) in enumerate(zip(row, widths))))
        if j == 0:
            print("  ".join("-" * w for w in widths))


def tip(ds) -> tuple[np.ndarray, np.ndarray]:
    return ds.time.values, ds.y.sel(point="T").values


def max_error(t, y, t_ref, y_ref, horizon: float | None = None) -> float:
    """max |y - y_ref| over the common output samples (times <= horizon)."""
    m = min(t.size, t_ref.size)
    if not np.allclose(t[:m], t_ref[:m], rtol=0, atol=1e-9):
        raise ValueError("output times differ from the reference's")
    keep = np.ones(m, bool) if horizon is None else t[:m] <= horizon * (1 + 1e-12)
    return float(np.max(np.abs(y[:m][keep] - y_ref[:m][keep])))


# --- configurations --------------------------------------------------------------------------


def model_overrides(model: str, elastic: str, t_end: float | None = None) -> list[str]:
    out = [f"simulation.elastic={elastic}"]
    if t_end is None and model == "model-R" and elastic == "paper":
        t_end = MODEL_R_PAPER_T_END
    if t_end is not None:
        out.append(f"simulation.t_end={t_end}")
    return out


def config_key(cfg) -> str:
    return hashlib.sha256((cfg.to_toml() + "\nflexwing " + fw.__version__).encode()).hexdigest()[:16]


def ref_method_for(spec: str, model: str) -> str:
    """``'rk65,model-3=rk6'`` -> the method for ``model``."""
    method = "rk65"
    for part in spec.split(","):
        part = part.strip()
        if "=" in part:
            m, meth = part.split("=", 1)
            if m.strip() == model:
                return meth.strip()
        elif part:
            method = part
    return method


def reference(model: str, elastic: str, t_end: float | None, refresh: bool, log=print,
              method: str = "rk65", check: bool = True) -> dict:
    """The converged reference tip trajectory (cached) and its self-check.

    ``method`` "rk65" (adaptive, rtol 1e-10, atol 1e-12; check at rtol 1e-9, atol 1e-11) or
    "rk6" (dt = 1e-6; check at dt = 2e-6). The check's difference from the reference bounds
    the reference's own error (from above: the check run is the less accurate one).
    """
    if method not in REF_METHODS:
        raise SystemExit(f"reference method {method!r}: allowed {sorted(REF_METHODS)}")
    spec, check_spec = REF_METHODS[method]
    base = model_overrides(model, elastic, t_end)
    cfg = fw.load_config(model, base + spec)
    key = config_key(cfg)
    suffix = ("" if method == "rk65" else f"_{method}") + ("" if t_end is None else f"_t{t_end:g}")
    path = RESULTS / f"ref_{model}_{elastic}{suffix}.npz"
    if path.exists() and not refresh:
        with np.load(path, allow_pickle=False) as z:
            if str(z["key"]) == key:
                return {k: (z[k] if z[k].ndim else z[k].item()) for k in z.files} | {"path": str(path),
                                                                                     "cached": True}
    log(f"  computing the reference {path.name} ({' '.join(spec)}) ...")
    w0 = time.perf_counter()
    try:
        ds = fw.simulate(cfg)
    except fw.SimulationError as exc:
        if method == "rk65":
            raise
        log(f"    {method} failed ({exc.reason} at t = {exc.time:.4g} s); falling back to rk65")
        return reference(model, elastic, t_end, refresh, log, "rk65", check)
    wall = time.perf_counter() - w0
    t, y = tip(ds)
    if check:
        tc, yc = tip(fw.simulate(fw.load_config(model, base + check_spec)))
        check_err = max_error(tc, yc, t, y)
    else:
        yc, check_err = np.full_like(y, np.nan), float("nan")
    res = {
        "key": key,
        "t": t,
        "tip_y": y,
        "tip_y_check": yc,
        "check_error": check_err,
        "wall_seconds": wall,
        "steps": int(ds.attrs["stats_steps"]),
        "force_evaluations": int(ds.attrs["stats_force_evaluations"]),
        "config_toml": cfg.to_toml(),
        "method": method,
        "spec": " ".join(spec),
        "check_spec": " ".join(check_spec) if check else "",
        "git_commit": machine_info()["git_commit"],
        "created": time.strftime("%Y-%m-%dT%H:%M:%S"),
    }
    RESULTS.mkdir(parents=True, exist_ok=True)
    np.savez(path, **res)
    log(f"    done in {wall:.1f} s (+ check); ref check {check_err:.2e} m")
    return res | {"path": str(path), "cached": False}


# --- timing ------------------------------------------------------------------------------------


def timed_runs(cfg, repeats: int, warm_full: bool = True) -> dict:
    """Warm-up run, then ``repeats`` runs of ``fw.simulate(cfg)``: medians and the last Dataset."""
    if warm_full:
        ds = fw.simulate(cfg)
    else:
        fw.simulate(fw.load_config(cfg.model_dump(), ["simulation.t_end=0.002"]))
        ds = None
    walls, totals = [], []
    for _ in range(repeats):
        w0 = time.perf_counter()
        ds = fw.simulate(cfg)
        totals.append(time.perf_counter() - w0)
        walls.append(float(ds.attrs["wall_seconds"]))
    a = ds.attrs
    steps = int(a["stats_steps"])
    return {
        "ds": ds,
        "wall_median": statistics.median(walls),
        "wall_min": min(walls),
        "wall_max": max(walls),
        "total_median": statistics.median(totals),
        "repeats": repeats,
        "steps": steps,
        "rejected": int(a["stats_rejected"]),
        "force_evaluations": int(a["stats_force_evaluations"]),
        "tangents": int(a["stats_tangents"]),
        "factorisations": int(a["stats_factorisations"]),
        "newton_per_step": int(a["stats_newton_iterations"]) / max(steps, 1),
        "f1_hz": float(a["f1_hz"]),
        "t_end": float(a["t_end"]),
    }


COLD_CODE = """
import json, sys, time
t0 = time.perf_counter()
import flexwing as fw
t1 = time.perf_counter()
ds = fw.simulate(fw.load_config(sys.argv[1], json.loads(sys.argv[2])))
t2 = time.perf_counter()
print(json.dumps({"import_s": t1 - t0, "first_simulate_s": t2 - t1,
                  "integration_s": float(ds.attrs["wall_seconds"])}))
"""


def cold_start(model: str, overrides: list[str], repeats: int) -> dict:
    """A fresh interpreter (warm numba cache): import flexwing and simulate once."""
    runs = []
    for _ in range(repeats):
        w0 = time.perf_counter()
        p = subprocess.run([sys.executable, "-c", COLD_CODE, model, json.dumps(overrides)],
                           capture_output=True, text=True)
        wall = time.perf_counter() - w0
        if p.returncode:
            return {"error": p.stderr.strip().splitlines()[-1] if p.stderr.strip() else "failed"}
        runs.append({"process_s": wall, **json.loads(p.stdout.strip().splitlines()[-1])})
    med = {k: statistics.median(r[k] for r in runs) for k in runs[0]}
    return med | {"repeats": repeats}


# --- the benchmark -------------------------------------------------------------------------------


def bench_models(args, log) -> list[dict]:
    rows = []
    for elastic in args.elastic:
        for model in args.models:
            t_end = args.horizon
            over = model_overrides(model, elastic, t_end)
            cfg = fw.load_config(model, over)
            ref = reference(model, elastic, t_end, args.refresh, log,
                            ref_method_for(args.ref_method, model), not args.no_ref_check)
            log(f"  {model} {elastic}: {args.repeats} timed runs ...")
            r = timed_runs(cfg, args.repeats)
            t, y = tip(r.pop("ds"))
            err = max_error(t, y, ref["t"], ref["tip_y"])
            cold = cold_start(model, over, args.cold_repeats) if args.cold_repeats else {}
            target = WALL_TARGET * r["t_end"] / 6.0
            row = {
                "model": model,
                "elastic": elastic,
                **r,
                "error": err,
                "ref_check": float(ref["check_error"]),
                "ref_method": str(ref.get("method", "rk65")),
                "ref_path": ref["path"],
                "ref_wall_s": float(ref["wall_seconds"]),
                "wall_target": target,
                "cold_process_s": cold.get("process_s"),
                "cold_first_simulate_s": cold.get("first_simulate_s"),
                "cold_import_s": cold.get("import_s"),
                "cold_error": cold.get("error"),
                "error_ok": err <= ERR_TARGET,
                "wall_ok": r["wall_median"] <= target,
                "note": ("t_end = 1.4 s: with the paper force the converged solution diverges near "
                         "1.45-1.6 s (PAPER_NOTES finding 7), so no reference exists beyond"
                         if model == "model-R" and elastic == "paper" and t_end is None else ""),
                "integrator": setting_label(cfg, ["x"]),
                "overrides": over,
            }
            row["ok"] = "yes" if row["error_ok"] and row["wall_ok"] else (
                "err" if not row["error_ok"] and row["wall_ok"] else
                "wall" if row["error_ok"] else "err+wall")
            row["wall_ms"] = 1e3 * r["wall_median"]
            row["total_ms"] = 1e3 * r["total_median"]
            row["target_ms"] = 1e3 * target
            rows.append(row)
    return rows


def model_r_default(log) -> dict:
    """The preset model-R with the paper force, as ``flexwing run model-R`` runs it (3.5 s)."""
    cfg = fw.load_config("model-R")
    label = setting_label(cfg, [])
    try:
        w0 = time.perf_counter()
        ds = fw.simulate(cfg)
        return {"status": "completed", "integrator": label, "t_end": float(ds.attrs["t_end"]),
                "total_s": time.perf_counter() - w0, "tip_y_max": float(ds.y.sel(point="T").max()),
                "energy_final": float(ds.energy[-1])}
    except fw.SimulationError as exc:
        log(f"  model-R (paper, preset t_end): SimulationError at t = {exc.time:.4g} s ({exc.reason})")
        return {"status": "SimulationError", "integrator": label, "time": exc.time, "reason": exc.reason}


def bench_ladder(args, ref, log) -> list[dict]:
    rows = []
    seen = set()
    for extra in LADDER:
        over = model_overrides("model-1", "paper", args.horizon) + extra
        cfg = fw.load_config("model-1", over)
        label = setting_label(cfg, extra)
        if cfg.to_toml() in seen:  # e.g. sdirk4 when it is the default
            continue
        seen.add(cfg.to_toml())
        log(f"  ladder: {label} ...")
        # JIT warm-up on a short run; one timed run first, more if it is short
        r = timed_runs(cfg, 1, warm_full=False)
        if r["wall_median"] < 2.0 and args.ladder_repeats > 1:
            r = timed_runs(cfg, args.ladder_repeats, warm_full=False)
        t, y = tip(r.pop("ds"))
        row = {"setting": label, "overrides": over, **r, "error": max_error(t, y, ref["t"], ref["tip_y"])}
        row["wall_per_6s"] = r["wall_median"] * 6.0 / r["t_end"]
        row["total_per_6s"] = r["total_median"] * 6.0 / r["t_end"]
        row["_t"], row["_y"] = t, y
        rows.append(row)
    return rows


def bench_recipe(args, ref, log) -> dict:
    h = args.recipe_horizon
    cfg = fw.load_config("model-1", RECIPE_SPEC + [f"simulation.t_end={h}"])
    fw.simulate(fw.load_config(cfg.model_dump(), ["simulation.t_end=0.001"]))  # warm-up
    log(f"  paper's recipe: RK6, dt = 1e-6, Lagrange, {h:g} s simulated ...")
    w0 = time.perf_counter()
    ds = fw.simulate(cfg)
    total = time.perf_counter() - w0
    t, y = tip(ds)
    wall = float(ds.attrs["wall_seconds"])
    return {
        "setting": "paper's recipe: rk6 dt=1e-6 lagrange (paper force)",
        "short": "recipe",
        "horizon_s": h,
        "wall_s": wall,
        "total_s": total,
        "wall_per_6s": wall * 6.0 / h,
        "total_per_6s": total * 6.0 / h,
        "scaled": h != 6.0,
        "steps": int(ds.attrs["stats_steps"]),
        "force_evaluations": int(ds.attrs["stats_force_evaluations"]),
        "error": max_error(t, y, ref["t"], ref["tip_y"], h),
        "ref_check_on_horizon": max_error(ref["t"], ref["tip_y_check"], ref["t"], ref["tip_y"], h),
    }


def bench_baseline(args, ref, log) -> dict:
    from _baseline_numpy import NumpyWing, rhs_agreement

    h = args.baseline_horizon
    cfg = fw.load_config("model-1", ["simulation.elastic=paper"])
    agree = rhs_agreement(cfg)
    base = NumpyWing.from_config(cfg)
    log(f"  numpy + scipy DOP853 baseline (rtol {args.baseline_rtol:g}, atol {args.baseline_atol:g}), "
        f"{h:g} s simulated ...")
    w0 = time.perf_counter()
    res = base.run(h, args.baseline_rtol, args.baseline_atol, cfg.simulation.output_interval)
    total = time.perf_counter() - w0
    err = max_error(res["t"], res["tip_y"], ref["t"], ref["tip_y"], h)
    return {
        "setting": f"numpy + scipy DOP853 rtol={args.baseline_rtol:g} atol={args.baseline_atol:g}",
        "short": "numpy DOP853",
        "horizon_s": h,
        "wall_s": res["wall_seconds"],
        "total_s": total,
        "wall_per_6s": res["wall_seconds"] * 6.0 / h,
        "total_per_6s": total * 6.0 / h,
        "scaled": h != 6.0,
        "rhs_calls": res["nfev"],
        "rhs_us": 1e6 * res["wall_seconds"] / max(res["nfev"], 1),
        "error": err,
        "agreement": agree,
        "agreement_tip_y_vs_reference_on_horizon": err,
        "ref_check_on_horizon": max_error(ref["t"], ref["tip_y_check"], ref["t"], ref["tip_y"], h),
    }


def speedups(default: dict, ladder: list[dict], other: dict, ref) -> list[dict]:
    """flexwing vs ``other`` (recipe or baseline) on ``other``'s horizon accuracy."""
    h = other["horizon_s"]
    out = []

    def entry(fwrow, label):
        e_h = max_error(fwrow["_t"], fwrow["_y"], ref["t"], ref["tip_y"], h)
        return {
            "comparison": f"{label} vs {other['short']}",
            "flexwing_setting": fwrow["setting"],
            "flexwing_error_full": fwrow["error"],
            "flexwing_error_on_horizon": e_h,
            "flexwing_wall_per_6s": fwrow["wall_per_6s"],
            "flexwing_total_per_6s": fwrow["total_per_6s"],
            "other_error_on_horizon": other["error"],
            "other_wall_per_6s": other["wall_per_6s"],
            "other_scaled_from_s": h if other["scaled"] else None,
            "speedup_wall": other["wall_per_6s"] / fwrow["wall_per_6s"],
            "speedup_total": other["total_per_6s"] / fwrow["total_per_6s"],
            "flexwing_equal_or_better": e_h <= other["error"],
        }

    out.append(entry(default, "default"))
    err_h = {id(r): max_error(r["_t"], r["_y"], ref["t"], ref["tip_y"], h) for r in ladder}
    resolution = other.get("ref_check_on_horizon", float("nan"))
    strict = [r for r in ladder if err_h[id(r)] <= other["error"]]
    loose = [r for r in ladder if err_h[id(r)] <= max(other["error"], resolution)]
    if strict:
        best = min(strict, key=lambda r: r["wall_per_6s"])
        out.append(entry(best, "cheapest at equal/better accuracy"))
    elif loose:
        best = min(loose, key=lambda r: r["wall_per_6s"])
        out.append(entry(best, f"cheapest within the ref's resolution ({resolution:.0e} m)"))
    else:
        tight = min(ladder, key=lambda r: err_h[id(r)])
        out.append(entry(tight, "most accurate tried (NOT equal accuracy)"))
    return out


def main(argv=None) -> dict:
    p = argparse.ArgumentParser(description="flexwing on the paper's models (issue 4)")
    p.add_argument("--quick", action="store_true",
                   help="smoke mode: 0.2 s horizons, 1 repeat, short recipe and baseline")
    p.add_argument("--models", nargs="+", default=MODELS, choices=MODELS)
    p.add_argument("--elastic", nargs="+", default=ELASTIC, choices=ELASTIC)
    p.add_argument("--repeats", type=int, default=5, help="timed runs per model after warm-up [5]")
    p.add_argument("--cold-repeats", type=int, default=3, help="cold-start processes per model [3]")
    p.add_argument("--ladder-repeats", type=int, default=3, help="timed runs per ladder setting [3]")
    p.add_argument("--horizon", type=float, default=None,
                   help="override every model's t_end (default: the presets')")
    p.add_argument("--recipe-horizon", type=float, default=1.0,
                   help="simulated seconds of the paper's recipe, scaled to 6 s [1.0]")
    p.add_argument("--baseline-horizon", type=float, default=1.0,
                   help="simulated seconds of the numpy baseline, scaled to 6 s [1.0]")
    p.add_argument("--baseline-rtol", type=float, default=1e-8)
    p.add_argument("--baseline-atol", type=float, default=1e-10)
    p.add_argument("--no-recipe", action="store_true")
    p.add_argument("--no-baseline", action="store_true")
    p.add_argument("--refresh", action="store_true", help="recompute the cached references")
    p.add_argument("--ref-method", default=DEFAULT_REF_METHOD,
                   help="reference method: rk65 (rtol 1e-10, atol 1e-12) or rk6 (dt 1e-6), for all "
                        f"models or per model, e.g. 'rk65,model-3=rk6' [{DEFAULT_REF_METHOD}]")
    p.add_argument("--no-ref-check", action="store_true",
                   help="skip the reference's self-check run (halves the reference cost)")
    p.add_argument("--cpu", type=int, default=None, help="pin this process (and children) to a CPU")
    p.add_argument("--out", type=Path, default=None)
    args = p.parse_args(argv)
    if args.quick:
        args.horizon = args.horizon or 0.2
        args.repeats = 1
        args.cold_repeats = 1
        args.ladder_repeats = 1
        args.recipe_horizon = min(args.recipe_horizon, 0.01)
        args.baseline_horizon = min(args.baseline_horizon, 0.01)
    out_path = args.out or RESULTS / ("paper_models_quick.json" if args.quick else "paper_models.json")
    pin_cpu(args.cpu)
    sys.path.insert(0, str(HERE))
    log = lambda m: print(m, file=sys.stderr, flush=True)  # noqa: E731

    result = {"machine_start": machine_info(), "args": {k: (str(v) if isinstance(v, Path) else v)
                                                          for k, v in vars(args).items()}}
    log("models ...")
    rows = bench_models(args, log)
    result["models"] = rows
    if "model-R" in args.models and "paper" in args.elastic and args.horizon is None:
        result["model_R_paper_preset"] = model_r_default(log)

    h6 = args.horizon  # Model 1's horizon for the comparisons
    ref1 = reference("model-1", "paper", h6, False, log, ref_method_for(args.ref_method, "model-1"),
                     not args.no_ref_check)
    log("ladder of flexwing settings on Model 1 (paper force) ...")
    ladder = bench_ladder(args, ref1, log)
    result["ladder"] = [{k: v for k, v in r.items() if not k.startswith("_")} for r in ladder]
    default = ladder[0]
    comps = []
    if not args.no_recipe:
        result["recipe"] = recipe = bench_recipe(args, ref1, log)
        comps += speedups(default, ladder, recipe, ref1)
    if not args.no_baseline:
        result["baseline"] = baseline = bench_baseline(args, ref1, log)
        comps += speedups(default, ladder, baseline, ref1)
    result["speedups"] = comps
    result["machine_end"] = machine_info()
    write_json(out_path, result)

    # --- report
    m = result["machine_start"]
    print(f"flexwing {m['flexwing']} on {m['cpu']} ({m['cpus']} CPUs), load average at start "
          f"{m['load_average'][0]:.2f}, at end {result['machine_end']['load_average'][0]:.2f}; "
          f"git {m['git_commit'][:10]}{' (src modified)' if m['src_dirty'] else ''}")
    print(f"\nDefault settings against the reference (ref: rk65 = rtol 1e-10 atol 1e-12, check at "
          f"rtol 1e-9 atol 1e-11; rk6 = dt 1e-6, check at dt 2e-6); wall = "
          f"integration, median of {args.repeats} warm runs; total = whole fw.simulate; cold = fresh "
          f"process with a warm cache (median of {args.cold_repeats}). Targets: error <= 1e-4 m, "
          f"wall <= 0.05 s x t_end / 6 s.")
    print_table(rows, [
        ("model", "model", ""), ("elastic", "elastic", ""), ("integrator", "default integrator", ""),
        ("t_end", "t_end", ".3g"),
        ("steps", "steps", "d"), ("rejected", "rej", "d"), ("force_evaluations", "f-evals", "d"),
        ("tangents", "tangents", "d"), ("newton_per_step", "Newton/step", ".2f"),
        ("wall_ms", "wall ms", ".1f"), ("total_ms", "total ms", ".1f"), ("target_ms", "target ms", ".1f"),
        ("cold_process_s", "cold s", ".2f"), ("error", "error m", ".2e"), ("ref_method", "ref", ""),
        ("ref_check", "ref check m", ".1e"),
        ("ok", "targets", ""),
    ])
    for r in rows:
        if r["note"]:
            print(f"  {r['model']} {r['elastic']}: {r['note']}")
        if r["cold_error"]:
            print(f"  {r['model']} {r['elastic']}: cold start failed: {r['cold_error']}")
    if "model_R_paper_preset" in result:
        d = result["model_R_paper_preset"]
        print(f"  model-R paper as the preset runs it (t_end 3.5 s, {d['integrator']}): {d['status']}"
              + (f" at t = {d['time']:.4g} s ({d['reason']})" if d["status"] != "completed" else
                 f" (tip y max {d['tip_y_max']:.3f} m; not comparable: no converged reference "
                 "beyond ~1.45 s)"))
    print("\nModel 1 (paper force): flexwing settings (wall and total per 6 s simulated)")
    print_table(ladder, [("setting", "setting", ""), ("steps", "steps", "d"),
                         ("force_evaluations", "f-evals", "d"), ("wall_per_6s", "wall s", ".4f"),
                         ("total_per_6s", "total s", ".4f"), ("error", "error m", ".2e")])
    for key in ("recipe", "baseline"):
        if key in result:
            o = result[key]
            print(f"\n{o['setting']}: {o['horizon_s']:g} s simulated in {o['wall_s']:.2f} s"
                  + (f" (scaled x{6.0 / o['horizon_s']:g} to 6 s: {o['wall_per_6s']:.1f} s)" if o["scaled"] else "")
                  + f"; error on [0, {o['horizon_s']:g}] s: {o['error']:.2e} m")
            if key == "recipe":
                print(f"  reference self-check on that horizon: {o['ref_check_on_horizon']:.1e} m "
                      "(the recipe's error is measured to about this level)")
            else:
                a = o["agreement"]
                print(f"  independent implementation: acceleration agrees with flexwing to "
                      f"{a['rhs_max_rel_diff']:.1e} (relative, {a['samples']} random states); f1 "
                      f"{a['f1_numpy']:.6f} vs {a['f1_flexwing']:.6f} Hz; {o['rhs_us']:.1f} us per rhs call")
    if comps:
        print("\nSpeed-ups (wall of the integration per 6 s simulated; errors on the other side's horizon)")
        print_table(comps, [
            ("comparison", "comparison", ""), ("flexwing_setting", "flexwing setting", ""),
            ("flexwing_error_on_horizon", "fw err", ".1e"),
            ("other_error_on_horizon", "other err", ".1e"), ("flexwing_wall_per_6s", "fw s", ".4f"),
            ("other_wall_per_6s", "other s", ".1f"), ("speedup_wall", "speed-up", ".0f"),
            ("speedup_total", "(total)", ".0f"),
        ])
    print(f"\nwritten {out_path}")
    return result


if __name__ == "__main__":
    main()
