"""Large-deflection statics: the cantilever elastica under a dead vertical tip load.

References:
* The classical elastica, P L^2 / EI = 1: tip vertical deflection 0.3017 L, horizontal
  shortening 0.0564 L, tip rotation 0.4614 rad. Bisshopp & Drucker, "Large deflection of
  cantilever beams", Q. Appl. Math. 3 (1945) 272-275; Mattiasson, "Numerical results from
  large deflection beam and frame problems analysed by means of elliptic integrals",
  Int. J. Numer. Meth. Engng 17 (1981) 145-153, Table 1 (0.30172, 0.05643, 0.46135).
* An independent solution computed here: the inextensible elastica ODE
  EI theta'' = P cos(theta), theta(0) = 0, theta'(L) = 0 (free end), by shooting (solve_ivp +
  brentq), with x' = cos theta, y' = sin theta.
* Small loads: the linear cantilever, tip deflection P L^3 / (3 EI), rotation P L^2 / (2 EI).

The ANCF wing is extensible (EA = 6.9e6 N): the axial strain ~P / EA = 5e-6 changes the
deflections by ~1e-5 relative, far below the tolerances used.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from flexwing import WingModel
from flexwing.forces.loads import forces_for
from flexwing.statics import StaticSolveError, residual, solve_static, static_solution, tip_state

PUBLISHED = np.array([0.3017, 0.0564, 0.4614])  # delta_y / L, delta_x / L, rotation (rad)


def elastica(alpha: float) -> np.ndarray:
    """(delta_y / L, delta_x / L, tip rotation) of the inextensible elastica, P L^2/EI = alpha."""

    def rhs(s, z):
        th, dth = z[0], z[1]
        return [dth, alpha * math.cos(th), math.cos(th), math.sin(th)]

    def end(k0):
        return solve_ivp(rhs, (0.0, 1.0), [0.0, k0, 0.0, 0.0], rtol=1e-12, atol=1e-14).y[:, -1]

    k0 = brentq(lambda k: end(k)[1], -3 * alpha, -1e-3 * alpha, xtol=1e-14)
    th, _, x, y = end(k0)
    return np.array([-y, 1.0 - x, -th])


def deflection(wing: WingModel, alpha: float, steps: int = 4) -> np.ndarray:
    length = wing.outer_length
    p = alpha * wing.ei / length**2
    e = solve_static(wing, tip_force=(0.0, -p), steps=steps)
    r, _ = residual(forces_for(wing, tip_force=(0.0, -p)), e, want_tangent=False)
    assert np.abs(r).max() < 1e-6 * p + 1e-5  # an equilibrium
    x, y, angle = tip_state(wing, e)
    return np.array([-y / length, 1.0 - (x - wing.inner_length) / length, -angle])


@pytest.fixture(scope="module")
def reference():
    ref = elastica(1.0)
    # the shooting solution agrees with the published table to its printed digits
    np.testing.assert_allclose(ref, PUBLISHED, rtol=0, atol=6e-5)
    return ref


def test_elastica_exact_model(reference):
    errors = []
    for n_e in (2, 4, 8, 16):
        got = deflection(WingModel(elements=n_e, elastic="exact"), 1.0)
        errors.append(np.abs(got / reference - 1).max())
    # converges with n_e (down to the extensibility, ~1e-5)
    assert errors[0] > errors[1] > errors[2] > errors[3], errors
    assert errors[3] < 1e-4, errors
    np.testing.assert_allclose(got, PUBLISHED, rtol=5e-3)


def test_elastica_paper_model_converges_more_slowly(reference):
    """Eq. 16 (chord strain): reported, and bounded loosely (it converges, at O(h^2))."""
    errors = []
    for n_e in (4, 8, 16):
        got = deflection(WingModel(elements=n_e, elastic="paper"), 1.0)
        errors.append(np.abs(got / reference - 1).max())
    assert errors[0] > errors[1] > errors[2], errors
    assert errors[2] < 5e-3
    rate = math.log2(errors[1] / errors[2])
    assert 1.5 < rate < 2.5, rate


@pytest.mark.parametrize("model", ["paper", "exact"])
def test_small_load_is_the_linear_cantilever(model):
    wing = WingModel(elements=4, elastic=model)
    alpha = 1e-4
    got = deflection(wing, alpha, steps=1)
    # cubic Hermite elements represent the cubic linear solution exactly; the remainder is
    # the geometric nonlinearity (relative ~alpha^2) and the extensibility (~1e-9)
    np.testing.assert_allclose([got[0], got[2]], [alpha / 3, alpha / 2], rtol=1e-6)
    # shortening, second order: int_0^L v'^2 / 2 ds with v' = alpha (s - s^2 / 2) (L = 1).
    # The paper's chord strain sees the arc-chord difference only to O((l / L)^2): 2 % at n_e = 4
    tol = 1e-3 if model == "exact" else 2e-2
    assert got[1] == pytest.approx(alpha**2 / 15, rel=tol)


def test_axial_pull():
    """Tip force along the wing: elongation F L / EA, up to the root effect of the clamp.

    The clamp of Eq. 17 prescribes r'_A = (1, 0), a unit vector, so for the exact model the
    axial strain at A is held at zero; its effect is confined to the first element, O(l / L).
    """
    force = 1e3
    for model in ("paper", "exact"):
        for n_e in (4, 16):
            wing = WingModel(elements=n_e, elastic=model)
            e = solve_static(wing, tip_force=(force, 0.0), steps=1)
            x, y, angle = tip_state(wing, e)
            stretch = (x - wing.inner_length - wing.outer_length) / (force * wing.outer_length / wing.ea)
            assert abs(stretch - 1) < 1.0 / n_e, (model, n_e, stretch)
            assert abs(y) < 1e-12 and abs(angle) < 1e-12


def test_newton_failure_is_reported():
    wing = WingModel(elements=8, elastic="exact")
    p = 5 * wing.ei / wing.outer_length**2
    with pytest.raises(StaticSolveError, match="did not converge at load step 1/1"):
        solve_static(wing, tip_force=(0.0, -p), steps=1, max_iterations=2)


def test_bad_arguments():
    wing = WingModel(elements=2)
    with pytest.raises(ValueError, match="steps"):
        solve_static(wing, (0.0, 1.0), steps=0)
    with pytest.raises(ValueError, match="tip_force"):
        solve_static(wing, (math.nan, 1.0))
    with pytest.raises(ValueError, match="tol"):
        solve_static(wing, (0.0, 1.0), tol=-1.0)
    # no load, no deflection
    np.testing.assert_allclose(solve_static(wing, (0.0, 0.0)), wing.straight(0.0), atol=1e-15)


def test_steady_air_load_bends_the_wing_as_a_uniform_load():
    """With ``aero``, the air of steady forward flight: a wing of constant chord at a small
    incidence carries the strip theory's steady lift ``q = 1/2 rho U^2 c C_L`` per unit span
    (the aspect-ratio-corrected slope), uniform along the outer wing, whose tip then moves by
    Euler-Bernoulli's ``q L^4 / (8 EI)``; the statics also reports that force."""
    from flexwing.aero.theory import steady_lift_coefficient
    from flexwing.forces.aero import AeroModel

    wing = WingModel(elements=8)
    alpha = 1e-3
    aero = AeroModel(model="strip", forward_speed=10.0, chord=0.3, strips=60,
                     twist_root_deg=math.degrees(alpha), twist_tip_deg=math.degrees(alpha),
                     dynamic_twist_tip_deg=10.0)  # no flapping: the dynamic twist is ignored
    sol = static_solution(wing, aero=aero)
    q = 0.5 * 1.225 * 10.0**2 * 0.3 * steady_lift_coefficient(
        alpha, aero.aspect_ratio(wing.inner_length + wing.outer_length))
    length = wing.outer_length
    assert sol.air_force[1] == pytest.approx(q * length, rel=1e-6)
    assert sol.tip_y == pytest.approx(q * length**4 / (8 * wing.ei), rel=1e-3)
    assert static_solution(wing).air_force == (0.0, 0.0)


def test_statics_command_with_air_reports_its_force():
    import json

    from click.testing import CliRunner

    from flexwing.cli import main

    args = ["statics", "model-1", "--json", "--set", "aero.model=strip", "--set",
            "aero.forward_speed=10", "--set", "aero.twist_root_deg=5", "--set",
            "aero.twist_tip_deg=5"]
    out = json.loads(CliRunner().invoke(main, args).stdout)
    assert out["air_force"][1] > 0 and out["tip_displacement_y"] > 0
    bare = json.loads(CliRunner().invoke(main, ["statics", "model-1", "--json"]).stdout)
    assert "air_force" not in bare


def test_a_static_start_in_air_is_in_equilibrium():
    """``initial_state = "static"`` with ``[aero]``: the run starts from the equilibrium
    under the steady air, so the outer wing's initial acceleration vanishes (the straight
    start accelerates at 274 m/s^2 in generalised coordinates under the same air)."""
    import flexwing as fw
    from flexwing.simulation import prepare

    sets = ["aero.model=strip", "aero.forward_speed=10", "aero.twist_root_deg=5",
            "aero.twist_tip_deg=5"]
    accelerations = []
    for start in ("static", "straight"):
        prep = prepare(fw.load_config("model-1", [*sets, f"simulation.initial_state={start}"]))
        system = prep.system
        if prep.initial_shape is None:
            q, v = system.initial_state()
        else:
            q, v = system.reduce(prep.initial_shape, np.zeros_like(prep.initial_shape))
        accelerations.append(np.abs(system.acceleration(0.0, q, v)[4:]).max())
    assert accelerations[0] < 1e-6 * accelerations[1]
