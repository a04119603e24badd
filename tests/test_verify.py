"""No silent artefacts: ``flexwing run --verify`` and the warnings a run writes about itself.

Model R with the paper's force (PAPER_NOTES finding 7): the default radau5 returns a bounded
result while the converged solution of the same equations diverges at t = 1.58 s (rk65 at
rtol 1e-8 stops there); --verify must say so, and the run itself warns that its energy is not
conserved after the flapping stops. Model 1 and Model R with the exact force are clean.
"""

from __future__ import annotations

import json
from types import SimpleNamespace

import pytest
from click.testing import CliRunner

import flexwing as fw
from flexwing import checks
from flexwing.cli import main
from flexwing.verify import settings


def run_json(*args):
    result = CliRunner().invoke(main, ["run", *map(str, args), "--json"],
                                catch_exceptions=False)
    assert result.exit_code == 0, result.output
    return json.loads(result.stdout), result.stderr


@pytest.mark.slow
def test_verify_flags_model_r_whose_converged_solution_diverges(tmp_path):
    out = tmp_path / "r.nc"
    data, err = run_json("model-R", "--t-end", 1.7, "--verify", "--out", out)
    assert data["verified"] is False
    assert data["verify_integrator"] == "rk65" and data["verify_rtol"] == 1e-8
    assert 1.55 < data["verify_diverged_at_s"] < 1.62  # dopri5 at rtol 1e-10: 1.58 s
    # compared up to just before the divergence: the radau5 tip is already off by > 1 cm
    assert data["verify_compared_until_s"] > 1.55
    assert data["verify_tip_difference_m"] > 10 * data["verify_threshold_m"]
    assert "diverged at t = 1.58 s while this run did not" in data["verify_message"]
    assert any("diverged" in w for w in data["warnings"])
    assert any("energy not conserved" in w for w in data["warnings"])
    assert err.count("flexwing: warning: ") == len(data["warnings"]) >= 2
    ds = fw.load(out)  # the file carries both
    assert json.loads(ds.attrs["verification"])["verified"] is False
    assert "diverged" in ds.attrs["warnings"] and "energy not conserved" in ds.attrs["warnings"]


def test_verify_passes_model_1():
    data, err = run_json("model-1", "--t-end", 1.0, "--verify")
    assert data["verified"] is True and data["verify_diverged_at_s"] is None
    assert data["verify_tip_difference_m"] < 2e-5  # radau5 default against rk65 1e-8
    assert data["verify_threshold_m"] == pytest.approx(1e-3 * 0.686, rel=0.01)
    assert data["warnings"] == [] and err == ""


def test_verify_flags_a_loose_tolerance():
    # sdirk4 at rtol 3e-2: 1.1e-3 m off the reference, 6x the threshold (radau5, whose dense
    # output is its collocation polynomial, stays within it there even at rtol 0.3)
    data, _ = run_json("model-1", "--t-end", 0.4, "--set", "simulation.integrator=sdirk4",
                       "--set", "simulation.rtol=3e-2", "--verify")
    assert data["verified"] is False and data["verify_diverged_at_s"] is None
    assert "not converged" in data["verify_message"]


def test_energy_warning_model_r_paper_force_not_exact():
    paper = fw.simulate("model-R")  # stop at 1.4 s, run to 3.5 s: drift -0.15 %
    change, _, _ = checks.energy_drift(paper)
    assert -2e-3 < change < -1e-3
    (warning,) = paper.attrs["warnings"].splitlines()
    assert "energy not conserved" in warning and "1.4 s" in warning and "-0.15" in warning
    exact = fw.simulate("model-R", overrides=["simulation.elastic=exact"])
    change, _, _ = checks.energy_drift(exact)
    assert abs(change) < 2e-5  # measured 2.7e-6: the threshold 1e-4 is 37x above
    assert exact.attrs["warnings"] == ""
    # a program that never stops has nothing to check
    assert checks.energy_drift(fw.simulate("model-1", overrides=["simulation.t_end=0.2"])) is None


def test_thresholds_and_choices():
    assert checks.drift_threshold(3e-4) == pytest.approx(1e-4)
    assert checks.drift_threshold(3e-3) == pytest.approx(1e-3)
    assert checks.drift_threshold(None) == checks.DRIFT_FLOOR
    choice = {}
    for over in ([], ["simulation.integrator=sdirk4"], ["simulation.integrator=rk6"],
                 ["simulation.integrator=rk65", "simulation.rtol=1e-6"],
                 ["simulation.integrator=dopri5", "simulation.rtol=1e-9"]):
        choice[over[0].split("=")[1] if over else "radau5"] = settings(
            fw.load_config("model-1", over))
    assert choice["radau5"] == ("rk65", 1e-8, 1e-10)  # radau5 3e-4/3e-6
    assert choice["sdirk4"][0] == "rk65" and choice["rk6"] == ("rk65", 1e-8, 1e-10)
    assert choice["rk65"] == ("dopri5", 1e-8, 1e-12)  # rk65 default atol 1e-10
    assert choice["dopri5"] == ("rk65", pytest.approx(1e-11), pytest.approx(1e-12))
    # damping (when a configuration has it) or dissipated energy switch the energy check off
    none = SimpleNamespace(damping=SimpleNamespace(model="none"))
    assert not checks.dissipative(none) and not checks.dissipative(SimpleNamespace())
    assert checks.dissipative(SimpleNamespace(damping=SimpleNamespace(model="rayleigh")))
