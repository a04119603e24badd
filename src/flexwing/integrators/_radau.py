"""Adaptive Radau IIA (order 5) step loop: simplified Newton on the analytic tangent, one
real and one complex banded factorisation per step."""

from __future__ import annotations

import numpy as np
from numba import njit

from ..ancf.banded import BAND, WIDTH, band_lu, band_solve
from ..equations import acceleration, iteration_mass, jacobians
from ._common import (FACTORISATIONS, FORCE_EVALUATIONS, MAX_STEPS, NEWTON_FAILURE,
                      NEWTON_ITERATIONS, NONFINITE, OK, REJECTED, STEP_UNDERFLOW, STEPS,
                      TANGENTS,
                      accept_step, clip_step, error_norm, out_of_steps, running, step_factor,
                      velocity_floor)

@njit(cache=True)
def shift_matrix(mu, mt, kq, cq, nc, out):
    """``N(mu) = mu^2 Mt + mu C + K`` (banded), real or complex ``mu``; ``C`` is non-zero in
    its first ``nc`` rows only (:func:`damped_rows`)."""
    mu2 = mu * mu
    for i in range(mt.shape[0]):
        if i < nc:
            for k in range(WIDTH):
                out[i, k] = mu2 * mt[i, k] + mu * cq[i, k] + kq[i, k]
        else:
            for k in range(WIDTH):
                out[i, k] = mu2 * mt[i, k] + kq[i, k]


@njit(cache=True)
def damped_rows(cq):
    """The number of leading rows of ``C`` that hold all its non-zeros (4 for the undamped
    Lagrange form: the Baumgarte rows; 0 for the undamped eliminated form; all with
    damping)."""
    for i in range(cq.shape[0] - 1, -1, -1):
        for k in range(cq.shape[1]):
            if cq[i, k] != 0.0:
                return i + 1
    return 0


@njit(cache=True)
def shift_solve(lu, mu, mt, cq, nc, rq, rv, xq, xv, tmp):
    """Solve ``(mu I - J) [xq; xv] = [rq; rv]`` for ``J = [[0, I], [-Mt^-1 K, -Mt^-1 C]]``.

    Second-order reduction: ``N(mu) xq = Mt (rv + mu rq) + C rq`` and ``xv = mu xq - rq``;
    ``C`` is non-zero in its first ``nc`` rows only (:func:`damped_rows`).
    """
    nq = mt.shape[0]
    for i in range(nq):
        tmp[i] = rv[i] + mu * rq[i]
    for i in range(nq):
        acc = 0.0 * tmp[0]
        lo = max(0, i - BAND)
        hi = min(nq, i + BAND + 1)
        for j in range(lo, hi):
            acc += mt[i, BAND + j - i] * tmp[j]
        if i < nc:
            for j in range(lo, hi):
                acc += cq[i, BAND + j - i] * rq[j]
        xq[i] = acc
    band_solve(lu, xq)
    for i in range(nq):
        xv[i] = mu * xq[i] - rq[i]


@njit(cache=True)
def radau_run(c_tab, t_mat, t_inv, mu_r, mu_c, e_err, d_end, sd, state, samples, limits, ctrl,
              t_stop, newton_max, newton_tol, newton_divergence, err_v, adaptive):
    """Adaptive (or, with ``adaptive=False``, fixed-step: ``limits.h_max``, halved after a
    Newton failure and doubled back) Radau IIA (order 5) with simplified Newton on the
    analytic tangent (one per accepted step: a rejected step is retried with its tangent).

    The collocation system is decoupled by ``T`` into one real and one complex banded system
    per iteration (Hairer & Wanner IV.8), each reduced to the size of ``q`` with the
    second-order structure (:func:`shift_solve`). Starting values extrapolate the previous
    step's collocation polynomial. A Newton failure halves the step and caps the following
    steps at half the failed size, the cap growing by ``ctrl.cap_growth`` (2 %) per accepted
    step: without it the error controller keeps proposing steps that Newton cannot converge
    at (on Model 1 the cap cut the failed attempts from 9000 to 60 and the force evaluations
    by 4x). On the flapping wing it is Newton, not the error estimate, that limits the step:
    the Jacobian frozen at the step's start carries the axial stiffness along the old
    direction of each element, and as the wing rotates by ``dphi`` over the step the error
    ``dphi EA / l`` exceeds the transverse part of the iteration matrix
    (``m / h^2 + EI / l^3``) near h ~ 3 ms (Model 1: rtol 1e-2 takes as many steps as 3e-4).
    For the same reason the first correction from a poor start (after a failure the stages start
    at the step's beginning) turns the elements linearly where they rotate, stretching them,
    and the second correction, which removes that axial residual, is often as large as the
    first: an increment that does not shrink is tolerated once per attempt, and only one that
    grows by ``newton_divergence`` (2x) or a second non-shrinking one counts as divergence.
    Rejecting at the first (Hairer's rule) turned each failure into a cascade of halvings down
    to h/32, which the cap then took 200 steps to recover from: tolerating it cut Model 1's
    steps from 2073 to 1432 and its air case's from 2415 to 1294.

    Newton's increments are measured in the error test's scales ``atol + rtol |y_i|``, with
    the velocity scales floored at the round-off the velocity increments cannot get under
    (:func:`._common.velocity_floor`); ``newton_tol`` is Hairer's FNEWT, at least ``10 uround / rtol``.

    The dense output (:func:`._common.hermite_output`) takes at each end of a step the
    acceleration of the collocation polynomial, ``G_3 = d^T Zv / h`` (``d`` the last row of
    ``A^-1``; ``state.acc`` holds it), not the equations' ``f(q1, v1)``, which the error
    estimate takes: a position error ``dq`` of a stiff axial component, within Newton's
    tolerance, shows in ``f`` as ``K dq / m`` (axial modes ~1e4 times stiffer than bending) and
    in the interpolated velocities at the samples as ``~h K dq / m``, which the loads that
    weigh the velocities with the stiffness magnify again. On Model 1 with Rayleigh damping
    (ratio 0.02, 6 s, default tolerances) the dissipated energy from the samples was 0.0613 J
    against 0.0272 J converged (rtol 1e-8), the same with ten times more samples; with ``G_3``
    it is 0.02724 J at the same 1672 steps.

    ``state.memory`` (``2 + 7 n`` numbers: the last step size, the cap, the last collocation
    polynomial and the equations' acceleration at the step's start) carries that state from
    one call to the next, so that splitting a run into chunks does not change it; zeros mean a
    fresh start.
    """
    q, v, acc, stats, mem = state.q, state.v, state.acc, state.stats, state.memory
    clock = state.clock
    rtol, atol, h_max = limits.rtol, limits.atol, limits.h_max
    n = q.shape[0]
    mt = iteration_mass(sd)  # Mt (+ the added mass of the air, if any)
    kq = np.empty((n, WIDTH))
    cq = np.empty((n, WIDTH))
    lu_r = np.empty((n, WIDTH))
    lu_c = np.empty((n, WIDTH), dtype=np.complex128)
    zq = np.zeros((3, n))
    zv = np.zeros((3, n))
    wq = np.zeros((3, n))
    wv = np.zeros((3, n))
    gq = np.empty((3, n))
    gv = np.empty((3, n))
    yq = np.empty(n)
    yv = np.empty(n)
    rq = np.empty(n)
    rv = np.empty(n)
    xq = np.empty(n)
    xv = np.empty(n)
    tmp = np.empty(n)
    rqc = np.empty(n, dtype=np.complex128)
    rvc = np.empty(n, dtype=np.complex128)
    xqc = np.empty(n, dtype=np.complex128)
    xvc = np.empty(n, dtype=np.complex128)
    tmpc = np.empty(n, dtype=np.complex128)
    q1 = np.empty(n)
    v1 = np.empty(n)
    a1 = np.empty(n)
    g1 = np.empty(n)
    sc_q = np.empty(n)
    sc_v = np.empty(n)
    # previous step's collocation points (for the starting values)
    pq = mem[2 : 2 + 3 * n].reshape((3, n))  # views: updates persist in mem
    pv = mem[2 + 3 * n : 2 + 6 * n].reshape((3, n))
    f0 = mem[2 + 6 * n : 2 + 7 * n]  # the equations' acceleration at the step's start
    if stats[STEPS] == 0:
        f0[:] = acc  # a fresh run starts from the equations' acceleration
    h_prev = mem[0]
    h_cap = mem[1] if mem[1] > 0.0 else h_max  # largest step Newton is expected to converge at
    h = state.clock[1]
    tangent_kept = False  # kq, cq (and the iteration mass) hold the step start's tangent
    nc = 0
    while running(clock, t_stop):
        if out_of_steps(stats, limits.max_steps):
            _keep(mem, h_prev, h_cap)
            state.clock[1] = h
            return MAX_STEPS
        t = clock[0]
        h_try = h
        h, last = clip_step(t, h, limits.t_end)
        if not tangent_kept:  # a new step start (a rejected step keeps its tangent)
            if not jacobians(t, q, v, sd, kq, cq):
                return NONFINITE
            nc = damped_rows(cq)
            stats[TANGENTS] += 1
            tangent_kept = True
        mur = mu_r / h
        muc = mu_c / h
        shift_matrix(mur, mt, kq, cq, nc, lu_r)
        shift_matrix(muc, mt, kq, cq, nc, lu_c)
        if not (band_lu(lu_r) and band_lu(lu_c)):
            return NONFINITE
        stats[FACTORISATIONS] += 2
        v_floor = velocity_floor(mu_r / h, newton_tol)
        for i in range(n):
            sc_q[i] = 1.0 / (atol + rtol * abs(q[i]))  # inverse scales: no division in loops
            sc_v[i] = 1.0 / max(atol + rtol * abs(v[i]), v_floor * abs(q[i]))
        # starting values Z from the previous collocation polynomial (nodes 0, c1, c2, 1)
        if h_prev > 0.0:
            for k in range(3):
                tau = 1.0 + c_tab[k] * h / h_prev
                l0 = (tau - c_tab[0]) * (tau - c_tab[1]) * (tau - 1.0) / (
                    (0.0 - c_tab[0]) * (0.0 - c_tab[1]) * (0.0 - 1.0))
                l1 = tau * (tau - c_tab[1]) * (tau - 1.0) / (
                    c_tab[0] * (c_tab[0] - c_tab[1]) * (c_tab[0] - 1.0))
                l2 = tau * (tau - c_tab[0]) * (tau - 1.0) / (
                    c_tab[1] * (c_tab[1] - c_tab[0]) * (c_tab[1] - 1.0))
                for m in range(n):
                    # values relative to y_n: the node tau = 1 contributes zero
                    zq[k, m] = l0 * pq[0, m] + l1 * pq[1, m] + l2 * pq[2, m]
                    zv[k, m] = l0 * pv[0, m] + l1 * pv[1, m] + l2 * pv[2, m]
        else:
            zq[:, :] = 0.0
            zv[:, :] = 0.0
        for k in range(3):
            for m in range(n):
                wq[k, m] = t_inv[k, 0] * zq[0, m] + t_inv[k, 1] * zq[1, m] + t_inv[k, 2] * zq[2, m]
                wv[k, m] = t_inv[k, 0] * zv[0, m] + t_inv[k, 1] * zv[1, m] + t_inv[k, 2] * zv[2, m]
        converged = False
        prev_nrm = 0.0
        rate = 1.0
        worst = 0.0
        tolerated = False
        for it in range(newton_max):
            for k in range(3):
                for m in range(n):
                    yq[m] = q[m] + zq[k, m]
                    yv[m] = v[m] + zv[k, m]
                    gq[k, m] = yv[m]
                acceleration(t + c_tab[k] * h, yq, yv, sd, gv[k])
            stats[FORCE_EVALUATIONS] += 3
            stats[NEWTON_ITERATIONS] += 1
            # real block
            for m in range(n):
                rq[m] = t_inv[0, 0] * gq[0, m] + t_inv[0, 1] * gq[1, m] + t_inv[0, 2] * gq[2, m] - mur * wq[0, m]
                rv[m] = t_inv[0, 0] * gv[0, m] + t_inv[0, 1] * gv[1, m] + t_inv[0, 2] * gv[2, m] - mur * wv[0, m]
            shift_solve(lu_r, mur, mt, cq, nc, rq, rv, xq, xv, tmp)
            # complex block
            for m in range(n):
                gqr = t_inv[1, 0] * gq[0, m] + t_inv[1, 1] * gq[1, m] + t_inv[1, 2] * gq[2, m]
                gqi = t_inv[2, 0] * gq[0, m] + t_inv[2, 1] * gq[1, m] + t_inv[2, 2] * gq[2, m]
                gvr = t_inv[1, 0] * gv[0, m] + t_inv[1, 1] * gv[1, m] + t_inv[1, 2] * gv[2, m]
                gvi = t_inv[2, 0] * gv[0, m] + t_inv[2, 1] * gv[1, m] + t_inv[2, 2] * gv[2, m]
                rqc[m] = complex(gqr, gqi) - muc * complex(wq[1, m], wq[2, m])
                rvc[m] = complex(gvr, gvi) - muc * complex(wv[1, m], wv[2, m])
            shift_solve(lu_c, muc, mt, cq, nc, rqc, rvc, xqc, xvc, tmpc)
            nrm = 0.0
            for m in range(n):
                wq[0, m] += xq[m]
                wv[0, m] += xv[m]
                wq[1, m] += xqc[m].real
                wq[2, m] += xqc[m].imag
                wv[1, m] += xvc[m].real
                wv[2, m] += xvc[m].imag
                wq_ = sc_q[m] * sc_q[m]
                wv_ = sc_v[m] * sc_v[m]
                nrm += wq_ * (xq[m] ** 2 + xqc[m].real ** 2 + xqc[m].imag ** 2)
                nrm += wv_ * (xv[m] ** 2 + xvc[m].real ** 2 + xvc[m].imag ** 2)
            nrm = np.sqrt(nrm / (6 * n))
            for k in range(3):
                for m in range(n):
                    zq[k, m] = t_mat[k, 0] * wq[0, m] + t_mat[k, 1] * wq[1, m] + t_mat[k, 2] * wq[2, m]
                    zv[k, m] = t_mat[k, 0] * wv[0, m] + t_mat[k, 1] * wv[1, m] + t_mat[k, 2] * wv[2, m]
            if not np.isfinite(nrm):
                break
            if it > 0:
                rate = nrm / prev_nrm
                if rate >= 1.0:  # not contracting: tolerated once, unless it grows fast
                    if tolerated or rate >= newton_divergence:
                        break
                    tolerated = True
            if nrm == 0.0 or (it > 0 and rate < 1.0 and rate / (1.0 - rate) * nrm < newton_tol) or nrm < 1e-3 * newton_tol:
                converged = True
                break
            prev_nrm = nrm
        if not converged:
            stats[REJECTED] += 1
            h_cap = ctrl.newton_failure_factor * h
            h *= ctrl.newton_failure_factor
            h_prev = 0.0
            if h < limits.h_min:
                return NEWTON_FAILURE
            continue
        for m in range(n):
            q1[m] = q[m] + zq[2, m]
            v1[m] = v[m] + zv[2, m]
        # embedded error estimate, filtered: (mu_r/h I - J)^-1 (f0 + Z^T e / h)
        for m in range(n if adaptive else 0):
            rq[m] = v[m] + (e_err[0] * zq[0, m] + e_err[1] * zq[1, m] + e_err[2] * zq[2, m]) / h
            rv[m] = f0[m] + (e_err[0] * zv[0, m] + e_err[1] * zv[1, m] + e_err[2] * zv[2, m]) / h
        if adaptive:
            shift_solve(lu_r, mur, mt, cq, nc, rq, rv, xq, xv, tmp)
            if not err_v:
                xv[:] = 0.0
            err = error_norm(xq, xv, q, v, q1, v1, rtol, atol)
            if not np.isfinite(err):
                err = 1e10
        else:
            err = 1.0
        if err > 1.0:
            stats[REJECTED] += 1
            h *= step_factor(ctrl, err)
            if h < limits.h_min:
                return STEP_UNDERFLOW
            continue
        worst = acceleration(t + h, q1, v1, sd, a1)
        stats[FORCE_EVALUATIONS] += 1
        # the dense output's end acceleration: the collocation polynomial's, d^T Zv / h
        for m in range(n):
            g1[m] = (d_end[0] * zv[0, m] + d_end[1] * zv[1, m] + d_end[2] * zv[2, m]) / h
        status = accept_step(state, h, last, q1, v1, g1, worst, limits, samples)
        tangent_kept = False
        if status != OK:
            return status
        f0[:] = a1
        # the collocation polynomial of this step relative to y_{n+1}, for the next start
        for m in range(n):
            pq[0, m] = -zq[2, m]
            pv[0, m] = -zv[2, m]
            pq[1, m] = zq[0, m] - zq[2, m]
            pv[1, m] = zv[0, m] - zv[2, m]
            pq[2, m] = zq[1, m] - zq[2, m]
            pv[2, m] = zv[1, m] - zv[2, m]
        h_prev = h
        if adaptive:
            h = min(h * step_factor(ctrl, err), h_max, h_cap)
            h_cap *= ctrl.cap_growth
        else:  # back to the fixed step after a Newton failure
            h = min(2.0 * h_try, h_max)
        if last:
            h = max(h, min(h_try, h_max))
    state.clock[1] = h
    _keep(mem, h_prev, h_cap)
    return OK


@njit(cache=True)
def _keep(mem, h_prev, h_cap):
    mem[0] = h_prev
    mem[1] = h_cap
