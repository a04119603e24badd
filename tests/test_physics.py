"""Whole-model physics: formulations, constraint residual, energy balance, published numbers.

Expected values are the paper's printed numbers (Silva & Bueno 2024, Sec. 4), exact identities
(energy balance, constraint Phi = 0), or references computed here with a different integrator
at a much tighter tolerance -- never numbers copied from a previous run.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import flexwing as fw
from flexwing.equations import lagrange_eq30_dense
from flexwing.simulation import prepare


@pytest.fixture(scope="module")
def model1_both():
    """Model 1 (published stiffness) in both formulations, default integrator, 3 s."""
    out = {}
    for form in ("lagrange", "eliminated"):
        out[form] = fw.simulate(
            "model-1", overrides=["simulation.t_end=3.0", f"simulation.formulation={form}"]
        )
    return out


def test_banded_lagrange_form_is_eq30():
    """The banded Mt q_ddot = F of the Lagrange form equals Eq. 30 evaluated literally."""
    rng = np.random.default_rng(3)
    cfg = fw.load_config("model-1")
    system = prepare(cfg).system
    wing = system.wing
    e = wing.straight(0.2) + 1e-3 * rng.standard_normal(wing.mesh.coordinates)
    ed = 0.3 * rng.standard_normal(wing.mesh.coordinates)
    for t in (0.3, 0.77, 2.1):
        acc = system.acceleration(t, e, ed)
        ref, lam = lagrange_eq30_dense(system, t, e, ed)
        assert np.allclose(acc, ref, rtol=1e-9, atol=1e-9 * np.abs(ref).max())


def test_formulations_agree_and_constraint_holds(model1_both):
    lag, eli = model1_both["lagrange"], model1_both["eliminated"]
    dy = float(np.abs(lag.y.sel(point="T") - eli.y.sel(point="T")).max())
    assert dy < 1e-5, dy  # measured ~1e-7 m: both are within tolerance of the same solution
    # the Lagrange form keeps |Phi| small over the whole run (Baumgarte, alpha = beta = 100/s)
    assert float(lag.constraint_residual.max()) < 1e-5
    # the eliminated form satisfies it exactly
    assert float(eli.constraint_residual.max()) == 0.0
    # joint reactions agree too (the multiplier of Eq. 24). The torque carries the root force
    # of the stiff axial vibrations, which the L-stable integrator damps without error control
    # (measured: 1.2 % of the peak torque at most, 0.02 % median); its integral, the actuator
    # work, filters them out and agrees closely.
    scale = float(np.abs(eli.joint_torque).max())
    diff = np.abs(lag.joint_torque - eli.joint_torque).values
    assert diff.max() < 0.03 * scale and np.median(diff) < 1e-3 * scale
    wmax = float(np.abs(eli.actuator_work).max())
    assert float(np.abs(lag.actuator_work - eli.actuator_work).max()) < 1e-3 * wmax


def test_point_a_follows_the_joint(model1_both):
    ds = model1_both["eliminated"]
    li = ds.attrs["inner_length"]
    assert np.allclose(ds.x.sel(point="A"), li * np.cos(ds.theta), atol=1e-12)
    assert np.allclose(ds.y.sel(point="A"), li * np.sin(ds.theta), atol=1e-12)


@pytest.mark.slow
def test_default_accuracy_model1_against_converged_reference(model1_both):
    """Issue 4: default settings within 1e-4 m of a converged reference (shortened run)."""
    ref = fw.simulate(
        "model-1",
        overrides=["simulation.t_end=3.0", "simulation.integrator=rk65",
                   "simulation.rtol=1e-9", "simulation.atol=1e-11"],
    )
    err = float(np.abs(model1_both["lagrange"].y.sel(point="T") - ref.y.sel(point="T")).max())
    assert err < 1e-4, err


def test_model1_published_tip_height():
    """Paper, Sec. 4: maximum tip height 0.804 m (Model 1), rigid wing 0.760 m."""
    ds = fw.simulate("model-1")
    tip = float(ds.y.sel(point="T").max())
    assert abs(tip / 0.804 - 1) < 0.005, tip
    rigid = float(ds.rigid_y.sel(point="T").max())
    assert abs(rigid - 1.8 * math.sin(math.radians(25))) < 1e-4  # 0.7607 m (PAPER_NOTES 8)
    assert abs(rigid - 0.7607) < 1e-4


@pytest.fixture(scope="module")
def model_r_exact():
    return fw.simulate("model-R", overrides=["simulation.elastic=exact"])


def test_exact_model_conserves_energy_after_flapping_stops(model_r_exact):
    """Free vibration after t = 1.4 s: the exact model's energy is an invariant."""
    ds = model_r_exact
    t, e = ds.time.values, ds.energy.values
    after = t >= 1.4 + 1e-9
    drift = np.abs(e[after] / e[after][0] - 1).max()
    assert drift < 1e-4, drift  # measured 2e-5 at the default tolerance
    # and it converges with the tolerance (conserved to integrator tolerance)
    tight = fw.simulate(
        "model-R",
        overrides=["simulation.elastic=exact", "simulation.rtol=1e-6", "simulation.atol=1e-8",
                   "simulation.t_end=2.2"],
    )
    t2, e2 = tight.time.values, tight.energy.values
    a2 = t2 >= 1.4 + 1e-9
    drift_tight = np.abs(e2[a2] / e2[a2][0] - 1).max()
    assert drift_tight < 1e-6, drift_tight
    assert e[after][0] > 50.0  # the resonant build-up stored tens of joules (Fig. 6b)


def test_actuator_work_equals_energy_change(model_r_exact):
    """dE/dt = joint power (no damping, conservative force): E(t) - E(0) = W(t).

    W is the trapezoid rule on the 1 ms samples of torque * theta_dot, whose error bounds
    the balance: 1e-4 of the largest energy.
    """
    ds = model_r_exact
    e, w = ds.energy.values, ds.actuator_work.values
    assert np.abs(e - e[0] - w).max() < 1e-4 * e.max()
    # the power is torque * theta_dot, and it vanishes once the flapping stops
    assert np.allclose(ds.joint_power, ds.joint_torque * ds.theta_dot)
    assert float(np.abs(ds.joint_power.sel(time=slice(1.41, None))).max()) < 1e-9


def test_paper_model_energy_is_not_conserved_but_bounded():
    """The paper's Eq. 16 is not conservative: its energy (Eq. 11) wanders after the stop.

    With n_e = 5 the exact ODE solution of Eq. 16 is unstable (PAPER_NOTES finding 7): an
    integrator that resolves the stiff modes (sdirk4 at its default tolerance) stops with the
    divergence error; radau5, the default, damps those modes and stays bounded. Either way no
    blown-up trajectory is returned.
    """
    ds = fw.simulate("model-R")  # paper force model, n_e = 5, radau5
    t, e = ds.time.values, ds.energy.values
    after = t >= 1.4
    wander = np.abs(e[after] / e[after][0] - 1).max()
    assert 1e-4 < wander < 0.05, wander  # measured 8.4e-3: not conserved, not blown up
    strain = np.abs(np.hypot(np.diff(ds.x, axis=1), np.diff(ds.y, axis=1)).sum(axis=1) / 1.25 - 1)
    assert strain.max() < 0.2  # the wing keeps its length (the chord of Q-points polyline)
    with pytest.raises(fw.SimulationError) as info:
        fw.simulate("model-R", overrides=["simulation.integrator=sdirk4", "simulation.t_end=2.0"])
    assert 1.2 < info.value.time < 1.8
    assert "diverged" in str(info.value)


def test_points_of_interest_between_nodes():
    """With n_e = 12 the points at 20/40/60/80 % of L_o are not nodes: they come from Eq. 4."""
    from flexwing.ancf.element import shape_functions

    wing = fw.WingModel(elements=12)
    rng = np.random.default_rng(5)
    e = wing.straight(0.3) + 1e-2 * rng.standard_normal(wing.mesh.coordinates)
    pts = (wing.point_matrix @ e).reshape(-1, 2)
    l = wing.mesh.element_length
    for frac, p in zip(fw.POINTS.values(), pts):
        s = frac * wing.outer_length
        j = min(int(s / l), wing.elements - 1)
        sf = shape_functions(s / l - j, l)
        blocks = e[4 * j: 4 * j + 8].reshape(4, 2)
        assert np.allclose(p, sf @ blocks, atol=1e-14)
    straight = (wing.point_matrix @ wing.straight(0.0)).reshape(-1, 2)
    expect = wing.inner_length + np.array(list(fw.POINTS.values())) * wing.outer_length
    assert np.allclose(straight[:, 0], expect) and np.allclose(straight[:, 1], 0.0)


@pytest.mark.slow
@pytest.mark.parametrize("integrator", ["radau5", "sdirk4", "dopri5"])
def test_progress_chunks_do_not_change_the_result(integrator):
    """The CLI integrates in chunks (for its progress bar); the library in one call."""
    ov = ["simulation.t_end=0.6", f"simulation.integrator={integrator}"]
    whole = fw.simulate("model-1", overrides=ov)
    calls = []
    chunked = fw.simulate("model-1", overrides=ov, progress=lambda t, t_end: calls.append(t))
    assert len(calls) == 50
    assert whole.attrs["stats_steps"] == chunked.attrs["stats_steps"]
    assert float(np.abs(whole.e - chunked.e).max()) == 0.0
