"""Issue 22, item 10: controlled resonant flapping with mass-proportional (frame-relative)
Rayleigh damping, ``damping.ratios`` or ``damping.mass_coefficient``. The servo's first
estimate, the damped linearisation (:func:`flexwing.resonance.linear_response`), holds for it:
``alpha M`` acts on the motion relative to the rigid wing, which is the linearisation's ``u``,
and the actuator's torque is the rate of the wing's angular momentum whatever the damping
(the frame's holding torque cancels the joint reaction's share of the damping)."""

from __future__ import annotations

import math

import pytest
from click.testing import CliRunner

import flexwing as fw
from flexwing.cli import main
from flexwing.config import load_config
from flexwing.resonance import linear_response

AMPLITUDE_DEG = 0.5


@pytest.mark.parametrize("damping", [["damping.mass_coefficient=20"],
                                     ["damping.ratios=[0.2, 0.2]"]])
def test_linear_response_matches_a_small_run(damping):
    """Tip and torque amplitudes of a small forced run (off resonance, its transient decayed)
    against the linear response, to 1e-3."""
    config = load_config("model-1", [
        "damping.model=rayleigh", *damping, "flapping.strategy=SHF",
        f"flapping.amplitude_deg={AMPLITUDE_DEG}", "flapping.frequency_ratio=0.6",
        "flapping.ramp_end=0.3", "simulation.t_end=3.0", "simulation.rtol=1e-7"])
    ds = fw.simulate(config)
    f = float(ds.attrs["flapping_frequency_hz"])
    linear = linear_response(config.wing_model(), config.damping_model(), [f])
    a = math.radians(AMPLITUDE_DEG)
    last = ds.time.values > ds.time.values[-1] - 2 / f
    for name, expected in (("tip", abs(linear.tip[0]) * a),
                           ("torque", abs(linear.torque[0]) * a)):
        values = (ds.y.sel(point="T") if name == "tip" else ds.joint_torque).values[last]
        assert 0.5 * (values.max() - values.min()) == pytest.approx(expected, rel=1e-3), name


@pytest.mark.parametrize("damping", ["damping.ratios=[0.02,0.03]", "damping.mass_coefficient=0.5"])
def test_crf_runs_with_mass_proportional_damping(damping):
    result = CliRunner().invoke(main, [
        "run", "model-1", "--json", "--set", "flapping.strategy=CRF", "--set",
        "damping.model=rayleigh", "--set", damping, "--set", "flapping.target_tip_amplitude=0.3",
        "--set", "flapping.frequency_ratio=1.0", "--set", "flapping.cycles=4"])
    assert result.exit_code == 0, result.output
    assert '"final_tip_amplitude"' in result.stdout
