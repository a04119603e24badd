"""Result files (flexwing.io): the format by suffix, atomic writes with the umask's mode, and
plain answers for files that are not flexwing results (library and command line)."""

from __future__ import annotations

import json
import os
import sys

import numpy as np
import pytest
import xarray as xr
from click.testing import CliRunner

import flexwing as fw
from flexwing.cli import main
from flexwing.io import ResultFileError

SMALL = ["mesh.elements=2", "simulation.t_end=0.02", "simulation.output_interval=0.002"]


@pytest.fixture(scope="module")
def ds():
    return fw.simulate("model-1", overrides=SMALL)


@pytest.fixture(scope="module")
def result_nc(ds, tmp_path_factory):
    return fw.save(ds, tmp_path_factory.mktemp("io") / "run.nc")


def invoke(*args):
    result = CliRunner().invoke(main, [str(a) for a in args])
    assert "Traceback" not in result.output, result.output
    assert not isinstance(result.exception, Exception) or isinstance(
        result.exception, SystemExit), repr(result.exception)
    return result


def leftovers(folder):
    return sorted(p.name for p in folder.iterdir() if p.name.startswith("."))


@pytest.mark.parametrize("suffix", [".nc", ".zarr"])
def test_round_trip(ds, tmp_path, suffix):
    path = fw.save(ds, tmp_path / f"run{suffix}")
    back = fw.load(path)
    for name in ds.data_vars:
        np.testing.assert_array_equal(back[name].values, ds[name].values, err_msg=name)
    assert list(back.point.values) == list(ds.point.values)
    assert back.attrs["config_toml"] == ds.attrs["config_toml"]
    assert float(back.attrs["f1_hz"]) == float(ds.attrs["f1_hz"])
    assert leftovers(tmp_path) == []
    # overwriting an existing result (file or store) replaces it
    fw.save(ds.isel(time=slice(0, 3)), path)
    assert fw.load(path).sizes["time"] == 3
    assert leftovers(tmp_path) == []


def test_csv_export(ds, tmp_path):
    import pandas as pd

    path = fw.save(ds, tmp_path / "run.csv")
    lines = path.read_text().splitlines()
    assert lines[0] == f"# flexwing {fw.__version__} result of model-1"
    assert all(ln.startswith("#") for ln in lines[:3])
    header = next(ln for ln in lines if not ln.startswith("#"))
    names = header.split(",")
    points = list(ds.point.values)
    scalars = [n for n in ds.data_vars if ds[n].dims == ("time",)]
    expected = ["time [s]"] + [f"{v}_{p} [{'m' if v in 'xy' else 'm/s'}]" for p in points
                               for v in ("x", "y", "vx", "vy")]
    expected += [f"{n} [{ds[n].attrs['units']}]" for n in scalars]
    assert names == expected
    assert "x_T [m]" in names and "joint_torque [N m]" in names and "theta [rad]" in names
    table = pd.read_csv(path, comment="#")
    assert table.shape == (ds.sizes["time"], len(expected))
    # the shortest repr reads back to the same doubles
    np.testing.assert_array_equal(table["time [s]"], ds.time.values)
    np.testing.assert_array_equal(table["vy_Q2 [m/s]"], ds.vy.sel(point="Q2").values)
    np.testing.assert_array_equal(table["energy [J]"], ds.energy.values)
    with pytest.raises(ResultFileError, match="csv is an export format"):
        fw.load(path)


def test_unknown_suffix_refused_before_anything_is_written(ds, tmp_path):
    for name in ("run.txt", "run", "run.NETCDF"):
        with pytest.raises(ResultFileError) as err:
            fw.save(ds, tmp_path / "sub" / name)
        assert ".nc" in str(err.value) and ".zarr" in str(err.value) and ".csv" in str(err.value)
    assert not (tmp_path / "sub").exists()
    assert isinstance(err.value, ValueError)
    # the command line refuses it before running: exit 2, the suffix and the allowed ones
    out = tmp_path / "x.txt"
    r = invoke("run", "model-1", "--set", "mesh.elements=2", "--t-end", "0.02", "--out", out)
    assert r.exit_code == 2, r.output
    assert "'.txt'" in r.stderr and ".nc" in r.stderr and ".csv" in r.stderr, r.stderr
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("suffix", [".nc", ".zarr", ".csv"])
def test_mode_follows_the_umask(ds, tmp_path, suffix):
    old = os.umask(0o027)
    try:
        path = fw.save(ds, tmp_path / f"run{suffix}")
    finally:
        os.umask(old)
    mode = path.stat().st_mode & 0o777
    assert mode == (0o750 if suffix == ".zarr" else 0o640), oct(mode)
    if suffix == ".zarr":
        assert (path / ".zgroup").stat().st_mode & 0o777 == 0o640


@pytest.mark.slow
def test_failed_write_leaves_nothing_and_keeps_the_old_file(ds, tmp_path, monkeypatch):
    real_replace, real_to_netcdf = os.replace, xr.Dataset.to_netcdf

    def dying_replace(src, dst):  # the data are written, the rename is interrupted
        if str(src).endswith(".tmp"):
            raise KeyboardInterrupt
        return real_replace(src, dst)

    def dying_writer(self, *args, **kwargs):  # the writer dies half-way
        real_to_netcdf(self, *args, **kwargs)
        raise OSError(28, "No space left on device")

    for suffix in (".nc", ".zarr", ".csv"):
        kept = fw.save(ds, tmp_path / f"old{suffix}")
        before = sorted(p.name for p in tmp_path.rglob("*"))
        with monkeypatch.context() as m:
            m.setattr(os, "replace", dying_replace)
            for target in (tmp_path / f"new{suffix}", kept):
                with pytest.raises(KeyboardInterrupt):
                    fw.save(ds, target)
        if suffix == ".nc":
            with monkeypatch.context() as m:
                m.setattr(xr.Dataset, "to_netcdf", dying_writer)
                with pytest.raises(OSError, match="No space"):
                    fw.save(ds, kept)
        assert sorted(p.name for p in tmp_path.rglob("*")) == before
        if suffix != ".csv":
            assert fw.load(kept).sizes["time"] == ds.sizes["time"]
    assert leftovers(tmp_path) == []


def test_zarr_refuses_to_replace_a_foreign_directory(ds, tmp_path):
    folder = tmp_path / "mine.zarr"
    folder.mkdir()
    (folder / "notes.txt").write_text("precious")
    with pytest.raises(ResultFileError, match="not a flexwing run store"):
        fw.save(ds, folder)
    assert (folder / "notes.txt").read_text() == "precious"


def test_zarr_missing_says_how_to_install(ds, tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "zarr", None)  # import zarr raises ImportError
    with pytest.raises(ResultFileError, match=r"flexwing\[sweep\]"):
        fw.save(ds, tmp_path / "run.zarr")
    assert list(tmp_path.iterdir()) == []


def sweep_store(path):
    xr.Dataset(
        {"status": ("frequency_ratio", np.array(["ok", "ok"])),
         "tip_peak_to_peak": ("frequency_ratio", [0.1, 0.2])},
        coords={"frequency_ratio": [0.5, 1.0]},
        attrs={"sweep_definition": json.dumps({"format": 1}), "flexwing_sweep_format": 1,
               "sweep_dims": '["frequency_ratio"]', "sweep_keys": '["flapping.frequency_ratio"]'},
    ).to_zarr(str(path), zarr_format=2, consolidated=True)
    return path


def not_results(folder, result_nc):
    """(path, words the message must hold) of things that are not run results."""
    cases = []

    def add(name, data, *words):
        p = folder / name
        p.write_bytes(data)
        cases.append((p, words))

    add("empty.nc", b"", "empty file")
    add("notes.nc", b"t, y\n0, 1\n", "text file")
    add("image.nc", b"\x89PNG\r\n\x1a\n" + bytes(64), "PNG image")
    add("random.nc", bytes(range(256)) * 4, "binary file")
    add("classic.nc", b"CDF\x01" + bytes(100), "NetCDF-3")
    full = result_nc.read_bytes()
    add("truncated.nc", full[: len(full) // 3], "HDF5", "truncated")
    other = folder / "other.nc"
    xr.Dataset({"a": ("t", np.arange(3.0))}).to_netcdf(other, engine="h5netcdf")
    cases.append((other, ("without the flexwing variables", "x, y")))
    plain = folder / "plain"
    plain.mkdir()
    (plain / "a.txt").write_text("a")
    cases.append((plain, ("not a Zarr store",)))
    return cases


def test_load_says_what_a_file_is(result_nc, tmp_path):
    for path, words in not_results(tmp_path, result_nc):
        with pytest.raises(ResultFileError) as err:
            fw.load(path)
        message = str(err.value)
        assert str(path) in message, message
        for w in words:
            assert w in message, (path.name, message)
        assert "signature" not in message
    store = sweep_store(tmp_path / "sweep.zarr")
    with pytest.raises(ResultFileError, match="sweep store, not a run result"):
        fw.load(store)
    assert fw.io.is_sweep(fw.io.open_any(store))
    with pytest.raises(FileNotFoundError, match="no such file"):
        fw.load(tmp_path / "absent.nc")


def test_plot_and_animate_answer_with_exit_2(result_nc, tmp_path):
    for path, words in not_results(tmp_path, result_nc):
        for args in (["plot", path, "--kind", "timeseries"], ["animate", path]):
            if args[0] == "animate" and path.is_dir():
                continue
            r = invoke(*args)
            assert r.exit_code == 2, (args, r.output)
            assert r.stderr.startswith("flexwing: error: ") and words[0] in r.stderr, r.stderr
            assert "signature" not in r.stderr
    assert not list(tmp_path.glob("*.png")) and not list(tmp_path.glob("*.gif"))
    # a sweep store with a run kind, and a run with a sweep kind
    store = sweep_store(tmp_path / "sweep.zarr")
    r = invoke("plot", store, "--kind", "timeseries")
    assert r.exit_code == 2 and "sweep store" in r.stderr and "resonance" in r.stderr, r.stderr
    r = invoke("plot", result_nc, "--kind", "resonance")
    assert r.exit_code == 2 and "run result" in r.stderr and "timeseries" in r.stderr, r.stderr


def test_plot_a_zarr_run(ds, tmp_path):
    store = fw.save(ds, tmp_path / "run.zarr")
    png = tmp_path / "xy.png"
    r = invoke("plot", store, "--kind", "xy", "--out", png)
    assert r.exit_code == 0, r.output
    assert png.stat().st_size > 0
