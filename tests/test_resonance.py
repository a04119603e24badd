"""Controlled resonant flapping (issue 9, item 5): the servo reaches and holds the target tip
amplitude, its holding input matches the linear frequency response of the modal model, the
energy supplied per cycle balances the dissipation, and theta stays C2 through every update;
``strategy = "CRF"`` in the configuration and through ``flexwing run`` (--json, --out .csv).
"""

from __future__ import annotations

import json
import math
import tomllib

import numpy as np
import pytest
from scipy.optimize import brentq

import flexwing as fw
from flexwing import flapping
from flexwing.config import ConfigError
from flexwing.equations import System
from flexwing.forces.damping import DampingModel
from flexwing.modal import modal_analysis
from flexwing.resonance import (ResonantServo, Schedule, controlled_resonance,
                                linear_response, linear_tip_response)

ZETA = ["damping.model=viscoelastic", "damping.ratio=0.02"]  # 2 % at f1


@pytest.fixture(scope="module")
def held():
    cfg = fw.load_config("model-1", ZETA + ["flapping.frequency_ratio=1.0"])
    servo = ResonantServo(target_tip_amplitude=0.05, max_amplitude_deg=1.0)
    return cfg, servo, controlled_resonance(cfg, servo, 45, samples_per_cycle=64)


def test_target_reached_and_held(held):
    _, servo, ds = held
    r = ds.tip_amplitude.values / servo.target_tip_amplitude
    inside = np.abs(r - 1) <= 0.02
    first = next(i for i in range(r.size) if inside[i:].all())
    assert r.size - first >= 20, (first, r)
    assert r.max() < 1.05  # no overshoot to speak of


def test_holding_input_matches_the_linear_response(held):
    """At a small target the steady input amplitude is target / |H(f)| (5 %)."""
    cfg, servo, ds = held
    wing = cfg.wing_model()
    f = float(ds.frequency_hz.values[-1])
    h = abs(linear_tip_response(wing, cfg.damping_model(), [f])[0])
    steady = math.radians(float(ds.input_amplitude_deg.values[-10:].mean()))
    assert steady == pytest.approx(servo.target_tip_amplitude / h, rel=0.05)


def test_energy_per_cycle_balances_the_dissipation(held):
    _, _, ds = held
    supplied = ds.actuator_work_cycle.values[-10:].mean()
    dissipated = ds.dissipated_energy_cycle.values[-10:].mean()
    assert supplied == pytest.approx(dissipated, rel=0.01)
    assert ds.positive_work.values[-1] >= ds.actuator_work_cycle.values[-1] > 0
    e, w, d = ds.energy.values, ds.actuator_work.values, ds.dissipated_energy.values
    assert np.abs(w - (e - e[0]) - d).max() < 2e-3 * np.abs(w).max()
    assert ds.attrs["mean_actuator_power"] > 0 and ds.attrs["strategy"] == "CRF"


def test_theta_is_c2_through_the_updates():
    """theta'' is continuous at the cycle boundaries (finite differences of the schedule)."""
    sch = Schedule(0.01, 2 * math.pi * 5.0)
    for a, w in ((0.03, 2 * math.pi * 5.2), (0.0, 2 * math.pi * 4.9), (0.02, 2 * math.pi * 5.0)):
        sch.push(a, w)
    for tb in sch.starts[1:-1]:
        jumps = []
        for h in (1e-4, 5e-5):
            t = tb + h * np.arange(-3, 4)
            th, _ = sch.theta_phase(t)
            left = (th[0] - 2 * th[1] + th[2]) / h**2
            right = (th[4] - 2 * th[5] + th[6]) / h**2
            jumps.append(abs(right - left))
        assert jumps[1] < 0.6 * jumps[0] + 1e-9  # vanishes with h: no jump in theta''
    th, phi = sch.theta_phase(np.linspace(0.0, sch.starts[-1], 4001))
    assert np.abs(th).max() <= 0.03 + 1e-12 and np.all(np.diff(phi) > 0)


@pytest.mark.slow
def test_phase_tracking_finds_the_resonance():
    """Started 3 % below f1, the phase-locked loop settles where the deflection lags theta
    by 90 degrees (from the linear response)."""
    cfg = fw.load_config("model-1", ZETA + ["flapping.frequency_ratio=0.97"])
    wing = cfg.wing_model()
    d = cfg.damping_model()
    f1 = modal_analysis(wing).bending(1)[0]
    radius = wing.inner_length + wing.outer_length
    f90 = brentq(lambda f: -np.angle(linear_tip_response(wing, d, [f])[0] - radius) - math.pi / 2,
                 0.9 * f1, 1.1 * f1)
    servo = ResonantServo(target_tip_amplitude=0.05, max_amplitude_deg=1.0,
                          frequency_tracking="phase")
    ds = controlled_resonance(cfg, servo, 80)
    assert float(ds.frequency_hz.values[-5:].mean()) == pytest.approx(f90, rel=3e-3)
    assert abs(float(ds.phase_lag_deg.values[-5:].mean()) - 90.0) < 5.0
    assert abs(float(ds.tip_amplitude.values[-1]) / 0.05 - 1) < 0.02


def test_needs_damping_and_valid_settings():
    with pytest.raises(ConfigError, match="needs damping"):
        controlled_resonance("model-1", ResonantServo(0.05), 5)
    with pytest.raises(ValueError, match="servo.target_tip_amplitude = -1"):
        ResonantServo(-1)
    with pytest.raises(ValueError, match="servo.frequency_tracking = 'pll'"):
        ResonantServo(0.05, frequency_tracking="pll")
    with pytest.raises(ValueError, match="servo.max_change_deg"):
        ResonantServo(0.05, max_amplitude_deg=1.0, max_change_deg=2.0)


def test_damping_frame_shares_the_program_table():
    """The servo updates the program in place: the damping's rigid frame must see it."""
    wing = fw.WingModel(elements=3)
    system = System(wing, flapping.Harmonic(0.2, 1.0), damping=DampingModel("rayleigh", 1.0, 0.0))
    assert system.data.forces.damping.factors is system.data.joint.factors


# --- strategy = "CRF" in the configuration ------------------------------------------------

CRF = ["flapping.strategy=CRF", "flapping.target_tip_amplitude=0.05",
       "flapping.frequency_ratio=1"]
RAYLEIGH = ["damping.model=rayleigh", "damping.ratio=0.05"]


def test_crf_configuration():
    cfg = fw.load_config("model-1", CRF + RAYLEIGH + [
        "flapping.max_amplitude_deg=2", "flapping.max_change_deg=0.1",
        "flapping.frequency_tracking=phase", "flapping.cycles=7"])
    servo = cfg.servo()
    assert (servo.target_tip_amplitude, servo.max_amplitude_deg, servo.max_change_deg,
            servo.frequency_tracking) == (0.05, 2.0, 0.1, "phase")
    assert servo.deadbeat == ResonantServo(0.05).deadbeat  # not given: the servo's default
    # --set flapping.strategy=CRF dropped the preset's SHF keys; the TOML round-trips
    flap = tomllib.loads(cfg.to_toml())["flapping"]
    assert "amplitude_deg" not in flap and "ramp_end" not in flap and flap["cycles"] == 7
    back = tomllib.loads(cfg.to_toml())
    assert fw.load_config({k: back[k] for k in ('flapping', 'damping')}).flapping == cfg.flapping
    assert fw.load_config("model-1", CRF + RAYLEIGH).servo().frequency_tracking == "none"
    with pytest.raises(ConfigError, match="theta.t. is decided by the servo"):
        cfg.program()


@pytest.mark.parametrize("sets,names", [
    (CRF, ("flapping.strategy = 'CRF' needs damping", "[damping]")),
    (CRF[::2] + RAYLEIGH, ("flapping.target_tip_amplitude: required",)),
    (CRF + RAYLEIGH + ["flapping.amplitude_deg=3"], ("flapping.amplitude_deg = 3.0",
                                                     "flapping.strategy = 'CRF'")),
    (["flapping.target_tip_amplitude=0.05"], ("flapping.target_tip_amplitude = 0.05",
                                              "flapping.strategy = 'SHF'")),
    (CRF + RAYLEIGH + ["flapping.max_amplitude_deg=50"], ("flapping.max_amplitude_deg",
                                                          "less than or equal to 45")),
    (CRF + RAYLEIGH + ["flapping.max_amplitude_deg=1", "flapping.max_change_deg=2"],
     ("flapping.max_change_deg = 2.0", "at most flapping.max_amplitude_deg = 1.0")),
    (CRF + RAYLEIGH + ["flapping.frequency_tracking=pll"], ("flapping.frequency_tracking",
                                                            "'none' or 'phase'")),
    (CRF + RAYLEIGH + ["flapping.cycles=1"], ("flapping.cycles",)),
    (CRF + RAYLEIGH + ["simulation.initial_state=static"], ("simulation.initial_state",)),
])
def test_crf_configuration_errors(sets, names):
    with pytest.raises(ConfigError) as err:
        fw.load_config("model-1", sets)
    for name in names:
        assert name in str(err.value), (name, str(err.value))


def test_crf_needs_a_run_length():
    data = {"flapping": {"strategy": "CRF", "target_tip_amplitude": 0.05,
                         "frequency_ratio": 1.0},
            "damping": {"model": "rayleigh", "ratio": 0.05}}
    with pytest.raises(ConfigError, match=r"simulation\.t_end: required .* flapping\.cycles"):
        fw.load_config(data)
    fw.load_config({**data, "simulation": {"t_end": 1.0}})
    fw.load_config({**data, "flapping": {**data["flapping"], "cycles": 3}})


def test_run_length_from_t_end():
    """Without flapping.cycles, the whole cycles that end by simulation.t_end."""
    t_end = 1.0
    ds = fw.simulate("model-1", overrides=CRF + RAYLEIGH + [f"simulation.t_end={t_end}"])
    f = ds.attrs["f1_hz"]
    assert ds.sizes["cycle"] == math.floor(t_end * f)
    assert ds.cycle_end.values[-1] <= t_end < ds.cycle_end.values[-1] + 1 / f
    assert ds.time.values[-1] == pytest.approx(ds.cycle_end.values[-1], abs=1e-3)


def test_linear_response_balances_and_has_the_rigid_limit():
    """The linearisation's torque: its mean power equals its dissipation (two independent
    paths), and at low frequency it is the rigid wing's inertia J_O = rho A (R^3 - L_i^3)/3."""
    cfg = fw.load_config("model-1", RAYLEIGH)
    wing = cfg.wing_model()
    f1 = modal_analysis(wing).bending(1)[0]
    lin = linear_response(wing, cfg.damping_model(), [0.01 * f1, 0.5 * f1, f1, 1.3 * f1])
    w = 2 * np.pi * lin.frequency_hz
    net = 0.5 * w * np.imag(lin.torque)  # mean of Im(T e^{iwt}) * w cos(wt)
    assert net == pytest.approx(lin.dissipation, rel=1e-9)
    radius = wing.inner_length + wing.outer_length
    j_o = wing.density * wing.area * (radius**3 - wing.inner_length**3) / 3
    assert -lin.torque[0].real / w[0] ** 2 == pytest.approx(j_o, rel=1e-3)
    # at resonance the torque is in phase with the rate: positive power = net power
    assert lin.mean_positive_power(1e-3)[2] == pytest.approx(net[2] * 1e-6, rel=1e-3)


# --- through the command line ---------------------------------------------------------------


def _cli(*args):
    from click.testing import CliRunner

    from flexwing.cli import main

    return CliRunner().invoke(main, [str(a) for a in args])


def _read_csv(path):
    lines = [ln for ln in path.read_text().splitlines() if not ln.startswith("#")]
    return lines[0].split(","), np.array([[float(x) for x in ln.split(",")] for ln in lines[1:]])


def test_cli_run_json_and_csv(tmp_path):
    """--json adds the CRF keys, checked against the linear response; the .csv export gets
    its per-cycle table beside it."""
    sets = CRF + RAYLEIGH + ["flapping.cycles=20", "simulation.rtol=1e-5",
                             "simulation.atol=1e-7"]
    out = tmp_path / "crf.csv"
    r = _cli("run", "model-1", *[a for s in sets for a in ("--set", s)], "--json",
             "--out", out)
    assert r.exit_code == 0, r.output
    summary = json.loads(r.stdout)
    cfg = fw.load_config("model-1", sets)
    wing = cfg.wing_model()
    lin = linear_response(wing, cfg.damping_model(), [summary["f1_hz"]])
    hold = 0.05 / abs(lin.tip[0])
    assert summary["final_tip_amplitude"] == pytest.approx(0.05, rel=0.02)
    assert summary["final_input_amplitude_deg"] == pytest.approx(math.degrees(hold), rel=0.05)
    assert summary["mean_actuator_power"] == pytest.approx(lin.mean_positive_power(hold)[0],
                                                           rel=0.03)
    header, table = _read_csv(tmp_path / "crf.cycles.csv")
    assert table.shape == (20, 11) and header[5] == "tip_amplitude [m]"
    assert table[-1, 5] == summary["final_tip_amplitude"]
    _, time_series = _read_csv(out)
    assert time_series[-1, 0] == pytest.approx(table[-1, 2], abs=1e-3)  # to the last cycle
    shf = json.loads(_cli("run", "model-1", "--t-end", "0.05", "--json").stdout)
    assert not {"final_tip_amplitude", "final_input_amplitude_deg",
                "mean_actuator_power"} & set(shf)


def test_cli_crf_without_damping_is_a_user_error():
    r = _cli("run", "model-1", *[a for s in CRF for a in ("--set", s)])
    assert r.exit_code == 2
    assert "needs damping" in r.output and "Traceback" not in r.output


def test_crf_refuses_aerodynamic_loads():
    """The servo's system has no aerodynamic term: a CRF run with [aero] is refused, not run
    silently without it."""
    if "aero" not in fw.Config.model_fields:
        pytest.skip("no [aero] section in this tree")
    with pytest.raises(ConfigError, match="aero.model = 'strip': not with flapping.strategy"):
        controlled_resonance("model-1", overrides=CRF + RAYLEIGH + ["flapping.cycles=2",
                                                                    "aero.model=strip"])
