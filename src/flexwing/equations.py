"""Equations of motion of the constrained wing, in the two selectable formulations.

Both are written as ``Mt q_ddot = F(t, q, q_dot)`` with a constant banded ``Mt``, which is
what every integrator of :mod:`flexwing.integrators` consumes, through ``Mt^-1 F``
(:func:`acceleration`), ``K = -dF/dq`` and ``C = -dF/dq_dot`` (:func:`jacobians`), never
through the formulation:

``lagrange`` (Eqs. 26-30)
    ``q = e``, all ``4(n_e+1)`` coordinates. With ``A = [I4 0]`` (Eq. 21), the multiplier
    elimination of Eq. 30 splits exactly into ``e_ddot_A = b - 2 alpha Phi_dot - beta^2 Phi``
    (the stabilised constraint, Eq. 26, a term of its own: :func:`stabilised_constraint`) and
    ``M_ff e_ddot_f + M_fA e_ddot_A = f_f``, so ``Mt = [[I4, 0], [M_fA, M_ff]]``.
    :func:`lagrange_eq30_dense` evaluates Eq. 30 literally (with the paper's ``M^-1 f``
    inside Eq. 29 read as ``A M^-1 f``) and the tests check that the two agree. ``Lambda``
    follows from the A rows of Eq. 24.
``eliminated``
    ``q = e_f``: node A's coordinates are prescribed exactly, ``e_A = d(t)``, and only the free
    coordinates are integrated: ``M_ff e_ddot_f = f_f(e) - M_fA d_ddot``; ``Mt = M_ff``.

The kernel data is a :data:`SystemData` record built by :class:`System`.
"""

from __future__ import annotations

from collections import namedtuple
from dataclasses import dataclass, field

import numpy as np
from numba import njit
from numba.extending import overload

from .ancf.banded import (BAND, WIDTH, band_cholesky, band_cholesky_solve, band_lu, band_matvec,
                          band_solve, band_to_dense)
from .constraints import DEFAULT_ALPHA, DEFAULT_BETA, joint_target
from .flapping import Program
from .forces import Forces, Scratch, new_scratch, physical_force, structural_force
from .forces.aero import AeroModel, NoAero, added_mass_force, strip_forces_free
from .forces.records import is_record as _is_record
from .forces.damping import DampingModel
from .forces.loads import Gravity, forces_for
from .validation import is_finite_number
from .wing import WingModel

ELIMINATED = 0
LAGRANGE = 1

#: The prescribed joint: inner-wing length and the flapping program's table (Eqs. 17-21).
Joint = namedtuple("Joint", ["inner_length", "factors", "starts"])
#: Baumgarte parameters of Eq. 26 [1/s].
Stabilisation = namedtuple("Stabilisation", ["alpha", "beta"])
#: Scratch of the system kernels (one run at a time): full coordinates ``e``, ``ed``; the
#: physical force ``f`` and its banded Jacobians ``kq = df/de``, ``kv = df/de_dot``; node A's
#: target ``d``, ``dd``, ``b``; ``fq`` the force in the integrated coordinates; element scratch.
Work = namedtuple("Work", ["e", "ed", "f", "kq", "kv", "d", "dd", "b", "fq", "scratch"])
#: Everything the integrators' kernels need. ``mass`` is the full banded mass matrix, ``mt``
#: the banded ``Mt`` of the integrated coordinates and ``mt_lu`` its factors.
SystemData = namedtuple(
    "SystemData", ["formulation", "forces", "joint", "stabilisation", "mass", "mt", "mt_lu", "work"]
)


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


@njit(cache=True)
def expand(t, q, v, sd, e, ed):
    """Full coordinates ``e, e_dot`` at time ``t``; node A's target into ``sd.work.d, dd, b``.

    Returns ``theta``.
    """
    w = sd.work
    return _expand(t, q, v, sd.formulation, sd.joint, w.d, w.dd, w.b, e, ed)


@njit(cache=True, inline="always")
def _expand(t, q, v, formulation, joint, d, dd, b, e, ed):
    """:func:`expand` on plain arrays (the hot path passes no large records)."""
    th = joint_target(t, joint.factors, joint.starts, joint.inner_length, d, dd, b)
    n = e.shape[0]
    off = 0
    if formulation != LAGRANGE:
        off = 4
        for i in range(4):
            e[i] = d[i]
            ed[i] = dd[i]
    for i in range(off, n):
        e[i] = q[i - off]
        ed[i] = v[i - off]
    return th


@njit(cache=True)
def expand_samples(ts, qs, vs, accs, sd, es, eds, eddots):
    """:func:`expand` at every sample time ``ts`` (rows of ``qs``, ``vs`` into ``es``,
    ``eds``); if ``eddots`` has rows, the accelerations ``accs`` too (node A's: ``b(t)`` in
    the eliminated form)."""
    w = sd.work
    for k in range(ts.shape[0]):
        expand(ts[k], qs[k], vs[k], sd, es[k], eds[k])
        if eddots.shape[0] > 0:
            off = eddots.shape[1] - accs.shape[1]
            for i in range(off):
                eddots[k, i] = w.b[i]
            for i in range(off, eddots.shape[1]):
                eddots[k, i] = accs[k, i - off]


@njit(cache=True, inline="always")
def stabilised_constraint(q, v, d, dd, b, alpha, beta, fq, kq, cq, want_jacobians):
    """The rows of node A in the Lagrange form (Eq. 26): ``F_A = b - 2 alpha Phi_dot -
    beta^2 Phi``, ``K_A = beta^2 I``, ``C_A = 2 alpha I``."""
    alpha2 = 2.0 * alpha
    beta2 = beta * beta
    for i in range(4):
        fq[i] = b[i] - alpha2 * (v[i] - dd[i]) - beta2 * (q[i] - d[i])
    if want_jacobians:
        for i in range(4):
            for k in range(WIDTH):
                kq[i, k] = 0.0
                cq[i, k] = 0.0
            kq[i, BAND] = beta2
            cq[i, BAND] = alpha2


@njit(cache=True, inline="always")
def rhs_jacobians(t, q, v, sd, fq, kq, cq):
    """``F(t, q, v)`` into ``fq``, and ``K = -dF/dq`` into ``kq`` and ``C = -dF/dq_dot`` into
    ``cq`` (banded, integrated coordinates); see :func:`acceleration` for ``F``."""
    w = sd.work
    e, ed, f, fkq, fkv, d, dd, b = w.e, w.ed, w.f, w.kq, w.kv, w.d, w.dd, w.b
    _expand(t, q, v, sd.formulation, sd.joint, d, dd, b, e, ed)
    worst = physical_force(t, e, ed, sd.forces, w.scratch, f, fkq, fkv, True)
    n = e.shape[0]
    if sd.formulation == LAGRANGE:
        st = sd.stabilisation
        stabilised_constraint(q, v, d, dd, b, st.alpha, st.beta, fq, kq, cq, True)
        for i in range(4, n):
            fq[i] = f[i]
            for k in range(WIDTH):
                kq[i, k] = -fkq[i, k]
                cq[i, k] = -fkv[i, k]
    else:
        eliminated_force(f, sd.mass, b, fq)
        for i in range(4, n):
            for k in range(WIDTH):
                if i + k - BAND >= 4:
                    kq[i - 4, k] = -fkq[i, k]
                    cq[i - 4, k] = -fkv[i, k]
                else:
                    kq[i - 4, k] = 0.0
                    cq[i - 4, k] = 0.0
    return worst


@njit(cache=True)
def eliminated_force(f, mass, b, fq):
    """``F = f_f - M_fA b`` of the eliminated form into ``fq`` (node A's acceleration ``b``
    prescribed)."""
    n = f.shape[0]
    for i in range(4, n):
        s = f[i]
        for j in range(max(0, i - BAND), 4):
            s -= mass[i, BAND + j - i] * b[j]
        fq[i - 4] = s


@njit(cache=True)
def acceleration(t, q, v, sd, a):
    """``q_ddot = Mt^-1 F(t, q, v)`` into ``a``; returns the largest axial strain.

    The hot path of every integrator, written out in one body: each compiled call that
    passes the system record takes a reference count per array of it.
    """
    w = sd.work
    e, ed, f, d, dd, b = w.e, w.ed, w.f, w.d, w.dd, w.b
    _expand(t, q, v, sd.formulation, sd.joint, d, dd, b, e, ed)
    # the air's loads, which depend on the acceleration, are added as it is solved for
    worst = structural_force(t, e, ed, sd.forces, w.scratch, f, w.kq, w.kv, False)
    n = e.shape[0]
    if sd.formulation == LAGRANGE:
        st = sd.stabilisation
        stabilised_constraint(q, v, d, dd, b, st.alpha, st.beta, a, w.kq, w.kv, False)
        for i in range(4, n):
            a[i] = f[i]
    else:
        eliminated_force(f, sd.mass, b, a)
    solve_acceleration(t, e, ed, sd, sd.forces.aero, a)
    return worst


def solve_acceleration(t, e, ed, sd, ar, a):
    """``a <- Mt^-1 a`` (``a`` holds ``F`` without the air); with aerodynamics
    ``(Mt + M_a) a = F + f_a(a_k)`` (compiled code only: an overload, resolved on the type
    of ``ar``)."""
    raise NotImplementedError("solve_acceleration is called from compiled kernels only")


@overload(solve_acceleration, inline="always")
def _solve_acceleration(t, e, ed, sd, ar, a):
    if _is_record(ar, NoAero):
        def plain(t, e, ed, sd, ar, a):
            band_solve(sd.mt_lu, a)
        return plain

    def solve(t, e, ed, sd, ar, a):
        _aero_solve(t, e, ed, sd.formulation, sd.mt, sd.work.f, sd.work.b, ar, a)
    return solve


@njit(cache=True, inline="always")
def _aero_solve(t, e, ed, formulation, mt, f, b, ar, a):
    """``(M_ff + M_a) a_f = F_f + f_a(a_k) - M_fA a_A`` for the acceleration (``F`` in ``a``
    on entry, without the air): the strips at the known part ``a_k`` of the acceleration
    (node A's, ``a_A``: the stabilised constraint's in the Lagrange form, ``b(t)`` in the
    eliminated form; zero elsewhere), their added mass on the free block assembled on (the
    lower half of) ``M_ff``, which stays symmetric positive definite: one banded Cholesky
    factorisation. Exact, as ``f_a`` is linear in the acceleration (``df_a/da = -M_a``). On
    exit ``ar.acc`` holds the full acceleration and ``f`` the physical force at it, air
    included:
    ``f_a(a) = f_a(a_k) - M_a (a - a_k)``."""
    n = f.shape[0]
    lagrange = formulation == LAGRANGE
    off = 0 if lagrange else 4  # the row of a and Mt of full coordinate i is i - off
    m = ar.m
    acc = ar.acc
    fa = ar.fa
    for i in range(4):
        acc[i] = a[i] if lagrange else b[i]
    for i in range(4, n):
        acc[i] = 0.0
    for r in range(n - 4):  # the lower half of M_ff, all the Cholesky factorisation reads
        for k in range(BAND + 1):
            m[r, k] = mt[r + 4 - off, k]
    if lagrange:  # node 1's couplings to node A dropped (the eliminated Mt has none)
        for r in range(4):
            for k in range(BAND - r):
                m[r, k] = 0.0
    strip_forces_free(t, e, ed, acc, ar.section, ar.strips, ar.factors, ar.starts, ar.shift,
                      fa, m)
    for i in range(4, n):
        s = a[i - off] + fa[i]
        if lagrange:  # the eliminated form's F holds -M_fA b already
            for j in range(max(0, i - BAND), 4):
                s -= mt[i, BAND + j - i] * acc[j]
        a[i - off] = s
    free = a[4 - off:]
    if not band_cholesky(m):
        free[:] = np.nan  # not positive definite: the integrator sees a non-finite result
    band_cholesky_solve(m, free)
    for i in range(4, n):
        acc[i] = free[i - 4]
    added_mass_force(ar.strips, acc, 4, fa)  # at the change from the known part
    for i in range(n):
        f[i] += fa[i]


@njit(cache=True)
def residual(t, q, v, acc, sd, r):
    """``r = Mt (acc - Mt^-1 F(t, q, v))`` (with aerodynamics the :func:`iteration_mass` in
    place of ``Mt`` and its acceleration); returns the largest axial strain."""
    a = sd.work.fq
    worst = acceleration(t, q, v, sd, a)
    for i in range(a.shape[0]):
        a[i] = acc[i] - a[i]
    band_matvec(iteration_mass(sd), a, r)
    return worst


def _field_type(record_type, name: str):
    """The numba type of field ``name`` of a namedtuple's numba type (in an overload)."""
    return record_type.types[record_type.fields.index(name)]


def iteration_mass(sd):
    """The mass of the implicit integrators' iteration matrices: ``Mt``, or with aerodynamics
    ``Mt + M_a`` at the last tangent (:func:`jacobians`), the same array throughout a run
    (compiled code only: resolved on the type of the system's air record, which the
    integrators need not know of)."""
    raise NotImplementedError("iteration_mass is called from compiled kernels only")


@overload(iteration_mass, inline="always")
def _iteration_mass(sd):
    if _is_record(_field_type(_field_type(sd, "forces"), "aero"), NoAero):
        return lambda sd: sd.mt
    return lambda sd: sd.forces.aero.mt_eff[: sd.mt.shape[0]]


def refresh_iteration_mass(sd, ar):
    """``ar.mt_eff = Mt + M_a`` (compiled code only; nothing without aerodynamics)."""
    raise NotImplementedError("refresh_iteration_mass is called from compiled kernels only")


@overload(refresh_iteration_mass, inline="always")
def _refresh_iteration_mass(sd, ar):
    if _is_record(ar, NoAero):
        def nothing(sd, ar):
            return None
        return nothing

    def impl(sd, ar):
        _effective_mass(sd.formulation, sd.mt, ar.ma, ar.mt_eff)
    return impl


@njit(cache=True)
def _effective_mass(formulation, mt, ma, out):
    """``out = Mt + M_a`` on the rows of the free coordinates (the columns the formulation
    integrates)."""
    n = ma.shape[0]
    off = 0 if formulation == LAGRANGE else 4
    for r in range(mt.shape[0]):
        for k in range(WIDTH):
            out[r, k] = mt[r, k]
    for i in range(4, n):
        for k in range(max(0, BAND + off - i), min(WIDTH, BAND + n - i)):
            out[i - off, k] += ma[i, k]


@njit(cache=True)
def jacobians(t, q, v, sd, kq, cq):
    """Banded ``K = -dF/dq`` and ``C = -dF/dq_dot`` at ``(t, q, v)``; False if not finite.
    With aerodynamics it also refreshes the :func:`iteration_mass`."""
    rhs_jacobians(t, q, v, sd, sd.work.fq, kq, cq)
    refresh_iteration_mass(sd, sd.forces.aero)
    total = 0.0  # finite only if every entry is (or on overflow: refused as well)
    for i in range(kq.shape[0]):
        for k in range(WIDTH):
            total += kq[i, k] + cq[i, k]
    return bool(np.isfinite(total))


@njit(cache=True)
def full_acceleration(t, q, v, sd, a, acc):
    """The full ``e_ddot`` into ``acc`` from the integrated ``q_ddot = a`` (node A's rows:
    ``b(t)`` in the eliminated form); ``sd.work`` holds ``e``, ``ed`` and ``f`` of ``t``."""
    acceleration(t, q, v, sd, a)
    off = acc.shape[0] - a.shape[0]  # 0 in the Lagrange form, node A's 4 in the eliminated
    b = sd.work.b
    for i in range(off):
        acc[i] = b[i]
    for i in range(a.shape[0]):
        acc[off + i] = a[i]


# --- the Python side -------------------------------------------------------------------


def _constrained_mass(mass: np.ndarray, formulation: int) -> np.ndarray:
    """``Mt`` (banded) of the formulation from the full banded mass matrix."""
    if formulation == LAGRANGE:
        mt = mass.copy()
        mt[:4] = 0.0
        mt[:4, BAND] = 1.0
        return mt
    mff = mass[4:].copy()
    for i in range(mff.shape[0]):  # drop the couplings to node A
        for k in range(WIDTH):
            if i + k - BAND < 0:
                mff[i, k] = 0.0
    return mff


@dataclass(frozen=True)
class System:
    """A wing, a flapping program, the loads, the damping and a formulation, ready for an
    integrator.

    Immutable: the kernel record :attr:`data` is built once from the fields.
    """

    wing: WingModel
    program: Program
    formulation: str = "lagrange"
    alpha: float = DEFAULT_ALPHA
    beta: float = DEFAULT_BETA
    gravity: Gravity = Gravity()
    damping: DampingModel = DampingModel()
    aero: AeroModel = AeroModel()
    data: SystemData = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        form = Formulation.get(self.formulation)
        for name in ("alpha", "beta"):
            val = getattr(self, name)
            if not is_finite_number(val) or val < 0:
                raise ValueError(f"baumgarte {name} = {val!r}: must be a finite number >= 0")
        w = self.wing
        n = w.mesh.coordinates
        mass = w.mass_band
        mt = _constrained_mass(mass, form.code)
        mt_lu = mt.copy()
        if not band_lu(mt_lu):
            raise ValueError("the mass matrix is singular")
        factors, starts = self.program.table()
        work = Work(
            np.empty(n), np.empty(n), np.empty(n), np.empty((n, WIDTH)), np.empty((n, WIDTH)),
            np.empty(4), np.empty(4), np.empty(4), np.empty(n), new_scratch(),
        )
        data = SystemData(
            form.code,
            # the damping's rigid frame shares the joint's program table (updated in place
            # by a servo, flexwing.resonance)
            forces_for(w, self.gravity, damping=self.damping, program=self.program,
                       table=(factors, starts), aero=self.aero),
            Joint(float(w.inner_length), factors, starts),
            Stabilisation(float(self.alpha), float(self.beta)),
            mass, mt, mt_lu, work,
        )
        object.__setattr__(self, "data", data)

    @property
    def forces(self) -> Forces:
        return self.data.forces

    @property
    def lagrange(self) -> bool:
        return self.data.formulation == LAGRANGE

    @property
    def integrated(self) -> slice:
        """The integrated coordinates within the full vector: all of them (Lagrange) or the
        free ones (eliminated)."""
        n = self.wing.mesh.coordinates
        return slice(0, n) if self.lagrange else self.wing.family.free(n)

    @property
    def size(self) -> int:
        """Number of integrated coordinates."""
        part = self.integrated
        return part.stop - part.start

    def reduce(self, e: np.ndarray, ed: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Integrated coordinates ``(q, v)`` of the full ``(e, e_dot)``."""
        part = self.integrated
        return np.array(e[part], dtype=float), np.array(ed[part], dtype=float)

    def joint_state(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Node A's prescribed ``(d, d_dot)`` at ``t``."""
        size = self.wing.family.node_size
        d, dd, b = np.empty(size), np.empty(size), np.empty(size)
        jt = self.data.joint
        joint_target(float(t), jt.factors, jt.starts, jt.inner_length, d, dd, b)
        return d, dd

    def initial_state(self, t0: float = 0.0, shape: np.ndarray | None = None):
        """``(q, v)``: the wing at rest in ``shape`` (full coordinates, default straight along
        the inner wing), node A on the joint: ``Phi(0) = 0``, ``Phi_dot(0) = 0``.

        For HF, theta_dot(0) != 0: node A's coordinates move with the joint from t = 0 (the
        consistent choice); the rest of the wing starts at rest.
        """
        th, _, _ = self.program(t0)
        e = self.wing.straight(float(th[0])) if shape is None else np.array(shape, dtype=float)
        d, dd = self.joint_state(t0)
        root = self.wing.family.root
        e[root] = d
        ed = np.zeros_like(e)
        ed[root] = dd
        return self.reduce(e, ed)

    def full(self, t, q, v) -> tuple[np.ndarray, np.ndarray, float]:
        """Full ``e, e_dot`` and theta at one time."""
        e = np.empty(self.wing.mesh.coordinates)
        ed = np.empty_like(e)
        th = expand(float(t), np.ascontiguousarray(q, dtype=float),
                    np.ascontiguousarray(v, dtype=float), self.data, e, ed)
        return e, ed, th

    def acceleration(self, t, q, v) -> np.ndarray:
        a = np.empty(self.size)
        acceleration(float(t), np.ascontiguousarray(q, dtype=float),
                     np.ascontiguousarray(v, dtype=float), self.data, a)
        return a


@njit(cache=True)
def _force_only(t, e, ed, forces, scratch, f, kq, kv):
    """:func:`~flexwing.forces.physical_force` without Jacobians (a constant flag: the element
    kernels compiled for the dynamics serve, not a third version for a run-time flag)."""
    return physical_force(t, e, ed, forces, scratch, f, kq, kv, False)


@njit(cache=True)
def _force_and_tangent(t, e, ed, forces, scratch, f, kq, kv):
    """:func:`~flexwing.forces.physical_force` with Jacobians (see :func:`_force_only`)."""
    return physical_force(t, e, ed, forces, scratch, f, kq, kv, True)


def physical_force_at(forces: Forces, e, ed=None, t: float = 0.0, jacobians: bool = False):
    """``f``, and with ``jacobians`` the dense ``df/de`` and ``df/de_dot``, at one state
    (full coordinates). The Python face of :func:`flexwing.forces.physical_force`."""
    e = np.ascontiguousarray(e, dtype=float)
    ed = np.zeros_like(e) if ed is None else np.ascontiguousarray(ed, dtype=float)
    n = e.size
    f = np.empty(n)
    kq = np.empty((n, WIDTH))
    kv = np.empty((n, WIDTH))
    kernel = _force_and_tangent if jacobians else _force_only
    kernel(float(t), e, ed, forces, new_scratch(), f, kq, kv)
    if not jacobians:
        return f
    return f, band_to_dense(kq), band_to_dense(kv)


def lagrange_eq30_dense(system: System, t, e, ed) -> tuple:
    """Eq. 30 evaluated literally with dense matrices: ``(e_ddot, Lambda)``. For tests."""
    n = e.size
    m = band_to_dense(system.data.mass)
    minv = np.linalg.inv(m)
    amat = np.zeros((4, n))
    amat[:, :4] = np.eye(4)
    f = physical_force_at(system.forces, e, ed, t)
    d, dd, b = np.empty(4), np.empty(4), np.empty(4)
    jt = system.data.joint
    joint_target(float(t), jt.factors, jt.starts, jt.inner_length, d, dd, b)
    alpha, beta = system.alpha, system.beta
    phi = amat @ e - d
    phid = amat @ ed - dd
    s = np.linalg.inv(amat @ minv @ amat.T)
    lam = s @ (-b + 2 * alpha * phid + beta**2 * phi + amat @ minv @ f)  # Eq. 29
    acc = minv @ (f - amat.T @ lam)  # Eq. 27 / 30
    return acc, lam


__all__ = [
    "Formulation", "System", "SystemData", "Work", "Joint", "Stabilisation", "Scratch",
    "acceleration", "residual", "jacobians", "rhs_jacobians", "expand", "full_acceleration",
    "physical_force_at", "lagrange_eq30_dense",
]
