"""Sweep scaling: a frequency sweep of Model 1 with 1 and with N local workers.

    python benchmarks/sweep.py                # 40 points, f_F/f_1 = 0.1 .. 2.0, 1 and 2 workers
    python benchmarks/sweep.py --repeat 5     # medians of 5 runs of each (interleaved)
    python benchmarks/sweep.py --points 4 --t-end 1.2 --repeat 1   # a quick check of the script

Each point runs ramp + 5 flapping cycles of its own frequency (the sweep's default) unless
--t-end is given. Every measurement is one ``flexwing sweep ... --workers N`` command in a
fresh process, timed from start to exit (Python imports and the numba cache load included, as
a user sees them): with 1 worker the points run in that process, with N > 1 on its warm
process pool (the driver loads the package and the kernels once, then forks its workers,
which inherit them), whose start is then part of the time. Parallel efficiency = T_1 / (N T_N), per repeat (the
runs of one repeat follow each other) and as the median over the repeats; the CPU time
(user + sys of the command and its workers) is printed beside each wall time. On a machine
that others load, the wall times say little; the CPU times still do, and the script also
prints the efficiency they imply on N free cores, CPU_1 / ((N - 1) S + CPU_N), with S the CPU
time of the driver's start before its workers exist (imports, validation and warm-up, measured
on their own): everything after S shared perfectly among the N cores. One untimed
run first fills numba's cache if a kernel was edited. Every run writes a fresh store in a
temporary directory (nothing is resumed).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from flexwing.sweep import open_sweep


def measure(args, workers: int, root: Path) -> dict:
    """One ``flexwing sweep`` command in a fresh process (imports and numba cache load
    included, as a user sees it)."""
    root.mkdir(parents=True, exist_ok=True)  # --out's folder must exist
    out = root / f"w{workers}.zarr"
    cmd = [sys.executable, "-c", "from flexwing.cli import main; main()", "sweep", args.model,
           "--vary", f"flapping.frequency_ratio={args.start}:{args.stop}:{args.points}",
           "--workers", str(workers), "--out", str(out), "--no-progress", "--json"]
    if args.t_end is not None:
        cmd += ["--t-end", str(args.t_end)]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    if proc.returncode != 0:
        raise SystemExit(f"flexwing sweep failed ({proc.returncode}): {proc.stderr}")
    summary = json.loads(proc.stdout.strip().splitlines()[-1])
    ds = open_sweep(out)
    return {
        "workers": workers,
        "executor": summary["executor"],
        "wall_s": wall,
        "cpu_s": cpu,
        "sweep_wall_s": summary["wall_seconds"],
        "point_seconds_sum": float(np.nansum(ds.wall_seconds.values)),
        "ok": summary["ok"],
        "failed": summary["failed"],
        "tip_peak_to_peak": ds.tip_peak_to_peak.values.tolist(),
    }


def startup_cpu(args) -> tuple[float, str]:
    """CPU seconds of what the driver does before its workers start: Python, the imports of
    ``flexwing sweep``, the validation of the sweep and its warm-up (:func:`warm`, before it
    forks the workers): the part no worker can share; and the start method it would use."""
    code = ("from flexwing.cli import main; from flexwing.sweep import Sweep, warm, "
            f"start_method; sw = Sweep({args.model!r}, ['flapping.frequency_ratio={args.start}:"
            f"{args.stop}:{args.points}']); warm(sw.configs[(0,)].model_dump(exclude_none=True));"
            " print(start_method())")
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    proc = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True,
                          text=True)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime), \
        proc.stdout.strip()


def fill_cache(args, root: Path) -> None:
    """One short untimed sweep: compiles the kernels into numba's cache if one was edited."""
    quick = argparse.Namespace(**{**vars(args), "points": 2, "t_end": 0.05})
    measure(quick, 1, root / "cache")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--model", default="model-1")
    ap.add_argument("--points", type=int, default=40)
    ap.add_argument("--start", type=float, default=0.1, help="first f_F/f_1")
    ap.add_argument("--stop", type=float, default=2.0, help="last f_F/f_1")
    ap.add_argument("--t-end", type=float, default=None,
                    help="fixed end time [s] (default: ramp + 5 cycles)")
    ap.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--repeat", type=int, default=3, help="runs of each worker count")
    ap.add_argument("--json", type=Path, help="also write the figures to this JSON file")
    args = ap.parse_args()
    if args.repeat < 1:
        ap.error(f"--repeat = {args.repeat}: must be >= 1")

    load = os.getloadavg()
    runs = []  # one dict {workers: row} per repeat
    with tempfile.TemporaryDirectory(prefix="flexwing-bench-") as tmp:
        fill_cache(args, Path(tmp))
        starts = [startup_cpu(args) for _ in range(3)]
        serial_start = statistics.median(cpu for cpu, _ in starts)
        print(f"the driver's start before its workers (imports, validation, warm-up; the pool "
              f"starts them by {starts[0][1]}): {serial_start:.2f} s CPU", flush=True)
        for k in range(args.repeat):
            rows = {}
            for n in args.workers:
                r = rows[n] = measure(args, n, Path(tmp) / f"r{k}")
                print(f"run {k + 1}: {n} worker(s) [{r['executor']}]: {r['wall_s']:.2f} s wall, "
                      f"{r['cpu_s']:.2f} s CPU ({r['sweep_wall_s']:.2f} s in run_sweep), "
                      f"{r['point_seconds_sum']:.2f} s of point time, {r['ok']} ok / "
                      f"{r['failed']} failed", flush=True)
            runs.append(rows)
    report_runs = []
    base_n = 1 if 1 in args.workers else None
    for k, rows in enumerate(runs):
        base = rows.get(base_n)
        for n, r in rows.items():
            if base is not None and n != base_n:
                r["same_numbers_as_1_worker"] = bool(np.array_equal(
                    np.asarray(r["tip_peak_to_peak"]), np.asarray(base["tip_peak_to_peak"]),
                    equal_nan=True))
                r["speedup"] = base["wall_s"] / r["wall_s"]
                r["parallel_efficiency"] = r["speedup"] / n
            report_runs.append({"repeat": k + 1, **{key: v for key, v in r.items()
                                                    if key != "tip_peak_to_peak"}})
    medians = {}
    for n in args.workers:
        rows = [rows[n] for rows in runs]
        med = {"workers": n, "wall_s": statistics.median(r["wall_s"] for r in rows),
               "cpu_s": statistics.median(r["cpu_s"] for r in rows)}
        if "parallel_efficiency" in rows[0]:
            med["parallel_efficiency"] = statistics.median(r["parallel_efficiency"]
                                                           for r in rows)
            same = all(r["same_numbers_as_1_worker"] for r in rows)
            print(f"{n} workers: median wall {med['wall_s']:.2f} s (1 worker: "
                  f"{medians[base_n]['wall_s']:.2f} s), median parallel efficiency "
                  f"{100 * med['parallel_efficiency']:.0f} % over {len(rows)} repeats (per "
                  "repeat: " + ", ".join(f"{100 * r['parallel_efficiency']:.0f} %"
                                        for r in rows)
                  + f"); same numbers as 1 worker: {same}")
        if n != base_n and base_n in medians:
            med["cpu_bound_efficiency"] = medians[base_n]["cpu_s"] / (
                (n - 1) * serial_start + med["cpu_s"])
            print(f"{n} workers: median CPU {med['cpu_s']:.2f} s (1 worker: "
                  f"{medians[base_n]['cpu_s']:.2f} s); the efficiency these CPU times imply on "
                  f"{n} free cores: {100 * med['cpu_bound_efficiency']:.0f} %")
        medians[n] = med
    report = {
        "model": args.model,
        "points": args.points,
        "frequency_ratio": [args.start, args.stop],
        "t_end": args.t_end if args.t_end is not None else "ramp + 5 cycles",
        "cpu_count": os.cpu_count(),
        "load_average_before": load,
        "load_average_after": os.getloadavg(),
        "machine": platform.platform(),
        "driver_start_cpu_s": serial_start,
        "runs": report_runs,
        "medians": list(medians.values()),
    }
    print(f"load average before {load[0]:.2f}, after {report['load_average_after'][0]:.2f} "
          f"({report['cpu_count']} cores)")
    if args.json:
        args.json.write_text(json.dumps(report, indent=2))


if __name__ == "__main__":
    main()
