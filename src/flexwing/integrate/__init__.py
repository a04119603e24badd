"""Time integrators behind one interface.

An :class:`Integrator` advances a :class:`~flexwing.equations.System` and fills output samples;
:func:`integrate` drives it in chunks (for progress reporting) and returns a
:class:`Trajectory`. Registered integrators (``Integrator.registry``):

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

import math
import time
from dataclasses import dataclass
from typing import Callable, ClassVar

import numpy as np

from . import kernels as k
from .tableau import DOPRI5, RADAU5, RK4, RK6, SDIRK4, ButcherTableau

#: Default integrator; chosen by the accuracy/time study in benchmarks/paper_models.py.
DEFAULT = "radau5"

STATS_FIELDS = ("steps", "rejected", "force_evaluations", "tangents", "factorisations", "newton_iterations")


class SimulationError(RuntimeError):
    """A run that could not be completed (divergence, Newton failure, step underflow)."""

    def __init__(self, message: str, time: float, reason: str):
        super().__init__(message)
        self.time = time
        self.reason = reason


@dataclass
class Trajectory:
    """Samples of the integrated coordinates at ``t`` and the integrator statistics."""

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    stats: dict
    wall_seconds: float


class Integrator:
    """Base class. Subclasses set ``name`` and ``kind`` and implement :meth:`advance`,
    :meth:`initial_step` and :meth:`describe`; defining a subclass registers it by ``name``.
    """

    name: ClassVar[str] = ""
    kind: ClassVar[str] = ""
    registry: ClassVar[dict[str, type[Integrator]]] = {}

    def __init_subclass__(cls, **kw):
        super().__init_subclass__(**kw)
        if cls.name:
            Integrator.registry[cls.name] = cls

    @classmethod
    def get(cls, name: str) -> type[Integrator]:
        try:
            return cls.registry[name]
        except KeyError:
            raise ValueError(
                f"integrator {name!r} is not known; allowed: {', '.join(sorted(cls.registry))}"
            ) from None

    @classmethod
    def create(cls, name: str, **settings) -> Integrator:
        return cls.get(name)(**{k: v for k, v in settings.items() if v is not None})

    def advance(self, sysd, q, v, acc, st, t_stop, t_end, strain_limit, t_out, k_out, out_q,
                out_v, stats) -> tuple[int, int]:
        """Integrate from ``st[0]`` past ``t_stop`` (soft) without passing ``t_end`` (hard).

        Updates the state ``q, v, acc`` and ``st = [t, h]`` in place, fills the output samples
        ``t_out[k_out:]`` that its steps cover and accumulates ``stats`` (see
        :mod:`.kernels`). Returns ``(status, k_out)`` with a status code of :mod:`.kernels`.
        """
        raise NotImplementedError

    def initial_step(self, t_end: float) -> float:
        """The first step size to try (the fixed step of a fixed-step method)."""
        raise NotImplementedError

    def describe(self) -> dict:
        """The settings, for the result's attributes."""
        raise NotImplementedError


def _check_positive(owner, **values):
    for name, val in values.items():
        if not (isinstance(val, (int, float)) and math.isfinite(val) and val > 0):
            raise ValueError(f"{owner}.{name} = {val!r}: must be a finite number > 0")


class FixedStepRK(Integrator):
    kind = "explicit, fixed step"
    tableau: ClassVar[ButcherTableau]

    def __init__(self, dt: float = 1e-6):
        _check_positive(self.name, dt=dt)
        self.dt = float(dt)

    def initial_step(self, t_end):
        return self.dt

    def describe(self):
        return {"integrator": self.name, "dt": self.dt, "tableau": self.tableau.reference}

    def advance(self, sysd, q, v, acc, st, t_stop, t_end, strain_limit, t_out, k_out, out_q, out_v, stats):
        tab = self.tableau
        return k.explicit_run(
            tab.a, tab.b, tab.c, tab.b, tab.order, False, sysd, q, v, acc, st, t_stop, t_end,
            1.0, 1.0, 0.0, self.dt, strain_limit, t_out, k_out, out_q, out_v, stats, 2**62,
        )


class RK6Fixed(FixedStepRK):
    name = "rk6"
    tableau = RK6


class RK4Fixed(FixedStepRK):
    name = "rk4"
    tableau = RK4


class AdaptiveRK(Integrator):
    kind = "explicit, adaptive"
    tableau: ClassVar[ButcherTableau]

    def __init__(self, rtol: float = 1e-8, atol: float = 1e-10, h_max: float = 0.01):
        _check_positive(self.name, rtol=rtol, atol=atol, h_max=h_max)
        self.rtol, self.atol, self.h_max = float(rtol), float(atol), float(h_max)

    def initial_step(self, t_end):
        return min(1e-6, self.h_max)

    def describe(self):
        return {"integrator": self.name, "rtol": self.rtol, "atol": self.atol,
                "tableau": self.tableau.reference}

    def advance(self, sysd, q, v, acc, st, t_stop, t_end, strain_limit, t_out, k_out, out_q, out_v, stats):
        tab = self.tableau
        return k.explicit_run(
            tab.a, tab.b, tab.c, tab.error_weights, tab.embedded_order, True, sysd, q, v, acc,
            st, t_stop, t_end, self.rtol, self.atol, 1e-14, self.h_max, strain_limit, t_out, k_out,
            out_q, out_v, stats, 2**62,
        )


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

    def __init__(self, rtol: float = 3e-6, atol: float = 1e-8, h_max: float = 0.02,
                 newton_max: int = 8, dt: float | None = None, error_on_velocity: bool = False):
        self.dt = dt
        self.err_v = bool(error_on_velocity)
        _check_positive(self.name, rtol=rtol, atol=atol, h_max=h_max)
        self.rtol, self.atol, self.h_max = float(rtol), float(atol), float(h_max)
        self.newton_max = int(newton_max)
        self.newton_tol = 0.03

    def initial_step(self, t_end):
        return self.dt if self.dt else min(1e-4, self.h_max)

    def describe(self):
        return {"integrator": self.name, "rtol": self.rtol, "atol": self.atol,
                "tableau": self.tableau.reference}

    def advance(self, sysd, q, v, acc, st, t_stop, t_end, strain_limit, t_out, k_out, out_q, out_v, stats):
        tab = self.tableau
        return k.sdirk_run(
            tab.a, tab.b, tab.c, tab.error_weights, tab.embedded_order, tab.diagonal, sysd,
            q, v, acc, st, t_stop, t_end, self.rtol, self.atol, 1e-12, self.dt or self.h_max, strain_limit,
            t_out, k_out, out_q, out_v, stats, 2**62, self.newton_max, self.newton_tol,
            self.dt is None, self.err_v,
        )


class Radau(Integrator):
    """Adaptive Radau IIA of order 5 (stiffly accurate, L-stable), Newton on the tangent.

    Made for the 1e-6..1e-3 tolerance range of engineering runs; below rtol ~1e-7 the
    simplified Newton iteration contracts slowly on the stiff axial modes and the steps become
    small (Model 1 at rtol 1e-8: ~1e6 steps). For references use ``rk65``.
    """

    name = "radau5"
    kind = "implicit, adaptive"

    def __init__(self, rtol: float = 3e-4, atol: float = 3e-6, h_max: float = 0.02,
                 newton_max: int = 7, error_on_velocity: bool = False):
        _check_positive(self.name, rtol=rtol, atol=atol, h_max=h_max)
        self.rtol, self.atol, self.h_max = float(rtol), float(atol), float(h_max)
        self.newton_max = int(newton_max)
        self.newton_tol = max(10 * 2.2e-16 / self.rtol, min(0.03, self.rtol**0.5))
        self.err_v = bool(error_on_velocity)
        self._mem = None  # state carried between calls of one run

    def initial_step(self, t_end):
        return min(1e-4, self.h_max)

    def describe(self):
        return {"integrator": self.name, "rtol": self.rtol, "atol": self.atol,
                "tableau": "Radau IIA order 5 (Hairer & Wanner 1996)"}

    def advance(self, sysd, q, v, acc, st, t_stop, t_end, strain_limit, t_out, k_out, out_q, out_v, stats):
        r = RADAU5
        if self._mem is None or self._mem.size != 2 + 6 * q.size or st[0] == 0.0:
            self._mem = np.zeros(2 + 6 * q.size)  # a fresh run (see radau_run's mem)
        return k.radau_run(
            r.c, r.t, r.t_inv, r.mu_real, r.mu_complex, r.e, sysd, q, v, acc, st, t_stop,
            t_end, self.rtol, self.atol, 1e-12, self.h_max, strain_limit, t_out, k_out, out_q,
            out_v, stats, 2**62, self.newton_max, self.newton_tol, self.err_v, self._mem,
        )


def integrate(
    system,
    integrator: Integrator,
    t_end: float,
    output_interval: float,
    *,
    strain_limit: float = 0.05,
    progress: Callable[[float], None] | None = None,
    chunks: int = 1,
    initial: tuple[np.ndarray, np.ndarray] | None = None,
) -> Trajectory:
    """Integrate ``system`` from its initial state to ``t_end``, sampling every interval.

    ``chunks`` splits the run into that many calls of the compiled loop (progress is reported
    after each). ``initial = (q0, v0)`` replaces the system's initial state (in the integrated
    coordinates of its formulation). Raises :class:`SimulationError` with the time and reason
    if the run stops.
    """
    _check_positive("simulation", t_end=t_end, output_interval=output_interval)
    if t_end / output_interval > 1e7:
        raise ValueError(
            f"simulation.output_interval = {output_interval}: {t_end / output_interval:.3g} "
            "samples requested, more than 1e7; choose a larger interval"
        )
    n_out = int(math.floor(t_end / output_interval + 1e-9)) + 1
    t_out = np.arange(n_out) * output_interval
    if t_out[-1] < t_end * (1 - 1e-12):
        t_out = np.append(t_out, t_end)
    if initial is None:
        q, v = system.initial_state(0.0)
    else:
        q, v = (np.array(x, dtype=float) for x in initial)
        if q.shape != (system.size,) or v.shape != (system.size,):
            raise ValueError(f"initial state must have {system.size} coordinates each")
    acc = system.acceleration(0.0, q, v)
    nq = q.size
    out_q = np.empty((t_out.size, nq))
    out_v = np.empty((t_out.size, nq))
    out_q[0], out_v[0] = q, v
    stats = np.zeros(len(STATS_FIELDS), dtype=np.int64)
    st = np.array([0.0, integrator.initial_step(t_end)])
    k_out = 1
    bounds = np.linspace(0.0, t_end, max(1, chunks) + 1)[1:]
    # load (or compile) the step loop before the clock starts: a call that takes no step
    integrator.advance(system.sysd, q, v, acc, st, 0.0, float(t_end), strain_limit, t_out,
                       k_out, out_q, out_v, stats)
    wall = 0.0
    for t_stop in bounds:
        w0 = time.perf_counter()
        status, k_out = integrator.advance(
            system.sysd, q, v, acc, st, float(t_stop), float(t_end), strain_limit, t_out, k_out, out_q, out_v, stats
        )
        wall += time.perf_counter() - w0
        if status != k.OK:
            raise SimulationError(
                f"the simulation stopped at t = {st[0]:.6g} s: {k.STATUS_TEXT[status]}. "
                + _hint(status, system.wing.elastic),
                float(st[0]),
                k.STATUS_TEXT[status],
            )
        if progress is not None:
            progress(float(st[0]))
    if k_out < t_out.size:  # the last sample sits exactly on t_end
        out_q[k_out:], out_v[k_out:] = q, v
    return Trajectory(t_out, out_q, out_v, dict(zip(STATS_FIELDS, map(int, stats))), wall)


def _hint(status: int, elastic: str) -> str:
    if status in (k.STRAIN_LIMIT, k.NONFINITE):
        if elastic == "paper":
            return (
                "The response has diverged. Try the 'exact' elastic model (the paper's Eq. 16 "
                "force is not conservative at large deflection), more elements, or a smaller "
                "flapping amplitude."
            )
        return (
            "The response has diverged (or left the range of a linear-elastic material). Try "
            "more elements, a smaller flapping amplitude, tighter tolerances, or raise "
            "simulation.strain_limit if such strains are intended."
        )
    if status in (k.STEP_UNDERFLOW, k.NEWTON_FAILURE):
        return "Try another integrator (radau5, sdirk4), looser tolerances, or more elements."
    return "Raise the step limit or shorten t_end."
