"""Issue 22, item 13: a fixed-step explicit run whose step is beyond the stability limit of the
linearised wing (Rayleigh damping makes the axial modes overdamped and stiff) says so: the
step, the limit and the implicit integrators, instead of "more elements, a smaller amplitude".
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from click.testing import CliRunner
from hypothesis import given, settings
from hypothesis import strategies as st

from flexwing.cli import main
from flexwing.config import load_config
from flexwing.integrators import Integrator
from flexwing.integrators.stability import (fixed_step_hint, ray_limits, stability_polynomial,
                                            stable_step, wing_eigenvalues)
from flexwing.integrators.tableau import RK4, RK6

DAMPED = ["--set", "damping.model=rayleigh", "--set", "damping.ratio=0.043"]


def test_the_stability_function_of_rk4():
    np.testing.assert_allclose(stability_polynomial(RK4), [1 / 24, 1 / 6, 1 / 2, 1, 1])
    real, imaginary = ray_limits(RK4, np.array([-1.0, 1j]))
    assert real == pytest.approx(2.785, abs=0.006)  # the textbook interval [-2.785, 0]
    assert imaginary == pytest.approx(2 * math.sqrt(2), abs=0.006)
    np.testing.assert_allclose(stability_polynomial(RK6)[-3:], [0.5, 1, 1])  # order >= 2


@pytest.fixture(scope="module")
def limit():
    config = load_config("model-1", ["damping.model=rayleigh", "damping.ratio=0.043"])
    return stable_step(RK6, wing_eigenvalues(config.wing_model(), config.damping_model()))[0]


def run(*args):
    return CliRunner().invoke(main, ["run", "model-1", *map(str, args)])


def test_the_reported_case(limit):
    """rk6 at dt = 1e-6 s, Rayleigh ratio 0.043: refused with the step named; radau5 runs it."""
    result = run("--integrator", "rk6", "--set", "simulation.dt=1e-6", "--t-end", 1e-4, *DAMPED)
    assert result.exit_code == 1, result.output
    assert "simulation.dt = 1e-06 s is too large for rk6" in result.output
    assert "radau5" in result.output and f"{limit:.3g}" in result.output
    assert "more elements" not in result.output and "Traceback" not in result.output
    assert run("--integrator", "radau5", "--t-end", 1e-3, *DAMPED).exit_code == 0


@settings(deadline=None, max_examples=4, derandomize=True, database=None)
@given(st.floats(1.2, 4.0))
def test_a_step_beyond_the_limit_is_named(limit, factor):
    dt = factor * limit
    result = run("--integrator", "rk6", "--set", f"simulation.dt={dt!r}", "--t-end",
                 3000 * dt, *DAMPED)
    assert result.exit_code == 1, result.output
    assert f"simulation.dt = {dt:g} s is too large" in result.output, result.output


def test_a_step_within_the_limit_runs_and_has_no_such_hint(limit):
    dt = 0.9 * limit
    result = run("--integrator", "rk6", "--set", f"simulation.dt={dt!r}", "--t-end",
                 3000 * dt, *DAMPED)
    assert result.exit_code == 0, result.output
    config = load_config("model-1", ["damping.model=rayleigh", "damping.ratio=0.043"])
    from flexwing.simulation import prepare

    system = prepare(config).system
    assert fixed_step_hint(Integrator.create("rk6", dt=dt), system) is None
    assert fixed_step_hint(Integrator.create("rk6", dt=1.1 * limit), system)
    assert fixed_step_hint(Integrator.create("radau5"), system) is None
