"""The strip-theory aerodynamics (issue 10) against unsteady thin-aerofoil theory, its own
finite differences and the energy balance."""

from __future__ import annotations

import math

import numpy as np
import pytest

import flexwing as fw
from flexwing import flapping as fl
from flexwing.aero import theory
from flexwing.aero.outputs import aero_outputs, strip_table
from flexwing.aero.strip import SectionConstants, section
from flexwing.ancf.banded import band_to_dense
from flexwing.equations import System, physical_force_at
from flexwing.forces.aero import AeroModel
from flexwing.simulation import prepare

RHO = 1.225


def _constants(speed, *, eta=1.0, stall=89.0, slope=1.0, downwash=0.0, alpha0=0.0, cdf=0.0):
    return SectionConstants(RHO, speed, alpha0, eta, cdf, 1.98, math.radians(stall), slope,
                            downwash)


# --- the section model against Theodorsen and Garrick -------------------------------------


def _harmonic_plunge(k, h0, chord, speed, lag, cycles_samples=400):
    """Loads of a strip in the plunge h = h0 sin(omega t) (positive down), over one cycle."""
    omega = 2 * k * speed / chord
    t = np.linspace(0, 2 * np.pi / omega, cycles_samples, endpoint=False)
    hd = h0 * omega * np.cos(omega * t)
    hdd = -h0 * omega**2 * np.sin(omega * t)
    sc = _constants(speed)
    out = np.array([section(sc, chord, lag.real, lag.imag / k, a, b, b, 0.0, 0.0, 0.0, 0.0)
                    for a, b in zip(hd, hdd)])
    return omega, t, out


@pytest.mark.parametrize("k", [0.05, 0.1, 0.3, 0.5, 1.0])
def test_plunge_lift_amplitude_and_phase_are_theodorsens(k):
    chord, speed, h0 = 0.3, 10.0, 1e-3
    omega, t, out = _harmonic_plunge(k, h0, chord, speed, theory.theodorsen(k))
    lift = out[:, 0]  # P = N at zero pitch
    # complex amplitude of the fundamental: L(t) = Re(L_hat e^{i omega t}), h = Re(-i h0 e^{iwt})
    l_hat = 2 * np.mean(lift * np.exp(-1j * omega * t))
    ref = theory.plunge_lift(k, -1j * h0, chord=chord, speed=speed, density=RHO)
    assert abs(abs(l_hat) / abs(ref) - 1) < 1e-2
    assert abs(np.angle(l_hat / ref)) < 1e-2


@pytest.mark.parametrize("k", [0.1, 0.5, 1.0])
def test_plunge_mean_thrust_is_garricks(k):
    """Full leading-edge suction (eta = 1), no friction: DeLaurier's suction term is Garrick's
    propulsive force exactly, to the small-amplitude order (V = U)."""
    chord, speed, h0 = 0.3, 10.0, 1e-3
    _, _, out = _harmonic_plunge(k, h0, chord, speed, theory.theodorsen(k))
    thrust = out[:, 4].mean()
    ref = theory.garrick_plunge_thrust(k, h0 / chord) * 0.5 * RHO * speed**2 * chord
    assert thrust == pytest.approx(ref, rel=1e-3)


@pytest.mark.parametrize("k", [0.1, 0.5, 1.0])
@pytest.mark.parametrize("h0c, a0", [(0.0, 1e-3), (1e-3, 1e-3j)], ids=["pitch", "pitch+plunge"])
def test_pitch_about_the_leading_edge_is_theodorsen_and_garrick(k, h0c, a0):
    """The pitch terms (the dynamic twist's): small harmonic pitch about the leading edge,
    alone and a quarter period ahead of a plunge, against Theodorsen's lift and Garrick's mean
    thrust (2D: exact C(k), no aspect-ratio factor, full suction, no friction)."""
    rho, u, c = RHO, 10.0, 0.3
    sc = _constants(u)
    q = 0.5 * rho * u * u * c
    cc = theory.theodorsen(k)
    w = 2.0 * k * u / c
    t = np.linspace(0.0, 2.0 * np.pi / w, 800, endpoint=False)
    e = np.exp(1j * w * t)
    hd, hdd = np.real(1j * w * h0c * c * e), np.real(-w * w * h0c * c * e)
    th, thd, thdd = np.real(a0 * e), np.real(1j * w * a0 * e), np.real(-w * w * a0 * e)
    out = np.array([section(sc, c, cc.real, cc.imag / k, a, b, b, x, y, z, 0.0)
                    for a, b, x, y, z in zip(hd, hdd, th, thd, thdd)])
    ref = theory.harmonic_loads(k, h0c, a0, pivot=-1.0)
    lift = 2.0 * np.mean(out[:, 3] * np.conj(e)) / q
    assert abs(lift / ref.lift - 1.0) < 1e-4
    assert out[:, 4].mean() / q == pytest.approx(ref.thrust, rel=1e-4)


def test_separated_branch_at_hover_is_cross_flow_drag():
    sc = _constants(0.0, stall=13.0)
    p, p_h, p_hh, n, thrust, attached = section(sc, 0.3, 1.0, 0.0, 2.0, 0.0, 0.0, 0.0, 0.0, 0.0,
                                                0.0)
    assert not attached
    assert n == pytest.approx(0.5 * 1.98 * RHO * 0.3 * 2.0 * 2.0, rel=1e-12)
    assert thrust == 0.0
    # half the apparent mass in separated flow
    assert p_hh == pytest.approx(0.5 * RHO * math.pi * 0.3**2 / 4, rel=1e-12)


# --- the wing: steady limit, tangents, energy balance ---------------------------------------


@pytest.mark.slow
def test_steady_lift_of_a_wing_at_incidence_is_the_aspect_ratio_corrected_slope():
    """No flapping, uniform small incidence: L = 1/2 rho U^2 S 2 pi AR/(2 + AR) alpha (the
    strip theory's lift with Jones' aspect-ratio correction), to 1e-6."""
    wing = fw.WingModel(inertia=8e-10, elements=4)
    alpha = 1e-4
    aero = AeroModel(model="strip", forward_speed=12.0, chord=0.3, chord_tip=0.2, strips=30,
                     twist_root_deg=math.degrees(alpha), twist_tip_deg=math.degrees(alpha))
    system = System(wing, fl.Constant(0.0), aero=aero)
    e = wing.straight(0.0)[None]
    zeros = np.zeros_like(e)
    t0 = np.zeros(1)
    air = aero_outputs(system, strip_table(system), np.zeros(1), e, zeros, zeros, t0, t0, t0)
    span = wing.inner_length + wing.outer_length
    area = span * 0.5 * (0.3 + 0.2)
    ar = aero.aspect_ratio(span)
    assert ar == pytest.approx((2 * span) ** 2 / (2 * area))
    expected = 0.5 * RHO * 12.0**2 * area * theory.steady_lift_slope(ar) * alpha
    assert air.lift[0] == pytest.approx(expected, rel=1e-6)
    # the outer wing's share is the force on the structure
    f = physical_force_at(system.forces, e[0]) - physical_force_at(System(wing, fl.Constant(0.0)).forces, e[0])
    outer = system.forces.aero.strips
    share = (0.5 * RHO * 12.0**2 * theory.steady_lift_slope(ar) * alpha
             * np.sum(outer["width"] * outer["chord"]))
    assert f[1::4].sum() == pytest.approx(share, rel=1e-6)


@pytest.mark.parametrize("speed, stall, transition", [
    (8.0, 89.0, 0.0), (0.5, 13.0, 0.0), (8.0, 10.0, 10.0)],
    ids=["attached", "separated", "stall-transition"])
def test_tangents_and_added_mass_match_finite_differences(speed, stall, transition):
    rng = np.random.default_rng(1)
    wing = fw.WingModel(inertia=8e-10, elements=3)
    aero = AeroModel(model="strip", forward_speed=speed, chord=0.3, chord_tip=0.2,
                     twist_root_deg=3, twist_tip_deg=-2, dynamic_twist_tip_deg=10,
                     zero_lift_angle_deg=2, friction_drag_coefficient=0.01,
                     stall_angle_deg=stall, stall_transition_deg=transition, strips=13)
    prog = fl.harmonic_flapping(math.radians(30), 1.3)
    system = System(wing, prog, aero=aero)
    rec = system.forces.aero
    e = wing.straight(0.3) + 0.01 * rng.standard_normal(wing.mesh.coordinates)
    ed = rng.standard_normal(e.size)
    rec.acc[:] = 3 * rng.standard_normal(e.size)
    t = 0.37

    def fa(e, ed):
        physical_force_at(system.forces, e, ed, t)
        return rec.fa.copy()

    _, k, c = physical_force_at(system.forces, e, ed, t, jacobians=True)
    _, k0, c0 = physical_force_at(System(wing, prog).forces, e, ed, t, jacobians=True)
    k, c = k - k0, c - c0
    ma = band_to_dense(rec.ma)
    h = 1e-6
    kfd, cfd, mfd = (np.empty_like(k) for _ in range(3))
    for j in range(e.size):
        d = np.zeros(e.size)
        d[j] = h
        kfd[:, j] = (fa(e + d, ed) - fa(e - d, ed)) / (2 * h)
        cfd[:, j] = (fa(e, ed + d) - fa(e, ed - d)) / (2 * h)
        a0 = rec.acc.copy()
        rec.acc[j] += h
        fp = fa(e, ed)
        rec.acc[:] = a0 - d
        fm = fa(e, ed)
        rec.acc[:] = a0
        mfd[:, j] = (fp - fm) / (2 * h)
    assert np.abs(k - kfd).max() < 1e-6 * np.abs(kfd).max()
    assert np.abs(c - cfd).max() < 1e-6 * np.abs(cfd).max()
    assert np.abs(-ma - mfd).max() < 1e-6 * np.abs(mfd).max()
    assert np.abs(ma - ma.T).max() < 1e-12 * np.abs(ma).max()


@pytest.fixture(scope="module")
def flapping_run():
    """Model 1 on a coarse mesh, flapping in forward flight with dynamic twist."""
    sets = ["mesh.elements=4", "simulation.t_end=2.0", "simulation.output_interval=0.002",
            "simulation.rtol=1e-6", "simulation.atol=1e-8", "aero.model=strip",
            "aero.forward_speed=8", "aero.chord=0.25", "aero.dynamic_twist_tip_deg=10",
            "aero.twist_root_deg=4", "aero.strips=24"]
    return fw.simulate("model-1", overrides=sets)


@pytest.mark.slow
def test_actuator_work_balances_energy_and_work_on_the_air(flapping_run):
    """To the trapezoid rule on the 2 ms samples (stall switches make the powers jump): the
    residual is 6e-4 of the work at rtol 1e-6 and 8e-4 at rtol 1e-7."""
    ds = flapping_run
    balance = ds.actuator_work - (ds.energy - ds.energy[0]) - ds.dissipated_energy \
        - ds.aerodynamic_work
    scale = float(np.abs(ds.actuator_work).max())
    assert float(np.abs(balance).max()) < 2e-3 * scale
    assert float(ds.aerodynamic_work[-1]) > 0  # the air takes energy out


def test_run_reports_lift_thrust_and_efficiency(flapping_run):
    ds = flapping_run
    assert ds.normal_load.dims == ("time", "strip")
    assert ds.strip.size == 24
    for key in ("aero_mean_lift", "aero_mean_thrust", "aero_mean_actuator_power",
                "aero_propulsive_efficiency"):
        assert np.isfinite(ds.attrs[key])
    assert ds.attrs["aero_mean_lift"] > 0  # positive incidence
    assert ds.cycle_mean_lift.dims == ("aero_cycle",)


def test_aero_settings_are_validated():
    with pytest.raises(fw.ConfigError, match="aero.chord"):
        fw.load_config("model-1", ["aero.chord=0.2"])  # model none takes no settings
    with pytest.raises(fw.ConfigError, match="aero.strips"):
        fw.load_config("model-1", ["aero.model=strip", "aero.strips=1"])
    with pytest.raises(ValueError, match="dynamic_twist_tip_deg"):
        AeroModel(model="strip", dynamic_twist_tip_deg=5).strip_data(
            fw.WingModel(elements=2), 1.0, None)


@pytest.mark.slow
def test_free_decay_in_forward_flight_decays_at_the_aeroelastic_eigenvalue():
    """The flapping stopped, the first mode released at small amplitude in a 3 m/s flow: the
    identified damping ratio and frequency are those of the complex eigenvalue of the
    linearised aeroelastic system (aerodynamic damping, about 6 % here)."""
    from flexwing.aero.modes import aeroelastic_modes
    from flexwing.identify import identify_free_decay
    from flexwing.modal import modal_analysis

    wing = fw.WingModel(elements=4)
    aero = AeroModel(model="strip", forward_speed=3.0, chord=0.1, strips=16)
    ref = aeroelastic_modes(wing, aero, 1)
    zeta, fd = float(ref.damping_ratios[0]), float(ref.damped_frequencies_hz[0])
    assert 0.03 < zeta < 0.1
    modes = modal_analysis(wing)
    phi = modes.shapes[:, modes.kinds.index("bending")]
    e0 = wing.straight(0.0) + 1e-3 / np.abs(phi).max() * phi
    system = System(wing, fl.Constant(0.0), formulation="eliminated", aero=aero)
    traj = fw.integrate(system, fw.Integrator.create("radau5", rtol=1e-6), 6.0 / fd,
                        1.0 / (100 * fd), initial=(e0, np.zeros_like(e0)))
    r = identify_free_decay(traj.t, traj.e[:, -3])
    assert r.damping_ratio == pytest.approx(zeta, rel=0.02)
    assert r.frequency_hz == pytest.approx(fd, rel=2e-3)


def test_run_json_reports_the_aerodynamic_means():
    import json

    from click.testing import CliRunner

    from flexwing.cli import main

    out = CliRunner().invoke(main, [
        "run", "model-1", "--json", "--set", "mesh.elements=4", "--set", "simulation.t_end=1.6",
        "--set", "aero.model=strip", "--set", "aero.forward_speed=8", "--set",
        "aero.twist_root_deg=4", "--set", "aero.strips=12"])
    assert out.exit_code == 0, out.output
    summary = json.loads(out.stdout)
    for key in ("mean_lift", "mean_thrust", "mean_actuator_power", "propulsive_efficiency"):
        assert math.isfinite(summary[key])
    assert summary["mean_lift"] > 0


@pytest.mark.parametrize("formulation", ["lagrange", "eliminated"])
def test_acceleration_satisfies_the_equations_with_the_air_at_it(formulation):
    """The acceleration solved for, put back into the strips: ``M e_ddot = f(e, e_dot,
    e_ddot)`` on the outer wing's rows (node A's hold the joint's reaction), and the force
    the solve leaves in the kernels' workspace is that force."""
    rng = np.random.default_rng(2)
    aero = AeroModel(model="strip", forward_speed=8.0, chord=0.3, chord_tip=0.2,
                     twist_root_deg=4, dynamic_twist_tip_deg=10, strips=13)
    system = System(fw.WingModel(inertia=8e-10, elements=3),
                    fl.harmonic_flapping(math.radians(30), 1.3), formulation=formulation,
                    aero=aero)
    t = 0.37
    e, ed, _ = system.full(t, *system.initial_state(t))
    e = e + 1e-3 * rng.standard_normal(e.size)
    ed = ed + 0.3 * rng.standard_normal(e.size)
    e[:4], ed[:4] = system.joint_state(t)
    q, v = system.reduce(e, ed)
    a = system.acceleration(t, q, v)
    acc = a.copy() if system.lagrange else np.concatenate([system.data.work.b, a])
    f_solve = system.data.work.f.copy()
    rec = system.forces.aero
    rec.acc[:] = acc
    f = physical_force_at(system.forces, e, ed, t)
    residual = band_to_dense(system.wing.mass_band) @ acc - f
    assert np.abs(residual[4:]).max() < 1e-9 * np.abs(f[4:]).max()
    assert np.abs(f_solve - f).max() < 1e-9 * np.abs(f).max()
    assert np.abs(band_to_dense(rec.ma)).max() > 0  # the air's added mass is there


def test_sampled_loads_of_a_stiff_wing_are_those_of_the_rigid_wing(flapping_run):
    """The samples' accelerations come from the dense output (the second derivative of the
    step's quintic), not from the equations at the interpolated states, which a stiff wing's
    elastic force magnifies the interpolation error of (E x 1000: the sampled lift peaked
    at 300 times the physical one). The wing 1000 times stiffer than Model 1's carries the
    rigid wing's lift (the same strips on the prescribed straight wing; the rest, 9 % of the
    peak at both rtol 1e-3 and 1e-6, is the stiff wing's own vibration, which the air
    damps); the run raises no warning, and 10 samples a cycle still do."""
    assert flapping_run.attrs["aero_load_resolution"] < 0.05
    assert "aerodynamic loads not resolved" not in flapping_run.attrs.get("warnings", "")
    sets = ["simulation.t_end=1.5", "aero.model=strip", "aero.forward_speed=8",
            "aero.strips=12", "material.youngs_modulus=7.17e13", "flapping.frequency_hz=1.0445"]
    stiff = fw.simulate("model-1", overrides=sets)
    assert stiff.attrs["aero_load_resolution"] < 0.05
    assert "aerodynamic loads not resolved" not in stiff.attrs.get("warnings", "")
    # the straight wing at theta(t) (the paper's Eqs. 1-2), its strips on that motion
    system = prepare(fw.load_config("model-1", sets)).system
    t = stiff.time.values
    th, thd, thdd = system.program(t)
    a, b = system.wing.straight(0.0), system.wing.straight(0.5 * math.pi)
    c, s = np.cos(th)[:, None], np.sin(th)[:, None]
    e = a * c + b * s
    ed = thd[:, None] * (b * c - a * s)
    acc = thdd[:, None] * (b * c - a * s) - (thd**2)[:, None] * e
    rigid = aero_outputs(system, strip_table(system), t, e, ed, acc, th, thd, thdd).lift
    peak = np.abs(rigid).max()
    assert abs(np.abs(stiff.lift.values).max() / peak - 1) < 0.03
    assert np.abs(stiff.lift.values - rigid).max() < 0.15 * peak
    coarse = fw.simulate("model-1", overrides=sets + ["simulation.output_interval=0.1"])
    assert coarse.attrs["aero_load_resolution"] > 0.05
    assert "aerodynamic loads not resolved" in coarse.attrs["warnings"]


def test_both_formulations_agree_with_aerodynamics():
    """The air's added mass couples node A's acceleration into the free rows: the eliminated
    form (node A's acceleration b(t) prescribed) and the Lagrange form (solved with the
    constraint) give the same tip history (at rtol 1e-7: tip 2.3e-7, lift 3.2e-5 of its peak;
    before the eliminated form took b(t) for node A's added-mass columns, 2.4e-4)."""
    sets = ["mesh.elements=4", "simulation.t_end=1.5", "simulation.rtol=1e-7",
            "simulation.atol=1e-9", "aero.model=strip", "aero.forward_speed=8",
            "aero.strips=12", "aero.twist_root_deg=4", "aero.stall_angle_deg=89",
            "aero.dynamic_twist_tip_deg=10"]
    runs = [fw.simulate("model-1", overrides=[*sets, f"simulation.formulation={f}"])
            for f in ("lagrange", "eliminated")]
    tips = [r.y.sel(point="T").values for r in runs]
    assert np.abs(tips[0] - tips[1]).max() < 1e-5 * np.abs(tips[0]).max()
    # the lift takes the accelerations of the dense output, except on the ramp's end, where
    # theta_ddot jumps (by 12 %) and with it the apparent mass's load: either side is right
    smooth = np.abs(runs[0].time.values - 1.0) > 1e-9
    lifts = [r.lift.values[smooth] for r in runs]
    assert np.abs(lifts[0] - lifts[1]).max() < 1e-4 * np.abs(lifts[0]).max()


@pytest.mark.slow
def test_modes_in_air_report_the_aerodynamic_damping():
    """``flexwing modes`` with ``[aero]``: the aeroelastic modes of the wing in forward flight
    (the flapping stopped). The attached flow's damping is ``1/2 rho U 2 pi c AR/(2+AR)`` per
    unit plunge speed, so the damping ratio doubles with the speed; the air's added mass lowers
    the frequency; a structure's own damping adds to the air's (small damping)."""
    import json

    from click.testing import CliRunner

    from flexwing.cli import main

    def modes(*sets):
        args = ["modes", "model-1", "--elements", "4", "--json", "--set", "aero.model=strip",
                "--set", "aero.chord=0.1", "--set", "aero.strips=16"]
        for s in sets:
            args += ["--set", s]
        out = CliRunner().invoke(main, args)
        assert out.exit_code == 0, out.output
        return json.loads(out.stdout)

    slow, fast = modes("aero.forward_speed=3"), modes("aero.forward_speed=6")
    z3, z6 = slow["aeroelastic_damping_ratios"][0], fast["aeroelastic_damping_ratios"][0]
    assert 0.03 < z3 < 0.1
    assert z6 / z3 == pytest.approx(2.0, rel=0.02)
    assert slow["aeroelastic_frequencies_hz"][0] < slow["frequencies_hz"][0]
    both = modes("aero.forward_speed=3", "damping.model=rayleigh", "damping.ratio=0.02")
    assert both["aeroelastic_damping_ratios"][0] == pytest.approx(z3 + 0.02, rel=0.03)
    plain = CliRunner().invoke(main, ["modes", "model-1", "--json"])
    assert "aeroelastic_damping_ratios" not in json.loads(plain.stdout)


def test_a_stall_transition_blends_the_regimes_and_keeps_the_means():
    """``stall_transition_deg``: the loads blend between attached and separated flow over the
    band (strips partly separated), and the cycle means stay those of DeLaurier's switch."""
    sets = ["mesh.elements=4", "simulation.t_end=3.5", "aero.model=strip",
            "aero.forward_speed=8", "aero.dynamic_twist_tip_deg=10", "aero.strips=16"]
    hard, soft = (fw.simulate("model-1", overrides=[*sets, f"aero.stall_transition_deg={d}"])
                  for d in (0, 2))
    for key in ("aero_mean_thrust", "aero_mean_actuator_power"):
        assert soft.attrs[key] == pytest.approx(hard.attrs[key], rel=5e-3)
    # DeLaurier's switch separates whole strips (a few distinct fractions), the blend parts
    fractions = [np.unique(np.round(r.separated_fraction.values, 9)).size for r in (hard, soft)]
    assert fractions[1] > 3 * fractions[0]
