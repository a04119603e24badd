"""The integrator contract.

An :class:`Integrator` holds settings only. A run's state (:data:`._common.StepState`) is
created by :meth:`Integrator.start` and passed to each :meth:`Integrator.advance`, which
calls the method's compiled step loop; the run driver (:mod:`.run`) makes the calls and
returns a :class:`Trajectory` in the full nodal coordinates of the wing, the same for both
formulations.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ..validation import finite_number
from ._common import (MAX_STEPS, NEWTON_FAILURE, NONFINITE, STATS_FIELDS, STEP_UNDERFLOW,
                      STRAIN_LIMIT, Controller, Limits, Samples, StepState)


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


def hint(status: int, system, integrator: Integrator) -> str:
    """What to try after a run of ``system`` by ``integrator`` stopped with ``status`` (one of
    :mod:`._common`'s codes)."""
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
