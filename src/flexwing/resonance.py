"""Controlled resonant flapping (CRF): a servo that sets the flapping amplitude and frequency
cycle by cycle from the measured tip response (the paper's Sec. 5).

The strategy the paper proposes: flap at resonance until the wing reaches the desired
amplitude, then lower the input amplitude to replace just what each cycle dissipates. It
needs damping (a ``[damping]`` section): without it the amplitude of a resonant wing grows
without bound and the holding input is zero.

**As a configuration**: ``[flapping] strategy = "CRF"`` with ``target_tip_amplitude`` and the
servo's keys (:meth:`flexwing.config.Config.servo`), run by :func:`flexwing.simulate` and
``flexwing run`` through :func:`controlled_resonance`; the run length is ``flapping.cycles``
or, without it, the whole cycles that end by ``simulation.t_end``. The result is the Dataset
of :func:`flexwing.simulate` with a ``cycle`` dimension; a ``.csv`` export
(:func:`flexwing.save`) holds the time series only, :func:`write_cycles_csv` the per-cycle
table (``flexwing run --out run.csv`` writes both, ``run.cycles.csv`` beside).

**The flapping angle.** ``theta(t) = A(t) sin phi(t)``, ``phi' = omega(t)``; in cycle ``k``
(``phi`` from ``2 pi k`` to ``2 pi (k + 1)``) ``A`` and ``omega`` pass from the previous
cycle's values to the new ones along the quintic ``S(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5``
(zero first and second derivatives at both ends), so ``theta`` is C2 through every update and
the constraint acceleration ``b(t)`` stays bounded. The cycle lasts ``2 pi / mean(omega)``. The
program the integrator sees is the C2 cubic spline (:class:`~flexwing.flapping.Tabulated`,
``knots_per_cycle`` knots a cycle) through this ``theta``, rebuilt after each cycle and
written *in place* into the system's program table (shared with the damping's rigid frame).
Each cycle is integrated to its end exactly (a hard end), so the update only changes the
future; the spline's global coupling moves the past by less than 1e-7 of the amplitude change.

**The servo** (at the end of each cycle ``k``, for cycle ``k + 1``):

* amplitude: the envelope of a lightly damped resonance obeys, cycle to cycle,
  ``h_{k+1} = a h_k + b mean(A)_{k+1}`` with ``a = exp(-2 pi zeta f_n / f)`` (``zeta`` of
  the first bending mode, from the damped modal analysis unless given) and the input gain
  ``b``, first ``(1 - a) |H(f)|`` of the linear response (:func:`linear_tip_response`),
  then measured (``b_k = (h_k - a h_{k-1}) / mean(A)_k``, averaged, at most a factor 2 per
  cycle). The new amplitude is the steady holding amplitude ``(1 - a) target / b`` plus
  ``deadbeat`` (default 0.2: no overshoot in the tests; 0.5 overshoots by 11 %) of the
  correction that would reach the target at the end of the next cycle, limited to
  ``max_change_deg`` per cycle and to ``[0, max_amplitude_deg]``; the first cycle ramps from
  rest by the same rule. ``h`` is the measured tip amplitude, half the peak-to-peak of the
  tip height over the cycle.
* frequency: fixed, or with ``frequency_tracking = "phase"`` a phase-locked loop holding the
  lag of the tip's deflection *relative to the rigid wing* (``-sin theta x_T + cos theta y_T``,
  fundamental over the cycle) behind theta at 90 degrees, which is the natural frequency of
  the (nonlinear) first mode: ``omega <- omega (1 + phase_gain zeta (pi/2 - lag))``, limited to
  ``max_frequency_change`` per cycle and ``frequency_range`` about the start.

:func:`linear_tip_response` is the small-amplitude tip height per radian of theta, from the
damped linearisation of the clamped wing, the reference of the tests.
"""

from __future__ import annotations

import math
import os
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Callable

import numpy as np
import xarray as xr

from . import __version__
from .ancf.banded import band_to_dense
from .config import Config, ConfigError, load_config
from .equations import System
from .flapping import Tabulated
from .forces.damping import frame_velocity
from .integrators import Run
from .integrators._common import Samples
from .modal import damped_modes, damping_matrix, modal_analysis, stiffness_matrix
from .results import build_dataset
from .simulation import run_attributes
from .servo import ResonantServo
from .limits import samples_problem

__all__ = ["LinearResponse", "ResonantServo", "linear_response", "controlled_resonance", "cycles_csv_text", "write_cycles_csv",
           "linear_tip_response",
           "MEAN_POWER_CYCLES"]

#: ``mean_actuator_power`` is the positive actuator work per second over this many last cycles.
MEAN_POWER_CYCLES = 5


# --- theta(t) of a schedule ------------------------------------------------------------------


def _smooth(tau):
    return tau**3 * (10.0 + tau * (-15.0 + 6.0 * tau))


def _smooth_integral(tau):
    return tau**4 * (2.5 + tau * (-3.0 + tau))


class Schedule:
    """Per-cycle amplitudes ``A_k`` [rad] and angular frequencies ``W_k`` [rad/s] reached at
    the end of cycle ``k`` (``A_-1 = 0``, ``W_-1 = W_0``), and the cycle boundaries."""

    def __init__(self, amplitude: float, omega: float):
        self.amps = [float(amplitude)]
        self.omegas = [float(omega)]
        self.starts = [0.0, 2.0 * math.pi / omega]

    def push(self, amplitude: float, omega: float) -> None:
        """Decide the next cycle."""
        w_prev = self.omegas[-1]
        self.amps.append(float(amplitude))
        self.omegas.append(float(omega))
        self.starts.append(self.starts[-1] + 2.0 * math.pi / (0.5 * (w_prev + omega)))

    def _ends(self, j):
        a0 = self.amps[j - 1] if j > 0 else 0.0
        w0 = self.omegas[j - 1] if j > 0 else self.omegas[0]
        return a0, self.amps[j], w0, self.omegas[j]

    def theta_phase(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(theta, phi)`` at times ``t``; after the last decided cycle the last amplitude and
        frequency are held."""
        t = np.asarray(t, dtype=float)
        starts = np.array(self.starts)
        n = len(self.amps)
        theta = np.empty_like(t)
        phi = np.empty_like(t)
        j = np.clip(np.searchsorted(starts, t, side="right") - 1, 0, n - 1)
        inside = t < starts[-1]
        for jj in np.unique(j[inside]):
            m = inside & (j == jj)
            a0, a1, w0, w1 = self._ends(jj)
            period = starts[jj + 1] - starts[jj]
            tau = (t[m] - starts[jj]) / period
            amp = a0 + (a1 - a0) * _smooth(tau)
            ph = 2 * math.pi * jj + period * (w0 * tau + (w1 - w0) * _smooth_integral(tau))
            theta[m], phi[m] = amp * np.sin(ph), ph
        past = ~inside
        ph = 2 * math.pi * n + self.omegas[-1] * (t[past] - starts[-1])
        theta[past], phi[past] = self.amps[-1] * np.sin(ph), ph
        return theta, phi


# --- the linear reference ----------------------------------------------------------------------


@dataclass(frozen=True)
class LinearResponse:
    """The damped linearisation's steady response to ``theta = A sin(2 pi f t)``, per radian
    of ``A`` (complex amplitudes, ``x(t) = Im(X A exp(i w t))``): ``tip`` [m/rad] the tip
    height, ``torque`` [N m/rad] the actuator torque about O, ``dissipation`` [W/rad^2] the
    mean dissipated power per ``A^2``."""

    frequency_hz: np.ndarray
    tip: np.ndarray
    torque: np.ndarray
    dissipation: np.ndarray

    def mean_positive_power(self, amplitude: float) -> np.ndarray:
        """Mean of ``max(torque * theta_dot, 0)`` over a cycle at input ``amplitude`` [rad]."""
        phase = np.linspace(0.0, 2 * math.pi, 4096, endpoint=False)
        out = []
        for f, tq in zip(self.frequency_hz, self.torque):
            w = 2 * math.pi * f
            power = np.imag(tq * np.exp(1j * phase)) * w * np.cos(phase) * amplitude**2
            out.append(np.maximum(power, 0.0).mean())
        return np.array(out)


def linear_response(wing, damping, frequencies_hz) -> LinearResponse:
    """The tip height, actuator torque and dissipation of the damped linearisation at the
    straight wing: ``y_T = R_T theta + u_T`` with the deflection ``u`` relative to the rigid
    wing, ``(K - w^2 M + i w C) u = w^2 M g theta`` (``g`` the nodal velocity of a unit
    rotation about O, which ``K`` and ``C`` annihilate); the torque is the rate of the outer
    wing's angular momentum about O, ``g^T M (g theta'' + u'')`` (a massless inner wing; with
    frame-relative damping too: ``alpha M`` acts on ``u_dot``, and the frame's holding torque
    cancels the damping's share of the joint reaction), the dissipation ``w^2 u^H C u / 2``
    (checked against runs in tests/test_crf_mass_damping.py)."""
    fam = wing.family
    free = fam.free(wing.mesh.coordinates)
    k = stiffness_matrix(wing)[free, free]
    m_full = band_to_dense(wing.mass_band)
    c = damping_matrix(wing, damping)[free, free]
    g = frame_velocity(wing, 0.0, 1.0)
    mg = m_full @ g
    load = mg[free]
    tip_y = fam.tip("y", wing.mesh.coordinates) - free.start  # in the free coordinates
    inertia = float(g @ mg)
    radius = wing.inner_length + wing.outer_length
    freqs = np.atleast_1d(np.asarray(frequencies_hz, dtype=float))
    tip, torque, diss = [], [], []
    for f in freqs:
        w = 2 * math.pi * f
        u = np.linalg.solve(k - w * w * m_full[free, free] + 1j * w * c, w * w * load)
        tip.append(radius + u[tip_y])
        torque.append(-w * w * (inertia + load @ u))
        diss.append(0.5 * w * w * float(np.real(np.conj(u) @ (c @ u))))
    return LinearResponse(freqs, np.array(tip), np.array(torque), np.array(diss))


def linear_tip_response(wing, damping, frequencies_hz) -> np.ndarray:
    """Complex tip height per radian of theta, ``y_T = H(f) theta`` (:func:`linear_response`),
    the reference of the tests."""
    return linear_response(wing, damping, frequencies_hz).tip


# --- the run -----------------------------------------------------------------------------------


def _extremum(t, x, k):
    """Value of a 3-point parabola through the sample ``k`` and its neighbours."""
    if 0 < k < x.size - 1:
        y0, y1, y2 = x[k - 1], x[k], x[k + 1]
        den = y0 - 2 * y1 + y2
        if den != 0.0:
            s = 0.5 * (y0 - y2) / den
            if abs(s) <= 1.0:
                return y1 - 0.25 * (y0 - y2) * s
    return x[k]


def _run_length(config: Config, cycles, t_end):
    """``(cycles, t_end)``: a number of cycles, or None and the time by which they end."""
    if cycles is None and config.flapping.strategy == "CRF":
        cycles = config.flapping.cycles
    if cycles is not None:
        if isinstance(cycles, bool) or not isinstance(cycles, int) or cycles < 2:
            raise ValueError(f"cycles = {cycles!r}: must be an integer >= 2")
        return cycles, None
    t_end = config.simulation.t_end if t_end is None else t_end
    if t_end is None:
        raise ConfigError("controlled resonant flapping needs a run length: flapping.cycles "
                          "(cycles) or simulation.t_end (the whole cycles that end by it)")
    return None, float(t_end)


class ServoLoop:
    """The CRF servo's decisions at each cycle's end (see the module docstring): the schedule
    of amplitudes and frequencies, the envelope model's measured input gain and the measured
    rows of each cycle ``(start, end, amplitude_deg, frequency_hz, tip_amplitude,
    phase_lag_deg)``. ``gain`` is the input gain's first estimate and ``a_env`` the envelope's
    factor per cycle at the start's angular frequency ``w0``; ``[lo, hi]`` is the range that
    phase tracking may use."""

    def __init__(self, servo: ResonantServo, zeta: float, f1: float, gain: float,
                 a_env: float, w0: float, lo: float, hi: float):
        self.servo, self.zeta, self.f1, self.gain = servo, zeta, f1, gain
        self.lo, self.hi = lo, hi
        self.change = math.radians(servo.change_deg)
        self.a_max = math.radians(servo.max_amplitude_deg)
        target = servo.target_tip_amplitude
        hold = (1 - a_env) * target / gain
        first = hold + servo.deadbeat * (2 * target / gain - hold)  # from rest
        self.schedule = Schedule(min(first, self.change, self.a_max), w0)
        self.rows: list[tuple] = []
        self.h_prev = 0.0

    def at_cycle_end(self, k: int, ts: np.ndarray, x: np.ndarray, y: np.ndarray
                     ) -> tuple[float, float]:
        """Measure cycle ``k`` from its tip samples ``(ts, x, y)`` and decide the next
        cycle's ``(amplitude, omega)``."""
        servo, schedule, zeta = self.servo, self.schedule, self.zeta
        t0, t1 = schedule.starts[k], schedule.starts[k + 1]
        th, ph = schedule.theta_phase(ts)
        h = 0.5 * (_extremum(ts, y, int(np.argmax(y))) - _extremum(ts, y, int(np.argmin(y))))
        d = -np.sin(th) * x + np.cos(th) * y
        body = slice(0, -1) if ts.size > 2 else slice(None)
        c1 = float(np.sum(d[body] * np.sin(ph[body])))
        c2 = float(np.sum(d[body] * np.cos(ph[body])))
        lag = math.atan2(-c2, c1) % (2 * math.pi)
        w_cycle = 2 * math.pi / (t1 - t0)
        # amplitude: envelope model h_k = a h_{k-1} + b mean(A)_k
        a_k = schedule.amps[k]
        mean_a = 0.5 * ((schedule.amps[k - 1] if k > 0 else 0.0) + a_k)
        a_env = math.exp(-2 * math.pi * zeta * (2 * math.pi * self.f1) / w_cycle)
        if mean_a > 0 and k > 0:  # the first cycle starts from rest: not an envelope yet
            b_k = (h - a_env * self.h_prev) / mean_a
            self.gain = 0.5 * (self.gain + min(max(b_k, 0.5 * self.gain), 2.0 * self.gain))
        target = servo.target_tip_amplitude
        hold = (1 - a_env) * target / self.gain
        dead = 2 * (target - a_env * h) / self.gain - a_k
        new_a = hold + servo.deadbeat * (dead - hold)
        new_a = min(max(new_a, 0.0, a_k - self.change), self.a_max, a_k + self.change)
        # frequency: hold the deflection's lag at 90 degrees
        new_w = schedule.omegas[k]
        if servo.frequency_tracking == "phase" and k > 0:
            lag_err = math.pi / 2 - (lag if lag < 1.5 * math.pi else lag - 2 * math.pi)
            rel = max(-servo.max_frequency_change,
                      min(servo.max_frequency_change, servo.phase_gain * zeta * lag_err))
            new_w = min(max(new_w * (1 + rel), self.lo), self.hi)
        self.rows.append((t0, t1, math.degrees(a_k), w_cycle / (2 * math.pi), h,
                          math.degrees(lag)))
        self.h_prev = h
        return new_a, new_w


def controlled_resonance(config: Config | str | Path, servo: ResonantServo | None = None,
                         cycles: int | None = None, *,
                         overrides: list[str] | dict | None = None,
                         samples_per_cycle: int | None = None, knots_per_cycle: int = 128,
                         progress: Callable[[float, float], None] | None = None
                         ) -> xr.Dataset:
    """Run ``config`` (a preset, TOML path or :class:`~flexwing.config.Config`: its wing,
    damping, formulation, integrator and gravity; the start frequency from ``[flapping]``)
    under the CRF ``servo`` for ``cycles`` flapping cycles.

    ``servo`` None: the config's own (``flapping.strategy = "CRF"``, :meth:`Config.servo`).
    ``cycles`` None: ``flapping.cycles``, else the whole cycles that end by
    ``simulation.t_end``. Samples every ``simulation.output_interval`` unless
    ``samples_per_cycle`` is given (per cycle of the start frequency). ``progress(t, t_end)``
    is called after each cycle.

    Returns the result Dataset of :func:`flexwing.simulate` plus a ``cycle`` dimension:
    ``cycle_start``, ``cycle_end`` [s], ``input_amplitude_deg`` (reached at the cycle's end),
    ``frequency_hz`` (the cycle's mean), ``tip_amplitude`` [m], ``phase_lag_deg`` (of the tip's
    deflection behind theta), ``positive_work``, ``actuator_work_cycle`` and
    ``dissipated_energy_cycle`` [J], ``peak_torque`` [N m] (largest ``|joint_torque|``). Its
    attrs add ``final_tip_amplitude``, ``final_input_amplitude_deg`` and
    ``mean_actuator_power`` (positive work per second over the last :data:`MEAN_POWER_CYCLES`
    cycles).
    """
    if not isinstance(config, Config) or overrides:
        config = load_config(config if not isinstance(config, Config) else config.model_dump(),
                             overrides)
    if servo is None:
        servo = config.servo()
    cycles, t_stop = _run_length(config, cycles, None)
    s = config.simulation
    aero = getattr(config, "aero", None)
    if aero is not None and aero.model != "none":
        raise ConfigError(f"aero.model = {aero.model!r}: not with flapping.strategy = 'CRF' "
                          "yet (the servo's system is built without aerodynamic loads); "
                          "allowed: 'none'")
    if s.initial_state != "straight":
        raise ConfigError(f"simulation.initial_state = {s.initial_state!r}: controlled resonant "
                          "flapping starts from the straight wing at rest; allowed: 'straight'")
    t_start = time.perf_counter()
    wing = config.wing_model()
    modes = modal_analysis(wing)
    f1 = float(modes.bending(1)[0])
    damping = config.damping_model(modes)
    if not damping.active:
        raise ConfigError("controlled resonant flapping needs damping (a [damping] section): "
                          "without it the resonant amplitude grows without bound")
    zeta = servo.damping_ratio
    if zeta is None:
        zeta = float(damped_modes(wing, damping, modes).bending(1)[1][0])
    f0 = config.flapping_frequency(f1)
    w0 = 2 * math.pi * f0
    tracking = servo.frequency_tracking == "phase"
    lo = w0 * (1 - servo.frequency_range) if tracking else w0
    hi = w0 * (1 + servo.frequency_range) if tracking else w0
    if t_stop is not None and t_stop * hi / (2 * math.pi) < 2:
        raise ConfigError(f"simulation.t_end = {t_stop:g} s holds fewer than 2 flapping cycles "
                          f"of {1 / f0:.4g} s: give a longer t_end or flapping.cycles")
    t_max = (cycles + 2) * 2 * math.pi / lo if t_stop is None else t_stop + 2 * 2 * math.pi / lo
    step = 1.0 / (f0 * knots_per_cycle)
    # the envelope model's input gain, first from the linear response (then measured)
    a_env = math.exp(-2 * math.pi * zeta * f1 / f0)
    gain = (1 - a_env) * abs(linear_tip_response(wing, damping, [f0])[0])
    loop = ServoLoop(servo, zeta, f1, gain, a_env, w0, lo, hi)
    grid = np.arange(int(math.ceil(t_max / step)) + 1) * step
    program = Tabulated(0.0, step, loop.schedule.theta_phase(grid)[0])
    system = System(wing, program, s.formulation, s.baumgarte_alpha, s.baumgarte_beta,
                    config.gravity_field(), damping)
    integ = config.integrator()
    run = Run(system, integ, t_max, strain_limit=s.strain_limit, max_steps=s.max_steps,
              name="the controlled run")
    dt_out = s.output_interval if samples_per_cycle is None else 1.0 / (f0 * samples_per_cycle)
    too_many = samples_problem(t_max / dt_out + 1, wing.elements)  # CRF has no air
    if too_many:
        raise ConfigError(too_many)
    t_out = np.arange(int(math.floor(t_max / dt_out)) + 1) * dt_out
    samples = run.samples(t_out)  # no acceleration rows: CRF has no air
    fam = wing.family
    off = 0 if system.lagrange else fam.node_size  # the integrated coordinates' offset
    n = wing.mesh.coordinates
    tip = (fam.tip("x", n) - off, fam.tip("y", n) - off)
    factors = system.data.joint.factors
    nominal_end = t_stop if t_stop is not None else cycles / f0
    schedule = loop.schedule
    for k in range(cycles if cycles is not None else 1 << 62):
        t0, t1 = schedule.starts[k], schedule.starts[k + 1]
        run.advance(samples, t1, end=t1, where=f" (cycle {k})")  # a hard end at the cycle's
        sel = np.flatnonzero((t_out >= t0 - 1e-12) & (t_out <= t1 + 1e-12))
        new_a, new_w = loop.at_cycle_end(k, t_out[sel], samples.q[sel, tip[0]],
                                         samples.q[sel, tip[1]])
        if progress is not None:
            progress(t1, max(nominal_end, t1))
        if cycles is not None:
            more = k + 1 < cycles
        else:  # the next cycle must end by t_end
            w_mean = 0.5 * (schedule.omegas[k] + new_w)
            more = t1 + 2 * math.pi / w_mean <= t_stop * (1 + 1e-12)
        if not more:
            break
        schedule.push(new_a, new_w)
        # the future only: this cycle has been integrated
        factors[:] = Tabulated(0.0, step, schedule.theta_phase(grid)[0]).table()[0]
    rows = loop.rows
    n_cycles = len(rows)
    t_end = schedule.starts[n_cycles]
    if progress is not None:  # the bar ends where the run does (before the nominal end)
        progress(t_end, t_end)
    keep = int(np.searchsorted(t_out, t_end * (1 + 1e-12), side="right"))
    run.finish(samples, keep)  # the last sample on t_end
    cut = Samples(t_out[:keep], samples.q[:keep], samples.v[:keep], samples.a[:keep],
                  samples.count)
    traj = run.trajectory(cut)
    attrs = run_attributes(
        config, system, modes, integ, traj,
        title=f"flexwing controlled resonant flapping of {config.name}",
        strategy="CRF",
        flapping_frequency_hz=rows[-1][3],  # the last cycle's
        flapping_amplitude_rad=math.radians(rows[-1][2]),
        ramp_end=t1 if n_cycles == 1 else schedule.starts[1],  # the first cycle starts at 0
        flapping_stops=1e300,
        t_end=t_end,
        cycles=n_cycles,
        **{f"servo_{k}": (v if v is not None else "") for k, v in asdict(servo).items()},
        servo_envelope_damping_ratio=zeta,
    )
    ds = build_dataset(system, traj, attrs=attrs)
    ds = _with_cycles(ds, np.array(rows), time.perf_counter() - t_start)
    ds.attrs["warnings"] = ""
    return ds


def _with_cycles(ds: xr.Dataset, rows: np.ndarray, total: float) -> xr.Dataset:
    t = ds.time.values
    power = ds.joint_power.values
    pos = np.concatenate([[0.0], np.cumsum(0.5 * (np.maximum(power[1:], 0)
                                                  + np.maximum(power[:-1], 0)) * np.diff(t))])
    ends = np.concatenate([rows[:, 0], rows[-1:, 1]])

    def per_cycle(cumulative):
        return np.diff(np.interp(ends, t, cumulative))

    torque = np.abs(ds.joint_torque.values)
    which = np.clip(np.searchsorted(ends, t, side="right") - 1, 0, rows.shape[0] - 1)
    peak = np.zeros(rows.shape[0])
    np.maximum.at(peak, which, torque)
    c = ("cycle",)
    ds = ds.assign_coords(cycle=("cycle", np.arange(rows.shape[0])))
    ds = ds.assign({
        "cycle_start": (c, rows[:, 0], {"units": "s"}),
        "cycle_end": (c, rows[:, 1], {"units": "s"}),
        "input_amplitude_deg": (c, rows[:, 2], {"units": "deg", "long_name": "flapping amplitude reached at the end of the cycle"}),
        "frequency_hz": (c, rows[:, 3], {"units": "Hz", "long_name": "the cycle's mean flapping frequency"}),
        "tip_amplitude": (c, rows[:, 4], {"units": "m", "long_name": "half the peak-to-peak of the tip height over the cycle"}),
        "phase_lag_deg": (c, rows[:, 5], {"units": "deg", "long_name": "lag of the tip's deflection relative to the rigid wing behind theta (fundamental)"}),
        "positive_work": (c, per_cycle(pos), {"units": "J", "long_name": "positive actuator work over the cycle"}),
        "actuator_work_cycle": (c, per_cycle(ds.actuator_work.values), {"units": "J", "long_name": "net actuator work over the cycle"}),
        "dissipated_energy_cycle": (c, per_cycle(ds.dissipated_energy.values), {"units": "J", "long_name": "energy dissipated over the cycle"}),
        "peak_torque": (c, peak, {"units": "N m", "long_name": "largest |actuator torque| over the cycle (samples)"}),
    })
    last = slice(max(0, rows.shape[0] - MEAN_POWER_CYCLES), None)
    duration = float(rows[last, 1][-1] - rows[last, 0][0])
    ds.attrs.update({
        "final_tip_amplitude": float(rows[-1, 4]),
        "final_input_amplitude_deg": float(rows[-1, 2]),
        "mean_actuator_power": float(ds.positive_work.values[last].sum() / duration),
        "mean_actuator_power_cycles": int(rows[last].shape[0]),
        "total_seconds": total,
    })
    return ds


#: The per-cycle variables, in the order of the ``.cycles.csv`` columns.
CYCLE_VARIABLES = ("cycle_start", "cycle_end", "input_amplitude_deg", "frequency_hz",
                   "tip_amplitude", "phase_lag_deg", "positive_work", "actuator_work_cycle",
                   "dissipated_energy_cycle", "peak_torque")


def cycles_csv_text(ds: xr.Dataset) -> str:
    """The per-cycle table of a CRF result as CSV (``#`` comments, then a header with units,
    then one row per cycle): what a ``.csv`` export of the time series leaves out."""
    if "cycle" not in ds.dims:
        raise ValueError("a per-cycle table needs a controlled resonant flapping result "
                         "(a cycle dimension); this Dataset has none")
    names = ["cycle"] + [f"{v} [{ds[v].attrs['units']}]" for v in CYCLE_VARIABLES]
    cols = [ds.cycle.values.astype(float)] + [np.asarray(ds[v].values, float)
                                              for v in CYCLE_VARIABLES]
    head = [f"# flexwing {ds.attrs.get('flexwing_version', __version__)} controlled resonant "
            f"flapping of {ds.attrs.get('model', 'an unnamed model')}: one row per cycle",
            "# " + "; ".join(f"{v}: {ds[v].attrs.get('long_name', v)}" for v in CYCLE_VARIABLES
                             if "long_name" in ds[v].attrs)]
    body = [",".join([str(int(r[0]))] + [repr(x) for x in r[1:]])
            for r in np.column_stack(cols).tolist()]
    return "\n".join(head + [",".join(names)] + body) + "\n"


def cycles_csv_path(path: str | Path) -> Path:
    """Where the per-cycle table of a ``.csv`` export goes: ``run.csv`` -> ``run.cycles.csv``."""
    path = Path(path)
    return path.with_name(path.stem + ".cycles.csv")


def write_cycles_csv(ds: xr.Dataset, path: str | Path) -> Path:
    """Write :func:`cycles_csv_text` beside a ``.csv`` export ``path`` (at
    :func:`cycles_csv_path`), atomically; returns where."""
    target = cycles_csv_path(path)
    text = cycles_csv_text(ds)
    tmp = target.with_name(f".{target.name}.{os.getpid()}.tmp")
    try:
        tmp.write_text(text)
        os.replace(tmp, target)
    finally:
        tmp.unlink(missing_ok=True)
    return target
