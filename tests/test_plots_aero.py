"""flexwing plot --kind aero: lift and thrust over the last full cycle, the spanwise load."""

from __future__ import annotations

import numpy as np
import pytest
from click.testing import CliRunner

import flexwing as fw
from flexwing.cli import main
from flexwing.plots.run import aero_cycle_window

COARSE = ["mesh.elements=4", "simulation.t_end=1.2", "simulation.output_interval=0.005"]
AERO = ["aero.model=strip", "aero.forward_speed=8", "aero.strips=12"]


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    """A short coarse Model 1 run with and without aerodynamics, saved as .nc."""
    d = tmp_path_factory.mktemp("aero_plot")
    with_air, without = d / "air.nc", d / "plain.nc"
    fw.save(fw.simulate("model-1", overrides=COARSE + AERO), with_air)
    fw.save(fw.simulate("model-1", overrides=COARSE), without)
    return with_air, without


@pytest.mark.slow
def test_aero_plot_is_written(results, tmp_path):
    png = tmp_path / "aero.png"
    result = CliRunner().invoke(main, ["plot", str(results[0]), "--kind", "aero",
                                       "--out", str(png)])
    assert result.exit_code == 0, result.output
    assert png.stat().st_size > 10_000
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_the_window_is_the_last_full_cycle(results):
    ds = fw.load(results[0])
    a, b, full = aero_cycle_window(ds)
    period = 1.0 / float(ds.attrs["flapping_frequency_hz"])
    assert full
    assert b - a == pytest.approx(period, rel=1e-12)
    assert a == pytest.approx(0.0, abs=1e-12)  # f_F = 1.04 Hz: one full cycle in 1.2 s
    assert b <= float(ds.time[-1]) < b + period
    # the per-cycle means of the run are over the same window
    assert float(ds.aero_cycle_start[-1]) == pytest.approx(a, abs=1e-12)


def test_the_window_ends_before_the_flapping_stops():
    import xarray as xr

    t = np.linspace(0.0, 3.0, 301)
    ds = xr.Dataset(coords={"time": t},
                    attrs={"flapping_frequency_hz": 2.0, "flapping_stops": 1.4})
    assert aero_cycle_window(ds) == (pytest.approx(0.5), pytest.approx(1.0), True)
    short = xr.Dataset(coords={"time": t[:20]}, attrs={"flapping_frequency_hz": 2.0})
    assert aero_cycle_window(short) == (0.0, pytest.approx(0.19), False)


def test_a_result_without_aerodynamics_is_refused(results, tmp_path):
    result = CliRunner().invoke(main, ["plot", str(results[1]), "--kind", "aero",
                                       "--out", str(tmp_path / "x.png")])
    assert result.exit_code == 2
    lines = result.output.strip().splitlines()
    assert len(lines) == 1
    assert "no aerodynamic loads" in lines[0] and "aero.model=strip" in lines[0]
    assert not (tmp_path / "x.png").exists()
