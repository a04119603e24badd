"""The integrator contract and the driver :func:`integrate`.

An :class:`Integrator` holds settings only. A run's state (:data:`._common.StepState`) is
created by :meth:`Integrator.start` and passed to each :meth:`Integrator.advance`, which
calls the method's compiled step loop; :func:`integrate` drives it in chunks (for progress
reports) and returns a :class:`Trajectory` in the full nodal coordinates of the wing, the same
for both formulations.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Callable, ClassVar

import numpy as np

from ..equations import expand_samples
from ..limits import samples_problem
from ..validation import finite_number
from ._common import (MAX_STEPS, NEWTON_FAILURE, NONFINITE, OK, STATS_FIELDS, STATUS_TEXT,
                      STEP_UNDERFLOW, STRAIN_LIMIT, Controller, Limits, Samples, StepState)


class SimulationError(RuntimeError):
    """A run that could not be completed (divergence, Newton failure, step underflow)."""

    def __init__(self, message: str, time: float, reason: str):
        super().__init__(message)
        self.time = time
        self.reason = reason


@dataclass(frozen=True)
class Trajectory:
    """Samples at ``t`` of the full nodal coordinates ``e``, ``e_dot`` (Eq. 5), the
    integrator statistics and the wall time of the integration; ``e_ddot``, the accelerations
    of the dense output, where the loads need them (the aerodynamics' apparent mass), else
    None."""

    t: np.ndarray
    e: np.ndarray
    e_dot: np.ndarray
    stats: dict
    wall_seconds: float
    e_ddot: np.ndarray | None = None


def _check_positive(owner, **values):
    for name, val in values.items():
        finite_number(f"{owner}.{name}", val, gt=0)


class Integrator:
    """Base class. Subclasses set ``name``, ``kind`` and ``controller`` and implement
    :meth:`advance`, :meth:`initial_step`, :meth:`describe` and :meth:`tolerances`;
    defining a subclass registers it by ``name``."""

    name: ClassVar[str] = ""
    kind: ClassVar[str] = ""
    description: ClassVar[str] = ""
    controller: ClassVar[Controller]
    #: smallest step before the run is declared failed [s]
    h_min: ClassVar[float] = 1e-12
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

    # -- the contract
    def memory_size(self, n: int) -> int:
        """Numbers of method memory carried between calls for ``n`` coordinates."""
        return 0

    def start(self, q: np.ndarray, v: np.ndarray, acc: np.ndarray, t0: float,
              t_end: float) -> StepState:
        """A fresh run's state at ``t0``."""
        n = q.size
        return StepState(
            np.array(q, dtype=float), np.array(v, dtype=float), np.array(acc, dtype=float),
            np.array([float(t0), self.initial_step(t_end)]),
            np.zeros(len(STATS_FIELDS), dtype=np.int64), np.zeros(self.memory_size(n)),
        )

    def limits(self, t_end: float, strain_limit: float, max_steps: int) -> Limits:
        rtol, atol, h_max = self.tolerances()
        return Limits(float(t_end), rtol, atol, self.h_min, h_max, float(strain_limit),
                      int(max_steps))

    def tolerances(self) -> tuple[float, float, float]:
        """``(rtol, atol, h_max)`` of the step loop."""
        raise NotImplementedError

    def advance(self, system, state: StepState, samples: Samples, limits: Limits,
                t_stop: float) -> int:
        """Integrate from ``state.clock[0]`` past ``t_stop`` (soft) without passing
        ``limits.t_end`` (hard), filling ``samples``. Returns a status code."""
        raise NotImplementedError

    def initial_step(self, t_end: float) -> float:
        """The first step size to try (the fixed step of a fixed-step method)."""
        raise NotImplementedError

    def describe(self) -> dict:
        """The settings, for the result's attributes."""
        raise NotImplementedError


#: No limit on the number of steps.
UNLIMITED = 2**62


def integrate(
    system,
    integrator: Integrator,
    t_end: float,
    output_interval: float,
    *,
    strain_limit: float = 0.05,
    max_steps: int | None = None,
    progress: Callable[[float], None] | None = None,
    chunks: int = 1,
    initial: tuple[np.ndarray, np.ndarray] | None = None,
) -> Trajectory:
    """Integrate ``system`` from its initial state to ``t_end``, sampling every interval.

    ``chunks`` splits the run into that many calls of the compiled loop (progress is reported
    after each). ``initial = (e0, e_dot0)`` (full coordinates; node A is put on the joint)
    replaces the system's initial state, the straight wing at rest. ``max_steps`` bounds the
    step attempts (accepted and rejected). Raises :class:`SimulationError` with the time and
    reason if the run stops.
    """
    _check_positive("simulation", t_end=t_end, output_interval=output_interval)
    if max_steps is not None and (isinstance(max_steps, bool) or not isinstance(max_steps, int)
                                  or max_steps < 1):
        raise ValueError(f"simulation.max_steps = {max_steps!r}: must be an integer >= 1")
    too_many = samples_problem(t_end / output_interval + 1, system.wing.elements,
                               system.aero.strips if system.aero.active else 0)
    if too_many:
        raise ValueError(too_many)
    n_out = int(math.floor(t_end / output_interval + 1e-9)) + 1
    t_out = np.arange(n_out) * output_interval
    if t_out[-1] < t_end * (1 - 1e-12):
        t_out = np.append(t_out, t_end)
    if initial is None:
        q, v = system.initial_state(0.0)
    else:
        e0, ed0 = (np.array(x, dtype=float) for x in initial)
        n = system.wing.mesh.coordinates
        if e0.shape != (n,) or ed0.shape != (n,):
            raise ValueError(f"initial state must have {n} coordinates each")
        root = system.wing.family.root
        e0[root], ed0[root] = system.joint_state(0.0)
        q, v = system.reduce(e0, ed0)
    acc = system.acceleration(0.0, q, v)
    state = integrator.start(q, v, acc, 0.0, t_end)
    samples = new_samples(system, t_out, q.size)
    samples.q[0], samples.v[0] = q, v
    samples.a[: min(1, samples.a.shape[0])] = acc
    samples.count[0] = 1
    limits = integrator.limits(t_end, strain_limit, max_steps or UNLIMITED)
    # load (or compile) the step loop before the clock starts: a call that takes no step
    integrator.advance(system, state, samples, limits, 0.0)
    wall = 0.0
    for t_stop in np.linspace(0.0, t_end, max(1, chunks) + 1)[1:]:
        w0 = time.perf_counter()
        status = integrator.advance(system, state, samples, limits, float(t_stop))
        wall += time.perf_counter() - w0
        if status != OK:
            t_fail = float(state.clock[0])
            raise SimulationError(
                f"the simulation stopped at t = {t_fail:.6g} s: {STATUS_TEXT[status]}. "
                + _hint(status, system, integrator),
                t_fail,
                STATUS_TEXT[status],
            )
        if progress is not None:
            progress(float(state.clock[0]))
    k = int(samples.count[0])
    if k < t_out.size:  # the last sample sits exactly on t_end
        samples.q[k:], samples.v[k:] = state.q, state.v
        if samples.a.shape[0]:
            samples.a[k:] = state.acc
    stats = dict(zip(STATS_FIELDS, map(int, state.stats)))
    return trajectory(system, samples, stats, wall)


def new_samples(system, t_out: np.ndarray, size: int) -> Samples:
    """Empty output buffers (none filled) for the times ``t_out`` of ``size`` integrated
    coordinates; with rows for the accelerations when the aerodynamics needs them."""
    rows = t_out.size if system.aero.active else 0
    return Samples(t_out, np.empty((t_out.size, size)), np.empty((t_out.size, size)),
                   np.empty((rows, size)), np.zeros(1, dtype=np.int64))


def trajectory(system, samples: Samples, stats: dict, wall: float) -> Trajectory:
    """The :class:`Trajectory` of filled ``samples``: full coordinates (node A from the joint
    in the eliminated form)."""
    e, ed, edd = samples.q, samples.v, samples.a
    if not system.lagrange:
        n, nt = system.wing.mesh.coordinates, samples.t.size
        e, ed, edd = np.empty((nt, n)), np.empty((nt, n)), np.empty((samples.a.shape[0], n))
        expand_samples(samples.t, samples.q, samples.v, samples.a, system.data, e, ed, edd)
    return Trajectory(samples.t, e, ed, stats, wall, edd if edd.shape[0] else None)


def _hint(status: int, system, integrator: Integrator) -> str:
    if status in (STRAIN_LIMIT, NONFINITE):
        from .stability import fixed_step_hint

        too_large = fixed_step_hint(integrator, system)  # a fixed explicit step: stable?
        if too_large:
            return too_large
        if system.wing.elastic == "paper":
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
    if status in (STEP_UNDERFLOW, NEWTON_FAILURE):
        return "Try another integrator (radau5, sdirk4), looser tolerances, or more elements."
    if status == MAX_STEPS:
        return "Raise simulation.max_steps, loosen the tolerances or shorten t_end."
    return ""
