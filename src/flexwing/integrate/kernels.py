"""Compiled step loops. No Python runs inside a loop; each call advances to ``t_stop``.

All loops integrate ``Mt q_ddot = F(t, q, q_dot)`` (see :mod:`flexwing.equations`) and
share one contract:

* ``q, v, acc`` hold the state and its acceleration at ``st[0] = t`` and are updated in place;
  ``st = [t, h]`` (current time and next step size).
* The loop returns after the first step that reaches ``t_stop`` (a soft stop, for progress
  reports: steps are never shortened for it, so chunking does not change the result); only
  the last step is shortened to land on ``t_end``.
* Output times ``t_out[k_out:]`` that fall inside a completed step are filled in
  ``out_q, out_v`` by quintic Hermite interpolation on ``(q, v, acc)`` at both ends of the step.
* ``stats`` accumulates ``[steps, rejected, force evaluations, tangents, factorisations,
  newton iterations]``.
* Returns ``(status, k_out)``: status ``OK``, or the reason the run stopped (the time is
  ``st[0]``).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..ancf.mesh import BAND as BAND_
from ..ancf.mesh import WIDTH, band_lu, band_matvec, band_solve
from ..equations import LAGRANGE, acceleration, newton_matrix, residual, stiffness_band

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
    MAX_STEPS: "the step limit was reached",
}


@njit(cache=True)
def _hermite_out(t0, h, q0, v0, a0, q1, v1, a1, t_out, k_out, out_q, out_v, t_end):
    n_out = t_out.shape[0]
    t1 = t0 + h
    while k_out < n_out and t_out[k_out] <= t1 + 1e-12 * abs(t1) and t_out[k_out] <= t_end * (1.0 + 1e-12):
        s = (t_out[k_out] - t0) / h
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
            out_q[k_out, i] = (
                h0 * q0[i] + h * h1 * v0[i] + hh * h2 * a0[i]
                + h3 * q1[i] + h * h4 * v1[i] + hh * h5 * a1[i]
            )
            out_v[k_out, i] = (
                d0 * (q0[i] - q1[i]) / h + d1 * v0[i] + h * d2 * a0[i]
                + d4 * v1[i] + h * d5 * a1[i]
            )
        k_out += 1
    return k_out


@njit(cache=True)
def _clip(t, h, t_end):
    """``(h, last)``: the step shortened to land exactly on ``t_end`` when it would pass it."""
    if t + h >= t_end:
        return t_end - t, True
    return h, False


@njit(cache=True)
def _accept(t, h, last, t_end, q, v, acc, q1, v1, a1, worst, strain_limit,
            t_out, k_out, out_q, out_v, stats):
    """Check and take a step ``(q, v, acc) <- (q1, v1, a1)``; fill the samples it covers.

    Returns ``(status, new time, k_out)``; the state is untouched unless status is ``OK``.
    """
    if not (_finite(q1) and _finite(v1)):
        return NONFINITE, t, k_out
    if worst > strain_limit:
        return STRAIN_LIMIT, t, k_out
    k_out = _hermite_out(t, h, q, v, acc, q1, v1, a1, t_out, k_out, out_q, out_v, t_end)
    q[:] = q1
    v[:] = v1
    acc[:] = a1
    stats[0] += 1
    return OK, (t_end if last else t + h), k_out


@njit(cache=True)
def _finite(x):
    for i in range(x.shape[0]):
        if not np.isfinite(x[i]):
            return False
    return True


@njit(cache=True)
def _err_norm(eq, ev, q0, v0, q1, v1, rtol, atol):
    s = 0.0
    n = q0.shape[0]
    for i in range(n):
        sq = atol + rtol * max(abs(q0[i]), abs(q1[i]))
        sv = atol + rtol * max(abs(v0[i]), abs(v1[i]))
        s += (eq[i] / sq) ** 2 + (ev[i] / sv) ** 2
    return np.sqrt(s / (2 * n))


@njit(cache=True)
def explicit_run(
    a_tab, b_tab, c_tab, e_tab, err_order, adaptive,
    sysd, q, v, acc, st, t_stop, t_end, rtol, atol, h_min, h_max, strain_limit,
    t_out, k_out, out_q, out_v, stats, max_steps,
):
    """Explicit Runge-Kutta on ``y = [q, v]``: fixed step ``h`` or embedded error control."""
    n = q.shape[0]
    s = b_tab.shape[0]
    kq = np.empty((s, n))
    kv = np.empty((s, n))
    yq = np.empty(n)
    yv = np.empty(n)
    q1 = np.empty(n)
    v1 = np.empty(n)
    a1 = np.empty(n)
    eq = np.empty(n)
    ev = np.empty(n)
    t = st[0]
    h = st[1]
    steps = 0
    while t < t_stop * (1.0 - 1e-15) - 1e-300:
        if steps >= max_steps:
            st[0] = t
            return MAX_STEPS, k_out
        h_try = h
        h, last = _clip(t, h, t_end)
        kq[0, :] = v
        kv[0, :] = acc
        for i in range(1, s):
            for m in range(n):
                sq = 0.0
                sv = 0.0
                for j in range(i):
                    aij = a_tab[i, j]
                    if aij != 0.0:
                        sq += aij * kq[j, m]
                        sv += aij * kv[j, m]
                yq[m] = q[m] + h * sq
                yv[m] = v[m] + h * sv
            kq[i, :] = yv
            acceleration(t + c_tab[i] * h, yq, yv, sysd, kv[i])
        stats[2] += s - 1
        for m in range(n):
            sq = 0.0
            sv = 0.0
            for j in range(s):
                sq += b_tab[j] * kq[j, m]
                sv += b_tab[j] * kv[j, m]
            q1[m] = q[m] + h * sq
            v1[m] = v[m] + h * sv
        if adaptive:
            for m in range(n):
                sq = 0.0
                sv = 0.0
                for j in range(s):
                    sq += e_tab[j] * kq[j, m]
                    sv += e_tab[j] * kv[j, m]
                eq[m] = h * sq
                ev[m] = h * sv
            err = _err_norm(eq, ev, q, v, q1, v1, rtol, atol)
            if not np.isfinite(err):
                err = 1e10
            if err > 1.0:
                stats[1] += 1
                h *= max(0.2, 0.9 * err ** (-1.0 / (err_order + 1)))
                if h < h_min:
                    st[0] = t
                    return STEP_UNDERFLOW, k_out
                continue
        worst = acceleration(t + h, q1, v1, sysd, a1)
        stats[2] += 1
        status, t_new, k_out = _accept(t, h, last, t_end, q, v, acc, q1, v1, a1, worst,
                                       strain_limit, t_out, k_out, out_q, out_v, stats)
        if status != OK:
            st[0] = t
            return status, k_out
        t = t_new
        steps += 1
        if adaptive:
            fac = 5.0 if err == 0.0 else min(5.0, max(0.2, 0.9 * err ** (-1.0 / (err_order + 1))))
            h = min(h * fac, h_max)
        if last:
            h = max(h, h_try) if adaptive else h_try
        st[0] = t
    st[0] = t
    st[1] = h
    return OK, k_out


@njit(cache=True)
def _filter_error(sysd, lu, hg, eq, ev, work):
    """Replace the raw error ``(eq, ev)`` by ``(I - h g J)^-1 (eq, ev)``.

    The embedded method is not L-stable, so its raw estimate is dominated by the stiff axial
    components; the filter (Hairer & Wanner IV.8) damps them as the main method does. With
    ``N = Mt - h g F_v - (h g)^2 F_q`` (the factorised iteration matrix):
    ``x = N^-1 [Mt (eq + h g ev) - h g F_v eq]``, ``z = (x - eq) / (h g)``.
    """
    n = eq.shape[0]
    tmp = np.empty(n)
    for i in range(n):
        tmp[i] = eq[i] + hg * ev[i]
    band_matvec(sysd[8], tmp, work)
    if sysd[0][1] == LAGRANGE:
        alpha = sysd[1][4]
        for i in range(4):
            work[i] += hg * 2.0 * alpha * eq[i]
    band_solve(lu, work)
    for i in range(n):
        ev[i] = (work[i] - eq[i]) / hg
        eq[i] = work[i]


@njit(cache=True)
def sdirk_run(
    a_tab, b_tab, c_tab, e_tab, err_order, gamma,
    sysd, q, v, acc, st, t_stop, t_end, rtol, atol, h_min, h_max, strain_limit,
    t_out, k_out, out_q, out_v, stats, max_steps, newton_max, newton_tol, adaptive, err_v,
):
    """Adaptive SDIRK with simplified Newton on the analytic tangent.

    Stage unknowns are the accelerations ``A_i``; with ``V_i = v_hat + h g A_i`` and
    ``Q_i = q_hat + h g V_i`` each stage solves ``Mt A_i - F(t_i, Q_i, V_i) = 0`` with the
    banded iteration matrix ``Mt - h g dF/dv - (h g)^2 dF/dq`` factorised once per step.
    """
    n = q.shape[0]
    s = b_tab.shape[0]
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
    lu = np.empty((n, WIDTH))
    t = st[0]
    h = st[1]
    steps = 0
    while t < t_stop * (1.0 - 1e-15) - 1e-300:
        if steps >= max_steps:
            st[0] = t
            return MAX_STEPS, k_out
        h_try = h
        h, last = _clip(t, h, t_end)
        hg = h * gamma
        ok = newton_matrix(t, q, v, sysd, hg, hg * hg, lu)
        stats[3] += 1
        if ok:
            ok = band_lu(lu)
            stats[4] += 1
        if not ok:
            st[0] = t
            return NONFINITE, k_out
        converged = True
        worst = 0.0
        theta_est = 1.0  # Newton contraction rate, measured afresh in every step
        for i in range(s):
            for m in range(n):
                sv = 0.0
                sa = 0.0
                for j in range(i):
                    aij = a_tab[i, j]
                    if aij != 0.0:
                        sv += aij * sq_[j, m]
                        sa += aij * sa_[j, m]
                qh[m] = q[m] + h * sv
                vh[m] = v[m] + h * sa
                ai[m] = acc[m] if i == 0 else sa_[i - 1, m]
            prev = 0.0
            conv = False
            for it in range(newton_max):
                for m in range(n):
                    vi[m] = vh[m] + hg * ai[m]
                    qi[m] = qh[m] + hg * vi[m]
                w = residual(t + c_tab[i] * h, qi, vi, ai, sysd, r)
                stats[2] += 1
                stats[5] += 1
                for m in range(n):
                    r[m] = -r[m]
                band_solve(lu, r)
                nrm = 0.0
                for m in range(n):
                    ai[m] += r[m]
                    sc_q = atol + rtol * abs(qi[m])
                    sc_v = atol + rtol * abs(vi[m])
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
            stats[1] += 1
            h *= 0.25
            if h < h_min:
                st[0] = t
                return NEWTON_FAILURE, k_out
            continue
        # stiffly accurate: the last stage is the new state
        for m in range(n):
            se_v = 0.0
            se_a = 0.0
            for j in range(s):
                se_v += e_tab[j] * sq_[j, m]
                se_a += e_tab[j] * sa_[j, m]
            eq[m] = h * se_v
            ev[m] = h * se_a
            vi[m] = sq_[s - 1, m]
            ai[m] = sa_[s - 1, m]
        # q_{n+1} = q + h sum_j b_j V_j
        for m in range(n):
            sv = 0.0
            for j in range(s):
                sv += b_tab[j] * sq_[j, m]
            qi[m] = q[m] + h * sv
        if adaptive:
            _filter_error(sysd, lu, hg, eq, ev, r)
            if not err_v:
                ev[:] = 0.0
            err = _err_norm(eq, ev, q, v, qi, vi, rtol, atol)
        else:
            err = 1.0
        if not np.isfinite(err):
            err = 1e10
        if err > 1.0:
            stats[1] += 1
            h *= max(0.2, 0.9 * err ** (-1.0 / (err_order + 1)))
            if h < h_min:
                st[0] = t
                return STEP_UNDERFLOW, k_out
            continue
        status, t_new, k_out = _accept(t, h, last, t_end, q, v, acc, qi, vi, ai, worst,
                                       strain_limit, t_out, k_out, out_q, out_v, stats)
        if status != OK:
            st[0] = t
            return status, k_out
        t = t_new
        steps += 1
        if adaptive:
            fac = 4.0 if err == 0.0 else min(4.0, max(0.2, 0.9 * err ** (-1.0 / (err_order + 1))))
            h = min(h * fac, h_max)
        else:
            h = min(2.0 * h_try, h_max)
        if last:
            h = max(h, min(h_try, h_max))
        st[0] = t
    st[0] = t
    st[1] = h
    return OK, k_out


@njit(cache=True)
def _shift_matrix(mu, mt, kq, sysd, out):
    """``N(mu) = mu^2 Mt - mu dF/dq_dot - dF/dq`` (banded), real or complex ``mu``."""
    nq = mt.shape[0]
    for i in range(nq):
        for k in range(WIDTH):
            out[i, k] = mu * mu * mt[i, k] - kq[i, k]
    if sysd[0][1] == LAGRANGE:
        alpha = sysd[1][4]
        for i in range(4):
            out[i, BAND_] += mu * 2.0 * alpha


@njit(cache=True)
def _shift_solve(lu, mu, mt, sysd, rq, rv, xq, xv, tmp):
    """Solve ``(mu I - J) [xq; xv] = [rq; rv]`` for ``J = [[0, I], [Mt^-1 F_q, Mt^-1 F_v]]``.

    Second-order reduction: ``N(mu) xq = Mt rv + (mu Mt - F_v) rq`` and ``xv = mu xq - rq``.
    """
    nq = mt.shape[0]
    for i in range(nq):
        tmp[i] = rv[i] + mu * rq[i]
    for i in range(nq):
        acc = 0.0 * tmp[0]
        for j in range(max(0, i - BAND_), min(nq, i + BAND_ + 1)):
            acc += mt[i, BAND_ + j - i] * tmp[j]
        xq[i] = acc
    if sysd[0][1] == LAGRANGE:
        alpha = sysd[1][4]
        for i in range(4):
            xq[i] += 2.0 * alpha * rq[i]
    band_solve(lu, xq)
    for i in range(nq):
        xv[i] = mu * xq[i] - rq[i]


@njit(cache=True)
def radau_run(
    c_tab, t_mat, t_inv, mu_r, mu_c, e_err,
    sysd, q, v, acc, st, t_stop, t_end, rtol, atol, h_min, h_max, strain_limit,
    t_out, k_out, out_q, out_v, stats, max_steps, newton_max, newton_tol, err_v, mem,
):
    """Adaptive Radau IIA (order 5) with simplified Newton on the analytic tangent.

    The collocation system is decoupled by ``T`` into one real and one complex banded system
    per iteration (Hairer & Wanner IV.8), each reduced to the size of ``q`` with the
    second-order structure (:func:`_shift_solve`). Starting values extrapolate the previous
    step's collocation polynomial. A Newton failure halves the step and caps the following
    steps at half the failed size, the cap relaxing by 2 % per accepted step: without it the
    error controller keeps proposing steps that Newton cannot converge at (on Model 1 the cap
    cut the failed attempts from 9000 to 60 and the force evaluations by 4x).

    ``mem`` (``2 + 6 n`` numbers: the last step size, the cap and the last collocation
    polynomial) carries that state from one call to the next, so that splitting a run into
    chunks does not change it; zeros mean a fresh start.
    """
    n = q.shape[0]
    mt = sysd[8]
    kq = np.empty((n, WIDTH))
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
    sc_q = np.empty(n)
    sc_v = np.empty(n)
    # previous step's collocation points (for the starting values)
    pq = mem[2 : 2 + 3 * n].reshape((3, n))  # views: updates persist in mem
    pv = mem[2 + 3 * n : 2 + 6 * n].reshape((3, n))
    h_prev = mem[0]
    h_cap = mem[1] if mem[1] > 0.0 else h_max  # largest step Newton is expected to converge at
    t = st[0]
    h = st[1]
    steps = 0
    while t < t_stop * (1.0 - 1e-15) - 1e-300:
        if steps >= max_steps:
            st[0] = t
            return MAX_STEPS, k_out
        h_try = h
        h, last = _clip(t, h, t_end)
        ok = stiffness_band(t, q, v, sysd, kq)
        stats[3] += 1
        if not ok:
            st[0] = t
            return NONFINITE, k_out
        mur = mu_r / h
        muc = mu_c / h
        _shift_matrix(mur, mt, kq, sysd, lu_r)
        _shift_matrix(muc, mt, kq, sysd, lu_c)
        if not (band_lu(lu_r) and band_lu(lu_c)):
            st[0] = t
            return NONFINITE, k_out
        stats[4] += 2
        for i in range(n):
            sc_q[i] = 1.0 / (atol + rtol * abs(q[i]))  # inverse scales: no division in loops
            sc_v[i] = 1.0 / (atol + rtol * abs(v[i]))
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
        for it in range(newton_max):
            for k in range(3):
                for m in range(n):
                    yq[m] = q[m] + zq[k, m]
                    yv[m] = v[m] + zv[k, m]
                    gq[k, m] = yv[m]
                acceleration(t + c_tab[k] * h, yq, yv, sysd, gv[k])
            stats[2] += 3
            stats[5] += 1
            # real block
            for m in range(n):
                rq[m] = t_inv[0, 0] * gq[0, m] + t_inv[0, 1] * gq[1, m] + t_inv[0, 2] * gq[2, m] - mur * wq[0, m]
                rv[m] = t_inv[0, 0] * gv[0, m] + t_inv[0, 1] * gv[1, m] + t_inv[0, 2] * gv[2, m] - mur * wv[0, m]
            _shift_solve(lu_r, mur, mt, sysd, rq, rv, xq, xv, tmp)
            # complex block
            for m in range(n):
                gqr = t_inv[1, 0] * gq[0, m] + t_inv[1, 1] * gq[1, m] + t_inv[1, 2] * gq[2, m]
                gqi = t_inv[2, 0] * gq[0, m] + t_inv[2, 1] * gq[1, m] + t_inv[2, 2] * gq[2, m]
                gvr = t_inv[1, 0] * gv[0, m] + t_inv[1, 1] * gv[1, m] + t_inv[1, 2] * gv[2, m]
                gvi = t_inv[2, 0] * gv[0, m] + t_inv[2, 1] * gv[1, m] + t_inv[2, 2] * gv[2, m]
                rqc[m] = complex(gqr, gqi) - muc * complex(wq[1, m], wq[2, m])
                rvc[m] = complex(gvr, gvi) - muc * complex(wv[1, m], wv[2, m])
            _shift_solve(lu_c, muc, mt, sysd, rqc, rvc, xqc, xvc, tmpc)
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
                if rate >= 1.0:
                    break
            if nrm == 0.0 or (it > 0 and rate / (1.0 - rate) * nrm < newton_tol) or nrm < 1e-3 * newton_tol:
                converged = True
                break
            prev_nrm = nrm
        if not converged:
            stats[1] += 1
            h_cap = 0.5 * h
            h *= 0.5
            h_prev = 0.0
            if h < h_min:
                st[0] = t
                return NEWTON_FAILURE, k_out
            continue
        for m in range(n):
            q1[m] = q[m] + zq[2, m]
            v1[m] = v[m] + zv[2, m]
        # embedded error estimate, filtered: (mu_r/h I - J)^-1 (f0 + Z^T e / h)
        for m in range(n):
            rq[m] = v[m] + (e_err[0] * zq[0, m] + e_err[1] * zq[1, m] + e_err[2] * zq[2, m]) / h
            rv[m] = acc[m] + (e_err[0] * zv[0, m] + e_err[1] * zv[1, m] + e_err[2] * zv[2, m]) / h
        _shift_solve(lu_r, mur, mt, sysd, rq, rv, xq, xv, tmp)
        if not err_v:
            xv[:] = 0.0
        err = _err_norm(xq, xv, q, v, q1, v1, rtol, atol)
        if not np.isfinite(err):
            err = 1e10
        if err > 1.0:
            stats[1] += 1
            h *= max(0.2, 0.9 * err ** -0.25)
            if h < h_min:
                st[0] = t
                return STEP_UNDERFLOW, k_out
            continue
        worst = acceleration(t + h, q1, v1, sysd, a1)
        stats[2] += 1
        status, t_new, k_out = _accept(t, h, last, t_end, q, v, acc, q1, v1, a1, worst,
                                       strain_limit, t_out, k_out, out_q, out_v, stats)
        if status != OK:
            st[0] = t
            return status, k_out
        # the collocation polynomial of this step relative to y_{n+1}, for the next start
        for m in range(n):
            pq[0, m] = -zq[2, m]
            pv[0, m] = -zv[2, m]
            pq[1, m] = zq[0, m] - zq[2, m]
            pv[1, m] = zv[0, m] - zv[2, m]
            pq[2, m] = zq[1, m] - zq[2, m]
            pv[2, m] = zv[1, m] - zv[2, m]
        h_prev = h
        t = t_new
        steps += 1
        fac = 10.0 if err == 0.0 else min(10.0, max(0.2, 0.9 * err ** -0.25))
        h = min(h * fac, h_max, h_cap)
        h_cap *= 1.02  # relax the cap learnt from Newton failures, slowly
        if last:
            h = max(h, min(h_try, h_max))
        st[0] = t
    st[0] = t
    st[1] = h
    mem[0] = h_prev
    mem[1] = h_cap
    return OK, k_out
