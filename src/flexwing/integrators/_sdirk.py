"""Adaptive SDIRK step loop with simplified Newton on the analytic tangent."""

from __future__ import annotations

import numpy as np
from numba import njit

from ..ancf.banded import WIDTH, band_lu, band_matvec, band_solve
from ..equations import iteration_mass, jacobians, residual
from ._common import (FACTORISATIONS, FORCE_EVALUATIONS, MAX_STEPS, NEWTON_FAILURE,
                      NEWTON_ITERATIONS, NONFINITE, OK, REJECTED, STEP_UNDERFLOW, TANGENTS,
                      accept_step, clip_step, error_norm, out_of_steps, running, stage_point,
                      step_factor, velocity_floor)


@njit(cache=True)
def iteration_matrix(mt, kq, cq, c_v, c_q, out):
    """Banded ``Mt + c_v C + c_q K`` (``C = -dF/dq_dot``, ``K = -dF/dq``)."""
    for i in range(mt.shape[0]):
        for k in range(WIDTH):
            out[i, k] = mt[i, k] + c_v * cq[i, k] + c_q * kq[i, k]


@njit(cache=True)
def filter_error(mt, cq, lu, hg, eq, ev, work, tmp):
    """Replace the raw error ``(eq, ev)`` by ``(I - h g J)^-1 (eq, ev)``.

    The embedded method is not L-stable, so its raw estimate is dominated by the stiff axial
    components; the filter (Hairer & Wanner IV.8) damps them as the main method does. With
    ``N = Mt + h g C + (h g)^2 K`` (the factorised iteration matrix):
    ``x = N^-1 [Mt (eq + h g ev) + h g C eq]``, ``z = (x - eq) / (h g)``.
    """
    n = eq.shape[0]
    for i in range(n):
        tmp[i] = eq[i] + hg * ev[i]
    band_matvec(mt, tmp, work)
    band_matvec(cq, eq, tmp)
    for i in range(n):
        work[i] += hg * tmp[i]
    band_solve(lu, work)
    for i in range(n):
        ev[i] = (work[i] - eq[i]) / hg
        eq[i] = work[i]


@njit(cache=True)
def sdirk_run(tab_a, tab_b, tab_c, tab_e, gamma, sd, state, samples, limits, ctrl, t_stop,
              newton_max, newton_tol, adaptive, err_v):
    """Adaptive (or, with ``adaptive=False``, fixed-step) SDIRK.

    Stage unknowns are the accelerations ``A_i``; with ``V_i = v_hat + h g A_i`` and
    ``Q_i = q_hat + h g V_i`` each stage solves ``Mt A_i - F(t_i, Q_i, V_i) = 0`` with the
    banded iteration matrix ``Mt + h g C + (h g)^2 K`` factorised once per step. Newton's
    increments are measured in the error test's scales, the velocities' floored at their
    round-off (:func:`._common.velocity_floor`).
    """
    q, v, acc, stats, clock = state.q, state.v, state.acc, state.stats, state.clock
    rtol, atol = limits.rtol, limits.atol
    mt = iteration_mass(sd)  # Mt (+ the added mass of the air, if any)
    n = q.shape[0]
    s = tab_b.shape[0]
    sq_ = np.empty((s, n))  # stage velocities V_i
    sa_ = np.empty((s, n))  # stage accelerations A_i
    qh = np.empty(n)
    vh = np.empty(n)
    qi = np.empty(n)
    vi = np.empty(n)
    ai = np.empty(n)
    r = np.empty(n)
    eq = np.empty(n)
    ev = np.empty(n)
    tmp = np.empty(n)
    kq = np.empty((n, WIDTH))
    cq = np.empty((n, WIDTH))
    lu = np.empty((n, WIDTH))
    h = state.clock[1]
    tangent_kept = False  # kq, cq (and the iteration mass) hold the step start's tangent
    while running(clock, t_stop):
        if out_of_steps(stats, limits.max_steps):
            state.clock[1] = h
            return MAX_STEPS
        t = clock[0]
        h_try = h
        h, last = clip_step(t, h, limits.t_end)
        hg = h * gamma
        ok = True
        if not tangent_kept:  # a new step start (a rejected step keeps its tangent)
            ok = jacobians(t, q, v, sd, kq, cq)
            stats[TANGENTS] += 1
            tangent_kept = True
        if ok:
            iteration_matrix(mt, kq, cq, hg, hg * hg, lu)
            ok = band_lu(lu)
            stats[FACTORISATIONS] += 1
        if not ok:
            return NONFINITE
        converged = True
        worst = 0.0
        v_floor = velocity_floor(1.0 / hg, newton_tol)  # round-off of the stage velocities
        theta_est = 1.0  # Newton contraction rate, measured afresh in every step
        for i in range(s):
            stage_point(tab_a, i, sq_, sa_, q, v, h, qh, vh)
            for m in range(n):
                ai[m] = acc[m] if i == 0 else sa_[i - 1, m]
            prev = 0.0
            conv = False
            for it in range(newton_max):
                for m in range(n):
                    vi[m] = vh[m] + hg * ai[m]
                    qi[m] = qh[m] + hg * vi[m]
                w = residual(t + tab_c[i] * h, qi, vi, ai, sd, r)
                stats[FORCE_EVALUATIONS] += 1
                stats[NEWTON_ITERATIONS] += 1
                for m in range(n):
                    r[m] = -r[m]
                band_solve(lu, r)
                nrm = 0.0
                for m in range(n):
                    ai[m] += r[m]
                    sc_q = atol + rtol * abs(qi[m])
                    sc_v = max(atol + rtol * abs(vi[m]), v_floor * abs(qi[m]))
                    nrm += (hg * hg * r[m] / sc_q) ** 2 + (hg * r[m] / sc_v) ** 2
                nrm = np.sqrt(nrm / (2 * n))
                if not np.isfinite(nrm):
                    break
                if nrm < newton_tol or (
                    it == 0 and theta_est < 0.5 and theta_est / (1.0 - theta_est) * nrm < newton_tol
                ):
                    # converged; after one iteration, judged by the contraction rate measured
                    # earlier in this step (Hairer & Wanner IV.8, as in Radau5)
                    conv = True
                    if i == s - 1:
                        worst = w
                    break
                if it > 0:
                    rate = nrm / prev
                    theta_est = rate
                    if rate >= 1.0:
                        break
                    if rate / (1.0 - rate) * nrm < newton_tol:
                        conv = True
                        if i == s - 1:
                            worst = w
                        break
                prev = nrm
            if not conv:
                converged = False
                break
            for m in range(n):
                vi[m] = vh[m] + hg * ai[m]
                sq_[i, m] = vi[m]
                sa_[i, m] = ai[m]
        if not converged:
            stats[REJECTED] += 1
            h *= ctrl.newton_failure_factor
            if h < limits.h_min:
                return NEWTON_FAILURE
            continue
        # stiffly accurate: the last stage is the new state
        for m in range(n):
            se_v = 0.0
            se_a = 0.0
            for j in range(s):
                se_v += tab_e[j] * sq_[j, m]
                se_a += tab_e[j] * sa_[j, m]
            eq[m] = h * se_v
            ev[m] = h * se_a
            vi[m] = sq_[s - 1, m]
            ai[m] = sa_[s - 1, m]
        # q_{n+1} = q + h sum_j b_j V_j
        for m in range(n):
            sv = 0.0
            for j in range(s):
                sv += tab_b[j] * sq_[j, m]
            qi[m] = q[m] + h * sv
        if adaptive:
            filter_error(mt, cq, lu, hg, eq, ev, r, tmp)
            if not err_v:
                ev[:] = 0.0
            err = error_norm(eq, ev, q, v, qi, vi, rtol, atol)
        else:
            err = 1.0
        if not np.isfinite(err):
            err = 1e10
        if err > 1.0:
            stats[REJECTED] += 1
            h *= step_factor(ctrl, err)
            if h < limits.h_min:
                return STEP_UNDERFLOW
            continue
        status = accept_step(state, h, last, qi, vi, ai, worst, limits, samples)
        tangent_kept = False
        if status != OK:
            return status
        if adaptive:
            h = min(h * step_factor(ctrl, err), limits.h_max)
        else:
            h = min(2.0 * h_try, limits.h_max)
        if last:
            h = max(h, min(h_try, limits.h_max))
    state.clock[1] = h
    return OK
