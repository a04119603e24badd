"""What the compiled step loops share: their records, the status codes, the step-size
controller, the acceptance of a step and the dense output.

Contract of every step loop (:mod:`._explicit`, :mod:`._sdirk`, :mod:`._radau`): it
integrates ``Mt q_ddot = F(t, q, q_dot)`` (:mod:`flexwing.equations`) from
``state.clock[0]`` and returns after the first step that reaches ``t_stop`` (a soft stop, for
progress reports: steps are never shortened for it, so chunking does not change the result);
only the last step is shortened to land on ``limits.t_end``. Output times
``samples.t[samples.count[0]:]`` that fall inside a completed step are filled by quintic
Hermite interpolation on ``(q, v, acc)`` at both ends of the step (and, where ``samples.a``
has rows, the accelerations, from the same polynomial). The loop returns a status:
``OK``, or the reason the run stopped (the time is ``state.clock[0]``).
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np
from numba import njit

#: The state of a run, created at its start and passed to each call (nothing is kept on the
#: integrator object): ``q, v, acc`` at ``clock = [t, h]`` (time, next step size), the
#: statistics (indexed by the constants below) and the method's own ``memory`` (radau5: the
#: last step, its Newton cap and collocation polynomial; empty for the others).
StepState = namedtuple("StepState", ["q", "v", "acc", "clock", "stats", "memory"])
#: Output buffers: times ``t``, samples ``q``, ``v``, the accelerations ``a`` (no rows: not
#: wanted) and ``count`` (one int: samples filled).
Samples = namedtuple("Samples", ["t", "q", "v", "a", "count"])
#: What a run may do: end time, tolerances, step bounds, the divergence strain, and the most
#: step attempts (accepted and rejected, over the whole run).
Limits = namedtuple("Limits", ["t_end", "rtol", "atol", "h_min", "h_max", "strain_limit",
                               "max_steps"])
#: Step-size controller: ``h_new = h * clip(safety * err^-exponent, min_factor, max_factor)``;
#: a step whose Newton iteration fails is multiplied by ``newton_failure_factor``, and (radau5)
#: the following steps are capped at that size, the cap growing by ``cap_growth`` per step.
Controller = namedtuple("Controller", ["safety", "min_factor", "max_factor", "exponent",
                                       "newton_failure_factor", "cap_growth"])

#: unit round-off of float64
EPS = 2.220446049250313e-16

# statistics, by name
STEPS = 0
REJECTED = 1
FORCE_EVALUATIONS = 2
TANGENTS = 3
FACTORISATIONS = 4
NEWTON_ITERATIONS = 5
STATS_FIELDS = ("steps", "rejected", "force_evaluations", "tangents", "factorisations",
                "newton_iterations")

# status codes
OK = 0
NONFINITE = 1
STEP_UNDERFLOW = 2
NEWTON_FAILURE = 3
STRAIN_LIMIT = 4
MAX_STEPS = 5

STATUS_TEXT = {
    NONFINITE: "the state became NaN or infinite",
    STEP_UNDERFLOW: "the step size fell below its minimum",
    NEWTON_FAILURE: "Newton's iteration failed to converge even at the minimum step",
    STRAIN_LIMIT: "an element's axial strain exceeded the strain limit",
    MAX_STEPS: "the step limit (simulation.max_steps) was reached",
}


@njit(cache=True)
def step_factor(ctrl, err):
    """The controller's factor for the next step after an error norm ``err``."""
    if err == 0.0:
        return ctrl.max_factor
    return min(ctrl.max_factor, max(ctrl.min_factor, ctrl.safety * err ** (-ctrl.exponent)))


@njit(cache=True)
def running(clock, t_stop):
    """True while the loop (at ``clock[0]``) has not reached ``t_stop``."""
    return clock[0] < t_stop * (1.0 - 1e-15) - 1e-300


@njit(cache=True)
def out_of_steps(stats, max_steps):
    """True once the step attempts (accepted and rejected) reach ``max_steps``."""
    return stats[STEPS] + stats[REJECTED] >= max_steps


@njit(cache=True)
def clip_step(t, h, t_end):
    """``(h, last)``: the step shortened to land exactly on ``t_end`` when it would pass it."""
    if t + h >= t_end:
        return t_end - t, True
    return h, False


@njit(cache=True)
def stage_point(tab_a, i, dq, dv, q, v, h, yq, yv):
    """``yq = q + h sum_j a_ij dq_j``, ``yv = v + h sum_j a_ij dv_j`` over the earlier stages
    ``j < i`` (explicit RK: ``dq, dv`` the stage slopes; SDIRK: the stage velocities and
    accelerations)."""
    for m in range(q.shape[0]):
        sq = 0.0
        sv = 0.0
        for j in range(i):
            aij = tab_a[i, j]
            if aij != 0.0:
                sq += aij * dq[j, m]
                sv += aij * dv[j, m]
        yq[m] = q[m] + h * sq
        yv[m] = v[m] + h * sv


@njit(cache=True)
def velocity_floor(shift, newton_tol):
    """The smallest velocity scale of Newton's test, per unit of ``|q_i|``:
    ``10 uround shift / newton_tol``, with ``shift`` the largest ``1 / h`` factor between a
    position and a velocity of the iteration (radau5: ``mu_r / h``, the stage velocities being
    ``Zv = A^-1 Zq / h - v``; SDIRK: ``1 / (h gamma)``, ``Q_i = q_hat + h gamma V_i``).

    Hairer's ``FNEWT >= 10 uround / rtol`` keeps Newton's tolerance above the round-off of
    each component, ``uround |y_i|``. That holds for the positions, but a velocity of the
    iteration is a difference of positions divided by the step, so its increments stall at
    ``~ shift ulp(q)``, not at ``ulp(v)``; with ``atol = rtol / 100`` and ``|v| ~ 0`` in the
    stiff coordinates the test asked for less than that below rtol ~1e-7. On Model 1 (exact
    model, rtol 5e-8, 0.5 s) the velocity increments of the slopes stalled at 0.005-0.05 of
    their scale with a tolerance of 2.2e-4, all position increments below 1e-9 of theirs:
    2737 Newton failures, the step driven from ~2 ms to ~4 us (98302 steps; error estimates of
    the accepted steps 1e-10). The floor ``10 uround shift |q_i| / newton_tol`` is Hairer's
    bound applied to the rounded quantity; it is far below ``atol + rtol |v_i|`` at the
    engineering tolerances, where the test is unchanged.
    """
    return 10.0 * EPS * shift / newton_tol


@njit(cache=True)
def finite(x):
    for i in range(x.shape[0]):
        if not np.isfinite(x[i]):
            return False
    return True


@njit(cache=True)
def error_norm(eq, ev, q0, v0, q1, v1, rtol, atol):
    """RMS of the error ``(eq, ev)`` scaled by ``atol + rtol max(|y0|, |y1|)``."""
    s = 0.0
    n = q0.shape[0]
    for i in range(n):
        sq = atol + rtol * max(abs(q0[i]), abs(q1[i]))
        sv = atol + rtol * max(abs(v0[i]), abs(v1[i]))
        s += (eq[i] / sq) ** 2 + (ev[i] / sv) ** 2
    return np.sqrt(s / (2 * n))


@njit(cache=True)
def hermite_output(t0, h, q0, v0, a0, q1, v1, a1, samples, t_end):
    """Fill the samples that fall in ``[t0, t0 + h]`` by quintic Hermite interpolation: ``q``,
    its derivative ``v`` and, if ``samples.a`` has rows, its second derivative ``a`` (an
    acceleration of the integrated motion, O(h^4), not one of the equations at the
    interpolated state, which a stiff wing's elastic force would magnify the interpolation
    error of)."""
    ts = samples.t
    out_q = samples.q
    out_v = samples.v
    out_a = samples.a
    want_a = out_a.shape[0] > 0
    k = samples.count[0]
    n_out = ts.shape[0]
    t1 = t0 + h
    while k < n_out and ts[k] <= t1 + 1e-12 * abs(t1) and ts[k] <= t_end * (1.0 + 1e-12):
        s = (ts[k] - t0) / h
        if s > 1.0:
            s = 1.0
        s2 = s * s
        s3 = s2 * s
        s4 = s3 * s
        s5 = s4 * s
        h0 = 1.0 - 10.0 * s3 + 15.0 * s4 - 6.0 * s5
        h1 = s - 6.0 * s3 + 8.0 * s4 - 3.0 * s5
        h2 = 0.5 * s2 - 1.5 * s3 + 1.5 * s4 - 0.5 * s5
        h3 = 10.0 * s3 - 15.0 * s4 + 6.0 * s5
        h4 = -4.0 * s3 + 7.0 * s4 - 3.0 * s5
        h5 = 0.5 * s3 - s4 + 0.5 * s5
        d0 = -30.0 * s2 + 60.0 * s3 - 30.0 * s4
        d1 = 1.0 - 18.0 * s2 + 32.0 * s3 - 15.0 * s4
        d2 = s - 4.5 * s2 + 6.0 * s3 - 2.5 * s4
        d4 = -12.0 * s2 + 28.0 * s3 - 15.0 * s4
        d5 = 1.5 * s2 - 4.0 * s3 + 2.5 * s4
        hh = h * h
        for i in range(q0.shape[0]):
            out_q[k, i] = (
                h0 * q0[i] + h * h1 * v0[i] + hh * h2 * a0[i]
                + h3 * q1[i] + h * h4 * v1[i] + hh * h5 * a1[i]
            )
            out_v[k, i] = (
                d0 * (q0[i] - q1[i]) / h + d1 * v0[i] + h * d2 * a0[i]
                + d4 * v1[i] + h * d5 * a1[i]
            )
        if want_a:
            c0 = -60.0 * s + 180.0 * s2 - 120.0 * s3
            c1 = -36.0 * s + 96.0 * s2 - 60.0 * s3
            c2 = 1.0 - 9.0 * s + 18.0 * s2 - 10.0 * s3
            c4 = -24.0 * s + 84.0 * s2 - 60.0 * s3
            c5 = 3.0 * s - 12.0 * s2 + 10.0 * s3
            for i in range(q0.shape[0]):
                out_a[k, i] = (c0 * (q0[i] - q1[i]) / hh + (c1 * v0[i] + c4 * v1[i]) / h
                               + c2 * a0[i] + c5 * a1[i])
        k += 1
    samples.count[0] = k


@njit(cache=True)
def accept_step(state, h, last, q1, v1, a1, worst, limits, samples):
    """Check and take a step ``(q, v, acc) <- (q1, v1, a1)``; fill the samples it covers.

    Returns the status; the state is untouched unless it is ``OK``.
    """
    if not (finite(q1) and finite(v1)):
        return NONFINITE
    if worst > limits.strain_limit:
        return STRAIN_LIMIT
    t = state.clock[0]
    hermite_output(t, h, state.q, state.v, state.acc, q1, v1, a1, samples, limits.t_end)
    q, v, acc = state.q, state.v, state.acc
    for i in range(q.shape[0]):  # loops: a slice copy compiles a shape-error message
        q[i] = q1[i]
        v[i] = v1[i]
        acc[i] = a1[i]
    state.stats[STEPS] += 1
    state.clock[0] = limits.t_end if last else t + h
    return OK
