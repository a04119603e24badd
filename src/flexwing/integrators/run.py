"""The one run driver: a run's initial state, its samples, its stops and its failures.

A :class:`Run` integrates a :class:`~flexwing.equations.System` with an :class:`Integrator`
from its initial state (the straight wing at rest, or a given shape; node A on the joint).
It owns the explicit step state, the limits and the integration's wall time, and turns every
status of the step loops into one :class:`SimulationError`. Every way of running a wing is
a loop over :meth:`Run.advance`: a plain run (:func:`integrate`, stops for progress reports),
controlled resonant flapping (:mod:`flexwing.resonance`: a stop at each cycle's end, where
its controller rewrites the program's future) and a steady-state run (:mod:`flexwing.steady`:
cycle-end stops into a rolling buffer of samples).
"""

from __future__ import annotations

import math
import time
from typing import Callable

import numpy as np

from ..equations import expand_samples
from ..limits import samples_problem
from ..validation import finite_number
from ._common import OK, STATS_FIELDS, STATUS_TEXT, Samples
from .base import Integrator, SimulationError, Trajectory, hint

#: No limit on the number of steps.
UNLIMITED = 2**62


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


def initial_coordinates(system, shape: np.ndarray | None = None,
                        velocity: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The integrated ``(q, v)`` at t = 0: the straight wing at rest, or the full coordinates
    ``shape`` (and ``velocity``, default at rest), node A put on the joint."""
    if shape is None:
        return system.initial_state(0.0)
    e0 = np.array(shape, dtype=float)
    ed0 = np.zeros_like(e0) if velocity is None else np.array(velocity, dtype=float)
    n = system.wing.mesh.coordinates
    if e0.shape != (n,) or ed0.shape != (n,):
        raise ValueError(f"initial state must have {n} coordinates each")
    root = system.wing.family.root
    e0[root], ed0[root] = system.joint_state(0.0)
    return system.reduce(e0, ed0)


class Run:
    """A run of ``system`` by ``integrator`` to ``t_end`` (the hard end; a stop of
    :meth:`advance` may set an earlier one), from ``shape`` (full coordinates, at rest unless
    ``velocity``; None: the straight wing). ``max_steps`` bounds the step attempts over the
    whole run; ``name`` starts the message of a failure ("the simulation stopped at ...")."""

    def __init__(self, system, integrator: Integrator, t_end: float, *,
                 shape: np.ndarray | None = None, velocity: np.ndarray | None = None,
                 strain_limit: float = 0.05, max_steps: int | None = None,
                 name: str = "the simulation"):
        q, v = initial_coordinates(system, shape, velocity)
        self.system, self.integrator, self.name = system, integrator, name
        self.strain_limit = float(strain_limit)
        self.max_steps = max_steps or UNLIMITED
        self.state = integrator.start(q, v, system.acceleration(0.0, q, v), 0.0, t_end)
        self.limits = integrator.limits(t_end, self.strain_limit, self.max_steps)
        self.wall = 0.0
        self._loaded = False

    @property
    def t(self) -> float:
        """The time the run has reached."""
        return float(self.state.clock[0])

    @property
    def stats(self) -> dict:
        """The integrator statistics so far, by name."""
        return dict(zip(STATS_FIELDS, map(int, self.state.stats)))

    def samples(self, t_out: np.ndarray) -> Samples:
        """Output buffers for the times ``t_out`` (``t_out[0]`` = the run's present time),
        the first sample filled with the present state."""
        st = self.state
        samples = new_samples(self.system, t_out, st.q.size)
        samples.q[0], samples.v[0] = st.q, st.v
        samples.a[: min(1, samples.a.shape[0])] = st.acc
        samples.count[0] = 1
        return samples

    def advance(self, samples: Samples, t_stop: float, *, end: float | None = None,
                where: str = "") -> None:
        """Integrate past ``t_stop`` (a soft stop: the steps are not shortened for it), never
        past ``end`` (a hard end, default the run's), filling ``samples``. Raises
        :class:`SimulationError` (``where`` is added to its message) if the run stops."""
        limits = self.limits if end is None else self.integrator.limits(
            end, self.strain_limit, self.max_steps)
        if not self._loaded:  # load (or compile) the step loop off the clock: no step taken
            self.integrator.advance(self.system, self.state, samples, limits, self.t)
            self._loaded = True
        clock = time.perf_counter()
        status = self.integrator.advance(self.system, self.state, samples, limits,
                                         float(t_stop))
        self.wall += time.perf_counter() - clock
        if status != OK:
            t_fail = self.t
            raise SimulationError(
                f"{self.name} stopped at t = {t_fail:.6g} s{where}: {STATUS_TEXT[status]}. "
                + hint(status, self.system, self.integrator),
                t_fail,
                STATUS_TEXT[status],
            )

    def finish(self, samples: Samples, keep: int | None = None) -> None:
        """Fill the samples from the last filled one up to ``keep`` (default all) with the
        present state: the samples that sit exactly on the run's end."""
        k, keep = int(samples.count[0]), samples.t.size if keep is None else keep
        if k < keep:
            samples.q[k:keep], samples.v[k:keep] = self.state.q, self.state.v
            if samples.a.shape[0]:
                samples.a[k:keep] = self.state.acc
            samples.count[0] = keep

    def trajectory(self, samples: Samples) -> Trajectory:
        """The :class:`Trajectory` of the filled ``samples`` with this run's statistics."""
        return trajectory(self.system, samples, self.stats, self.wall)


def output_times(system, t_end: float, output_interval: float) -> np.ndarray:
    """Sample times every ``output_interval`` from 0, and ``t_end`` last; refused if the
    samples of ``system`` would not fit in memory (:func:`flexwing.limits.samples_problem`)."""
    for name, val in (("t_end", t_end), ("output_interval", output_interval)):
        finite_number(f"simulation.{name}", val, gt=0)
    too_many = samples_problem(t_end / output_interval + 1, system.wing.elements,
                               system.aero.strips if system.aero.active else 0)
    if too_many:
        raise ValueError(too_many)
    t_out = np.arange(int(math.floor(t_end / output_interval + 1e-9)) + 1) * output_interval
    if t_out[-1] < t_end * (1 - 1e-12):
        t_out = np.append(t_out, t_end)
    return t_out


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
    t_out = output_times(system, t_end, output_interval)
    if max_steps is not None and (isinstance(max_steps, bool) or not isinstance(max_steps, int)
                                  or max_steps < 1):
        raise ValueError(f"simulation.max_steps = {max_steps!r}: must be an integer >= 1")
    shape, velocity = (None, None) if initial is None else initial
    run = Run(system, integrator, t_end, shape=shape, velocity=velocity,
              strain_limit=strain_limit, max_steps=max_steps)
    samples = run.samples(t_out)
    for t_stop in np.linspace(0.0, t_end, max(1, chunks) + 1)[1:]:
        run.advance(samples, float(t_stop))
        if progress is not None:
            progress(run.t)
    run.finish(samples)
    return run.trajectory(samples)
