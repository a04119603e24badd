"""The steady state of a point: the runner of damped resonance curves.

:class:`SteadyState` (``flexwing sweep --steady-state``) runs each point of a sweep until its tip
amplitude is steady: :func:`run_steady` integrates a prepared HF or SHF point cycle by cycle
after its ramp, measuring each cycle (:func:`half_peak_to_peak` of the tip height, and the
complex amplitude of its fundamental) until the transient left (:func:`transient_left`) and the
spread of the amplitudes are within the tolerance. A sweep of such points stores
:data:`STEADY`: damped resonance curves. :func:`flexwing.sweep.run_point` runs it, and
:mod:`flexwing.sweep` re-exports these names.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .config import ConfigError
from .validation import is_finite_number

@dataclass(frozen=True)
class SteadyState:
    """Run each point to its steady state (``flexwing sweep --steady-state``).

    After the ramp the point is measured one flapping cycle at a time, as the integration
    goes on. Per cycle ``k``: the tip amplitude ``h_k``, half the peak-to-peak of the tip
    height, and the complex amplitude ``c_k`` of its fundamental (at f_F). A decaying
    transient makes ``c_k`` a geometric sequence, ``d_k = c_k - c_{k-1}`` with
    ``d_{k+1} = z d_k`` (``|z| < 1``, the transient's decay and turn per cycle), so the
    transient left in ``c_k`` is ``|d_k z / (1 - z)|`` (``z`` fitted over the last differences,
    :func:`transient_left`), whatever the beat between the wing's and the flapping frequencies
    (the spread of ``h_k`` alone vanishes at the turns of a beat). The point is steady once,
    for each of its ``cycles`` last cycles, that estimate is at most ``tolerance * |c_k|`` and
    the ``h_k`` spread by at most ``tolerance`` of their largest; it stops there, or after
    ``max_cycles`` cycles, flagged ``steady = false``.
    """

    tolerance: float = 1e-3
    cycles: int = 5
    max_cycles: int = 1000

    def __post_init__(self):
        t, c, m = self.tolerance, self.cycles, self.max_cycles
        if not is_finite_number(t) or not 0 < t < 1:
            raise ConfigError(f"--steady-tolerance = {t!r}: must be a number > 0 and < 1 "
                              "(the relative transient left and amplitude spread, e.g. 1e-3)")
        if isinstance(c, bool) or not isinstance(c, int) or c < 2:
            raise ConfigError(f"--steady-cycles = {c!r}: must be an integer >= 2")
        if isinstance(m, bool) or not isinstance(m, int) or not c <= m <= 1_000_000:
            raise ConfigError(f"--max-cycles = {m!r}: must be an integer >= --steady-cycles "
                              f"({c}) and <= 1000000")

    def as_dict(self) -> dict:
        return {"tolerance": float(self.tolerance), "cycles": self.cycles,
                "max_cycles": self.max_cycles}


#: Strategies a steady state is defined for (a periodic theta after the ramp).
STEADY_STRATEGIES = ("HF", "SHF")

#: Per-point numbers of a steady-state sweep: name -> (units, description).
STEADY: dict[str, tuple[str, str]] = {
    "steady_tip_amplitude": ("m", "half the peak-to-peak tip height over the steady window "
                                  "(the last steady-cycles cycles)"),
    "settling_time": ("s", "start of the steady window: from then on the tip amplitude stays "
                           "within the tolerance (nan if never steady)"),
    "steady_cycles": ("1", "flapping cycles simulated after the ramp"),
}


@dataclass(frozen=True)
class SteadyRun:
    """A point run to its steady state: the Dataset of the steady window (its last cycles),
    the per-cycle tip amplitudes after the ramp and what was detected."""

    window: Any
    amplitudes: np.ndarray
    steady_tip_amplitude: float
    steady: bool
    settling_time: float
    cycles: int
    t_end: float


def _peak(y: np.ndarray, k: int) -> float:
    """The extremum of the parabola through sample ``k`` and its neighbours."""
    if 0 < k < y.size - 1:
        den = y[k - 1] - 2 * y[k] + y[k + 1]
        if den != 0.0:
            s = 0.5 * (y[k - 1] - y[k + 1]) / den
            if abs(s) <= 1.0:
                return float(y[k] - 0.25 * (y[k - 1] - y[k + 1]) * s)
    return float(y[k])


def half_peak_to_peak(y: np.ndarray) -> float:
    """Half the peak-to-peak of samples ``y``, each extremum refined by a parabola."""
    return 0.5 * (_peak(y, int(np.argmax(y))) - _peak(y, int(np.argmin(y))))


def transient_left(phasors: list[complex], pairs: int = 4) -> float:
    """The transient left in the last of the per-cycle complex amplitudes ``phasors``, from
    their geometric convergence (see :class:`SteadyState`): ``|d z / (1 - z)|`` for the last
    difference ``d``, with the ratio ``z`` of consecutive differences fitted by least squares
    over the last ``pairs`` pairs (exact for a geometric sequence; for integrator noise, whose
    differences are anticorrelated, ``z`` is near -1/2 and the estimate near the noise's
    size). ``inf`` before three cycles or while the differences do not shrink."""
    if len(phasors) < 3:
        return math.inf
    d = np.diff(np.asarray(phasors[-(pairs + 2):], dtype=complex))
    den = float(np.sum(np.abs(d[:-1]) ** 2))
    if den == 0.0:
        return abs(d[-1]) if d[-1] == 0 else math.inf
    z = complex(np.sum(d[1:] * np.conj(d[:-1])) / den)
    return abs(d[-1] * z / (1 - z)) if abs(z) < 1 else math.inf


def run_steady(prepared, steady: SteadyState, samples_per_cycle: int = 64) -> SteadyRun:
    """Integrate a prepared HF or SHF point (:func:`flexwing.simulation.prepare`) cycle by cycle
    after its ramp until its tip amplitude is steady (:class:`SteadyState`).

    Each cycle is sampled at ``max(samples_per_cycle, period / output_interval)`` points and
    ends on a sample; the steps run on through the cycles' ends (the run is the one a single
    integration would give). Raises :class:`flexwing.SimulationError` if the run diverges.
    """
    from .integrators import Run
    from .integrators._common import Samples
    from .integrators.run import new_samples
    from .results import build_dataset
    from .simulation import run_attributes

    cfg, system = prepared.config, prepared.system
    fp, s = cfg.flapping, cfg.simulation
    if fp.strategy not in STEADY_STRATEGIES:
        raise ConfigError(f"--steady-state: flapping.strategy = {fp.strategy!r} has no steady "
                          f"state; allowed: {', '.join(STEADY_STRATEGIES)}")
    period = 1.0 / cfg.flapping_frequency(prepared.f1)
    t0 = max(fp.ramp_end, 0.0) if fp.strategy == "SHF" else 0.0
    per = max(int(samples_per_cycle), int(math.ceil(period / s.output_interval - 1e-9)))
    integ = cfg.integrator()
    t_max = t0 + steady.max_cycles * period
    run = Run(system, integ, t_max, shape=prepared.initial_shape, strain_limit=s.strain_limit,
              max_steps=s.max_steps)
    state = run.state
    q = state.q
    fam = system.wing.family
    off = 0 if system.lagrange else fam.node_size  # the integrated coordinates' offset
    iy = fam.tip("y", system.wing.mesh.coordinates) - off  # the tip's height in q

    # One sample grid, t0 + j period / per, filled by the integrator's dense output into a
    # buffer of a few cycles that rolls on (steps are never shortened at a cycle's end: a
    # hard end every cycle would kick the first mode once a cycle, and at f_F = 1.5 f_1 that
    # kick builds a numerical beat that never decays).
    room = 8 * per + 1
    buf = new_samples(system, np.empty(0), q.size)
    j_buf = 0  # global index of the buffer's first sample

    def roll(j0: int) -> None:
        """A new buffer from global sample j0 on, holding the filled samples from j0."""
        nonlocal buf, j_buf
        t = t0 + (j0 + np.arange(room)) * (period / per)
        new = new_samples(system, t, q.size)
        keep = max(0, j_buf + int(buf.count[0]) - j0)
        if keep:
            new.q[:keep] = buf.q[j0 - j_buf:j0 - j_buf + keep]
            new.v[:keep] = buf.v[j0 - j_buf:j0 - j_buf + keep]
            if new.a.shape[0]:
                new.a[:keep] = buf.a[j0 - j_buf:j0 - j_buf + keep]
        new.count[0] = keep
        buf, j_buf = new, j0

    window: list = []  # (t, q, v) of the last steady.cycles cycles, each with both ends
    amplitudes: list[float] = []
    phasors: list[complex] = []
    settled: list[bool] = []
    kernel = np.exp(-2j * math.pi * np.arange(per) / per) * (2.0 / per)
    done = False
    k = 0  # the next cycle to measure
    while k < steady.max_cycles and not done:
        if j_buf + room - (k * per) < 3 * per or not buf.t.size:
            roll(k * per)
        run.advance(buf, t0 + (k + 1) * period)  # a soft stop: past the cycle's end
        filled = j_buf + int(buf.count[0])
        j_max = steady.max_cycles * per  # the sample on t_max
        if filled == j_max and state.clock[0] >= t_max * (1 - 1e-12):
            buf.q[j_max - j_buf], buf.v[j_max - j_buf] = state.q, state.v
            if buf.a.shape[0]:
                buf.a[j_max - j_buf] = state.acc
            filled += 1
        elif filled == j_buf + room and state.clock[0] > buf.t[-1]:
            raise RuntimeError("a step of the integrator spanned more than a few flapping "
                               "cycles; lower simulation.output_interval or the tolerances")
        while k < steady.max_cycles and (k + 1) * per < filled:
            lo = k * per - j_buf
            cycle = (buf.t[lo:lo + per + 1].copy(), buf.q[lo:lo + per + 1].copy(),
                     buf.v[lo:lo + per + 1].copy(), buf.a[lo:lo + per + 1].copy())
            y = cycle[1][:, iy]
            amplitudes.append(half_peak_to_peak(y))
            phasors.append(complex(np.dot(kernel, y[:-1])))  # periodic trapezoid rule
            size = abs(phasors[-1])
            settled.append(transient_left(phasors) <= steady.tolerance * size)
            window = (window + [cycle])[-steady.cycles:]
            last = amplitudes[-steady.cycles:]
            k += 1
            if (len(last) == steady.cycles and all(settled[-steady.cycles:])
                    and max(last) - min(last) <= steady.tolerance * max(last)):
                done = True
                break
    cycles = len(amplitudes)
    t_end = t0 + cycles * period
    # the steady window as one trajectory (each cycle's first sample is the previous one's last)
    ts, qs, vs, accs = (np.concatenate([window[0][i]] + [c[i][1:] for c in window[1:]])
                        for i in range(4))
    joined = Samples(ts, qs, vs, accs, np.array([ts.size], dtype=np.int64))
    traj = run.trajectory(joined)
    attrs = run_attributes(cfg, system, prepared.modes, integ, traj,
                           flapping_frequency_hz=1.0 / period, ramp_end=float(ts[0]),
                           flapping_stops=1e300, t_end=t_end)
    ds = build_dataset(system, traj, attrs=attrs)
    amplitude = half_peak_to_peak(qs[:, iy])
    return SteadyRun(ds, np.array(amplitudes), amplitude, done,
                     float(ts[0]) if done else math.nan, cycles, t_end)
