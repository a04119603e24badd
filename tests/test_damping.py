"""Damping (issue 9): Rayleigh and Kelvin-Voigt force terms, damped modes, energy balance.

Each check compares with an independent result: the closed-form modal ratios of Rayleigh
damping, closed-form Kelvin-Voigt dissipation of uniform strain and curvature rates, finite
differences of the force, a damped free decay identified by a least-squares fit, and the
energy identity actuator work = change of mechanical energy + dissipated energy.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from click.testing import CliRunner

import flexwing as fw
from flexwing import flapping
from flexwing.cli import main
from flexwing.config import ConfigError
from flexwing.equations import System, physical_force_at
from flexwing.forces import physical_force
from flexwing.forces.damping import (NO_DAMPING, DampingModel, StrainDamping,
                                     dissipation_samples, frame_velocity)
from flexwing.forces.loads import forces_for
from flexwing.identify import identify_free_decay
from flexwing.integrators import Integrator, integrate
from flexwing.modal import damped_modes, modal_analysis
from flexwing.results import build_dataset
from flexwing.statics import solve_static

ELASTIC = ("paper", "exact")


def omegas(wing, count=3):
    return 2 * math.pi * modal_analysis(wing).bending(count)


def dissipation(wing, damping, e, ed, t=0.0, program=None):
    """``(-f_d . e_dot, D, tau_d)`` of the damping term alone at one state."""
    forces = forces_for(wing, damping=damping, program=program)
    f = physical_force_at(forces, e, ed, t) - physical_force_at(forces_for(wing), e, ed, t)
    p, tau = np.zeros(1), np.zeros(1)
    dissipation_samples(np.array([float(t)]), e[None, :], ed[None, :], forces, p, tau)
    return float(-f @ ed), float(p[0]), float(tau[0])


# --- modal ratios ---------------------------------------------------------------------------


@pytest.mark.slow
@pytest.mark.parametrize("elastic", ELASTIC)
def test_rayleigh_ratios_from_complex_eigenvalues(elastic):
    """zeta_n = alpha / (2 omega_n) + beta omega_n / 2 for the first three bending modes."""
    wing = fw.WingModel(elements=8, elastic=elastic)
    modes = modal_analysis(wing)
    w = 2 * math.pi * modes.bending(3)
    for damping in (DampingModel.rayleigh_ratios((0.02, 0.03), w[:2]),
                    DampingModel("rayleigh", 0.8, 3e-4)):
        fd, zeta = damped_modes(wing, damping, modes).bending(3)
        expected = damping.mass_coefficient / (2 * w) + damping.stiffness_coefficient * w / 2
        assert np.allclose(zeta, expected, rtol=1e-6, atol=0), (zeta, expected)
        assert np.allclose(2 * math.pi * fd, w * np.sqrt(1 - expected**2), rtol=1e-9)
    # the targets themselves: 2 % and 3 % at f1 and f2
    fd, zeta = damped_modes(wing, DampingModel.rayleigh_ratios((0.02, 0.03), w[:2])).bending(2)
    assert zeta == pytest.approx([0.02, 0.03], rel=1e-6)


@pytest.mark.parametrize("elastic", ELASTIC)
def test_viscoelastic_ratio_is_matched_at_f1(elastic):
    """Kelvin-Voigt bending damping is stiffness-proportional on the bending modes: zeta_n =
    tau_b omega_n / 2 (at the straight wing), whatever tau_a is."""
    wing = fw.WingModel(elements=8, elastic=elastic)
    w = omegas(wing)
    for damping in (DampingModel.viscoelastic_ratio(0.02, w[0]),
                    DampingModel("viscoelastic", axial_retardation=2e-4, bending_retardation=1e-3)):
        _, zeta = damped_modes(wing, damping).bending(3)
        assert np.allclose(zeta, damping.bending_retardation * w / 2, rtol=1e-6)


def test_no_damping_gives_the_undamped_frequencies():
    wing = fw.WingModel(elements=5)
    dm = damped_modes(wing, DampingModel("rayleigh"))
    fd, zeta = dm.bending(3)
    assert np.allclose(fd, modal_analysis(wing).bending(3), rtol=1e-12)
    assert np.abs(zeta).max() < 1e-12


# --- the force term itself ------------------------------------------------------------------


def deformed_state(wing, seed=2, theta=0.3):
    rng = np.random.default_rng(seed)
    n = wing.mesh.coordinates
    e = wing.straight(theta) + 0.05 * rng.standard_normal(n)
    return e, rng.standard_normal(n)


DAMPINGS = [DampingModel("rayleigh", 0.7, 2e-3),
            DampingModel("viscoelastic", axial_retardation=1e-3, bending_retardation=3e-3)]


@pytest.mark.slow
@pytest.mark.parametrize("elastic", ELASTIC)
@pytest.mark.parametrize("damping", DAMPINGS, ids=["rayleigh", "viscoelastic"])
def test_jacobians_against_finite_differences(elastic, damping):
    wing = fw.WingModel(elements=3, elastic=elastic, area_tip=6e-5, inertia_tip=5e-10)
    program = flapping.Ramp(0, 1) * flapping.Harmonic(0.4, 2.0)
    forces = forces_for(wing, damping=damping, program=program)
    t = 1.3
    e, ed = deformed_state(wing)
    f, kq, kv = physical_force_at(forces, e, ed, t, jacobians=True)
    scale = np.abs(kv).max()
    for which, jac, step in (("e", kq, 1e-6), ("e_dot", kv, 1e-4)):
        num = np.zeros_like(jac)
        for j in range(e.size):
            d = np.zeros(e.size)
            d[j] = step
            if which == "e":
                # the elastic term alone is checked elsewhere: difference it out
                df = (physical_force_at(forces, e + d, ed, t) - physical_force_at(forces, e - d, ed, t)
                      - physical_force_at(forces_for(wing), e + d, ed, t)
                      + physical_force_at(forces_for(wing), e - d, ed, t))
            else:
                df = physical_force_at(forces, e, ed + d, t) - physical_force_at(forces, e, ed - d, t)
            num[:, j] = df / (2 * step)
        if which == "e":
            jac = jac - physical_force_at(forces_for(wing), e, ed, t, jacobians=True)[1]
            ref = max(np.abs(jac).max(), 1e-3 * scale)
        else:
            ref = scale
        assert np.abs(num - jac).max() < 1e-6 * ref, (which, np.abs(num - jac).max() / ref)


@pytest.mark.slow
@pytest.mark.parametrize("elastic", ELASTIC)
@pytest.mark.parametrize("damping", DAMPINGS, ids=["rayleigh", "viscoelastic"])
def test_dissipation_is_never_negative(elastic, damping):
    """D = -f_d . e_dot >= 0 at random, strongly deformed states; for Rayleigh, D = w^T C w
    with w the velocity relative to the rigid frame, and -f_d . e_dot = D - tau_d theta_dot
    (the frame's share goes through the actuator)."""
    wing = fw.WingModel(elements=4, elastic=elastic)
    program = flapping.Harmonic(0.5, 1.5)
    for seed in range(20):
        t = 0.1 * seed
        e, ed = deformed_state(wing, seed, theta=0.2 * seed)
        power, d, tau = dissipation(wing, damping, e, ed, t, program)
        assert d >= 0
        thd = float(program(t)[1][0])
        assert power == pytest.approx(d - tau * thd, rel=1e-9, abs=1e-12 * d)


@pytest.mark.parametrize("elastic", ELASTIC)
def test_rigid_flapping_is_not_damped(elastic):
    """The straight wing turning with the prescribed theta(t): no damping force, no dissipation
    (the mass-proportional part acts on the motion relative to the rigid flapping wing)."""
    wing = fw.WingModel(elements=4, elastic=elastic)
    program = flapping.Harmonic(0.5, 1.5)
    forces = forces_for(wing, damping=DampingModel("rayleigh", 2.0, 1e-3), program=program)
    for t in (0.1, 0.4, 0.77):
        th, thd, _ = (float(x[0]) for x in program(t))
        e, ed = wing.straight(th), frame_velocity(wing, th, thd)
        f = physical_force_at(forces, e, ed, t) - physical_force_at(forces_for(wing), e, ed, t)
        bent = ed * (1 + 0.1 * np.sin(np.arange(e.size)))  # not rigid: the force's scale
        ref = physical_force_at(forces, e, bent, t) - physical_force_at(forces_for(wing), e, bent, t)
        assert np.abs(f).max() < 1e-9 * np.abs(ref).max()
        _, d, tau = dissipation(wing, DampingModel("rayleigh", 2.0, 1e-3), e, ed, t, program)
        _, d_ref, tau_ref = dissipation(wing, DampingModel("rayleigh", 2.0, 1e-3), e, bent, t,
                                        program)
        assert abs(d) < 1e-12 * d_ref and abs(tau) < 1e-12 * abs(tau_ref)


@pytest.mark.parametrize("elastic", ELASTIC)
def test_kelvin_voigt_uniform_strain_and_curvature_rates(elastic):
    """Closed forms: a uniform axial strain rate dissipates tau_a eps_dot^2 int EA ds, a
    uniform curvature rate tau_b kappa_dot^2 int EI ds (tapered wing: linear EA and EI)."""
    wing = fw.WingModel(elements=4, elastic=elastic, area_tip=5e-5, inertia_tip=3e-10)
    tau_a, tau_b = 2e-4, 3e-3
    damping = DampingModel("viscoelastic", axial_retardation=tau_a, bending_retardation=tau_b)
    length = wing.outer_length
    e_mod = wing.youngs_modulus
    int_ea = e_mod * 0.5 * (9.6e-5 + 5e-5) * length
    int_ei = e_mod * 0.5 * (8e-10 + 3e-10) * length
    s = np.arange(wing.mesh.nodes) * wing.mesh.element_length
    for theta in (0.0, 0.7):  # along x, and turned: the strain measures are objective
        c, sn = math.cos(theta), math.sin(theta)
        e = wing.straight(theta)
        # uniform stretching: the velocity grows linearly along the span, along the wing
        eps_dot = 0.3
        ed = np.zeros_like(e)
        for k, sk in enumerate(s):
            ed[4 * k: 4 * k + 4] = eps_dot * np.array([sk * c, sk * sn, c, sn])
        power, d, _ = dissipation(wing, damping, e, ed)
        assert power == pytest.approx(tau_a * eps_dot**2 * int_ea, rel=1e-10)
        assert d == pytest.approx(power, rel=1e-12)
        # uniform bending rate: transverse velocity kappa_dot s^2 / 2, slope rate kappa_dot s
        kap_dot = 0.8
        ed = np.zeros_like(e)
        for k, sk in enumerate(s):
            ed[4 * k: 4 * k + 4] = kap_dot * np.array([-0.5 * sk**2 * sn, 0.5 * sk**2 * c,
                                                       -sk * sn, sk * c])
        power, d, _ = dissipation(wing, damping, e, ed)
        assert power == pytest.approx(tau_b * kap_dot**2 * int_ei, rel=1e-9)


@pytest.mark.parametrize("elastic", ELASTIC)
def test_kelvin_voigt_in_a_rigid_rotation_of_a_bent_wing(elastic):
    """A bent wing turning as a whole: the exact measures are objective (no dissipation); the
    paper's bending rate r''_dot is not, and dissipates exactly 2 tau_b omega^2 U_b (module
    notes)."""
    wing = fw.WingModel(elements=4, elastic=elastic)
    tau_b = 3e-3
    damping = DampingModel("viscoelastic", axial_retardation=1e-3, bending_retardation=tau_b)
    e = wing.straight(0.2)
    s = np.arange(wing.mesh.nodes) * wing.mesh.element_length
    e[1::4] += 0.1 * s**2  # bend it (y and y')
    e[3::4] += 0.2 * s
    omega = 2.5
    ed = np.zeros_like(e)
    ed[0::2], ed[1::2] = -omega * e[1::2], omega * e[0::2]  # omega x r for positions and slopes
    power, d, _ = dissipation(wing, damping, e, ed)
    if elastic == "exact":
        assert abs(power) < 1e-9
    else:
        from flexwing.forces import new_scratch, potential_energy

        _, ub, _ = potential_energy(e, forces_for(wing), new_scratch())
        assert power == pytest.approx(2 * tau_b * omega**2 * ub, rel=1e-9)


def test_no_damping_adds_no_work():
    """model = "none": the default record, the force bit for bit that of the undamped term."""
    wing = fw.WingModel(elements=5)
    assert forces_for(wing, damping=DampingModel()).damping is NO_DAMPING
    assert System(wing, flapping.Constant(0.0)).forces.damping is NO_DAMPING
    e, ed = deformed_state(wing)
    f1, kq1, kv1 = physical_force_at(forces_for(wing), e, ed, 0.3, jacobians=True)
    f2, kq2, kv2 = physical_force_at(forces_for(wing, damping=DampingModel()), e, ed, 0.3,
                                     jacobians=True)
    assert np.array_equal(f1, f2) and np.array_equal(kq1, kq2) and not kv2.any()
    assert physical_force.__module__ == "flexwing.forces"
    # without a mass-proportional part the record holds no arrays either
    record = forces_for(wing, damping=DampingModel("rayleigh", 0.0, 1e-3)).damping
    assert type(record) is StrainDamping and record.tau_a == record.tau_b == 1e-3


# --- configuration --------------------------------------------------------------------------


@pytest.mark.parametrize(
    "sets,match",
    [
        (["damping.ratio=0.02"], r"damping\.ratio = 0\.02: damping\.model = 'none' takes no"),
        (["damping.model=rayleigh"], r"give exactly one way"),
        (["damping.model=rayleigh", "damping.ratio=0.02", "damping.mass_coefficient=1"],
         r"damping\.mass_coefficient = 1\.0, damping\.ratio = 0\.02\): give exactly one way"),
        (["damping.model=rayleigh", "damping.axial_retardation=1e-3"],
         r"damping\.axial_retardation = 0\.001 is not a key of damping\.model = 'rayleigh'"),
        (["damping.model=viscoelastic", "damping.ratios=[0.01, 0.02]"],
         r"damping\.ratios = .* is not a key of damping\.model = 'viscoelastic'"),
        (["damping.model=rayleigh", "damping.frequency_hz=3"], r"exactly one way"),
        (["damping.model=rayleigh", "damping.ratio=1.2"], r"damping\.ratio = 1\.2"),
        (["damping.model=rayleigh", "damping.mass_coefficient=-1"],
         r"damping\.mass_coefficient = -1"),
        (["damping.model=coulomb"], r"damping\.model = 'coulomb'"),
        (["damping.model=viscoelastic", "damping.bending_retardation=true"],
         r"damping\.bending_retardation = True"),
    ],
)
def test_config_errors_name_the_field(sets, match):
    with pytest.raises(ConfigError, match=match):
        fw.load_config("model-1", sets)


def test_config_resolves_ratios():
    cfg = fw.load_config("model-1", ["damping.model=rayleigh", "damping.ratios=[0.02, 0.03]"])
    modes = modal_analysis(cfg.wing_model())
    w = 2 * math.pi * modes.bending(2)
    d = cfg.damping_model(modes)
    assert d.rayleigh_ratio_at(w) == pytest.approx([0.02, 0.03], rel=1e-12)
    d = fw.load_config("model-1", ["damping.model=rayleigh", "damping.ratio=0.05",
                                   "damping.frequency_hz=10"]).damping_model(modes)
    assert d.mass_coefficient == 0 and d.stiffness_coefficient == pytest.approx(0.1 / (20 * math.pi))
    d = fw.load_config("model-1", ["damping.model=viscoelastic",
                                   "damping.ratio=0.02"]).damping_model(modes)
    assert d.bending_retardation == pytest.approx(0.04 / w[0]) and d.axial_retardation == 0
    with pytest.raises(ConfigError, match=r"damping\.ratios = \[0\.02, 0\.001\].*between"):
        fw.load_config("model-1", ["damping.model=rayleigh",
                                   "damping.ratios=[0.02, 0.001]"]).damping_model(modes)


# --- dynamics -------------------------------------------------------------------------------


def free_decay(elastic, damping, amplitude=1e-3, periods=12, elements=5, tip_force=None,
               rtol=3e-6, per_period=100):
    """The first bending mode released from rest at small amplitude, theta == 0 (or the
    static deflection under ``tip_force``). radau5 at its default tolerance: the identified
    ratio agrees to 4e-5 relative, and below rtol ~1e-7 radau5 needs ~1e6 steps here."""
    wing = fw.WingModel(elements=elements, elastic=elastic)
    modes = modal_analysis(wing)
    j = modes.kinds.index("bending")
    phi = modes.shapes[:, j]
    f1 = modes.frequencies_hz[j]
    if callable(damping):
        damping = damping(2 * math.pi * modal_analysis(wing).bending(2))
    system = System(wing, flapping.Constant(0.0), formulation="eliminated", damping=damping)
    if tip_force is None:
        e0 = wing.straight(0.0) + amplitude / np.abs(phi).max() * phi
    else:
        e0 = solve_static(wing, tip_force=tip_force, steps=4)
    t_end = periods / f1
    traj = integrate(system, Integrator.create("radau5", rtol=rtol), t_end,
                     1.0 / (f1 * per_period), initial=(e0, np.zeros_like(e0)))
    return system, traj, f1, damping


@pytest.mark.parametrize("elastic", ELASTIC)
@pytest.mark.parametrize(
    "make,zeta",
    [(lambda w: DampingModel.rayleigh_ratios((0.02, 0.03), w), 0.02),
     (lambda w: DampingModel.viscoelastic_ratio(0.015, w[0]), 0.015)],
    ids=["rayleigh", "viscoelastic"],
)
@pytest.mark.slow
def test_free_decay_of_the_first_mode(elastic, make, zeta):
    """Identified from the tip's free decay: the configured ratio within 1 %, the damped
    frequency f1 sqrt(1 - zeta^2) within 0.1 %."""
    system, traj, f1, _ = free_decay(elastic, make)
    tip = traj.e[:, -3]
    r = identify_free_decay(traj.t, tip)
    assert r.damping_ratio == pytest.approx(zeta, rel=0.01)
    assert r.frequency_hz == pytest.approx(f1 * math.sqrt(1 - zeta**2), rel=1e-3)


@pytest.mark.parametrize("elastic", ELASTIC)
@pytest.mark.parametrize("damping", [DampingModel("rayleigh", 1.0, 1e-3),
                                     DampingModel("viscoelastic", axial_retardation=1e-4,
                                                  bending_retardation=2e-3)],
                         ids=["rayleigh", "viscoelastic"])
@pytest.mark.slow
def test_energy_decreases_in_large_free_vibration(elastic, damping):
    """Released from a large static deflection (tip load 30 N: the tip 0.3 m down): the
    mechanical energy never increases, the dissipation is >= 0 at every sample, and energy +
    dissipated energy stays constant."""
    system, traj, _, _ = free_decay(elastic, damping, periods=4, tip_force=(0.0, -30.0),
                                    rtol=1e-6, per_period=2000)
    ds = build_dataset(system, traj)
    assert float(ds.y.sel(point="T")[0]) < -0.25
    e = ds.energy.values
    d = ds.dissipation_power.values
    assert d.min() >= 0.0
    assert np.diff(e).max() <= 1e-6 * e[0], np.diff(e).max() / e[0]
    assert e[-1] < 0.7 * e[0]
    if elastic == "exact":  # the paper's elastic force is not conservative by itself
        total = e + ds.dissipated_energy.values
        assert np.abs(total - e[0]).max() < 1e-4 * e[0]


@pytest.fixture(scope="module")
def model1_damped():
    """Model 1 with Rayleigh damping (2 % and 3 % at f1, f2: alpha and beta), both
    formulations, at a tolerance that resolves the stiff axial relaxation (module notes)."""
    over = ["damping.model=rayleigh", "damping.ratios=[0.02, 0.03]", "simulation.rtol=1e-7",
            "simulation.t_end=3.0"]
    return {form: fw.simulate("model-1", overrides=over + [f"simulation.formulation={form}"])
            for form in ("lagrange", "eliminated")}


@pytest.mark.parametrize("form", ["lagrange", "eliminated"])
def test_energy_balance_with_dissipation(model1_damped, form):
    """Actuator work = change of mechanical energy + dissipated energy."""
    ds = model1_damped[form]
    e, w, d = ds.energy.values, ds.actuator_work.values, ds.dissipated_energy.values
    assert d[-1] > 0.005 * np.abs(w).max()  # the damping matters
    assert ds.dissipation_power.values.min() >= 0.0
    assert np.abs(w - (e - e[0]) - d).max() < 1e-4 * np.abs(w).max()


def test_dissipation_nonnegative_at_large_deflection():
    """Model 2 (the tip 53 % above the rigid wing's), both elastic models, both damping
    models: D >= 0 at every sample."""
    for elastic in ELASTIC:
        for damp in (["damping.model=rayleigh", "damping.ratios=[0.02, 0.03]"],
                     ["damping.model=viscoelastic", "damping.axial_retardation=1e-4",
                      "damping.bending_retardation=2e-3"]):
            ds = fw.simulate("model-2", overrides=damp + [f"simulation.elastic={elastic}",
                                                          "simulation.t_end=2.5"])
            assert ds.dissipation_power.values.min() >= 0.0
            assert float(ds.y.sel(point="T").max()) > 1.0


# --- command line ---------------------------------------------------------------------------


def test_cli_modes_and_run_json():
    r = CliRunner().invoke(main, ["modes", "model-1", "--json", "--set", "damping.model=rayleigh",
                                  "--set", "damping.ratios=[0.02, 0.03]"])
    assert r.exit_code == 0, r.output
    out = json.loads(r.stdout)
    assert out["damping_ratios"][:2] == pytest.approx([0.02, 0.03], rel=1e-6)
    f, fd = np.array(out["frequencies_hz"]), np.array(out["damped_frequencies_hz"])
    assert np.allclose(fd, f * np.sqrt(1 - np.array(out["damping_ratios"]) ** 2), rtol=1e-9)
    r = CliRunner().invoke(main, ["modes", "model-1", "--json"])
    out = json.loads(r.stdout)
    assert out["damped_frequencies_hz"] == out["frequencies_hz"] and not any(out["damping_ratios"])
    r = CliRunner().invoke(main, ["run", "model-1", "--json", "--t-end", "0.5", "--set",
                                  "damping.model=viscoelastic", "--set", "damping.ratio=0.02"])
    assert r.exit_code == 0, r.output
    out = json.loads(r.stdout.strip().splitlines()[-1])
    assert out["energy_dissipated"] > 0
    r = CliRunner().invoke(main, ["modes", "model-1", "--set", "damping.model=rayleigh", "--set",
                                  "damping.ratios=[0.02, 0.001]"])
    assert r.exit_code == 2 and "damping.ratios" in r.output


def test_readme_damping_example_is_a_valid_config():
    import re
    import tomllib
    from pathlib import Path

    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text(encoding="utf-8")
    (text,) = [b for b in re.findall(r"```toml\n(.*?)```", readme, flags=re.S)
               if "[damping]" in b]
    cfg = fw.load_config(tomllib.loads(text))
    d = cfg.damping_model()
    w1 = 2 * math.pi * modal_analysis(cfg.wing_model()).bending(1)[0]
    assert d.model == "rayleigh" and d.stiffness_coefficient == pytest.approx(0.04 / w1)
