#!/usr/bin/env python
"""Cost and accuracy of the implicit integrators against the tolerance (issue 23).

For each case (a preset, an elastic model, optionally damping or air) and each rtol of
``--rtols`` (atol = rtol / 100), one run of ``--integrator`` (default radau5) over
``--t-end`` simulated seconds: steps, rejected steps, Newton iterations per step and the wall
time of the integration (``Dataset.attrs["wall_seconds"]``), and the growth of the steps per
decade of rtol between the first and the last rtol that ran (radau5's error estimate is of
order 3, so ``steps ~ rtol^-1/4``: 1.8x per decade; the issue's bound is 2.5x).

``--errors`` adds the tip error ``max_t |r_T - r_T,ref|`` over the output samples against an
independent reference, explicit ``rk65`` at rtol 1e-11, atol 1e-12 (cached in
``benchmarks/results/tolerance_ref_*.npy``), and the reference's own check (rk65 at rtol
1e-10 against it).

Runs that hit ``--max-steps`` step attempts (a tree whose steps collapse) are shown as
``>N``. Default: Model 1, both elastic models, 0.5 s, rtol 1e-6..1e-10 (about a minute with a
warm numba cache). ``--full``: Models 1, 2, R, 3, both elastic models, each without damping,
with Rayleigh and with Kelvin-Voigt damping (ratio 0.01), with air (strip theory, 8 m/s) and
with air whose stall switch is a smooth blend (``air-blend``).

    python benchmarks/tolerance.py                     # quick table
    python benchmarks/tolerance.py --full --errors     # the full table with tip errors
    PYTHONPATH=OLD/src python benchmarks/tolerance.py  # another tree

Writes ``benchmarks/results/tolerance[_full].json``.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ.setdefault(_var, "1")  # one core: no BLAS or numba threads

import argparse  # noqa: E402
import hashlib  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

import flexwing as fw  # noqa: E402

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "results"
RTOLS = [1e-6, 1e-7, 1e-8, 1e-9, 1e-10]
VARIANTS = {
    "none": [],
    "rayleigh": ["damping.model=rayleigh", "damping.ratio=0.01"],
    "kelvin-voigt": ["damping.model=viscoelastic", "damping.ratio=0.01"],
    "air": ["aero.model=strip", "aero.forward_speed=8"],
    # the same with a smooth (C1) stall blend instead of DeLaurier's switch, a force jump that
    # the error control has to step through at every crossing of the stall angle
    "air-blend": ["aero.model=strip", "aero.forward_speed=8", "aero.stall_transition_deg=3"],
}
QUICK_CASES = [("model-1", "exact", "none"), ("model-1", "paper", "none")]
FULL_MODELS = ["model-1", "model-2", "model-R", "model-3"]
REFERENCE = ["simulation.integrator=rk65", "simulation.rtol=1e-11", "simulation.atol=1e-12"]
REFERENCE_CHECK = ["simulation.integrator=rk65", "simulation.rtol=1e-10", "simulation.atol=1e-12"]


def tip(ds) -> np.ndarray:
    return np.stack([ds["x"].values[:, -1], ds["y"].values[:, -1]], axis=1)


def case_overrides(model: str, elastic: str, variant: str, t_end: float) -> list[str]:
    return [f"simulation.t_end={t_end}", f"simulation.elastic={elastic}", *VARIANTS[variant]]


def reference(model, elastic, variant, t_end, refresh=False):
    """Tip of the rk65 reference and its check (the difference to a looser rk65 run)."""
    base = case_overrides(model, elastic, variant, t_end)
    key = hashlib.sha1(repr((model, base, REFERENCE, fw.__version__)).encode()).hexdigest()[:12]
    path = RESULTS / f"tolerance_ref_{model}_{elastic}_{variant}_{key}.npy"
    if path.exists() and not refresh:
        ref = np.load(path)
    else:
        ref = tip(fw.simulate(model, overrides=base + REFERENCE))
        RESULTS.mkdir(exist_ok=True)
        np.save(path, ref)
    check = float(np.abs(tip(fw.simulate(model, overrides=base + REFERENCE_CHECK)) - ref).max())
    return ref, check


def run(model, elastic, variant, t_end, integrator, rtol, max_steps):
    over = case_overrides(model, elastic, variant, t_end) + [
        f"simulation.integrator={integrator}", f"simulation.rtol={rtol}",
        f"simulation.atol={rtol / 100}", f"simulation.max_steps={max_steps}"]
    try:
        ds = fw.simulate(model, overrides=over)
    except fw.SimulationError as exc:
        return {"rtol": rtol, "failed": str(exc.reason)}, None
    a = ds.attrs
    steps = int(a["stats_steps"])
    return {"rtol": rtol, "steps": steps, "rejected": int(a["stats_rejected"]),
            "newton_per_step": a["stats_newton_iterations"] / max(1, steps),
            "wall": float(a["wall_seconds"])}, tip(ds)


def growth(rows) -> float | None:
    """Steps' factor per decade of rtol between the loosest and the tightest run (None if a
    run did not complete)."""
    ok = [r for r in rows if "steps" in r]
    if len(ok) < 2 or len(ok) < len(rows):
        return None
    a, b = ok[0], ok[-1]
    decades = math.log10(a["rtol"] / b["rtol"])
    return (b["steps"] / a["steps"]) ** (1 / decades) if decades > 0 else None


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--full", action="store_true", help="Models 1, 2, R, 3 x elastic x "
                   "(none, rayleigh, kelvin-voigt, air, air-blend)")
    p.add_argument("--models", nargs="+", help="presets (default: model-1; --full: 1, 2, R, 3)")
    p.add_argument("--elastic", nargs="+", default=["exact", "paper"])
    p.add_argument("--variants", nargs="+", choices=list(VARIANTS),
                   help="default: none; --full: all")
    p.add_argument("--t-end", type=float, default=0.5)
    p.add_argument("--rtols", type=float, nargs="+", default=RTOLS)
    p.add_argument("--integrator", default="radau5")
    p.add_argument("--max-steps", type=int, default=300_000,
                   help="step attempts before a run is cut off (shown as >N)")
    p.add_argument("--errors", action="store_true", help="tip errors against rk65 (slow: "
                   "about 10 s a case for 0.5 s of the exact model)")
    p.add_argument("--refresh", action="store_true", help="recompute the references")
    p.add_argument("--out", type=Path)
    args = p.parse_args(argv)

    models = args.models or (FULL_MODELS if args.full else ["model-1"])
    variants = args.variants or (list(VARIANTS) if args.full else ["none"])
    cases = [(m, e, v) for m in models for e in args.elastic for v in variants]
    if not (args.full or args.models or args.variants):
        cases = QUICK_CASES
    print(f"flexwing {fw.__version__} from {Path(fw.__file__).parent}; {args.integrator}, "
          f"t_end {args.t_end} s, atol = rtol/100; load {os.getloadavg()[0]:.2f}")
    header = f"{'case':32s} {'rtol':>7s} {'steps':>8s} {'rej':>6s} {'N/step':>6s} {'wall s':>8s}"
    if args.errors:
        header += f" {'tip err m':>10s}"
    print(header)
    out = []
    t_start = time.perf_counter()
    for model, elastic, variant in cases:
        label = f"{model} {elastic} {variant}"
        ref = check = None
        if args.errors:
            ref, check = reference(model, elastic, variant, args.t_end, args.refresh)
        rows = []
        for rtol in args.rtols:
            row, tp = run(model, elastic, variant, args.t_end, args.integrator, rtol,
                          args.max_steps)
            if ref is not None and tp is not None:
                row["tip_error"] = float(np.abs(tp - ref).max())
            rows.append(row)
            if "steps" in row:
                line = (f"{label:32s} {rtol:7.0e} {row['steps']:8d} {row['rejected']:6d} "
                        f"{row['newton_per_step']:6.2f} {row['wall']:8.3f}")
                if "tip_error" in row:
                    line += f" {row['tip_error']:10.2e}"
            else:
                shown = f">{args.max_steps}" if "step limit" in row["failed"] else "failed"
                line = f"{label:32s} {rtol:7.0e} {shown:>8s}  ({row['failed']})"
            print(line, flush=True)
        g = growth(rows)
        summary = (f"{label:32s} steps x{g:.2f} per decade" if g else
                   f"{label:32s} steps per decade: - (a run did not complete)")
        if check is not None:
            summary += f"; reference check {check:.1e} m"
        print(summary, flush=True)
        out.append({"model": model, "elastic": elastic, "variant": variant, "rows": rows,
                    "growth_per_decade": g, "reference_check": check})
    print(f"total {time.perf_counter() - t_start:.0f} s; load {os.getloadavg()[0]:.2f}")
    path = args.out or RESULTS / ("tolerance_full.json" if args.full else "tolerance.json")
    RESULTS.mkdir(exist_ok=True)
    path.write_text(json.dumps({"args": {k: (str(v) if isinstance(v, Path) else v)
                                         for k, v in vars(args).items()},
                                "flexwing": fw.__version__, "cases": out}, indent=1))
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
