#!/usr/bin/env python
"""Wall time per simulated second against the number of elements n_e (issue 4).

Model 1 (SHF, 25 deg, f_F = 0.2 f_1 of each mesh's own f_1) with the default integrator and
n_e = 5, 10, 20, 40, 80, for each elastic model. Reports steps, force evaluations, Newton
iterations per step, the median integration wall time over ``--repeats`` warm runs, the wall
per simulated second, per step and per force evaluation, and the growth exponent
``d log(wall) / d log(n_e)`` (between neighbours and a least-squares fit; the aim is <= 1,
no worse than linear). The same exponent per step separates the cost of one step from the
change in the number of steps.

Writes ``benchmarks/results/scaling.json`` (``scaling_quick.json`` with ``--quick``).
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import math  # noqa: E402
import statistics  # noqa: E402
import sys  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

import flexwing as fw  # noqa: E402

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from paper_models import machine_info, pin_cpu, print_table, write_json  # noqa: E402

ELEMENTS = [5, 10, 20, 40, 80]


def slope(x, y) -> float:
    lx, ly = np.log(np.asarray(x, float)), np.log(np.asarray(y, float))
    return float(np.polyfit(lx, ly, 1)[0])


def run_one(model: str, n_e: int, elastic: str, t_end: float, repeats: int, extra: list[str]) -> dict:
    cfg = fw.load_config(model, [f"mesh.elements={n_e}", f"simulation.elastic={elastic}",
                                 f"simulation.t_end={t_end}", *extra])
    ds = fw.simulate(cfg)  # warm-up (and compile for a new n_e: shapes are runtime values)
    walls = []
    for _ in range(repeats):
        ds = fw.simulate(cfg)
        walls.append(float(ds.attrs["wall_seconds"]))
    a = ds.attrs
    wall = statistics.median(walls)
    steps = int(a["stats_steps"])
    fe = int(a["stats_force_evaluations"])
    return {
        "n_e": n_e,
        "elastic": elastic,
        "t_end": t_end,
        "f1_hz": float(a["f1_hz"]),
        "steps": steps,
        "rejected": int(a["stats_rejected"]),
        "force_evaluations": fe,
        "tangents": int(a["stats_tangents"]),
        "newton_per_step": int(a["stats_newton_iterations"]) / max(steps, 1),
        "wall_median": wall,
        "wall_min": min(walls),
        "wall_per_sim_s": wall / t_end,
        "us_per_step": 1e6 * wall / max(steps, 1),
        "us_per_force_eval": 1e6 * wall / max(fe, 1),
        "tip_y_max": float(ds.y.sel(point="T").max()),
        "repeats": repeats,
    }


def main(argv=None) -> dict:
    p = argparse.ArgumentParser(description="wall time per simulated second against n_e")
    p.add_argument("--quick", action="store_true", help="smoke mode: t_end 0.1 s, 1 repeat")
    p.add_argument("--model", default="model-1")
    p.add_argument("--elements", type=int, nargs="+", default=ELEMENTS)
    p.add_argument("--elastic", nargs="+", default=["paper", "exact"], choices=["paper", "exact"])
    p.add_argument("--t-end", type=float, default=6.0, help="simulated seconds [6]")
    p.add_argument("--repeats", type=int, default=3, help="timed runs after warm-up [3]")
    p.add_argument("--set", dest="sets", action="append", default=[],
                   help="extra config override, e.g. simulation.integrator=rk65")
    p.add_argument("--cpu", type=int, default=None)
    p.add_argument("--out", type=Path, default=None)
    args = p.parse_args(argv)
    if args.quick:
        args.t_end, args.repeats = min(args.t_end, 0.1), 1
    pin_cpu(args.cpu)
    out = args.out or HERE / "results" / ("scaling_quick.json" if args.quick else "scaling.json")
    result = {"machine_start": machine_info(), "args": {k: str(v) if isinstance(v, Path) else v
                                                          for k, v in vars(args).items()}}
    rows = []
    for elastic in args.elastic:
        for n_e in args.elements:
            print(f"  {args.model} {elastic} n_e = {n_e} ...", file=sys.stderr, flush=True)
            rows.append(run_one(args.model, n_e, elastic, args.t_end, args.repeats, args.sets))
    fits = {}
    for elastic in args.elastic:
        rs = [r for r in rows if r["elastic"] == elastic]
        for a, b in zip(rs, rs[1:]):
            b["exponent_wall"] = math.log(b["wall_median"] / a["wall_median"]) / math.log(b["n_e"] / a["n_e"])
            b["exponent_per_step"] = math.log(b["us_per_step"] / a["us_per_step"]) / math.log(b["n_e"] / a["n_e"])
        if len(rs) > 1:
            n = [r["n_e"] for r in rs]
            fits[elastic] = {
                "exponent_wall": slope(n, [r["wall_median"] for r in rs]),
                "exponent_per_step": slope(n, [r["us_per_step"] for r in rs]),
                "exponent_steps": slope(n, [r["steps"] for r in rs]),
                "exponent_wall_upper_half": slope(n[len(n) // 2:], [r["wall_median"] for r in rs][len(n) // 2:]),
            }
    result["rows"] = rows
    result["fits"] = fits
    result["machine_end"] = machine_info()
    write_json(out, result)

    m = result["machine_start"]
    print(f"{args.model}, default integrator{' + ' + ' '.join(args.sets) if args.sets else ''}, "
          f"t_end {args.t_end:g} s, median of {args.repeats} warm runs; {m['cpu']}, load average "
          f"{m['load_average'][0]:.2f} at start, {result['machine_end']['load_average'][0]:.2f} at end")
    print_table(rows, [
        ("elastic", "elastic", ""), ("n_e", "n_e", "d"), ("f1_hz", "f1 Hz", ".4f"), ("steps", "steps", "d"),
        ("rejected", "rej", "d"), ("force_evaluations", "f-evals", "d"),
        ("newton_per_step", "Newton/step", ".2f"), ("wall_median", "wall s", ".4f"),
        ("wall_per_sim_s", "wall/sim s", ".4f"), ("us_per_step", "us/step", ".1f"),
        ("us_per_force_eval", "us/f-eval", ".2f"), ("exponent_wall", "exp wall", ".2f"),
        ("exponent_per_step", "exp/step", ".2f"),
    ])
    for elastic, f in fits.items():
        verdict = "no worse than linear" if f["exponent_wall"] <= 1.05 else "WORSE than linear"
        print(f"{elastic}: wall ~ n_e^{f['exponent_wall']:.2f} (least squares over n_e; "
              f"n_e >= {args.elements[len(args.elements) // 2]}: n_e^{f['exponent_wall_upper_half']:.2f}), "
              f"per step ~ n_e^{f['exponent_per_step']:.2f}, steps ~ n_e^{f['exponent_steps']:.2f}: {verdict}")
    print(f"written {out}")
    return result


if __name__ == "__main__":
    main()
