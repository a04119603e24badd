"""A lean start (issue 11, item 6): what ``import flexwing`` and ``flexwing run`` import, and
the numpy-only result that lets a run that writes no file skip xarray.

The imports are checked in fresh interpreters (``sys.modules`` at exit), so that a new
top-level import of a heavy package cannot slip in unnoticed; the timings themselves are
measured by ``benchmarks/startup.py``.
"""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

import flexwing as fw
from flexwing.checks import run_warnings
from flexwing.cli import run_summary
from flexwing.results import Result, as_dataset
from flexwing.simulation import simulate_result

#: Never imported by ``import flexwing`` / ``import flexwing.cli``: plotting, the Dask and
#: Zarr stack, the file formats, xarray and pandas, scipy's linear algebra and optimisers,
#: the progress bar.
HEAVY = ("matplotlib", "dask", "distributed", "zarr", "h5netcdf", "h5py", "xarray", "pandas",
         "scipy.linalg", "scipy.optimize", "scipy.sparse", "rich")
#: Never imported by ``flexwing run MODEL`` without ``--out`` (xarray is, at present, through
#: ``flexwing.checks``' import of it, and rich when the bar shows on a slow machine).
NOT_FOR_A_RUN = ("matplotlib", "dask", "distributed", "zarr", "h5netcdf", "h5py",
                 "scipy.optimize")


def imported_by(*steps: str) -> list[set[str]]:
    """The modules in ``sys.modules`` after each of ``steps`` in one fresh interpreter."""
    probe = "import json, sys\n" + "".join(
        f"{code}\nprint(json.dumps(sorted(sys.modules)))\n" for code in steps)
    p = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True)
    return [set(json.loads(line)) for line in p.stdout.strip().splitlines()[-len(steps):]]


def test_import_pulls_in_no_heavy_package():
    for code, mods in zip(("import flexwing", "import flexwing.cli"),
                          imported_by("import flexwing", "import flexwing.cli")):
        assert "flexwing" in mods and "numba" in mods  # the probe works: the kernels are loaded
        assert not sorted(m for m in HEAVY if m in mods), f"{code} imports heavy packages"


@pytest.mark.slow
def test_run_without_out_imports_no_plotting_dask_zarr_or_netcdf():
    code = ("import sys\nfrom flexwing.cli import main\nsys.argv = ['flexwing', 'run', "
            "'model-1', '--t-end', '0.05', '--set', 'mesh.elements=3']\ntry:\n    main()\n"
            "except SystemExit as exc:\n    assert not exc.code, exc.code")
    (mods,) = imported_by(code)
    assert "flexwing.integrators._radau" in mods  # it did run
    assert not sorted(m for m in NOT_FOR_A_RUN if m in mods)


@pytest.fixture(scope="module")
def pair():
    """One short Model R run (3 elements; the flapping stops at 1.4 s and the energy drift
    after it is flagged) as a Result, and the Dataset that fw.simulate returns for it."""
    cfg = fw.load_config("model-R", ["mesh.elements=3", "simulation.t_end=2.0",
                                     "simulation.rtol=1e-2"])
    return cfg, simulate_result(cfg), fw.simulate(cfg)


def test_result_is_the_dataset_of_simulate(pair):
    _, result, ds = pair
    assert isinstance(result, Result)
    built = result.to_dataset()
    timing = {"wall_seconds", "total_seconds"}
    assert set(built.attrs) == set(ds.attrs)
    assert {k: v for k, v in built.attrs.items() if k not in timing} == \
        {k: v for k, v in ds.attrs.items() if k not in timing}
    for k in timing:
        built.attrs[k] = ds.attrs[k]
    assert built.identical(ds)  # the same variables, coordinates, dims, dtypes and attrs
    assert as_dataset(ds) is ds


def test_result_reads_like_the_dataset(pair):
    _, result, ds = pair
    assert set(result.variables) == set(ds.data_vars) and set(result.coords) == set(ds.coords)
    assert dict(result.dims) == dict(ds.sizes)
    assert "energy" in result and "point" in result and "nonsense" not in result
    assert result.y.dims == ds.y.dims == ("time", "point")
    assert float(result.time[-1]) == float(ds.time[-1])
    np.testing.assert_array_equal(np.asarray(result["e"]), ds.e.values)
    assert result.energy.attrs == ds.energy.attrs
    with pytest.raises(KeyError, match="'nonsense' is not a variable or coordinate"):
        result["nonsense"]
    with pytest.raises(AttributeError, match="nonsense"):
        result.nonsense


def test_warnings_and_summary_from_numpy_equal_those_from_xarray(pair):
    cfg, result, ds = pair
    warnings = run_warnings(result, cfg)
    assert len(warnings) == 1 and "energy not conserved" in warnings[0]
    assert warnings == run_warnings(ds, cfg) == ds.attrs["warnings"].splitlines()
    a, b = run_summary(result), run_summary(ds)
    assert a.pop("wall_seconds") > 0 and b.pop("wall_seconds") > 0
    assert a == b
    # the summary's numbers from xarray's own reductions
    assert a["tip_y_max"] == float(ds.y.sel(point="T").max())
    assert a["rigid_tip_y_max"] == float(ds.rigid_y.sel(point="T").max())
    assert a["max_constraint_residual"] == float(ds.constraint_residual.max())


def test_public_api_names_resolve_lazily():
    assert set(fw.__all__) <= set(dir(fw))
    for name in fw.__all__:
        assert getattr(fw, name) is not None
    from flexwing.io import ResultFileError, load, save

    assert (fw.load, fw.save, fw.ResultFileError) == (load, save, ResultFileError)
    import flexwing.simulation  # the module of the function simulate, of another name

    assert callable(fw.simulate) and fw.simulate is flexwing.simulation.simulate
    assert fw.simulation is flexwing.simulation  # the submodule shadows nothing
    with pytest.raises(AttributeError, match="no attribute 'nonsense'"):
        fw.nonsense


@pytest.mark.parametrize("sets", [
    ["aero.model=strip", "aero.forward_speed=8", "simulation.t_end=1.2"],
    ["damping.model=rayleigh", "damping.ratio=0.02", "flapping.strategy=CRF",
     "flapping.frequency_ratio=1.0", "flapping.target_tip_amplitude=0.2", "flapping.cycles=3"],
], ids=["air", "crf"])
def test_one_result_type_whatever_the_physics(sets):
    """With air or a servo too, simulate_result gives a Result, whose Dataset is simulate's."""
    cfg = fw.load_config("model-1", ["mesh.elements=3"] + sets)
    result = simulate_result(cfg)
    assert isinstance(result, Result)
    built, ds = result.to_dataset(), fw.simulate(cfg)
    assert set(built.data_vars) == set(ds.data_vars) and set(built.coords) == set(ds.coords)
    assert ("lift" in ds) == ("aero.model=strip" in sets) and ("cycle" in ds.dims) == (
        "flapping.strategy=CRF" in sets)
    for name in ds.variables:
        assert built[name].dims == ds[name].dims
        a, b = built[name].values, ds[name].values
        if a.dtype.kind in "fiu":
            np.testing.assert_allclose(a, b, rtol=1e-12, atol=0, err_msg=name)
        else:
            assert np.array_equal(a, b), name
