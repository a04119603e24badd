"""Time integrators: tableaux order conditions and measured orders of convergence.

The known solution: theta == 0, the eliminated formulation, and as initial state the straight
wing plus ``a`` times one mode shape ``phi`` at rest. The linearised system's exact solution is
``q(t) = straight + a phi cos(omega t)`` (omega from the same discrete eigenproblem).

* Explicit methods are stability-limited by the axial modes, so they are measured on the first
  axial mode of the ``exact`` model (about 1.1 kHz with one element). For a motion along the
  straight wing (y == 0) that model is *exactly* linear: eps = |1 + u'| - 1 = u', kappa = 0,
  so the amplitude can be large enough (1e-3 m) to keep round-off far below the errors.
* SDIRK4 is measured on the first bending mode with dt 1e-3..1e-2, amplitude 1e-7 m; the error
  is taken on the transverse coordinates (y, y'), which feel the nonlinearity only at third
  order, (a / L)^2 ~ 1e-14; the test bounds it by a run at ten times the amplitude.

For a linear autonomous problem a Runge-Kutta step is ``R(h J)`` with the stability function
``R(z) = 1 + z b^T (I - z A)^-1 1 = sum_k b^T A^(k-1) 1 z^k``, and the global error after a
fixed time is O(h^p_lin), ``p_lin`` the last ``k`` with ``b^T A^(k-1) 1 = 1 / k!`` for all
lower k. That is the order a linear test can measure. It equals the classical order for RK4
and SDIRK4, but Prince & Dormand's RK6(5)8M also satisfies the "tall tree" condition of order
7 (b^T A^6 1 = 1/7!), so on this problem it converges at order 7; its order 6 for nonlinear
problems is established by the rooted-tree conditions (``test_tableau_orders``).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from flexwing import Integrator, System, WingModel, flapping, integrate, modal_analysis
from flexwing.integrators.tableau import DOPRI5, RADAU5, RK4, RK6, SDIRK4, order_conditions

TABLEAUX = [RK4, DOPRI5, RK6, SDIRK4]


def linear_order(a: np.ndarray, b: np.ndarray, kmax: int = 12) -> int:
    """Order of the stability function as an approximation of exp(z)."""
    v = np.ones(b.size)
    for k in range(1, kmax + 1):
        if abs(b @ v - 1.0 / math.factorial(k)) > 1e-13:
            return k - 1
        v = a @ v
    return kmax


# --- tableaux -----------------------------------------------------------------------------


@pytest.mark.parametrize("tab", TABLEAUX, ids=lambda t: t.name)
def test_tableau_orders(tab):
    res = order_conditions(tab.a, tab.b, tab.order + 1)
    for p in range(1, tab.order + 1):
        assert res[p] < 1e-13, (tab.name, p, res[p])
    assert res[tab.order + 1] > 1e-6, (tab.name, "satisfies the next order too")
    if tab.b_hat is not None:
        emb = order_conditions(tab.a, tab.b_hat, tab.embedded_order + 1)
        for p in range(1, tab.embedded_order + 1):
            assert emb[p] < 1e-13, (tab.name, "embedded", p)
        assert emb[tab.embedded_order + 1] > 1e-6


def test_order_conditions_count_the_trees():
    # numbers of rooted trees of orders 1..7: 1, 1, 2, 4, 9, 20, 48 (OEIS A000081); the
    # conditions of order <= 4 are the classical 8 (Butcher), e.g. Kutta's RK4 satisfies them
    from flexwing.integrators.tableau import rooted_trees

    assert [len(rooted_trees(p)) for p in range(1, 8)] == [1, 1, 2, 4, 9, 20, 48]
    # a first-order method fails order 2
    res = order_conditions(np.zeros((1, 1)), np.ones(1), 2)
    assert res[1] == 0 and res[2] == pytest.approx(0.5)


def test_linear_orders_of_the_tableaux():
    assert linear_order(RK4.a, RK4.b) == 4
    assert linear_order(SDIRK4.a, SDIRK4.b) == 4
    assert linear_order(DOPRI5.a, DOPRI5.b) == 5
    assert linear_order(RK6.a, RK6.b) == 7  # one more than its classical order 6


# --- the known solution ----------------------------------------------------------------


class ModeProblem:
    """Free vibration in one mode of the clamped wing, at rest, theta == 0."""

    def __init__(self, elements: int, kind: str, index: int, amplitude: float):
        self.wing = WingModel(elements=elements, elastic="exact")
        modes = modal_analysis(self.wing)
        j = [i for i, k in enumerate(modes.kinds) if k == kind][index]
        self.omega = 2 * math.pi * modes.frequencies_hz[j]
        self.phi = modes.shapes[:, j]
        self.system = System(self.wing, flapping.Constant(0.0), formulation="eliminated")
        self.q0, self.v0 = self.wing.straight(0.0), np.zeros(self.wing.mesh.coordinates)
        self.amplitude = amplitude
        self.a = amplitude / np.abs(self.phi).max()
        self.rows = slice(None) if kind == "axial" else slice(1, None, 2)  # y, y' for bending

    @property
    def period(self) -> float:
        return 2 * math.pi / self.omega

    def error(self, name: str, t_end: float, scale: float = 1.0, **settings):
        """Max error in q and v / omega at t_end, relative to the amplitude; and the stats."""
        a = self.a * scale
        tr = integrate(self.system, Integrator.create(name, **settings), t_end, t_end,
                       initial=(self.q0 + a * self.phi, self.v0))
        assert tr.t[-1] == pytest.approx(t_end)
        q_ex = self.q0 + a * self.phi * math.cos(self.omega * t_end)
        v_ex = -a * self.omega * self.phi * math.sin(self.omega * t_end)
        dq = np.abs(tr.e[-1] - q_ex)[self.rows].max()
        dv = np.abs(tr.e_dot[-1] - v_ex)[self.rows].max() / self.omega
        return max(dq, dv) / (self.amplitude * scale), tr.stats


@pytest.fixture(scope="module")
def axial():
    return ModeProblem(elements=1, kind="axial", index=0, amplitude=1e-3)


@pytest.fixture(scope="module")
def bending():
    return ModeProblem(elements=2, kind="bending", index=0, amplitude=1e-7)


def fitted_order(steps, errors) -> float:
    return float(np.polyfit(np.log(steps), np.log(errors), 1)[0])


@pytest.mark.parametrize(
    "name,tab,per_period",
    [("rk4", RK4, (16, 24, 32, 48, 64)), ("rk6", RK6, (12, 16, 24, 32))],
)
def test_explicit_fixed_step_order(axial, name, tab, per_period):
    t_end = 2 * axial.period
    dts = np.array([axial.period / n for n in per_period])
    errors = []
    for dt in dts:
        err, stats = axial.error(name, t_end, dt=dt)
        # fixed steps: t_end / dt of them (plus at most one round-off sliver at the end)
        assert round(t_end / dt) <= stats["steps"] <= round(t_end / dt) + 1
        errors.append(err)
    errors = np.array(errors)
    assert np.all(np.diff(errors) < 0), errors
    assert errors.min() > 1e-9  # well above the round-off floor (about 1e-11 here)
    expected = linear_order(tab.a, tab.b)
    assert expected >= tab.order
    assert fitted_order(dts, errors) == pytest.approx(expected, abs=0.3), errors


def test_axial_mode_is_linear(axial):
    """The exact model along the wing is linear: the error scales with the amplitude."""
    dt = axial.period / 24
    e1, _ = axial.error("rk4", 2 * axial.period, dt=dt)
    e10, _ = axial.error("rk4", 2 * axial.period, scale=10.0, dt=dt)
    assert abs(e10 / e1 - 1) < 1e-6


@pytest.mark.parametrize("name", ["dopri5", "rk65"])
def test_adaptive_tolerance_proportionality(axial, name):
    t_end = 2 * axial.period
    tols = np.array([1e-6, 1e-8, 1e-10, 1e-12])
    errors = []
    steps = []
    for tol in tols:
        err, stats = axial.error(name, t_end, rtol=tol, atol=tol)
        errors.append(err)
        steps.append(stats["steps"])
    errors = np.array(errors)
    # the error falls with the tolerance, in proportion (slope of log err vs log tol ~ 1)
    assert np.all(np.diff(errors) < 0), errors
    slope = fitted_order(tols, errors)
    assert 0.7 < slope < 1.3, (slope, errors)
    # and a tight tolerance is met: the global error over 2 periods stays below 1e-9 of a
    # (the local tolerance 1e-12 of coordinates of size ~1.8 m, on an amplitude of 1e-3 m)
    assert errors[-1] < 1e-9
    assert steps[-1] > steps[0]


def test_sdirk4_fixed_step_order(bending):
    t_end = 0.2
    counts = np.array([20, 40, 80, 160])
    dts = t_end / counts
    errors = []
    for n, dt in zip(counts, dts):
        err, stats = bending.error("sdirk4", t_end, dt=dt)
        assert stats["rejected"] == 0 and n <= stats["steps"] <= n + 1
        errors.append(err)
    errors = np.array(errors)
    assert np.all(np.diff(errors) < 0), errors
    assert fitted_order(dts, errors) == pytest.approx(linear_order(SDIRK4.a, SDIRK4.b), abs=0.3)
    # the nonlinearity is negligible: at ten times the amplitude the relative error changes
    # by (100 - 1) times the nonlinear part (third-order effect ~ a^2), so at amplitude a the
    # nonlinear part is below |e10 - e1| / 99
    e10, _ = bending.error("sdirk4", t_end, scale=10.0, dt=dts[-1])
    nonlinear_bound = abs(e10 - errors[-1]) / 99
    assert nonlinear_bound < 1e-2 * errors[-1], (nonlinear_bound, errors[-1])


def test_radau5_fixed_step_order(bending):
    """Radau IIA's order 5 measured at fixed steps (``dt``) on the bending mode.

    The problem is linear and homogeneous, so the stage order (3) does not reduce the order
    (that needs stiff forcing or a stiff nonlinearity): the error is that of the stability
    function, the (2, 3) Pade approximant of exp, O(h^5) globally. Measured: 2.9e-3, 1.0e-4,
    3.3e-6, 1.0e-7 for 5, 10, 20, 40 steps over 0.2 s (local slopes 4.83, 4.95, 4.98).
    Newton's tolerance (rtol 1e-10) is far below these errors.
    """
    assert linear_order(RADAU5.a, RADAU5.a[2]) == 5  # b = the last row of A
    t_end = 0.2
    counts = np.array([5, 10, 20, 40])
    dts = t_end / counts
    errors = []
    for n, dt in zip(counts, dts):
        err, stats = bending.error("radau5", t_end, dt=dt, rtol=1e-10, atol=1e-14)
        assert stats["rejected"] == 0 and n <= stats["steps"] <= n + 1
        errors.append(err)
    errors = np.array(errors)
    assert np.all(np.diff(errors) < 0), errors
    assert errors.min() > 1e-9  # above round-off (positions ~1 m, amplitude 1e-7 m)
    assert fitted_order(dts, errors) == pytest.approx(5.0, abs=0.3), errors
    assert fitted_order(dts[-2:], errors[-2:]) == pytest.approx(5.0, abs=0.15), errors
    # the nonlinearity is negligible (see test_sdirk4_fixed_step_order)
    e10, _ = bending.error("radau5", t_end, scale=10.0, dt=dts[-1], rtol=1e-10, atol=1e-14)
    assert abs(e10 - errors[-1]) / 99 < 1e-2 * errors[-1]


def test_sdirk4_adaptive_meets_tolerance(bending):
    errs = []
    for rtol in (1e-4, 1e-6, 1e-8):
        err, _ = bending.error("sdirk4", 0.2, rtol=rtol, atol=rtol * bending.amplitude)
        errs.append(err)
    assert errs[0] > errs[1] > errs[2], errs
    assert errs[2] < 1e-5


@pytest.mark.parametrize("name", ["radau5", "sdirk4"])
def test_a_rejected_step_keeps_its_tangent(name):
    """A rejected step is retried from the same state: the implicit methods reuse its tangent
    (one per accepted step) instead of evaluating it again. With air the tangent depends on
    the acceleration at the step's start, which the failed attempt's stage evaluations have
    moved on from, so a fresh one would also be taken at the wrong point."""
    import flexwing as fw

    ds = fw.simulate("model-1", overrides=["simulation.t_end=1.0",
                                           f"simulation.integrator={name}"])
    assert ds.attrs["stats_rejected"] > 0  # the case exercises retries
    assert ds.attrs["stats_tangents"] == ds.attrs["stats_steps"]
