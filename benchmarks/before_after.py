#!/usr/bin/env python
"""Speed of two source trees of flexwing on the presets, measured in one run.

    python benchmarks/before_after.py --before /path/to/old/src [--after src] [--repeats 5]
                                      [--models model-0 model-1 model-1+air ...]

For each preset (default settings, one core) a fresh interpreter per tree and repeat, the two
trees alternating, runs the model once to warm up and then ``--repeats`` times, and reports
the medians of the integration time (``attrs["wall_seconds"]``), of the post-processing
(``build_result``, or ``build_dataset`` in older trees) and of the whole ``fw.simulate`` call (wall and CPU time), with the
after/before ratios (``NAME+air``: the preset with ``[aero] model = "strip"`` at 8 m/s). The
machine is shared and noisy: read the ratios, which come from the
same run, and prefer the CPU column when other jobs run.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path

WORKER = r"""
import json, sys, time
import flexwing as fw
sim = sys.modules.get("flexwing.simulation") or sys.modules["flexwing.simulate"]
model, repeats = sys.argv[1], int(sys.argv[2])
post = []
# the post-processing: build_result (numpy) in newer trees, build_dataset in older ones
name = "build_result" if hasattr(sim, "build_result") else "build_dataset"
orig = getattr(sim, name)
def timed(*a, **k):
    t0 = time.perf_counter(); ds = orig(*a, **k); post.append(time.perf_counter() - t0); return ds
setattr(sim, name, timed)
model, _, extra = model.partition("+")  # NAME+air: with the strip aerodynamics at 8 m/s
over = ["simulation.t_end=1.4"] if model == "model-R" else []
if extra == "air":
    over += ["aero.model=strip", "aero.forward_speed=8"]
fw.simulate(model, overrides=over)
out = {"wall": [], "post": [], "total": [], "cpu": [], "steps": 0}
post.clear()
for _ in range(repeats):
    t0 = time.perf_counter()
    c0 = time.process_time()
    ds = fw.simulate(model, overrides=over)
    out["cpu"].append(time.process_time() - c0)
    out["total"].append(time.perf_counter() - t0)
    out["wall"].append(ds.attrs["wall_seconds"])
    out["steps"] = int(ds.attrs["stats_steps"])
out["post"] = post
print(json.dumps(out))
"""


def run(tree: Path, model: str, repeats: int) -> dict:
    env = dict(os.environ, PYTHONPATH=str(tree), OMP_NUM_THREADS="1", NUMBA_NUM_THREADS="1")
    res = subprocess.run([sys.executable, "-c", WORKER, model, str(repeats)], env=env,
                         capture_output=True, text=True, check=True)
    return json.loads(res.stdout.strip().splitlines()[-1])


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--before", type=Path, required=True, help="src/ of the old tree")
    p.add_argument("--after", type=Path, default=Path(__file__).resolve().parent.parent / "src")
    p.add_argument("--models", nargs="+", default=["model-1", "model-2", "model-R", "model-3"])
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--rounds", type=int, default=2, help="alternating processes per tree")
    args = p.parse_args()
    print(f"{'model':10s} {'integration ms':>22s} {'post-processing ms':>22s} "
          f"{'simulate ms':>22s} {'steps':>11s}")
    print(f"{'':10s} {'before  after  ratio':>22s} {'before  after  ratio':>22s} "
          f"{'before  after  ratio':>22s} {'bef  aft':>11s}")
    for model in args.models:
        got = {side: {"wall": [], "post": [], "total": [], "cpu": []}
               for side in ("before", "after")}
        steps = {}
        for _ in range(args.rounds):
            for side, tree in (("before", args.before), ("after", args.after)):
                r = run(tree, model, args.repeats)
                for k in ("wall", "post", "total", "cpu"):
                    got[side][k] += r[k]
                steps[side] = r["steps"]
        cells = []
        for k in ("wall", "post", "total", "cpu"):
            b = 1e3 * statistics.median(got["before"][k])
            a = 1e3 * statistics.median(got["after"][k])
            cells.append(f"{b:7.1f} {a:6.1f} {a / b:6.2f}")
        print(f"{model:10s} {cells[0]:>22s} {cells[1]:>22s} {cells[2]:>22s} {cells[3]:>22s} "
              f"{steps['before']:5d} {steps['after']:5d}", flush=True)


if __name__ == "__main__":
    main()
