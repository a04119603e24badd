"""The registered integrators: settings, controller constants and the call of their loop.

``rk6``      fixed-step explicit RK6(5)8M of Prince & Dormand 1981 (the paper's ref. [34]).
``rk4``      fixed-step classical RK4.
``dopri5``   adaptive explicit Dormand-Prince 5(4).
``rk65``     adaptive explicit Prince-Dormand 6(5)8M.
``sdirk4``   adaptive, L-stable, stiffly accurate SDIRK of order 4 (Hairer & Wanner), Newton
             on the analytic tangent; also fixed-step with ``dt``.
``radau5``   adaptive Radau IIA of order 5 (L-stable, stiffly accurate), simplified Newton on
             the analytic tangent with one real and one complex banded factorisation per step;
             the default (see :data:`DEFAULT`).

Error norms of the implicit integrators measure positions only by default
(``error_on_velocity=False``): the L-stable methods damp the stiff axial vibrations the
imposed motion excites, and a velocity error test would force steps that resolve them.
"""

from __future__ import annotations

from typing import ClassVar

from ._common import EPS, Controller
from ._explicit import explicit_run
from ._radau import radau_run
from ._sdirk import sdirk_run
from .base import Integrator, _check_positive
from .tableau import DOPRI5, RADAU5, RK4, RK6, SDIRK4, ButcherTableau

#: Default integrator; chosen by the accuracy/time study in benchmarks/paper_models.py.
DEFAULT = "radau5"

#: A fixed-step method never changes its step.
FIXED = Controller(1.0, 1.0, 1.0, 0.0, 1.0, 1.0)


def _explicit_controller(embedded_order: int) -> Controller:
    return Controller(safety=0.9, min_factor=0.2, max_factor=5.0,
                      exponent=1.0 / (embedded_order + 1), newton_failure_factor=1.0,
                      cap_growth=1.0)


class FixedStepRK(Integrator):
    kind = "explicit, fixed step"
    tableau: ClassVar[ButcherTableau]
    controller = FIXED

    def __init__(self, dt: float = 1e-6):
        _check_positive(self.name, dt=dt)
        self.dt = float(dt)

    def initial_step(self, t_end):
        return self.dt

    def tolerances(self):
        return 1.0, 1.0, self.dt

    def describe(self):
        return {"integrator": self.name, "dt": self.dt, "tableau": self.tableau.reference}

    def advance(self, system, state, samples, limits, t_stop):
        tab = self.tableau
        return explicit_run(tab.a, tab.b, tab.c, tab.b, False, system.data, state, samples,
                            limits, self.controller, t_stop)


class RK6Fixed(FixedStepRK):
    name = "rk6"
    tableau = RK6


class RK4Fixed(FixedStepRK):
    name = "rk4"
    tableau = RK4


class AdaptiveRK(Integrator):
    kind = "explicit, adaptive"
    tableau: ClassVar[ButcherTableau]
    h_min = 1e-14

    def __init__(self, rtol: float = 1e-8, atol: float = 1e-10, h_max: float = 0.01):
        _check_positive(self.name, rtol=rtol, atol=atol, h_max=h_max)
        self.rtol, self.atol, self.h_max = float(rtol), float(atol), float(h_max)

    @property
    def controller(self):
        return _explicit_controller(self.tableau.embedded_order)

    def initial_step(self, t_end):
        return min(1e-6, self.h_max)

    def tolerances(self):
        return self.rtol, self.atol, self.h_max

    def describe(self):
        return {"integrator": self.name, "rtol": self.rtol, "atol": self.atol,
                "tableau": self.tableau.reference}

    def advance(self, system, state, samples, limits, t_stop):
        tab = self.tableau
        return explicit_run(tab.a, tab.b, tab.c, tab.error_weights, True, system.data, state,
                            samples, limits, self.controller, t_stop)


class DOPRI5Adaptive(AdaptiveRK):
    name = "dopri5"
    tableau = DOPRI5


class RK65Adaptive(AdaptiveRK):
    name = "rk65"
    tableau = RK6


class SDIRK(Integrator):
    """Adaptive L-stable SDIRK4 with simplified Newton on the analytic tangent."""

    name = "sdirk4"
    kind = "implicit, adaptive"
    tableau = SDIRK4
    controller = Controller(safety=0.9, min_factor=0.2, max_factor=4.0,
                            exponent=1.0 / (SDIRK4.embedded_order + 1),
                            newton_failure_factor=0.25, cap_growth=1.0)
    #: Newton stops when the scaled increment, extrapolated by the contraction, is below this
    newton_tol = 0.03

    def __init__(self, rtol: float = 3e-6, atol: float = 1e-8, h_max: float = 0.02,
                 newton_max: int = 8, dt: float | None = None, error_on_velocity: bool = False):
        _check_positive(self.name, rtol=rtol, atol=atol, h_max=h_max)
        if dt is not None:
            _check_positive(self.name, dt=dt)
        self.dt = dt
        self.err_v = bool(error_on_velocity)
        self.rtol, self.atol, self.h_max = float(rtol), float(atol), float(h_max)
        self.newton_max = int(newton_max)

    def initial_step(self, t_end):
        return self.dt if self.dt else min(1e-4, self.h_max)

    def tolerances(self):
        return self.rtol, self.atol, self.dt or self.h_max

    def describe(self):
        return {"integrator": self.name, "rtol": self.rtol, "atol": self.atol,
                "tableau": self.tableau.reference}

    def advance(self, system, state, samples, limits, t_stop):
        tab = self.tableau
        return sdirk_run(tab.a, tab.b, tab.c, tab.error_weights, tab.diagonal, system.data,
                         state, samples, limits, self.controller, t_stop, self.newton_max,
                         self.newton_tol, self.dt is None, self.err_v)


class Radau(Integrator):
    """Adaptive Radau IIA of order 5 (stiffly accurate, L-stable), Newton on the tangent.

    Fixed-step with ``dt`` (for order tests; the tolerances then set Newton's test only).
    Its cost keeps the order's rate down to rtol 1e-10 (steps ~ rtol^-1/4 from the error
    estimate of order 3; benchmarks/tolerance.py): Newton's test floors each velocity scale at
    the round-off of the stage velocities (:func:`._common.velocity_floor`).
    """

    name = "radau5"
    kind = "implicit, adaptive"
    controller = Controller(safety=0.9, min_factor=0.2, max_factor=10.0, exponent=0.25,
                            newton_failure_factor=0.5, cap_growth=1.02)
    #: Newton's iteration has diverged when an increment is this many times the one before;
    #: one that does not shrink (a ratio between 1 and this) is tolerated once per attempt.
    newton_divergence = 2.0

    def __init__(self, rtol: float = 3e-4, atol: float = 3e-6, h_max: float = 0.02,
                 newton_max: int = 7, error_on_velocity: bool = False, dt: float | None = None):
        _check_positive(self.name, rtol=rtol, atol=atol, h_max=h_max)
        if dt is not None:
            _check_positive(self.name, dt=dt)
        self.dt = dt
        self.rtol, self.atol, self.h_max = float(rtol), float(atol), float(h_max)
        self.newton_max = int(newton_max)
        self.newton_tol = max(10 * EPS / self.rtol, min(0.03, self.rtol**0.5))
        self.err_v = bool(error_on_velocity)

    def memory_size(self, n):
        return 2 + 7 * n  # last step, Newton cap, last collocation polynomial, f at its end

    def initial_step(self, t_end):
        return self.dt if self.dt else min(1e-4, self.h_max)

    def tolerances(self):
        return self.rtol, self.atol, self.dt or self.h_max

    def describe(self):
        return {"integrator": self.name, "rtol": self.rtol, "atol": self.atol,
                "tableau": "Radau IIA order 5 (Hairer & Wanner 1996)"}

    def advance(self, system, state, samples, limits, t_stop):
        r = RADAU5
        return radau_run(r.c, r.t, r.t_inv, r.mu_real, r.mu_complex, r.e, r.d, system.data, state,
                         samples, limits, self.controller, t_stop, self.newton_max,
                         self.newton_tol, self.newton_divergence, self.err_v,
                         self.dt is None)
