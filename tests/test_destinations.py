"""Where results go (issue 22, items 11, 12 and 14): a destination that cannot be written is
found before the run and named by its option and the path given (never a temporary file); a
sweep store's ``--out`` has a store's suffix; the temporaries of a writer killed during its
write are removed by the next write of the same target, and no one else's."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest
from click.testing import CliRunner
from hypothesis import given, settings
from hypothesis import strategies as st

import flexwing as fw
from flexwing import destinations
from flexwing.cli import main
from flexwing.destinations import STALE_AFTER, remove_stale_temporaries, temporary_name
from flexwing.io import ResultFileError

SMALL = ["mesh.elements=2", "simulation.t_end=0.02", "simulation.output_interval=0.002"]
RUN = ["run", "model-1", "--set", "mesh.elements=2", "--t-end", "0.02"]
SWEEP = ["sweep", "model-1", "--vary", "flapping.amplitude_deg=1,2", "--t-end", "0.02",
         "--set", "mesh.elements=2", "--workers", "1", "--no-progress"]


@pytest.fixture(scope="module")
def ds():
    return fw.simulate("model-1", overrides=SMALL)


@pytest.fixture
def no_run(monkeypatch):
    """Fail the test if a run starts: the destination must be refused before it."""
    def refuse(*args, **kwargs):
        raise AssertionError("the run started before the destination was checked")

    import flexwing.simulation
    import flexwing.sweep

    monkeypatch.setattr(flexwing.simulation, "simulate_result", refuse)
    monkeypatch.setattr(flexwing.sweep, "run_sweep", refuse)


def invoke(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


def assert_refused(result, given: str, option: str = "--out"):
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output and ".tmp" not in result.output, result.output
    assert f"{option} {given!r}" in result.output, result.output


def _bad_destinations(tmp_path: Path) -> dict[str, str]:
    (tmp_path / "a-file").write_text("x")
    return {"a pseudo file system": "/proc/x{suffix}",
            "a missing parent folder": str(tmp_path / "missing" / "x{suffix}"),
            "a file as the folder": str(tmp_path / "a-file" / "x{suffix}")}


@pytest.mark.parametrize("what", ["a pseudo file system", "a missing parent folder",
                                  "a file as the folder"])
@pytest.mark.parametrize("command, suffix", [(RUN, ".nc"), (RUN, ".zarr"), (RUN, ".csv"),
                                             (SWEEP, ".zarr")])
def test_a_bad_out_is_refused_before_the_run(command, suffix, what, tmp_path, no_run):
    out = _bad_destinations(tmp_path)[what].format(suffix=suffix)
    assert_refused(invoke(*command, "--out", out), out)
    assert not (tmp_path / "missing").exists()


def test_plot_animate_and_reproduce_check_their_out(tmp_path, monkeypatch):
    import flexwing.reproduce

    monkeypatch.setattr(flexwing.reproduce, "reproduce", lambda **kw: 1 / 0)
    for what, out in _bad_destinations(tmp_path).items():
        if what != "a missing parent folder":  # reproduce makes its folders
            for option in ("--out", "--docs"):
                result = invoke("reproduce", option, out.format(suffix=""))
                assert_refused(result, out.format(suffix=""), option)
    missing = str(tmp_path / "missing" / "x.png")
    run = fw.save(fw.simulate("model-1", overrides=SMALL), tmp_path / "run.nc")
    assert_refused(invoke("plot", run, "--kind", "xy", "--out", missing), missing)
    assert_refused(invoke("animate", run, "--out", missing.replace(".png", ".gif")),
                   missing.replace(".png", ".gif"))
    assert not (tmp_path / "missing").exists()


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into a read-only folder")
def test_a_read_only_folder_is_refused_before_the_run(tmp_path, no_run):
    folder = tmp_path / "ro"
    folder.mkdir()
    folder.chmod(0o555)
    try:
        out = str(folder / "r.nc")
        result = invoke(*RUN, "--out", out)
        assert_refused(result, out)
        assert "ermission denied" in result.output
    finally:
        folder.chmod(0o755)


def test_a_failing_write_names_the_target_not_the_temporary(ds, tmp_path, monkeypatch):
    import xarray as xr

    def full_disk(self, path, **kwargs):
        raise OSError(28, "No space left on device", str(path))

    monkeypatch.setattr(xr.Dataset, "to_netcdf", full_disk)
    with pytest.raises(ResultFileError) as err:
        fw.save(ds, tmp_path / "r.nc")
    assert str(tmp_path / "r.nc") in str(err.value) and ".tmp" not in str(err.value)
    assert "No space left" in str(err.value)
    assert list(tmp_path.iterdir()) == []


# --- item 12: a sweep store's suffix -------------------------------------------------------


@settings(deadline=None, max_examples=25, derandomize=True, database=None)
@given(st.from_regex(r"\.[A-Za-z0-9_]{1,6}", fullmatch=True).filter(
    lambda s: s.lower() != ".zarr"))
def test_a_sweep_refuses_a_suffix_that_is_not_a_stores(suffix):
    with tempfile.TemporaryDirectory() as folder:
        out = os.path.join(folder, f"s{suffix}")
        result = invoke(*SWEEP, "--out", out)
        assert result.exit_code == 2, result.output
        assert f"--out {out!r}" in result.output and ".zarr" in result.output
        assert "Traceback" not in result.output
        assert os.listdir(folder) == []


def test_a_sweep_takes_zarr_or_no_suffix(tmp_path):
    for name in ("s.zarr", "s.ZARR", "s"):
        result = invoke(*SWEEP, "--out", tmp_path / name)
        assert result.exit_code == 0, result.output
        assert (tmp_path / name / ".zmetadata").is_file()


# --- item 14: stale temporaries --------------------------------------------------------------


def _dead_pid() -> int:
    p = subprocess.Popen([sys.executable, "-c", "pass"])
    p.wait()
    return p.pid


def _make(path: Path, age: float = 0.0, directory: bool = False) -> Path:
    if directory:
        path.mkdir()
        (path / "chunk").write_text("x")
    else:
        path.write_text("x")
    if age:
        then = time.time() - age
        for p in ([path / "chunk"] if directory else []) + [path]:
            os.utime(p, (then, then))
    return path


def test_stale_temporaries_are_removed_and_no_one_elses(tmp_path):
    target = tmp_path / "x.nc"
    host = destinations._host()
    dead, alive = _dead_pid(), os.getpid()
    removed = {
        "a killed writer of this host": _make(tmp_path / f".x.nc.{host}-{dead}.0123abcd.tmp"),
        "a killed writer's store": _make(tmp_path / f".x.nc.{host}-{dead}.89abcdef.tmp",
                                         directory=True),
        "another host, untouched for long": _make(
            tmp_path / f".x.nc.ffffff-{alive}.0123abcd.tmp", age=STALE_AFTER + 60),
        "an earlier flexwing's, untouched for long": _make(tmp_path / ".x.nc.0123abcd.tmp",
                                                           age=STALE_AFTER + 60),
    }
    kept = {
        "a live writer of this host, even old": _make(
            tmp_path / f".x.nc.{host}-{alive}.0123abcd.tmp", age=STALE_AFTER + 60),
        "another host, recent": _make(tmp_path / f".x.nc.ffffff-{dead}.0123abcd.tmp"),
        "another host's store, written to lately": _make(
            tmp_path / f".x.nc.ffffff-{dead}.fedcba98.tmp", directory=True),
        "an earlier flexwing's, recent": _make(tmp_path / ".x.nc.fedcba98.tmp"),
        "another target": _make(tmp_path / f".y.nc.{host}-{dead}.0123abcd.tmp"),
        "a longer name": _make(tmp_path / f".x.nc2.{host}-{dead}.0123abcd.tmp"),
        "another pattern": _make(tmp_path / ".x.nc.0123abcd.old", age=STALE_AFTER + 60),
        "the target": _make(target),
    }
    # the store written to lately: its folder is old, a chunk in it new
    store = kept["another host's store, written to lately"]
    os.utime(store, (time.time() - 2 * STALE_AFTER,) * 2)
    assert sorted(remove_stale_temporaries(target)) == sorted(removed.values())
    for what, p in removed.items():
        assert not p.exists(), what
    for what, p in kept.items():
        assert p.exists(), what


def test_a_write_killed_midway_is_cleaned_by_the_next(ds, tmp_path):
    target = tmp_path / "x.nc"
    code = ("import os, signal, sys\nfrom pathlib import Path\nfrom flexwing.io import _temporary\n"
            f"tmp = _temporary(Path({str(target)!r}), False)\n"
            "tmp.write_bytes(b'half a file')\nos.kill(os.getpid(), signal.SIGKILL)\n")
    p = subprocess.run([sys.executable, "-c", code], env={**os.environ,
                       "PYTHONPATH": str(Path(fw.__file__).parents[1])})
    assert p.returncode == -signal.SIGKILL
    (left,) = [q.name for q in tmp_path.iterdir()]
    assert left.startswith(".x.nc.") and left.endswith(".tmp")
    fw.save(ds, target)
    assert sorted(q.name for q in tmp_path.iterdir()) == ["x.nc"]


def test_the_temporary_name_carries_host_and_pid(tmp_path):
    name = temporary_name(tmp_path / "x.nc").name
    assert name.startswith(f".x.nc.{destinations._host()}-{os.getpid()}.")
    assert destinations._pattern(tmp_path / "x.nc").fullmatch(name)


def test_a_store_in_a_read_only_folder_can_be_resumed(tmp_path, monkeypatch):
    """The folder refuses new entries (as a read-only one does, even to root here), the store
    in it takes them: a resume is not refused."""
    folder = tmp_path / "ro"
    folder.mkdir()
    out = folder / "s.zarr"
    assert invoke(*SWEEP, "--out", out).exit_code == 0
    real_open, real_mkdir = os.open, os.mkdir

    def read_only(real):
        def call(path, *args, **kwargs):
            if Path(path).parent == folder:
                raise PermissionError(13, "Permission denied", str(path))
            return real(path, *args, **kwargs)
        return call

    monkeypatch.setattr(os, "open", read_only(real_open))
    monkeypatch.setattr(os, "mkdir", read_only(real_mkdir))
    result = invoke(*SWEEP, "--out", out)
    assert result.exit_code == 0 and "nothing to compute" in result.output, result.output
    result = invoke(*SWEEP, "--out", folder / "new.zarr")
    assert result.exit_code == 2 and "Permission denied" in result.output, result.output


def test_a_store_that_takes_no_entry_is_refused(tmp_path, monkeypatch):
    out = tmp_path / "s.zarr"
    out.mkdir()
    real_open = os.open

    def refuse_inside(path, *args, **kwargs):
        if Path(path).parent == out:
            raise PermissionError(13, "Permission denied", str(path))
        return real_open(path, *args, **kwargs)

    monkeypatch.setattr(os, "open", refuse_inside)
    with pytest.raises(destinations.DestinationError, match="cannot write in the store"):
        destinations.check_store(out)
