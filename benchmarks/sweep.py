"""Sweep scaling: a frequency sweep of Model 1 with 1 and with N local workers.

    python benchmarks/sweep.py                # 40 points, f_F/f_1 = 0.1 .. 2.0, 1 and 2 workers
    python benchmarks/sweep.py --points 4 --t-end 1.2   # a quick check of the script itself

Each point runs ramp + 5 flapping cycles of its own frequency (the sweep's default) unless
--t-end is given. Every measurement is one ``flexwing sweep ... --workers N`` command in a
fresh process, timed from start to exit (Python imports and the numba cache load included, as
a user sees them): with 1 worker the points run in that process, with N > 1 on its spawned
process pool (whose start is then part of the time). Parallel efficiency = T_1 / (N T_N).
Every run writes a fresh store in a temporary directory (nothing is resumed).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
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
    out = root / f"w{workers}.zarr"
    cmd = [sys.executable, "-c", "from flexwing.cli import main; main()", "sweep", args.model,
           "--vary", f"flapping.frequency_ratio={args.start}:{args.stop}:{args.points}",
           "--workers", str(workers), "--out", str(out), "--no-progress", "--json"]
    if args.t_end is not None:
        cmd += ["--t-end", str(args.t_end)]
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        raise SystemExit(f"flexwing sweep failed ({proc.returncode}): {proc.stderr}")
    summary = json.loads(proc.stdout.strip().splitlines()[-1])
    ds = open_sweep(out)
    return {
        "workers": workers,
        "executor": summary["executor"],
        "wall_s": wall,
        "sweep_wall_s": summary["wall_seconds"],
        "point_seconds_sum": float(np.nansum(ds.wall_seconds.values)),
        "ok": summary["ok"],
        "failed": summary["failed"],
        "tip_peak_to_peak": ds.tip_peak_to_peak.values.tolist(),
    }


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
    ap.add_argument("--json", type=Path, help="also write the figures to this JSON file")
    args = ap.parse_args()

    load = os.getloadavg()
    rows = []
    with tempfile.TemporaryDirectory(prefix="flexwing-bench-") as tmp:
        for n in args.workers:
            rows.append(measure(args, n, Path(tmp)))
            r = rows[-1]
            print(f"{n} worker(s) [{r['executor']}]: {r['wall_s']:.2f} s wall "
                  f"({r['sweep_wall_s']:.2f} s in run_sweep), {r['point_seconds_sum']:.2f} s of "
                  f"point time, {r['ok']} ok / {r['failed']} failed", flush=True)
    base = next((r for r in rows if r["workers"] == 1), None)
    for r in rows:
        if base is not None and r is not base:
            same = np.array_equal(np.asarray(r["tip_peak_to_peak"]),
                                  np.asarray(base["tip_peak_to_peak"]), equal_nan=True)
            r["speedup"] = base["wall_s"] / r["wall_s"]
            r["parallel_efficiency"] = r["speedup"] / r["workers"]
            print(f"{r['workers']} workers: speedup {r['speedup']:.2f}, parallel efficiency "
                  f"{100 * r['parallel_efficiency']:.0f} %; same numbers as 1 worker: {same}")
    report = {
        "model": args.model,
        "points": args.points,
        "frequency_ratio": [args.start, args.stop],
        "t_end": args.t_end if args.t_end is not None else "ramp + 5 cycles",
        "cpu_count": os.cpu_count(),
        "load_average_before": load,
        "load_average_after": os.getloadavg(),
        "machine": platform.platform(),
        "runs": [{k: v for k, v in r.items() if k != "tip_peak_to_peak"} for r in rows],
    }
    print(f"load average before {load[0]:.2f}, after {report['load_average_after'][0]:.2f} "
          f"({report['cpu_count']} cores)")
    if args.json:
        args.json.write_text(json.dumps(report, indent=2))


if __name__ == "__main__":
    main()
