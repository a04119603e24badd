"""Equations of motion of the constrained wing, in the two selectable formulations.

Both are written as ``Mt q_ddot = F(t, q, q_dot)`` with a constant banded ``Mt``, which is
what every integrator of :mod:`flexwing.integrate` consumes:

``lagrange`` (Eqs. 26-30)
    ``q = e``, all ``4(n_e+1)`` coordinates. With ``A = [I4 0]`` (Eq. 21), the multiplier
    elimination of Eq. 30 splits exactly into ``e_ddot_A = b - 2 alpha Phi_dot - beta^2 Phi``
    (the stabilised constraint, Eq. 26) and ``M_ff e_ddot_f = f_f - M_fA e_ddot_A``, so
    ``Mt = [[I4, 0], [M_fA, M_ff]]``. :func:`lagrange_eq30_dense` evaluates Eq. 30 literally
    (with the paper's ``M^-1 f`` inside Eq. 29 read as ``A M^-1 f``) and the tests check that
    the two agree. ``Lambda`` follows from the A rows of Eq. 24.
``eliminated``
    ``q = e_f``: node A's coordinates are prescribed exactly, ``e_A = d(t)``, and only the free
    coordinates are integrated: ``M_ff e_ddot_f = f_f(e) - M_fA d_ddot``; ``Mt = M_ff``.

The kernel data tuple ``sysd`` is built by :class:`System`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numba import njit

from .ancf.mesh import BAND, WIDTH, assemble_force, assemble_force_ws, band_lu, band_solve
from .constraints import DEFAULT_ALPHA, DEFAULT_BETA, joint_target
from .flapping import Program
from .wing import WingModel

ELIMINATED = 0
LAGRANGE = 1


class Formulation:
    """Base of the formulations; subclasses are registered by ``name``."""

    name = ""
    code = -1
    description = ""
    registry: dict[str, type[Formulation]] = {}

    def __init_subclass__(cls, **kw):
        super().__init_subclass__(**kw)
        Formulation.registry[cls.name] = cls

    @classmethod
    def get(cls, name: str) -> type[Formulation]:
        try:
            return cls.registry[name]
        except KeyError:
            raise ValueError(
                f"formulation {name!r} is not known; allowed: {', '.join(sorted(cls.registry))}"
            ) from None


class Lagrange(Formulation):
    name = "lagrange"
    code = LAGRANGE
    description = "Lagrange multipliers with Baumgarte stabilisation (Eqs. 26-30)"


class Eliminated(Formulation):
    name = "eliminated"
    code = ELIMINATED
    description = "node A prescribed exactly; only the free coordinates are integrated"


# --- kernels ------------------------------------------------------------------------------


@njit(cache=True, inline="always")
def expand(t, q, v, sysd, e, ed, acc_a):
    """Full coordinates ``e, e_dot`` and node A's acceleration ``acc_a`` (4) at time ``t``.

    For ``lagrange`` ``acc_a`` is the stabilised constraint acceleration of Eq. 26, for
    ``eliminated`` it is ``b(t)``. Returns ``theta``.
    """
    ip, fp = sysd[0], sysd[1]
    factors, starts = sysd[9], sysd[10]
    ws = sysd[11]
    d = ws[5]
    dd = ws[6]
    th = joint_target(t, factors, starts, fp[3], d, dd, acc_a)
    n = e.shape[0]
    if ip[1] == LAGRANGE:
        e[:] = q
        ed[:] = v
        alpha, beta = fp[4], fp[5]
        for i in range(4):
            acc_a[i] -= 2.0 * alpha * (v[i] - dd[i]) + beta * beta * (q[i] - d[i])
    else:
        e[:4] = d
        ed[:4] = dd
        e[4:n] = q
        ed[4:n] = v
    return th


@njit(cache=True, inline="always")
def _force(e, sysd, f, kband, want):
    ip, fp = sysd[0], sysd[1]
    ws = sysd[11]
    return assemble_force_ws(
        e, ip[0], fp[0], fp[1], fp[2], ip[2], sysd[2], sysd[3], sysd[4], sysd[5], f, kband, want,
        ws[7], ws[8],
    )


@njit(cache=True)
def acceleration(t, q, v, sysd, a):
    """``q_ddot`` into ``a``; returns the largest element chord strain (divergence check)."""
    ip = sysd[0]
    mband, mff_lu = sysd[6], sysd[7]
    n = 4 * (ip[0] + 1)
    ws = sysd[11]
    e, ed, f, acc_a, kdummy = ws[0], ws[1], ws[2], ws[4], ws[10]
    expand(t, q, v, sysd, e, ed, acc_a)
    worst = _force(e, sysd, f, kdummy, False)
    # rhs of the free rows: f_f - M_fA acc_a
    rhs = ws[3][4:]
    rhs[:] = f[4:]
    for i in range(4, min(n, 4 + BAND + 1)):
        for j in range(max(0, i - BAND), 4):
            rhs[i - 4] -= mband[i, BAND + j - i] * acc_a[j]
    band_solve(mff_lu, rhs)
    if ip[1] == LAGRANGE:
        a[:4] = acc_a
        a[4:] = rhs
    else:
        a[:] = rhs
    return worst


@njit(cache=True)
def residual(t, q, v, acc, sysd, r):
    """``r = Mt acc - F(t, q, v)``; returns the largest chord strain."""
    ip = sysd[0]
    mband = sysd[6]
    n = 4 * (ip[0] + 1)
    ws = sysd[11]
    e, ed, f, full, acc_a, kdummy = ws[0], ws[1], ws[2], ws[3], ws[4], ws[10]
    expand(t, q, v, sysd, e, ed, acc_a)
    worst = _force(e, sysd, f, kdummy, False)
    if ip[1] == LAGRANGE:
        full[:] = acc
        for i in range(4):
            r[i] = acc[i] - acc_a[i]
        off = 0
    else:
        full[:4] = acc_a
        full[4:] = acc
        off = 4
    # free rows: (M full)_f - f_f
    for i in range(4, n):
        s = 0.0
        for j in range(max(0, i - BAND), min(n, i + BAND + 1)):
            s += mband[i, BAND + j - i] * full[j]
        r[i - off] = s - f[i]
    return worst


@njit(cache=True)
def newton_matrix(t, q, v, sysd, c1, c2, out):
    """Banded ``Mt - c1 dF/dq_dot - c2 dF/dq`` at ``(t, q, v)`` into ``out``.

    ``dF/dq`` is the analytic tangent of the elastic force; ``dF/dq_dot`` is non-zero only for
    the Baumgarte rows. Returns False if the tangent is not finite.
    """
    ip, fp = sysd[0], sysd[1]
    mt = sysd[8]
    ws = sysd[11]
    e, ed, f, acc_a, kb = ws[0], ws[1], ws[2], ws[4], ws[9]
    expand(t, q, v, sysd, e, ed, acc_a)
    _force(e, sysd, f, kb, True)
    nq = mt.shape[0]
    off = 0 if ip[1] == LAGRANGE else 4
    for i in range(nq):
        for k in range(WIDTH):
            out[i, k] = mt[i, k]
    if ip[1] == LAGRANGE:
        alpha, beta = fp[4], fp[5]
        for i in range(4):
            out[i, BAND] += c1 * 2.0 * alpha + c2 * beta * beta
        for i in range(4, nq):
            for k in range(WIDTH):
                out[i, k] -= c2 * kb[i, k]
    else:
        for i in range(nq):
            for k in range(WIDTH):
                j = i + k - BAND
                if 0 <= j < nq:
                    out[i, k] -= c2 * kb[i + off, k]
    for i in range(nq):
        for k in range(WIDTH):
            if not np.isfinite(out[i, k]):
                return False
    return True


@njit(cache=True)
def stiffness_band(t, q, v, sysd, out):
    """Banded ``dF/dq`` in the integrated coordinates at ``(t, q, v)`` into ``out``.

    Rows of node A in the Lagrange form carry the Baumgarte term ``-beta^2``; ``dF/dq_dot`` is
    ``-2 alpha`` on the same rows and zero elsewhere. Returns False if not finite.
    """
    ip, fp = sysd[0], sysd[1]
    ws = sysd[11]
    e, ed, f, acc_a, kb = ws[0], ws[1], ws[2], ws[4], ws[9]
    expand(t, q, v, sysd, e, ed, acc_a)
    _force(e, sysd, f, kb, True)
    nq = out.shape[0]
    if ip[1] == LAGRANGE:
        beta = fp[5]
        for i in range(4):
            for k in range(WIDTH):
                out[i, k] = 0.0
            out[i, BAND] = -beta * beta
        for i in range(4, nq):
            for k in range(WIDTH):
                out[i, k] = kb[i, k]
    else:
        for i in range(nq):
            for k in range(WIDTH):
                j = i + k - BAND
                out[i, k] = kb[i + 4, k] if 0 <= j < nq else 0.0
    for i in range(nq):
        for k in range(WIDTH):
            if not np.isfinite(out[i, k]):
                return False
    return True


# --- the Python side -------------------------------------------------------------------


@dataclass
class System:
    """A wing, a flapping program and a formulation, ready for an integrator."""

    wing: WingModel
    program: Program
    formulation: str = "lagrange"
    alpha: float = DEFAULT_ALPHA
    beta: float = DEFAULT_BETA
    sysd: tuple = field(init=False, repr=False)

    def __post_init__(self) -> None:
        form = Formulation.get(self.formulation)
        for name in ("alpha", "beta"):
            val = getattr(self, name)
            if not (np.isfinite(val) and val >= 0):
                raise ValueError(f"baumgarte {name} = {val!r}: must be a finite number >= 0")
        w = self.wing
        n = w.mesh.coordinates
        mband = w.mass_band
        mff = mband[4:].copy()
        for i in range(mff.shape[0]):  # drop the couplings to node A
            for k in range(WIDTH):
                if i + k - BAND < 0:
                    mff[i, k] = 0.0
        mff_lu = mff.copy()
        if not band_lu(mff_lu):
            raise ValueError("the mass matrix is singular")
        if form.code == LAGRANGE:
            mt = mband.copy()
            mt[:4] = 0.0
            mt[:4, BAND] = 1.0
        else:
            mt = mff
        kt4, ka4 = w.element_factors
        gx, gw = w.gauss
        ip = np.array([w.elements, form.code, w.elastic_code], dtype=np.int64)
        fp = np.array(
            [w.mesh.element_length, w.ea, w.ei, w.inner_length, self.alpha, self.beta]
        )
        factors, starts = self.program.table()
        # scratch for the kernels: e, e_dot, f, full acceleration, acc_A, d, d_dot, element
        # force, element tangent, banded tangent, dummy (not thread-safe: one run at a time)
        ws = (
            np.empty(n), np.empty(n), np.empty(n), np.empty(n), np.empty(4), np.empty(4),
            np.empty(4), np.empty(8), np.empty((8, 8)), np.empty((n, WIDTH)), np.empty((1, 1)),
        )
        self.sysd = (ip, fp, kt4, ka4, gx, gw, mband, mff_lu, mt, factors, starts, ws)
        self._n = n

    @property
    def code(self) -> int:
        return int(self.sysd[0][1])

    @property
    def size(self) -> int:
        """Number of integrated coordinates."""
        return self._n if self.code == LAGRANGE else self._n - 4

    def initial_state(self, t0: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """Straight wing at rest, node A on the joint: ``Phi(0) = 0``, ``Phi_dot(0) = 0``.

        For HF, theta_dot(0) != 0: node A's coordinates move with the joint from t = 0 (the
        consistent choice, PAPER_NOTES finding 5); the rest of the wing starts at rest.
        """
        th, thd, _ = self.program(t0)
        e = self.wing.straight(float(th[0]))
        ed = np.zeros_like(e)
        c, s = np.cos(th[0]), np.sin(th[0])
        li = self.wing.inner_length
        ed[:4] = (-li * thd[0] * s, li * thd[0] * c, -thd[0] * s, thd[0] * c)
        if self.code == LAGRANGE:
            return e, ed
        return e[4:].copy(), ed[4:].copy()

    def full(self, t, q, v) -> tuple[np.ndarray, np.ndarray, float]:
        """Full ``e, e_dot`` and theta at one time."""
        e = np.empty(self._n)
        ed = np.empty(self._n)
        acc = np.empty(4)
        th = expand(float(t), np.ascontiguousarray(q), np.ascontiguousarray(v), self.sysd, e, ed, acc)
        return e, ed, th

    def acceleration(self, t, q, v) -> np.ndarray:
        a = np.empty(self.size)
        acceleration(float(t), np.ascontiguousarray(q), np.ascontiguousarray(v), self.sysd, a)
        return a


def lagrange_eq30_dense(wing: WingModel, program: Program, t, e, ed, alpha, beta) -> tuple:
    """Eq. 30 evaluated literally with dense matrices: ``(e_ddot, Lambda)``. For tests."""
    from .ancf.mesh import band_to_dense

    n = e.size
    m = band_to_dense(wing.mass_band)
    minv = np.linalg.inv(m)
    amat = np.zeros((4, n))
    amat[:, :4] = np.eye(4)
    f = np.empty(n)
    assemble_force(e, *wing.kernel_args(), f, np.empty((1, 1)), False)
    d, dd, b = np.empty(4), np.empty(4), np.empty(4)
    factors, starts = program.table()
    joint_target(float(t), factors, starts, wing.inner_length, d, dd, b)
    phi = amat @ e - d
    phid = amat @ ed - dd
    s = np.linalg.inv(amat @ minv @ amat.T)
    lam = s @ (-b + 2 * alpha * phid + beta**2 * phi + amat @ minv @ f)  # Eq. 29
    acc = minv @ (f - amat.T @ lam)  # Eq. 27 / 30
    return acc, lam
