#!/usr/bin/env python
"""What a new user waits for: the CPU time of first runs with an empty numba cache.

    python benchmarks/compile_time.py [--src OTHER/src ...] [--repeats 1]

For each source tree (this checkout's ``src`` first, then each ``--src``), in a fresh empty
cache (``XDG_CACHE_HOME`` set to a new temporary folder, so numba's cache starts empty):

1. ``flexwing run model-1`` (the README's first command, without ``--out``): cold;
2. then ``flexwing run model-1`` with air and Rayleigh damping (a further combination of
   terms, the cache holding the first run's kernels);
3. then ``flexwing run model-1`` again: warm (every kernel loaded from the cache).

Printed: CPU seconds (user + sys of the child process, as ``/usr/bin/time`` counts them) and
wall seconds of each, medians over ``--repeats`` (each repeat in a new empty cache). The
trees' rows alternate within a repeat, so a loaded machine slows them alike.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
AIR_DAMPING = ["--set", "aero.model=strip", "--set", "aero.forward_speed=8",
               "--set", "damping.model=rayleigh", "--set", "damping.ratio=0.02"]
STEPS = {"cold model-1": [], "+ air and Rayleigh": AIR_DAMPING, "warm model-1": []}


def _child(src: Path, cache: str, args: list[str]) -> tuple[float, float]:
    """CPU (user + sys) and wall seconds of ``flexwing run model-1 ARGS`` on ``src``."""
    env = {**os.environ, "PYTHONPATH": str(src), "XDG_CACHE_HOME": cache}
    env.pop("NUMBA_CACHE_DIR", None)
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    w0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "flexwing.cli", "run", "model-1", *args], env=env,
                   check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                   cwd=tempfile.gettempdir())
    wall = time.perf_counter() - w0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return cpu, wall


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--src", action="append", default=[], help="another tree's src folder")
    ap.add_argument("--repeats", type=int, default=1)
    args = ap.parse_args()
    trees = [ROOT / "src"] + [Path(s).resolve() for s in args.src]
    rows = {(str(t), step): [] for t in trees for step in STEPS}
    for _ in range(args.repeats):
        for tree in trees:
            with tempfile.TemporaryDirectory(prefix="flexwing-cold-") as cache:
                for step, extra in STEPS.items():
                    rows[(str(tree), step)].append(_child(tree, cache, extra))
    print(f"{'tree':40s} {'run':20s} {'CPU s':>7s} {'wall s':>7s}")
    for (tree, step), vals in rows.items():
        cpu = statistics.median(v[0] for v in vals)
        wall = statistics.median(v[1] for v in vals)
        print(f"{tree[-40:]:40s} {step:20s} {cpu:7.1f} {wall:7.1f}")


if __name__ == "__main__":
    main()
