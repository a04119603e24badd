"""Result files: :func:`save` picks the format from the suffix, :func:`load` reads it back.

* ``.nc``: NetCDF-4 (HDF5, h5netcdf engine), the whole Dataset with its attrs.
* ``.zarr``: a Zarr directory store (format 2, consolidated metadata), the whole Dataset; needs
  the optional ``zarr`` package (``pip install 'flexwing[sweep]'``).
* ``.csv``: an export, a flat table for spreadsheets and other tools (not read back). A block
  of comment lines (``#``) first: ``# flexwing <version> result of <model>``, what the columns
  are and the configuration as TOML; then one line of comma-separated column names, each with
  its units in brackets (``time [s]``, ``x_T [m]``, ``vy_Q1 [m/s]``, ``theta [rad]``, ...);
  then one row per output sample. The columns are ``time``, then ``x, y, vx, vy`` of each
  point in turn (A, Q1..Q4, T: ``x_A, y_A, vx_A, vy_A, x_Q1, ...``), then every scalar time
  series of the Dataset (the variables with dims ``("time",)`` only: ``theta``,
  ``theta_dot``, the energies, the joint loads, ``constraint_residual``, ...). Numbers are
  written in the shortest form that reads back to the same double (``repr``). Read it with
  e.g. ``pandas.read_csv(path, comment="#")``.

Any other suffix is refused with a :class:`ResultFileError` naming the allowed ones, before
anything is written. Writes are atomic: the data go to a temporary file (or directory) in the
target's folder, renamed onto the target on success and removed on failure, so the target is
either the complete new result or what it was before; the temporaries of a writer killed
during its write are removed by the next write of the same target
(:mod:`flexwing.destinations`). The final file gets the mode that the
umask gives a new file (the temporary is created with ``0o666``, ``0o777`` for a directory,
and the kernel applies the umask), not ``mkstemp``'s ``0o600``.

:func:`load` reads ``.nc`` and ``.zarr`` results (by content, whatever the suffix) and raises a
:class:`ResultFileError` saying plainly what a file is when it is not a flexwing run result:
an empty file, a text file, an image, a NetCDF/HDF5 file without the flexwing variables, a
truncated HDF5 file, a flexwing sweep store, ... :func:`open_any` also accepts sweep stores.
"""

from __future__ import annotations

import codecs
import contextlib
import gc
import os
import secrets
import shutil
import sys
import warnings
from pathlib import Path

import numpy as np
import xarray as xr

from .destinations import remove_stale_temporaries, temporary_name

ENGINE = "h5netcdf"

#: suffix -> what it writes (``save``); only the first two are read back.
FORMATS = {
    ".nc": "NetCDF-4",
    ".zarr": "Zarr directory store, needs the zarr package",
    ".csv": "flat table, export only",
}

#: What makes a Dataset a flexwing run result (what the plots and the analysis read).
RUN_VARIABLES = {
    ("time", "point"): ("x", "y", "vx", "vy", "rigid_x", "rigid_y"),
    ("time",): ("theta", "kinetic_energy", "strain_energy", "energy"),
}
RUN_ATTRS = ("flapping_frequency_hz", "inner_length", "outer_length", "ramp_end")

_HDF5 = b"\x89HDF\r\n\x1a\n"
_MAGIC = (
    (b"CDF\x01", "a NetCDF-3 (classic) file; flexwing results are NetCDF-4 (HDF5)"),
    (b"CDF\x02", "a NetCDF-3 (64-bit offset) file; flexwing results are NetCDF-4 (HDF5)"),
    (b"CDF\x05", "a NetCDF-3 (64-bit data) file; flexwing results are NetCDF-4 (HDF5)"),
    (b"\x89PNG\r\n\x1a\n", "a PNG image"),
    (b"GIF87a", "a GIF image"),
    (b"GIF89a", "a GIF image"),
    (b"\xff\xd8\xff", "a JPEG image"),
    (b"%PDF", "a PDF document"),
    (b"PK\x03\x04", "a ZIP archive"),
    (b"\x1f\x8b", "a gzip file"),
    (b"# flexwing", "a flexwing CSV export (an export format, not read back)"),
)


class ResultFileError(ValueError):
    """A path that cannot be written or read as a flexwing result; the message says why."""


class ResultWriteError(ResultFileError, OSError):
    """The system refused a write (a full disk, a folder gone); named by the target."""


# --- formats -----------------------------------------------------------------------------


def _allowed() -> str:
    return ", ".join(f"{s} ({what})" for s, what in FORMATS.items())


def output_format(path: str | Path) -> str:
    """The suffix of ``path`` (``.nc``, ``.zarr`` or ``.csv``) if :func:`save` can write it
    there; otherwise raise a :class:`ResultFileError` (nothing is written)."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in FORMATS:
        given = f"unknown result format {path.suffix!r}" if path.suffix else "no suffix"
        raise ResultFileError(f"{path}: {given}; allowed suffixes: {_allowed()}")
    if suffix == ".zarr":
        _zarr(f"{path}: writing")
        if path.is_dir() and any(path.iterdir()) and _store_kind(path) != "run":
            raise ResultFileError(
                f"{path}: exists and is not a flexwing run store "
                f"({_describe_dir(path)}); delete it or choose another path"
            )
        if path.exists() and not path.is_dir():
            raise ResultFileError(
                f"{path}: exists and is not a directory (a .zarr result is a "
                "directory store); delete it or choose another path"
            )
    elif path.is_dir():
        raise ResultFileError(f"{path}: is a directory; a {suffix} result is a file")
    return suffix


def _zarr(what: str):
    try:
        import zarr
    except ImportError:
        raise ResultFileError(
            f"{what} a .zarr store needs the optional zarr package: "
            "pip install 'flexwing[sweep]' (or use .nc)"
        ) from None
    return zarr


# --- writing -----------------------------------------------------------------------------


def _temporary(path: Path, directory: bool) -> Path:
    """A new, empty temporary file or directory next to ``path``
    (:func:`~flexwing.destinations.temporary_name`), mode 0o666 / 0o777 less the umask (the
    kernel applies it, so the umask is never read or changed)."""
    for _ in range(100):
        tmp = temporary_name(path)
        try:
            if directory:
                os.mkdir(tmp, 0o777)
            else:
                os.close(os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666))
        except FileExistsError:
            continue
        except OSError as exc:
            raise ResultWriteError(f"{path}: cannot be written: {exc.strerror or exc}") from None
        return tmp
    raise ResultFileError(f"{path}: could not create a temporary file next to it")


def _remove(p: Path) -> None:
    if p.is_dir() and not p.is_symlink():
        shutil.rmtree(p, ignore_errors=True)
    elif p.exists() or p.is_symlink():
        p.unlink()


def save(ds: xr.Dataset, path: str | Path) -> Path:
    """Write ``ds`` to ``path`` atomically, in the format of its suffix (``.nc``, ``.zarr`` or
    ``.csv``, see the module docstring); an unknown suffix raises :class:`ResultFileError`."""
    path = Path(path)
    suffix = output_format(path)
    if suffix == ".csv":
        text = csv_text(ds)  # refuses a Dataset that is not a run before anything is created
    path.parent.mkdir(parents=True, exist_ok=True)
    remove_stale_temporaries(path)  # of writers killed during an earlier write
    tmp = _temporary(path, directory=suffix == ".zarr")
    try:
        if suffix == ".nc":
            ds.to_netcdf(tmp, engine=ENGINE)
            os.replace(tmp, path)
        elif suffix == ".csv":
            with open(tmp, "w", encoding="utf-8", newline="\n") as f:
                f.write(text)
            os.replace(tmp, path)
        else:
            ds.to_zarr(str(tmp), mode="w", zarr_format=2, consolidated=True)
            _replace_dir(tmp, path)
    except OSError as exc:  # a full disk, a folder gone: named by the target, not the temporary
        _remove(tmp)
        raise ResultWriteError(f"{path}: cannot be written: {exc.strerror or exc}") from None
    except BaseException:
        _remove(tmp)
        raise
    return path


def _replace_dir(tmp: Path, path: Path) -> None:
    """Rename the directory ``tmp`` onto ``path``; an existing store is moved aside first and
    deleted once the new one is in place."""
    if not path.exists():
        os.replace(tmp, path)
        return
    if path.is_dir() and not any(path.iterdir()):
        path.rmdir()
        os.replace(tmp, path)
        return
    old = path.with_name(f".{path.name}.{secrets.token_hex(4)}.old")
    os.replace(path, old)
    try:
        os.replace(tmp, path)
    except BaseException:
        os.replace(old, path)
        raise
    shutil.rmtree(old, ignore_errors=True)


def _units(var) -> str:
    units = var.attrs.get("units", "")
    return f" [{units}]" if units else ""


def csv_text(ds: xr.Dataset) -> str:
    """The ``.csv`` export of a run result (see the module docstring)."""
    missing = [v for v in ("x", "y", "vx", "vy") if v not in ds or ds[v].dims != ("time", "point")]
    if "time" not in ds.coords or missing:
        raise ResultFileError(
            "a .csv export needs a run result (x, y, vx, vy over time and point); "
            f"this Dataset lacks {', '.join(missing) or 'time'}"
            + ("; a sweep store is written by flexwing sweep" if "sweep_definition" in ds.attrs
               else "")
        )
    from . import __version__

    names = [f"time{_units(ds.time)}"]
    columns = [np.asarray(ds.time.values, dtype=float)]
    for p in ds.point.values:
        for v in ("x", "y", "vx", "vy"):
            names.append(f"{v}_{p}{_units(ds[v])}")
            columns.append(np.asarray(ds[v].sel(point=p).values, dtype=float))
    scalars = [n for n in ds.data_vars if ds[n].dims == ("time",)]
    for n in scalars:
        names.append(f"{n}{_units(ds[n])}")
        columns.append(np.asarray(ds[n].values, dtype=float))
    model = ds.attrs.get("model", "an unnamed model")
    head = [
        f"# flexwing {ds.attrs.get('flexwing_version', __version__)} result of {model}",
        "# columns: time, then x, y, vx, vy of each point ("
        + ", ".join(map(str, ds.point.values)) + "), then the scalar time series; "
        "units in brackets; one row per output sample",
    ]
    toml = ds.attrs.get("config_toml")
    if toml:
        head.append("# configuration (TOML):")
        head.extend(f"#   {line}" if line else "#" for line in str(toml).splitlines())
    rows = np.column_stack(columns).tolist()
    body = "\n".join(",".join(map(repr, row)) for row in rows)
    return "\n".join(head + [",".join(names), body]) + "\n"


# --- reading -----------------------------------------------------------------------------


def _describe_file(path: Path) -> str:
    """What a file that is not a readable result looks like (``a text file``, ...)."""
    size = path.stat().st_size
    if size == 0:
        return "an empty file"
    with open(path, "rb") as f:
        head = f.read(4096)
    for magic, what in _MAGIC:
        if head.startswith(magic):
            return what
    if b"\x00" not in head:
        try:
            codecs.getincrementaldecoder("utf-8")().decode(head, final=len(head) == size)
            return "a text file"
        except UnicodeDecodeError:
            pass
    return f"a binary file of unknown type ({size} bytes)"


def _is_hdf5(path: Path) -> bool:
    """HDF5's signature at offset 0, 512, 1024 or 2048 (after a user block)."""
    with open(path, "rb") as f:
        for offset in (0, 512, 1024, 2048):
            f.seek(offset)
            if f.read(8) == _HDF5:
                return True
    return False


def _describe_dir(path: Path) -> str:
    names = sorted(p.name for p in path.iterdir())
    if not names:
        return "an empty directory"
    shown = ", ".join(names[:5]) + (", ..." if len(names) > 5 else "")
    return f"a directory holding {shown}"


def _is_zarr_dir(path: Path) -> bool:
    return any((path / m).is_file() for m in (".zgroup", ".zmetadata", "zarr.json"))


def _store_kind(path: Path) -> str | None:
    """``'run'``, ``'sweep'`` or None for a Zarr directory (by its attributes)."""
    if not _is_zarr_dir(path):
        return None
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            with xr.open_zarr(str(path)) as ds:
                return _kind(ds)
    except Exception:  # noqa: BLE001 - any unreadable store is simply not ours
        return None


def _kind(ds: xr.Dataset) -> str | None:
    if "sweep_definition" in ds.attrs or "flexwing_sweep_format" in ds.attrs:
        return "sweep"
    if not _missing(ds):
        return "run"
    return None


def _missing(ds: xr.Dataset) -> list[str]:
    out = []
    for dims, names in RUN_VARIABLES.items():
        out.extend(n for n in names if n not in ds.variables or ds[n].dims != dims)
    out.extend(f"attribute {a}" for a in RUN_ATTRS if a not in ds.attrs)
    return out


def _not_ours(path: Path, ds: xr.Dataset, what: str) -> ResultFileError:
    names = sorted(map(str, ds.variables))
    has = ", ".join(names[:8]) + (", ..." if len(names) > 8 else "") if names else "nothing"
    return ResultFileError(
        f"{path}: not a flexwing result: {what} without the flexwing variables "
        f"(it lacks {', '.join(_missing(ds)[:6])}; it has {has})"
    )


@contextlib.contextmanager
def _quietly():
    """No warnings, and no "Exception ignored in ... Traceback" on stderr: a reader that fails
    half-way (h5netcdf on a damaged file) raises again when its half-made file object is
    deleted, which happens here, with the unraisable hook silenced."""
    hook = sys.unraisablehook
    sys.unraisablehook = lambda unraisable: None
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            yield
    finally:
        sys.unraisablehook = hook


def _read(path: Path, zarr: bool) -> tuple[xr.Dataset | None, str]:
    """``(dataset, "")`` or ``(None, why it could not be read)``."""
    why = ""
    with _quietly():
        try:
            opened = xr.open_zarr(str(path)) if zarr else xr.open_dataset(path, engine=ENGINE)
            with opened as ds:
                return ds.load(), ""
        except Exception as exc:  # noqa: BLE001 - any reader error: a damaged file
            why = f"{type(exc).__name__}: {exc}"
        # the exception, the reader's frames and its objects are released here; a cycle
        # among them is collected now, still quietly
        gc.collect(0)
    return None, why


def _open(path: Path) -> tuple[str, xr.Dataset]:
    """``(kind, dataset)`` of a run result or a sweep store, fully loaded, file closed."""
    if path.suffix.lower() == ".csv" and not path.is_dir():
        raise ResultFileError(
            f"{path}: .csv is an export format (a flat table without the configuration and "
            "the nodal coordinates) and is not read back; save the run as .nc or .zarr"
        )
    if not path.exists():
        raise FileNotFoundError(f"{path}: no such file or directory")
    if path.is_dir():
        if not _is_zarr_dir(path):
            raise ResultFileError(
                f"{path}: not a flexwing result: {_describe_dir(path)}, not a Zarr store "
                "(no .zgroup or zarr.json)"
            )
        _zarr(f"{path}: reading")
        ds, why = _read(path, zarr=True)
        if ds is None:
            raise ResultFileError(
                f"{path}: a Zarr store that cannot be read (damaged or incomplete?): {why}")
        what = "a Zarr store"
    else:
        if not _is_hdf5(path):
            raise ResultFileError(f"{path}: not a flexwing result: {_describe_file(path)}")
        ds, why = _read(path, zarr=False)
        if ds is None:
            raise ResultFileError(
                f"{path}: an HDF5 file that cannot be read as NetCDF (truncated or damaged?): "
                f"{why}")
        what = "a NetCDF/HDF5 file"
    kind = _kind(ds)
    if kind is None:
        raise _not_ours(path, ds, what)
    return kind, ds


def load(path: str | Path) -> xr.Dataset:
    """Read a run result written by :func:`save` (``.nc`` or ``.zarr``; fully loaded, file
    closed). Anything else raises a :class:`ResultFileError` that says what the file is."""
    path = Path(path)
    kind, ds = _open(path)
    if kind == "sweep":
        raise ResultFileError(
            f"{path}: a flexwing sweep store, not a run result; plot it with flexwing plot "
            f"{path} --kind resonance (or map), or read it with flexwing.sweep.open_sweep"
        )
    return ds


def open_any(path: str | Path) -> xr.Dataset:
    """A run result (:func:`load`) or a flexwing sweep store, fully loaded."""
    return _open(Path(path))[1]


def is_sweep(ds: xr.Dataset) -> bool:
    """Whether a Dataset from :func:`open_any` is a sweep store (else it is a run)."""
    return _kind(ds) == "sweep"
