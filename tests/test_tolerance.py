"""The implicit integrators against the tolerance (issue 23): cost, accuracy, integrated outputs.

* Cost: radau5's error estimate is of order 3, so its steps grow as rtol^-1/4 (1.8x per
  decade), sdirk4's likewise; the issue's bound is 2.5x per decade. Below rtol ~1e-7 Newton's
  velocity increments used to stall at round-off (:func:`flexwing.integrators._common.
  velocity_floor`) and the steps collapsed (Model 1, rtol 1e-8, 0.5 s: > 100000 steps).
* Accuracy: the tip's global error against explicit rk65 at rtol 1e-11, whose own error is
  bounded by a run at rtol 1e-10 (both independent of the implicit methods' code).
* Integrated outputs: the dissipated energy, actuator work and air work of a default run
  against a converged run and against the energy balance (actuator work = change of
  mechanical energy + dissipated energy + air work), which the dissipation integral does not
  enter.
"""

from __future__ import annotations

import numpy as np
import pytest

import flexwing as fw


def tip(ds) -> np.ndarray:
    return np.stack([ds["x"].values[:, -1], ds["y"].values[:, -1]], axis=1)


def run(overrides, rtol=None, **kw):
    over = list(overrides)
    if rtol is not None:
        over += [f"simulation.rtol={rtol}", f"simulation.atol={rtol / 100}"]
    over += [f"simulation.{k}={v}" for k, v in kw.items()]
    return fw.simulate("model-1", overrides=over)


@pytest.mark.parametrize("integrator", ["radau5", "sdirk4"])
@pytest.mark.parametrize("damping", [[], ["damping.model=rayleigh", "damping.ratio=0.01"]],
                         ids=["undamped", "rayleigh"])
@pytest.mark.slow
def test_steps_grow_at_the_order_rate_down_to_1e_10(integrator, damping):
    """Three decades of rtol (1e-7 -> 1e-10) cost at most 2.5^3 = 15.6 times the steps.
    Measured (exact model, 0.5 s): radau5 238 -> 1935 (8.1x), sdirk4 308 -> 3627 (11.8x);
    before the velocity floor radau5 stopped at the 100000-step limit from rtol 1e-8 on."""
    base = ["simulation.t_end=0.5", "simulation.elastic=exact",
            f"simulation.integrator={integrator}", *damping]
    steps = {}
    for rtol in (1e-7, 1e-10):
        ds = run(base, rtol, max_steps=40_000)  # a collapse stops at the limit
        steps[rtol] = ds.attrs["stats_steps"]
    assert steps[1e-10] > steps[1e-7]
    assert steps[1e-10] / steps[1e-7] < 2.5**3, steps


@pytest.mark.slow
@pytest.mark.parametrize("elastic,t_end", [("paper", 0.5), ("exact", 0.2)])
def test_radau5_global_error_follows_the_tolerance(elastic, t_end):
    """The tip's global error against rk65 (rtol 1e-11) from rtol 1e-4 to 1e-10.

    Measured (paper, 0.5 s): 2.6e-6, 5.4e-7, 1.4e-7, 5.0e-8, 9.7e-9, 1.1e-9, 1.1e-10 m, i.e.
    err / rtol = 0.03 .. 1.15 m: proportional (slope 0.93-1.02) where the error estimate
    sets the steps (rtol <= 1e-8); at looser tolerances the steps are held below what the
    estimate allows by the Newton cap (median estimate 0.0025 of the tolerance at rtol 1e-4),
    and the error is smaller than proportional. The exact model, 0.2 s: 8.4e-5 .. 1.8e-11 m.
    """
    base = [f"simulation.t_end={t_end}", f"simulation.elastic={elastic}"]
    rk65 = ["simulation.integrator=rk65", "simulation.atol=1e-12"]
    ref = tip(run(base + rk65 + ["simulation.rtol=1e-11"]))
    ref_check = np.abs(tip(run(base + rk65 + ["simulation.rtol=1e-10"])) - ref).max()
    scale = np.abs(ref).max()  # the tip's coordinates, ~1.8 m: the unit of rtol
    rtols = np.array([1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10])
    errors = np.array([np.abs(tip(run(base, r)) - ref).max() for r in rtols])
    assert ref_check < 1e-2 * errors.min(), (ref_check, errors)
    # the tolerance is met at every rtol, and tightening it always pays
    assert np.all(errors < rtols * scale), errors / (rtols * scale)
    assert np.all(np.diff(np.log10(errors)) < -0.2), errors
    # in proportion where the error estimate sets the step
    slope = np.polyfit(np.log(rtols[-3:]), np.log(errors[-3:]), 1)[0]
    assert 0.8 < slope < 1.2, (slope, errors)
    assert np.polyfit(np.log(rtols), np.log(errors), 1)[0] > 0.6, errors


DAMPED = ["simulation.t_end=6", "damping.model=rayleigh", "damping.ratio=0.02"]
DAMPED_AIR = ["simulation.t_end=2", "damping.model=rayleigh", "damping.ratio=0.02",
              "aero.model=strip", "aero.forward_speed=8"]


def balance(ds) -> float:
    """Actuator work - change of mechanical energy - air work: the dissipated energy that the
    energy balance implies (computed without the dissipation integral)."""
    air = ds["aerodynamic_work"].values[-1] if "aerodynamic_work" in ds else 0.0
    e = ds["energy"].values
    return float(ds["actuator_work"].values[-1] - (e[-1] - e[0]) - air)


@pytest.mark.slow
@pytest.mark.parametrize("case", [DAMPED, DAMPED_AIR], ids=["rayleigh", "rayleigh+air"])
def test_integrated_outputs_at_the_default_tolerance(case):
    """Dissipated energy, actuator work and air work of a default run within 1 % of a
    converged run (rtol 1e-8), and (without air) the default run's dissipated energy within
    1 % of the energy balance. The first case is the issue's: 0.0613 J dissipated against 0.0272 J
    converged before the dense output took the collocation polynomial's acceleration
    (the Hermite velocities carried K dq / m of the stiff positions' Newton error)."""
    default = run(case)
    tight = run(case, 1e-8)
    keys = ["dissipated_energy", "actuator_work"] + (
        ["aerodynamic_work"] if "aerodynamic_work" in tight else [])
    for k in keys:
        got, want = default[k].values[-1], tight[k].values[-1]
        assert got == pytest.approx(want, rel=1e-2), (k, got, want)
    if "aerodynamic_work" not in tight:
        # the converged run closes its balance; the default run's integral agrees with it (with
        # air the balance is a difference of works ~500 times the dissipated energy, whose
        # trapezoids on the samples are not that precise)
        assert tight["dissipated_energy"].values[-1] == pytest.approx(balance(tight), rel=2e-3)
        assert default["dissipated_energy"].values[-1] == pytest.approx(balance(default),
                                                                        rel=1e-2)
