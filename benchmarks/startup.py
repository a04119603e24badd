#!/usr/bin/env python
"""Start-up cost of the command line (issue 11, item 6: `flexwing run model-1` <= 0.7 s warm).

Every measurement is a fresh process with a warm numba cache and, as on a user's machine, the
modules' bytecode cached (``PYTHONPYCACHEPREFIX``, a folder under the temporary directory;
``--no-bytecode`` keeps an environment's PYTHONDONTWRITEBYTECODE); a warm-up run of each
command comes first and is not counted:

``commands``  median wall time, CPU time (user + sys of the child, from ``os.wait4``) and peak
              RSS of ``--repeats`` runs of: ``python -c pass``; the floor (numpy, pydantic
              and numba imported, numba's target context set up: what any run needs before
              flexwing's own code); ``python -c "import flexwing"``, ``python -c "import
              flexwing.cli"``, ``flexwing run model-1`` and ``flexwing run model-1 --out
              <tmp>.nc``;
``imports``   ``python -X importtime -m flexwing run model-1``: the import time of every
              top-level package that the whole command imports (its modules' own times
              summed), lazy imports during the run included;
``phases``    one fresh process that runs what ``flexwing run`` does, step by step, with CPU
              and wall time, the packages each step imports and the time numba spends loading
              cached kernels in it (the one-off set-up of numba's target context, then each
              kernel); ``NUMBA_DEBUG_CACHE`` is checked for compilations (there must be none).

``--before OLD/src`` (and ``--tree LABEL=SRC``, repeatable) runs the same commands on other
source trees (``PYTHONPATH``), alternating the trees run by run, and prints the CPU-time
ratios to the last tree's (this checkout's, "after", unless ``--tree`` names "after" earlier).
``--report FILE`` prints the tables of a saved JSON again. Writes
``benchmarks/results/startup.json`` (``startup_quick.json`` with ``--quick``).
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import json  # noqa: E402
import statistics  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from dataclasses import asdict, dataclass  # noqa: E402
from pathlib import Path  # noqa: E402

HERE = Path(__file__).resolve().parent
SRC = HERE.parent / "src"
sys.path.insert(0, str(HERE))

TARGET_S = 0.7
TARGET_MB = 150.0

PHASES = r"""
import json, os, sys, tempfile, time

T, W = time.process_time, time.perf_counter
out, model = {}, sys.argv[1]
loads, setup = [], [0.0]

def top_level():  # third-party packages and flexwing
    return {m.split(".")[0] for m in sys.modules if not m.startswith("_")} - set(sys.stdlib_module_names)

class Phase:
    def __init__(self, name):
        self.name = name
    def __enter__(self):
        self.mods, self.c, self.w = top_level(), T(), W()
        self.n, self.s = len(loads), setup[0]
    def __exit__(self, *exc):
        new = sorted(top_level() - self.mods - {"__main__"})
        out[self.name] = {"cpu_s": T() - self.c, "wall_s": W() - self.w,
                          "kernel_setup_s": setup[0] - self.s,
                          "kernel_loads": loads[self.n:], "new_packages": new}

with Phase("import flexwing.cli"):
    import flexwing.cli
    from numba.core import base, caching

# numba's one-off set-up (the target context's registries) and each cached kernel's load
_load, _refresh = caching.Cache.load_overload, base.BaseContext.refresh
def load_overload(self, sig, ctx):
    c = T()
    r = _load(self, sig, ctx)
    loads.append([self._name.split(" ")[1] if " " in self._name else self._name, T() - c])
    return r
def refresh(self):
    c = T()
    _refresh(self)
    setup[0] += T() - c
caching.Cache.load_overload, base.BaseContext.refresh = load_overload, refresh

from flexwing.config import load_config
import flexwing
try:  # the module of the function simulate (named flexwing.simulate in older trees)
    import flexwing.simulation as sim
except ImportError:
    sim = sys.modules["flexwing.simulate"]
with Phase("load_config"):
    config = load_config(model)
with Phase("prepare (modal analysis, system)"):
    prepared = sim.prepare(config)
lean = hasattr(sim, "simulate_result")
with Phase("simulate: integrate, post-process" + ("" if lean else ", Dataset")):
    result = (sim.simulate_result if lean else sim.simulate)(config, prepared=prepared)
out["integration_wall_s"] = float(result.attrs["wall_seconds"])
with Phase("summary"):
    flexwing.cli.run_summary(result)
if lean:
    with Phase("Dataset (to_dataset)"):
        ds = result.to_dataset()
else:
    ds = result
with Phase("save .nc"):
    from flexwing.io import save
    with tempfile.TemporaryDirectory() as tmp:
        save(ds, os.path.join(tmp, "run.nc"))
with Phase("second simulate (warm)"):
    sim.simulate(config)
print(json.dumps(out))
"""


#: What any run needs before flexwing's own code: numpy, pydantic, numba and numba's target
#: context (set up at the first cached kernel that is loaded).
FLOOR = ("import numpy, pydantic, numba\nfrom numba.core.registry import cpu_target\n"
         "cpu_target.target_context.refresh()\ncpu_target.typing_context.refresh()")


@dataclass(frozen=True)
class Run:
    """One child process: wall and CPU seconds, peak RSS (MB), exit status."""

    wall_s: float
    cpu_s: float
    peak_mb: float
    returncode: int
    stderr: str


def run_child(cmd: list[str], env: dict) -> Run:
    t0 = time.perf_counter()
    with tempfile.TemporaryFile("w+") as so, tempfile.TemporaryFile("w+") as se:
        proc = subprocess.Popen(cmd, stdout=so, stderr=se, env=env, text=True)
        _, status, usage = os.wait4(proc.pid, 0)
        wall = time.perf_counter() - t0
        se.seek(0)
        return Run(wall, usage.ru_utime + usage.ru_stime, usage.ru_maxrss / 1024,
                   os.waitstatus_to_exitcode(status), se.read()[-400:])


#: Where the children's bytecode is cached (``PYTHONPYCACHEPREFIX``): outside the source
#: trees, which stay clean, and kept between runs of this script.
PYCACHE = Path(tempfile.gettempdir()) / f"flexwing-startup-pycache-{os.getuid()}"


def tree_env(src: Path, bytecode: bool = True) -> dict:
    """The children's environment: ``src`` first on the path; with ``bytecode``, compiled
    modules cached as on a user's machine (even where PYTHONDONTWRITEBYTECODE is set)."""
    env = dict(os.environ)
    env["PYTHONPATH"] = str(src) + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    env.pop("NUMBA_DEBUG_CACHE", None)
    if bytecode:
        env.pop("PYTHONDONTWRITEBYTECODE", None)
        env["PYTHONPYCACHEPREFIX"] = str(PYCACHE)
    return env


def commands(tmp: Path, model: str) -> dict[str, list[str]]:
    py = sys.executable
    script = Path(py).parent / "flexwing"  # the console script, as a user runs it
    fw = [str(script)] if script.exists() else [py, "-m", "flexwing"]
    return {
        "python -c pass": [py, "-c", "pass"],
        "floor: numpy, pydantic, numba + its set-up": [py, "-c", FLOOR],
        'python -c "import flexwing"': [py, "-c", "import flexwing"],
        'python -c "import flexwing.cli"': [py, "-c", "import flexwing.cli"],
        f"flexwing run {model}": [*fw, "run", model],
        f"flexwing run {model} --out x.nc": [*fw, "run", model, "--out", str(tmp / "x.nc")],
    }


def median_of(runs: list[Run]) -> dict:
    return {"wall_s": statistics.median(r.wall_s for r in runs),
            "cpu_s": statistics.median(r.cpu_s for r in runs),
            "peak_mb": statistics.median(r.peak_mb for r in runs),
            "wall_min_s": min(r.wall_s for r in runs), "repeats": len(runs)}


def import_breakdown(env: dict, model: str) -> dict:
    """Own import times (s) summed per top-level package over the whole ``flexwing run``."""
    p = subprocess.run([sys.executable, "-X", "importtime", "-m", "flexwing", "run", model],
                       env=env, capture_output=True, text=True)
    per: dict[str, float] = {}
    for line in p.stderr.splitlines():
        if not line.startswith("import time:") or "self [us]" in line:
            continue
        own, _, name = line.split(":", 1)[1].split("|")
        top = name.strip().split(".")[0]
        per[top] = per.get(top, 0.0) + int(own) / 1e6
    return dict(sorted(per.items(), key=lambda kv: -kv[1]))


def phases(env: dict, model: str) -> dict:
    p = subprocess.run([sys.executable, "-c", PHASES, model], env={**env, "NUMBA_DEBUG_CACHE": "1"},
                       capture_output=True, text=True)
    if p.returncode:
        raise SystemExit(f"phase run failed:\n{p.stderr[-2000:]}")
    lines = p.stdout.strip().splitlines()
    out = json.loads(lines[-1])
    # numba prints "[cache] data saved to ..." when it compiles and stores a kernel
    out["compiled_kernels"] = [ln.split("'")[1].rsplit("/", 1)[-1] for ln in lines
                               if ln.startswith("[cache] data saved")]
    return out


def machine_info() -> dict:
    """paper_models.machine_info() from a child process: this parent stays small, since a
    child's peak RSS (``ru_maxrss``) counts the parent's memory that it was forked from."""
    code = "import json, paper_models; print(json.dumps(paper_models.machine_info()))"
    p = subprocess.run([sys.executable, "-c", code], cwd=HERE, capture_output=True, text=True,
                       check=True)
    return json.loads(p.stdout.strip().splitlines()[-1])


def write_json(path: Path, obj) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(obj, indent=1) + "\n")


def pin_cpu(cpu: int | None) -> None:
    if cpu is not None and hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {cpu})


def main(argv=None) -> dict:
    p = argparse.ArgumentParser(description="start-up cost of the flexwing command line")
    p.add_argument("--quick", action="store_true", help="smoke mode: 1 repeat")
    p.add_argument("--repeats", type=int, default=7)
    p.add_argument("--model", default="model-1")
    p.add_argument("--before", type=Path, default=None, help="another source tree (its src/)")
    p.add_argument("--tree", action="append", default=[], metavar="LABEL=SRC",
                   help="one more source tree to compare (repeatable)")
    p.add_argument("--cpu", type=int, default=None)
    p.add_argument("--out", type=Path, default=None)
    p.add_argument("--no-bytecode", action="store_true",
                   help="keep the environment's PYTHONDONTWRITEBYTECODE (every module compiled "
                        "from source at every start) instead of a bytecode cache")
    p.add_argument("--report", type=Path, default=None, help="print a saved JSON's tables")
    args = p.parse_args(argv)
    if args.report is not None:
        saved = json.loads(args.report.read_text())
        report(saved, saved["args"]["model"])
        return saved
    repeats = 1 if args.quick else args.repeats
    pin_cpu(args.cpu)
    out = args.out or HERE / "results" / ("startup_quick.json" if args.quick else "startup.json")
    trees = {} if args.before is None else {"before": args.before.resolve()}
    for spec in args.tree:
        label, sep, src = spec.partition("=")
        if not sep or not label or not Path(src).is_dir():
            raise SystemExit(f"--tree {spec!r}: expected LABEL=SRC with SRC a source folder")
        trees[label] = Path(src).resolve()
    trees.setdefault("after", SRC)  # (--tree after=SRC measures another tree as "after")
    result = {"machine_start": machine_info(), "args": {k: str(v) for k, v in vars(args).items()},
              "trees": {k: str(v) for k, v in trees.items()}, "target_s": TARGET_S,
              "target_mb": TARGET_MB, "bytecode": not args.no_bytecode}
    with tempfile.TemporaryDirectory() as tmp:
        cmds = commands(Path(tmp), args.model)
        envs = {k: tree_env(v, not args.no_bytecode) for k, v in trees.items()}
        runs: dict[str, dict[str, list[Run]]] = {k: {c: [] for c in cmds} for k in trees}
        for label, cmd in cmds.items():
            for tree, env in envs.items():  # warm-up: fills the numba cache, not counted
                r = run_child(cmd, env)
                if r.returncode:
                    raise SystemExit(f"{tree}: {label} failed ({r.returncode}): {r.stderr}")
            print(f"  {label} ...", file=sys.stderr, flush=True)
            for _ in range(repeats):
                for tree, env in envs.items():  # alternating the trees
                    runs[tree][label].append(run_child(cmd, env))
        result["commands"] = {t: {c: {**median_of(rs), "runs": [asdict(r) for r in rs]}
                                  for c, rs in per.items()} for t, per in runs.items()}
        result["imports"] = {t: import_breakdown(env, args.model) for t, env in envs.items()}
        result["phases"] = {t: phases(env, args.model) for t, env in envs.items()}
    result["machine_end"] = machine_info()
    write_json(out, result)
    report(result, args.model)
    print(f"written {out}")
    return result


def report(result: dict, model: str) -> None:
    m, m2 = result["machine_start"], result["machine_end"]
    trees = list(result["commands"])
    cached = result.get("bytecode", result["args"].get("no_bytecode", "?") == "False"
                        if "no_bytecode" in result["args"] else None)
    bytecode = {True: "bytecode cached", False: "no bytecode cache"}.get(cached,
                                                                        "bytecode not recorded")
    print(f"{m['cpu']}, load average {m['load_average'][0]:.2f} -> {m2['load_average'][0]:.2f}; "
          f"{bytecode}; medians of {next(iter(result['commands'][trees[0]].values()))['repeats']} fresh "
          f"processes, warm numba cache; target: flexwing run {model} <= {TARGET_S} s, "
          f"<= {TARGET_MB:g} MB")
    head = "".join(f" | {t} wall s | {t} CPU s | {t} peak MB" for t in trees)
    others = trees[:-1]  # ratios against the last tree ("after" unless --tree said otherwise)
    print(f"| command{head}" + "".join(f" | CPU {t}/{trees[-1]}" for t in others) + " |")
    print("|---" * (1 + 3 * len(trees) + len(others)) + "|")
    for label in result["commands"][trees[0]]:
        cells = [result["commands"][t][label] for t in trees]
        row = "".join(f" | {c['wall_s']:.3f} | {c['cpu_s']:.3f} | {c['peak_mb']:.0f}" for c in cells)
        ratio = "".join(f" | {c['cpu_s'] / cells[-1]['cpu_s']:.2f}" for c in cells[:-1])
        print(f"| `{label}`{row}{ratio} |")
    for t in trees:
        imp = result["imports"][t]
        print(f"\n{t}: import time of flexwing run {model} by package (own times summed, s; "
              f"total {sum(imp.values()):.3f}): "
              + ", ".join(f"{k} {v:.3f}" for k, v in list(imp.items())[:14]))
        ph = result["phases"][t]
        print(f"{t}: the steps of flexwing run {model} in one process (CPU s; numba's kernel "
              f"loading in brackets; integration alone {ph['integration_wall_s']:.3f} s wall):")
        for name, v in ph.items():
            if not isinstance(v, dict):
                continue
            k = sum(x[1] for x in v["kernel_loads"])
            numba = (f" [numba set-up {v['kernel_setup_s']:.3f}, {len(v['kernel_loads'])} kernels "
                     f"{k - min(k, v['kernel_setup_s']):.3f}]" if v["kernel_loads"] else "")
            print(f"  {name:48s} {v['cpu_s']:6.3f}{numba}"
                  + (f"; imports {', '.join(v['new_packages'])}" if v["new_packages"] else ""))
        if ph["compiled_kernels"]:
            print(f"  COMPILED (not loaded from the cache): {', '.join(ph['compiled_kernels'])}")


if __name__ == "__main__":
    main()
