"""Where results are written: the check that a destination can be written (before a run),
and the temporary files next to it (their names, and the removal of stale ones).

A temporary is named ``.NAME.HOST-PID.HEX.tmp`` (``HOST`` a short hash of the host name,
``PID`` the writer's process id): a file or directory of that pattern next to ``NAME`` whose
writer is a process of this host that no longer runs is stale (the writer was killed during
the write), and so is one untouched for :data:`STALE_AFTER` seconds (a writer on another
host sharing the folder, whose processes cannot be seen from here, or a name of an earlier
flexwing, ``.NAME.HEX.tmp``, without a pid). A temporary of a live writer on this host is
never removed, nor, within the hour, one of another host; names of other patterns never.
"""

from __future__ import annotations

import hashlib
import os
import re
import secrets
import shutil
import socket
import time
from pathlib import Path

#: Seconds without a change after which a temporary whose writer cannot be checked is stale:
#: a writer changes its file at least every few seconds while it writes (a result of the
#: largest size the configuration allows is written in minutes).
STALE_AFTER = 3600.0


class DestinationError(ValueError):
    """A destination that cannot be written; the message names the option and the path."""


def _host() -> str:
    return hashlib.sha1(socket.gethostname().encode()).hexdigest()[:6]


def temporary_name(path: Path) -> Path:
    """A fresh temporary name next to ``path``: ``.NAME.HOST-PID.HEX.tmp``."""
    return path.with_name(f".{path.name}.{_host()}-{os.getpid()}.{secrets.token_hex(4)}.tmp")


def _pattern(path: Path) -> re.Pattern:
    return re.compile(rf"\.{re.escape(path.name)}\.(?:([0-9a-f]{{6}})-(\d+)\.)?[0-9a-f]{{8}}\.tmp")


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError):
        return True
    return True


def _last_change(p: Path) -> float:
    """The newest modification time of ``p`` or, for a directory, of anything in it."""
    newest = p.lstat().st_mtime
    if p.is_dir() and not p.is_symlink():
        for root, dirs, files in os.walk(p):
            for name in dirs + files:
                try:
                    newest = max(newest, os.lstat(os.path.join(root, name)).st_mtime)
                except OSError:
                    pass
    return newest


def stale_temporaries(path: Path, now: float | None = None) -> list[Path]:
    """The stale temporaries of ``path`` (see the module docstring)."""
    path = Path(path)
    now = time.time() if now is None else now
    pattern, host = _pattern(path), _host()
    try:
        entries = list(os.scandir(path.parent or "."))
    except OSError:
        return []
    out = []
    for entry in entries:
        match = pattern.fullmatch(entry.name)
        if not match:
            continue
        p = Path(entry.path)
        try:
            if match[1] == host and not _alive(int(match[2])):
                out.append(p)
            elif not (match[1] == host and _alive(int(match[2]))) and (
                    now - _last_change(p) > STALE_AFTER):
                out.append(p)
        except OSError:  # gone meanwhile
            continue
    return out


def remove_stale_temporaries(path: Path) -> list[Path]:
    """Remove the stale temporaries of ``path``; the ones removed."""
    removed = []
    for p in stale_temporaries(path):
        try:
            if p.is_dir() and not p.is_symlink():
                shutil.rmtree(p)
            else:
                p.unlink()
        except OSError:
            continue
        removed.append(p)
    return removed


def check_writable(path: str | Path, option: str = "--out", *, directory: bool = False) -> None:
    """Raise :class:`DestinationError` naming ``option`` and ``path`` unless a file (or, with
    ``directory``, a directory) can be created next to ``path``: its folder exists, is a
    folder, and takes a new entry (tried with a probe of the temporary pattern, removed at
    once, so that a read-only folder, ``/proc`` or a full quota is found before the run)."""
    path = Path(path)
    folder = path.parent
    given = f"{option} {str(path)!r}"
    if not folder.exists():
        raise DestinationError(f"{given}: the folder {str(folder)!r} does not exist; create it "
                               "first or choose another path")
    if not folder.is_dir():
        raise DestinationError(f"{given}: {str(folder)!r} is not a folder")
    _probe(temporary_name(path), directory,
           f"{given}: cannot write in the folder {str(folder)!r}")


def _probe(probe: Path, directory: bool, failure: str) -> None:
    """Create and remove the file (or directory) ``probe``; a :class:`DestinationError` that
    starts with ``failure`` if the system refuses."""
    try:
        if directory:
            os.mkdir(probe, 0o777)
            os.rmdir(probe)
        else:
            os.close(os.open(probe, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666))
            os.unlink(probe)
    except OSError as exc:
        raise DestinationError(f"{failure}: {exc.strerror or exc}") from None


def check_store(path: str | Path, option: str = "--out") -> None:
    """Raise :class:`DestinationError` unless a directory store can be written at ``path``:
    an existing one takes new entries (a resumed sweep writes into it), else its folder takes
    a new directory."""
    path = Path(path)
    if not path.is_dir():
        check_writable(path, option, directory=True)
        return
    _probe(temporary_name(path / "probe"), False,
           f"{option} {str(path)!r}: cannot write in the store")


def check_folder(path: str | Path, option: str = "--out") -> None:
    """Raise :class:`DestinationError` unless ``path`` is a folder, or can be made one (its
    nearest existing ancestor a folder that takes a new entry)."""
    path = Path(path)
    if path.exists():
        if not path.is_dir():
            raise DestinationError(f"{option} {str(path)!r}: exists and is not a folder")
        check_writable(path / "probe", option, directory=True)
        return
    ancestor = path.parent
    while not ancestor.exists() and ancestor != ancestor.parent:
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise DestinationError(f"{option} {str(path)!r}: {str(ancestor)!r} is not a folder")
    try:
        check_writable(ancestor / "probe", option, directory=True)
    except DestinationError as exc:
        raise DestinationError(str(exc).replace(f"{option} {str(ancestor / 'probe')!r}",
                                                f"{option} {str(path)!r}")) from None
