"""numba's cache is never stale: an edited kernel is seen by the kernels of other files that
call it (flexwing._numba_cache). A copy of the package is imported by subprocesses that call
``constraints.joint_target`` -> ``flapping.evaluate`` -> ``_factor`` -> ``_smooth`` (two files),
then the callee's file is edited; also a read-only package, an unusable cache folder and a
user-set NUMBA_CACHE_DIR."""

from __future__ import annotations

import json
import os
import shutil
import stat
import subprocess
import sys
import time
from pathlib import Path

import pytest

import flexwing
from flexwing import _numba_cache

PROBE = """
import json
import numba
import numpy as np

import flexwing
from flexwing import _numba_cache, flapping
from flexwing.constraints import joint_target

factors, starts = flapping.Ramp(0.0, 1.0).table()
d, dd, ddd = np.empty(4), np.empty(4), np.empty(4)
theta = joint_target(2.0, factors, starts, 0.55, d, dd, ddd)  # after the ramp: s = 1
stats = joint_target.stats
print(json.dumps({"theta": theta, "cache": _numba_cache.CACHE_DIR,
                  "numba_cache_dir": numba.config.CACHE_DIR, "file": flexwing.__file__,
                  "hits": sum(stats.cache_hits.values()),
                  "misses": sum(stats.cache_misses.values())}))
"""
#: In ``flapping._smooth``: the value of s(t; a, b) after the ramp.
AFTER_RAMP = "        return 1.0, 0.0, 0.0\n"


@pytest.fixture
def copy(tmp_path):
    """A copy of the package (sources only) and a clean environment for it."""
    root = tmp_path / "pkg"
    shutil.copytree(Path(flexwing.__file__).parent, root / "flexwing",
                    ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    (tmp_path / "tmp").mkdir()
    env = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_")}
    env.update(PYTHONPATH=str(root), XDG_CACHE_HOME=str(tmp_path / "cache"),
               TMPDIR=str(tmp_path / "tmp"), PYTHONDONTWRITEBYTECODE="1")
    return root / "flexwing", env


def probe(env, cwd) -> dict:
    p = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True, env=env,
                       cwd=cwd, timeout=300)
    assert p.returncode == 0, p.stderr
    assert p.stderr == "", p.stderr  # quiet, also when falling back
    return json.loads(p.stdout)


def numba_files(folder: Path) -> list[Path]:
    return [p for p in folder.rglob("*") if p.suffix in (".nbi", ".nbc")]


def read_only(folder: Path, on: bool = True) -> None:
    for p in [folder, *folder.rglob("*")]:
        mode = p.stat().st_mode
        p.chmod(mode & ~(stat.S_IWUSR | stat.S_IWGRP | stat.S_IWOTH) if on else mode | stat.S_IWUSR)


@pytest.mark.slow
def test_an_edited_callee_in_another_file_is_never_run_stale(copy, tmp_path):
    pkg, env = copy
    first = probe(env, tmp_path)
    assert first["file"] == str(pkg / "__init__.py")
    assert first["theta"] == 1.0 and first["misses"] > 0
    base = tmp_path / "cache" / "flexwing" / "numba"
    assert Path(first["cache"]).parent == base
    assert numba_files(Path(first["cache"]))
    # from the cache, also with a read-only package
    read_only(pkg)
    try:
        again = probe(env, tmp_path)
    finally:
        read_only(pkg, False)
    assert again["cache"] == first["cache"] and again["hits"] > 0 and again["misses"] == 0
    # an unused folder of an older version is pruned when a new one is made
    stale = base / "0123456789abcdef"
    stale.mkdir()
    old = time.time() - (_numba_cache.KEEP_DAYS + 1) * 86400
    os.utime(stale, (old, old))
    # edit the callee (flapping.py); the caller's file (constraints.py) is unchanged
    source = pkg / "flapping.py"
    text = source.read_text()
    assert text.count(AFTER_RAMP) == 1, "flapping._smooth changed: update AFTER_RAMP"
    source.write_text(text.replace(AFTER_RAMP, AFTER_RAMP.replace("1.0", "2.0", 1)))
    edited = probe(env, tmp_path)
    assert edited["theta"] == 2.0, edited  # numba alone would load the stale joint_target: 1.0
    assert edited["cache"] != first["cache"] and edited["misses"] > 0
    assert not stale.exists() and Path(first["cache"]).is_dir()
    # the cache home cannot be created (a file is in the way): a temporary folder instead
    blocked = tmp_path / "not-a-folder"
    blocked.write_text("")
    fallback = probe({**env, "XDG_CACHE_HOME": str(blocked)}, tmp_path)
    assert fallback["theta"] == 2.0
    assert Path(fallback["cache"]).is_relative_to(tmp_path / "tmp"), fallback
    # a user's NUMBA_CACHE_DIR is respected: the hash folder goes under it, and numba's
    # setting is given back once flexwing's kernels are decorated
    user = tmp_path / "numba-cache"
    mine = probe({**env, "NUMBA_CACHE_DIR": str(user)}, tmp_path)
    assert mine["theta"] == 2.0 and Path(mine["cache"]).parent == user / "flexwing"
    assert mine["numba_cache_dir"] == str(user)
    assert numba_files(Path(mine["cache"]))
    # nothing was ever written into the package
    assert numba_files(pkg) == []


def test_the_hash_covers_the_kernel_modules_only(tmp_path):
    root = Path(flexwing.__file__).parent
    names = {p.relative_to(root).as_posix() for p in _numba_cache.kernel_sources(root)}
    # the kernel modules and what they import directly
    assert {"flapping.py", "constraints.py", "ancf/element.py", "equations.py"} <= names
    assert not {"cli/__init__.py", "config.py", "plots/run.py", "sweep.py"} & names
    # every kernel module is imported (and decorated) by `import flexwing`, while the cache
    # folder is set
    for p in _numba_cache.kernel_sources(root):
        if b"numba" in p.read_bytes() and _numba_cache._NUMBA.search(p.read_bytes()):
            module = ".".join(("flexwing", *p.relative_to(root).with_suffix("").parts))
            assert module.removesuffix(".__init__") in sys.modules, module
    # editing a file that is not a kernel module keeps the cache
    pkg = tmp_path / "flexwing"
    shutil.copytree(root, pkg, ignore=shutil.ignore_patterns("__pycache__"))
    before = _numba_cache.source_hash(pkg)
    with open(pkg / "cli" / "__init__.py", "a") as f:
        f.write("\n# an edit\n")
    assert _numba_cache.source_hash(pkg) == before
    with open(pkg / "ancf" / "element.py", "a") as f:
        f.write("\n# an edit\n")
    assert _numba_cache.source_hash(pkg) != before


def test_pruning_keeps_the_recent_folders(tmp_path):
    now = time.time()
    ages = {f"{i:016x}": days for i, days in enumerate([0.1, 0.5, 2, 3, 4, 5, 6, 7, 8, 9, 20])}
    for name, days in ages.items():
        (tmp_path / name).mkdir()
        os.utime(tmp_path / name, (now - days * 86400, now - days * 86400))
    (tmp_path / "not-a-hash").mkdir()
    (tmp_path / "ffffffffffffffff").mkdir()  # the new one
    _numba_cache._prune(tmp_path, "ffffffffffffffff")
    left = sorted(p.name for p in tmp_path.iterdir())
    # the new one, the KEEP - 1 most recent others, younger ones than a day, no foreign folder
    kept = sorted(ages, key=ages.get)[: _numba_cache.KEEP - 1]
    assert left == sorted(kept + ["ffffffffffffffff", "not-a-hash"])
