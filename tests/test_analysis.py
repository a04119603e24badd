"""flexwing.analysis: checked against synthetic signals with known answers and analytical facts."""

from __future__ import annotations

import math

import numpy as np
import pytest
import xarray as xr

from flexwing import analysis as an

POINTS = ["A", "Q1", "Q2", "Q3", "Q4", "T"]
F = 2.0  # flapping frequency [Hz]
OMEGA = 2 * math.pi * F
AMP = math.radians(25.0)


def synthetic(t_end=4.3, ramp_end=1.0, lags_deg=None, stops=1e300, dt=1e-3, power_mean=0.0):
    """A Dataset shaped like a run result with y_p = cos(omega t - lag_p) and a known power."""
    t = np.arange(0.0, t_end + dt / 2, dt)
    lags = np.radians(np.array(lags_deg if lags_deg is not None else [0, 0, 0, 0, 0, 0], float))
    y = np.cos(OMEGA * t[:, None] - lags[None, :])
    vy = -OMEGA * np.sin(OMEGA * t[:, None] - lags[None, :])
    y[t < ramp_end] *= 10.0  # a large transient during the ramp that the metrics must ignore
    power = power_mean + 3.0 * np.sin(OMEGA * t)
    energy = 5.0 + 0.001 * t
    tp = ("time", "point")
    return xr.Dataset(
        {
            "y": (tp, y), "vy": (tp, vy), "rigid_y": (tp, 0.5 * y), "rigid_vy": (tp, 0.5 * vy),
            "joint_power": ("time", power), "joint_torque": ("time", -7.0 * np.cos(OMEGA * t)),
            "energy": ("time", energy),
        },
        coords={"time": t, "point": POINTS},
        attrs={"flapping_frequency_hz": F, "flapping_amplitude_rad": AMP, "ramp_end": ramp_end,
               "flapping_stops": stops, "inner_length": 0.55, "outer_length": 1.25},
    )


def test_scales_follow_eqs_36_37():
    ds = synthetic()
    assert an.y_scale(ds) == pytest.approx(1.8 * math.sin(AMP))
    assert an.velocity_scale(ds) == pytest.approx(1.8 * OMEGA * AMP * math.cos(AMP))
    # one unit of normalised time is one flapping cycle (erratum 2)
    tn = an.normalised_time(ds)
    assert float(tn.sel(time=1.5, method="nearest")) == pytest.approx(1.5 * F, abs=1e-6)
    n = an.normalise(ds)
    np.testing.assert_allclose(n.y.values, ds.y.values / an.y_scale(ds))
    np.testing.assert_allclose(n.rigid_vy.values, ds.rigid_vy.values / an.velocity_scale(ds))


def test_metrics_ignore_the_ramp():
    ds = synthetic()
    assert an.max_tip_height(ds) == pytest.approx(1.0, abs=1e-9)
    assert an.tip_peak_to_peak(ds) == pytest.approx(2.0, abs=1e-4)
    assert an.rigid_max_tip_height(ds) == pytest.approx(0.5, abs=1e-9)
    assert an.rigid_tip_peak_to_peak(ds) == pytest.approx(1.0, abs=1e-4)
    assert an.peak_torque(ds) == pytest.approx(7.0, abs=1e-6)
    assert an.peak_energy(ds) == pytest.approx(5.0 + 0.001 * 4.3, abs=1e-9)


def test_cycle_window_is_whole_cycles_after_the_ramp():
    ds = synthetic(t_end=4.3, ramp_end=1.0)
    t0, t1, n = an.cycle_window(ds)
    assert (t0, n) == (1.0, 6)  # 3.3 s at 2 Hz: 6 whole cycles
    assert t1 == pytest.approx(4.0)
    ds = synthetic(t_end=4.3, ramp_end=1.0, stops=2.3)  # stopped program: cycles before the stop
    assert an.cycle_window(ds)[2] == 2
    assert math.isnan(an.mean_power(synthetic(t_end=1.2, ramp_end=1.0)))


def test_mean_power_and_work_per_cycle():
    ds = synthetic(power_mean=2.5)
    assert an.mean_power(ds) == pytest.approx(2.5, abs=1e-6)
    assert an.work_per_cycle(ds) == pytest.approx(2.5 / F, abs=1e-6)


@pytest.mark.parametrize("lag", [0.0, 30.0, 90.0, 180.0, 250.0, -45.0])
def test_phase_lag_of_a_known_shift(lag):
    ds = synthetic(lags_deg=[0, 0, 0, 0, 0, lag])
    assert an.phase_lag(ds, "T", "A") == pytest.approx(lag, abs=0.05)
    assert an.phase_lag(ds, "A", "T") == pytest.approx(-lag if lag < 90 else 360 - lag, abs=0.05)


def test_phase_lag_ignores_a_second_harmonic():
    ds = synthetic()
    t = ds.time.values
    ds["y"].loc[dict(point="T")] = np.cos(OMEGA * t - math.radians(120)) + 0.7 * np.cos(2 * OMEGA * t)
    assert an.phase_lag(ds) == pytest.approx(120.0, abs=0.05)


def test_poincare_samples_multiples_of_the_period_after_the_ramp():
    ds = synthetic(t_end=4.3, ramp_end=1.2)
    p = an.poincare(ds)
    times = p.time.values
    np.testing.assert_allclose(times, np.arange(3, 9) / F)  # 1.5, 2.0, ..., 4.0 s
    # y = cos(omega t) is 1 at every multiple of the period; the section sees a fixed point
    np.testing.assert_allclose(p.y.sel(point="A").values, 1.0, atol=1e-9)
    np.testing.assert_allclose(p.vy.sel(point="A").values, 0.0, atol=1e-6)


def test_energy_drift():
    ds = synthetic(stops=2.0)
    d = an.energy_drift(ds)
    assert d["energy_at_stop_J"] == pytest.approx(5.002)
    assert d["relative_drift"] == pytest.approx(0.001 * 2.3 / 5.002, rel=1e-6)
    assert math.isnan(an.energy_drift(synthetic())["relative_drift"])


@pytest.mark.slow
def test_rigid_tip_of_a_real_run_is_the_analytical_value():
    """Eq. 1: the rigid tip reaches (L_i + L_o) sin a_F = 0.7607 m; normalised, exactly 1."""
    import flexwing as fw

    ds = fw.simulate("model-1", overrides=["simulation.t_end=2.1"])
    assert an.rigid_max_tip_height(ds) == pytest.approx(1.8 * math.sin(AMP), rel=2e-5)
    n = an.normalise(ds)
    assert float(an.after_ramp(n.assign_attrs(ds.attrs)).rigid_y.sel(point="T").max()) == \
        pytest.approx(1.0, rel=2e-5)
    # the joint A is prescribed: its flexible and rigid heights coincide
    np.testing.assert_allclose(ds.y.sel(point="A"), ds.rigid_y.sel(point="A"), atol=1e-5)
    # below resonance (f_F = 0.2 f_1) the tip moves in phase with A
    assert abs(an.phase_lag(ds)) < 10.0


def test_poincare_of_a_run_that_ends_before_the_first_section_is_empty():
    ds = synthetic(t_end=1.2, ramp_end=1.1)  # first multiple of 0.5 s after 1.1 s is 1.5 s
    assert an.poincare(ds).sizes["section"] == 0
