"""Gravity, point masses, taper, a massive inner wing and the static start, each through the
force-term interface, against independent results (analytical or
``reference_solutions``)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import reference_solutions as rs
from click.testing import CliRunner

import flexwing as fw
from flexwing import Gravity, Integrator, PointMass, System, WingModel, flapping, integrate
from flexwing.cli import main
from flexwing.statics import static_solution


@pytest.mark.parametrize("elastic", ["paper", "exact"])
def test_gravity_sag_small_load_is_euler_bernoulli(elastic):
    wing = WingModel(elements=8, elastic=elastic)
    g = 1e-3  # m/s^2: a linear response
    sol = static_solution(wing, gravity=Gravity(g), steps=1)
    q = wing.rho_a * g
    expected = q * wing.outer_length**4 / (8 * wing.ei)
    assert -sol.tip_y == pytest.approx(expected, rel=1e-3)


@pytest.mark.parametrize("ratio", [0.1, 1.0, 10.0])
@pytest.mark.parametrize("with_inertia", [False, True])
def test_tip_mass_frequencies(ratio, with_inertia):
    """Against the roots of the characteristic equation of a cantilever with a tip body."""
    bare = WingModel(elements=12)
    m = ratio * bare.rho_a * bare.outer_length
    j = m * (0.05 * bare.outer_length) ** 2 if with_inertia else 0.0
    wing = bare.with_(point_masses=(PointMass(1.0, m, j),))
    got = fw.modal_analysis(wing).bending(3)
    ref = rs.cantilever_tip_mass_frequencies(wing.outer_length, wing.ei, wing.rho_a, m, j, 3)
    np.testing.assert_allclose(got, ref, rtol=5e-4)


def test_tapered_frequencies_converge_to_the_independent_solution():
    """A linear taper: area to 50 %, I to 20 % at the tip (shooting reference)."""
    base = WingModel(area_tip=0.5 * 9.6e-5, inertia_tip=0.2 * 8.0e-10)
    ref = rs.tapered_cantilever_frequencies(base.outer_length, base.ei, 0.2 * base.ei,
                                            base.rho_a, 0.5 * base.rho_a, 3)
    errors = []
    for n in (3, 6, 12):
        got = fw.modal_analysis(base.with_(elements=n)).bending(3)
        errors.append(np.abs(got / ref - 1))
    assert errors[-1].max() < 5e-4, errors[-1]
    rate = np.log2(errors[1][0] / errors[2][0])  # f1, measured ~4 (cubic Hermite)
    assert rate > 3.5, rate
    # the element integrals are exact for the variation: the mass is the integral of rho A
    w12 = base.with_(elements=12)
    assert w12.outer_mass == pytest.approx(0.75 * base.rho_a * base.outer_length, rel=1e-12)


def test_inner_wing_enters_the_torque_not_the_motion():
    """Same outer-wing motion; the torque adds I_O theta_ddot and the moment of its weight."""
    prog = flapping.smooth_harmonic_flapping(math.radians(20), 1.0, 0.0, 0.5)
    grav = Gravity(9.81)
    runs = {}
    for name, wing in (("bare", WingModel()),
                       ("massive", WingModel(inner_mass=0.4, inner_inertia=0.03,
                                             inner_center=0.4))):
        system = System(wing, prog, "eliminated", gravity=grav)
        traj = integrate(system, Integrator.create("radau5"), 1.0, 1e-2)
        runs[name] = fw.results.build_dataset(system, traj)
    a, b = runs["bare"], runs["massive"]
    assert float(np.abs(a.y - b.y).max()) == 0.0
    th, _, thdd = prog(b.time.values)
    extra = 0.03 * thdd + 0.4 * 9.81 * 0.4 * 0.55 * np.cos(th)
    diff = (b.joint_torque - a.joint_torque).values
    assert np.abs(diff - extra).max() < 1e-9 * np.abs(extra).max()


@pytest.fixture(scope="module")
def loaded_run():
    """Model 1 with gravity, a tip mass, a massive inner wing (exact model, 2 s)."""
    return fw.simulate("model-1", overrides={
        "simulation.elastic": "exact", "simulation.t_end": 2.0, "simulation.rtol": 1e-5,
        "simulation.atol": 1e-8, "gravity.acceleration": 9.81, "wing.inner_mass": 0.3,
        "wing.inner_inertia": 0.02, "point_masses": [{"position": 1.0, "mass": 0.05}],
    })


def test_energy_balance_with_gravity_tip_mass_and_inner_wing(loaded_run):
    ds = loaded_run
    e = ds.energy.values
    balance = ds.actuator_work.values - (e - e[0])
    scale = np.abs(ds.kinetic_energy).max() + np.abs(ds.strain_energy).max()
    assert np.abs(balance).max() < 1e-3 * float(scale), np.abs(balance).max() / float(scale)
    assert float(np.abs(ds.gravitational_energy).max()) > 0.1 * float(scale)


def test_static_initial_state_starts_without_the_drop():
    over = {"gravity.acceleration": 9.81, "flapping.amplitude_deg": 0.0, "simulation.t_end": 1.0,
            "point_masses": [{"position": 1.0, "mass": 0.05}]}
    straight = fw.simulate("model-1", overrides=over)
    static = fw.simulate("model-1", overrides={**over, "simulation.initial_state": "static"})
    ys = static.y.sel(point="T").values
    assert np.ptp(ys) < 1e-5  # at rest in its equilibrium
    yd = straight.y.sel(point="T").values
    assert np.ptp(yd) > 100 * np.ptp(ys)  # the straight start drops and swings
    assert ys[0] == pytest.approx(yd.mean(), rel=0.05)


@pytest.mark.slow
def test_statics_cli_reproduces_the_extensible_elastica(tmp_path):
    e_mod, b, length = 2.07e11, 0.1, 2.0
    ei, ea = e_mod * b**4 / 12, e_mod * b * b
    toml = tmp_path / "stocky.toml"
    toml.write_text(
        f"[wing]\ninner_length = 0.0\nouter_length = {length}\n[section]\narea = {b * b}\n"
        f"inertia = {b**4 / 12}\n[material]\nyoungs_modulus = {e_mod}\ndensity = 7850.0\n"
        "[mesh]\nelements = 32\n[simulation]\nelastic = \"exact\"\n"
    )
    p = 3 * ei / length**2
    res = CliRunner().invoke(main, ["statics", str(toml), "--tip-force", f"0,{-p}",
                                    "--steps", "20", "--json"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    assert {"tip_x", "tip_y", "tip_slope_rad", "iterations"} <= set(out)
    ref = rs.extensible_elastica(length, ea, ei, tip_force=(0.0, -p))
    assert math.hypot(out["tip_x"] - ref.tip_x, out["tip_y"] - ref.tip_y) < 1e-7
    assert out["tip_slope_rad"] == pytest.approx(ref.tip_angle, abs=1e-7)
    bad = CliRunner().invoke(main, ["statics", "model-1", "--tip-force", "1"])
    assert bad.exit_code == 2 and "--tip-force" in bad.output


def test_point_masses_and_taper_in_toml_round_trip(tmp_path):
    cfg = fw.load_config("model-1", {"point_masses": [{"position": 0.5, "mass": 0.1,
                                                         "rotary_inertia": 1e-4}],
                                     "section.area_tip": 5e-5, "gravity.acceleration": 9.81})
    path = tmp_path / "m.toml"
    path.write_text(cfg.to_toml())
    again = fw.load_config(str(path))
    assert again == cfg
    assert again.wing_model().point_masses == (PointMass(0.5, 0.1, 1e-4),)
    for bad, word in ((["point_masses=[{position = 1.5, mass = 1.0}]"], "position"),
                      (["gravity.direction=[1.0, 1.0]"], "unit vector"),
                      (["simulation.initial_state=relaxed"], "initial_state")):
        with pytest.raises(fw.ConfigError, match=word):
            fw.load_config("model-1", bad)


def test_max_steps_works_with_its_error():
    res = CliRunner().invoke(main, ["run", "model-1", "--set", "simulation.max_steps=20",
                                    "--set", "simulation.t_end=1.0"])
    assert res.exit_code == 1
    assert "step limit" in res.output and "max_steps" in res.output


def test_integrator_holds_no_run_state():
    """One instance, two runs: identical (the state is created per run)."""
    system = fw.simulation.prepare(fw.load_config("model-1")).system
    radau = Integrator.create("radau5")
    a = integrate(system, radau, 0.5, 1e-3)
    b = integrate(system, radau, 0.5, 1e-3)
    np.testing.assert_array_equal(a.e, b.e)
    assert a.stats == b.stats
