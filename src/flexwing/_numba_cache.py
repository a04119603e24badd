"""numba's on-disk cache of flexwing's kernels, in a folder per version of the kernel sources.

numba's ``cache=True`` checks only the timestamp of the file that defines each function: a
kernel that calls a kernel from another file (every integrator step calls the force kernels,
which call the element kernels) is loaded from the cache with the *old* callee compiled in
after that callee's file is edited. So :func:`configure`, run by ``flexwing/__init__.py``
before any kernel module is imported, points ``numba.config.CACHE_DIR`` at a folder named by a
hash of

* the sources of every module of the package that imports numba (the kernel modules), and of
  the package modules they import directly (whose constants and records they compile in),
* the versions of Python, numba, llvmlite and NumPy,

so an edit of any of them starts an empty cache, and a cache is never stale. numba's cache
locator reads ``numba.config.CACHE_DIR`` when a function is decorated (numba/core/caching.py,
``UserProvidedCacheLocator``), and ``numba.config`` is re-read from the environment only when
a ``NUMBA_*`` variable changes, so setting it after ``import numba`` and before the kernel
modules are imported is enough; ``flexwing/__init__.py`` restores the previous value once its
kernel modules are loaded, so other packages' kernels are not affected.

The folder: ``$NUMBA_CACHE_DIR/flexwing/<hash>`` if the user set NUMBA_CACHE_DIR (or numba's
config file), else ``$XDG_CACHE_HOME/flexwing/numba/<hash>`` (``~/.cache/...``). If it cannot
be created or written (a read-only home, ...), a folder under the system's temporary directory
is used, and if that fails too numba's own default is left alone. Nothing is ever written into
the package directory, which may be read-only. When a new hash folder is created, the old ones
are pruned (:data:`KEEP_DAYS`, :data:`KEEP`).
"""

from __future__ import annotations

import hashlib
import os
import re
import shutil
import sys
import tempfile
import time
from pathlib import Path

#: When a new hash folder is made, the others unused for this many days are deleted, and so
#: are those beyond the :data:`KEEP` most recently used that have not been used for a day.
KEEP_DAYS = 14
KEEP = 8
_HASH_LENGTH = 16

#: The folder chosen by :func:`configure` (None before, or if none could be used).
CACHE_DIR: str | None = None
#: Whether :func:`configure` created that folder (an empty cache: every kernel compiles).
CREATED = False


#: Top-level imports (kernels cannot import, so what they compile in comes from these).
_NUMBA = re.compile(rb"^(?:import|from)\s+numba\b", re.M)
_RELATIVE = re.compile(rb"^from\s+(\.+)([\w.]*)\s+import\s+(\([^)]*\)|[^\n]*)", re.M)


def _relative_imports(path: str, text: bytes, known: set[str]) -> set[str]:
    """The package files that the top-level ``from .x import y`` lines of ``path`` name
    (plain strings, not pathlib: this runs at every ``import flexwing``)."""
    out = set()
    for dots, module, names in _RELATIVE.findall(text):
        base = os.path.dirname(path)
        for _ in range(len(dots) - 1):
            base = os.path.dirname(base)
        mod = os.path.join(base, *module.decode().split(".")) if module else base
        words = re.findall(r"\w+", names.decode().split("#")[0])
        for m in [mod] + [os.path.join(mod, w) for w in words if w != "as"]:  # from . import x
            for candidate in (m + ".py", os.path.join(m, "__init__.py")):
                if candidate in known:
                    out.add(candidate)
    return out


def kernel_sources(root: Path) -> list[Path]:
    """The kernel modules under ``root`` (those that import numba at the top level) and the
    package modules they import directly, sorted."""
    files = set()
    paths = []
    for folder, dirs, names in os.walk(root):
        dirs[:] = [d for d in dirs if d != "__pycache__" and not d.startswith(".")]
        paths.extend(os.path.join(folder, n) for n in names if n.endswith(".py"))
    known = set(paths)
    for path in paths:
        try:
            with open(path, "rb") as f:
                text = f.read()
        except OSError:
            continue
        if b"numba" in text and _NUMBA.search(text):
            files.add(path)
            files.update(_relative_imports(path, text, known))
    return sorted(Path(p) for p in files)


def source_hash(root: Path) -> str:
    """Hash of the kernel sources under ``root`` and of the compiler's versions."""
    import llvmlite
    import numba
    import numpy

    h = hashlib.sha256()
    h.update(f"{sys.version}|{numba.__version__}|{llvmlite.__version__}|{numpy.__version__}"
             .encode())
    for path in kernel_sources(root):
        h.update(b"\0" + path.relative_to(root).as_posix().encode() + b"\0")
        h.update(path.read_bytes())
    return h.hexdigest()[:_HASH_LENGTH]


def _usable(folder: Path) -> bool:
    """Create ``folder`` and check that a file can be written in it (as numba does)."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=folder):
            pass
        return True
    except OSError:
        return False


def _prune(base: Path, keep: str) -> None:
    now = time.time()
    folders = []
    try:
        for entry in base.iterdir():
            name = entry.name
            if name != keep and len(name) == _HASH_LENGTH and entry.is_dir() \
                    and all(c in "0123456789abcdef" for c in name):
                folders.append((entry.stat().st_mtime, entry))
    except OSError:
        return
    folders.sort(reverse=True)  # most recently used first
    for rank, (used, entry) in enumerate(folders, start=1):
        if now - used > KEEP_DAYS * 86400 or (rank >= KEEP and now - used > 86400):
            shutil.rmtree(entry, ignore_errors=True)


def _user_cache_home() -> Path:
    xdg = os.environ.get("XDG_CACHE_HOME", "")
    return Path(xdg) if os.path.isabs(xdg) else Path.home() / ".cache"


def configure(package_dir: str | Path) -> str:
    """Point numba's cache at the hash folder of ``package_dir``'s kernel sources; return the
    previous ``numba.config.CACHE_DIR`` (to restore once the kernels are decorated)."""
    global CACHE_DIR, CREATED
    from numba.core import config

    previous = config.CACHE_DIR
    root = Path(package_dir)
    if not root.is_dir():  # e.g. imported from a zip: numba's own rules apply
        return previous
    try:
        digest = source_hash(root)
    except OSError:
        return previous
    user = previous or ""
    try:
        bases = [Path(user).expanduser().absolute() / "flexwing"] if user else \
            [_user_cache_home() / "flexwing" / "numba"]
    except RuntimeError:  # no home directory
        bases = []
    bases.append(Path(tempfile.gettempdir()) / f"flexwing-numba-{os.getuid()}"
                 if hasattr(os, "getuid") else Path(tempfile.gettempdir()) / "flexwing-numba")
    for base in bases:
        folder = base / digest
        new = not folder.is_dir()
        if _usable(folder):
            try:
                os.utime(folder)  # marks it as used, for the pruning of other checkouts
            except OSError:
                pass
            if new:
                _prune(base, digest)
            CACHE_DIR = str(folder)
            CREATED = new
            config.CACHE_DIR = CACHE_DIR
            break
    return previous


def restore(previous: str) -> None:
    """Give ``numba.config.CACHE_DIR`` back its value from before :func:`configure`."""
    from numba.core import config

    config.CACHE_DIR = previous
