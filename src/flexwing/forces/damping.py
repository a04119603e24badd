"""Structural damping as a force term: Rayleigh or Kelvin-Voigt (viscoelastic).

The paper's wing has no dissipation (``model = "none"``, the default). Two models, for both
elastic models, selected by :class:`DampingModel` (the ``[damping]`` section):

``viscoelastic``: Kelvin-Voigt dissipation on the element's own strain measures (Garcia
    Vallejo, Valverde & Dominguez, Nonlinear Dynamics 42, 2005):
    ``f_d = -int (EA tau_a eps_dot d(eps)/de + EI tau_b kappa_dot d(kappa)/de) ds``, with the
    retardation times ``tau_a`` (axial) and ``tau_b`` (bending) [s]. The exact model's
    measures are ``eps = |r'| - 1`` and ``kappa = r' x r'' / |r'|^2`` at its Gauss points:
    objective (no dissipation in any rigid motion), and the dissipation power is
    ``D = -f_d . e_dot = int (EA tau_a eps_dot^2 + EI tau_b kappa_dot^2) ds >= 0``. The
    paper's are the chord strain ``eps_bar`` of Eq. 13 (objective) and the linear bending of
    Eq. 15 (``-K_t e`` for the elastic force, so ``-tau_b K_t e_dot`` here):
    ``D = tau_a eps_bar_dot^2 int EA ds + tau_b e_dot^T K_t e_dot >= 0``; like Eq. 15 itself
    its rate ``r''_dot`` is not objective: a bent wing turning as a whole at ``omega``
    dissipates ``2 tau_b omega^2 U_b``, about ``(theta_dot / omega_1)^2`` (~1 % on Model 1)
    of what the vibration itself dissipates. The Jacobians ``df/de``, ``df/de_dot`` are exact.

``rayleigh``: ``C = alpha M + beta K``.

    * ``beta K``: ``K`` is the *material* part of the elastic tangent at the *current* state,
      ``K_m(e) = int (EA B_eps B_eps^T + EI B_kappa B_kappa^T) ds`` (``B = d(strain)/de``, the
      Gauss-Newton part of the Hessian of the strain energy), so that ``beta K_m(e) e_dot`` is
      exactly the Kelvin-Voigt force above with ``tau_a = tau_b = beta``. At the straight,
      unstressed configuration ``K_m`` equals the whole elastic tangent ``K0`` of either
      model (there is no stress, so no geometric stiffness), and the modal damping ratios of
      the linearisation are exactly ``zeta_n = alpha / (2 omega_n) + beta omega_n / 2``.
      Why not the whole tangent, as Exudyn's and Chrono's stiffness-proportional damping
      does: the geometric part makes the exact model's tangent indefinite under compression
      (it would feed energy in) and the paper model's is not symmetric. Why not the constant
      ``K0`` (rotated with the flapping frame): its axial stiffness, fixed in the frame, is
      struck at first order by the bending of the wing (a bent element's chord turns out of
      the frame's axis); on Model 1 at ``ratio = 0.02`` it dissipated 119 J, fifty times
      the wing's peak mechanical energy (2.4 J), and cut the tip height from 0.804 m to
      0.479 m (below the rigid wing's 0.761 m).
    * ``alpha M``: acts on the motion *relative to the rigid flapping wing*, ``f_d = -alpha M
      (e_dot - v_F(t))``, with ``v_F`` the velocity of the rigid straight wing turning at the
      prescribed ``theta_dot`` about the joint O (positions ``theta_dot (L_i + s_k) n``,
      slopes ``theta_dot n``, ``n = (-sin theta, cos theta)``). An absolute ``alpha M
      e_dot`` would brake the whole flapping wing like a viscous fluid. The term acts between
      the wing and the rigid frame, and the actuator supplies the frame's reaction: the torque
      ``tau_d = f_d . dv_F/dtheta_dot`` (:func:`dissipation_samples`) is part of the actuator
      torque, so that the actuator work balances the change of mechanical energy plus the
      dissipated energy ``int D dt``, ``D = alpha w^T M w >= 0`` (``w = e_dot - v_F``) plus
      the Kelvin-Voigt part. In a frame at rest (modal analysis, free decay at theta = 0)
      it is the classical ``alpha M e_dot``.

**Stiff axial damping and the integrator's tolerance.** Rayleigh's ``beta`` (and any
``axial_retardation``) damps the axial modes too, overdamped (``zeta = beta omega / 2 >> 1``)
with a slow relaxation of time constant ``beta``. The axial strain of the flapping wing is
~1e-6 while an integrator's error on the absolute nodal positions (~1 m) is ``rtol`` times
that: at radau5's default ``rtol = 3e-6`` the axial strain carries step-to-step error that the
damping then dissipates, and ``dissipated_energy`` counts it (Model 1, ``ratio = 0.02``:
0.055 J, against 0.0272 J at ``rtol <= 1e-6``, where the balance closes to 4e-5 J; the tip
height agrees to 1e-6 m). Use ``rtol = 1e-7`` when the dissipated energy matters. The
viscoelastic ``ratio`` therefore sets ``tau_b`` only.

Kernels take arrays and floats only (a compiled call with a large record costs a reference
count per array). ``model = "none"`` adds no work: its record is of another type
(:data:`NoDamping`, no arrays), for which :func:`damping_force`, called by
:func:`flexwing.forces.physical_force`, compiles to nothing (a flag tested at run time would
leave the damping's code and arrays in every undamped kernel, which costs time).
"""

from __future__ import annotations

import math
from collections import namedtuple
from dataclasses import dataclass

import numpy as np
from numba import njit
from numba.extending import overload

from ..ancf import element as el
from ..ancf.banded import BAND, WIDTH
from ..flapping import evaluate
from ..validation import finite_number, is_finite_number
from .records import is_record

NONE = 0
RAYLEIGH = 1
VISCOELASTIC = 2
MODELS = {"none": NONE, "rayleigh": RAYLEIGH, "viscoelastic": VISCOELASTIC}

#: The damping term's kernel record. ``model`` is one of :data:`NONE`, :data:`RAYLEIGH`,
#: :data:`VISCOELASTIC`; ``alpha`` [1/s] the frame-relative mass-proportional coefficient,
#: ``tau_a``, ``tau_b`` [s] the Kelvin-Voigt times (Rayleigh: both beta); ``mass`` the banded
#: ``alpha M``, ``mass_frame`` ``alpha M g0`` with ``g0`` the rigid frame's velocity per unit
#: ``theta_dot`` at theta = 0 (``(0, L_i + s_k)`` for positions, ``(0, 1)`` for slopes);
#: ``inner_length`` [m] and the program table ``factors``, ``starts``: the rigid frame.
Damping = namedtuple(
    "Damping",
    ["model", "alpha", "tau_a", "tau_b", "inner_length", "mass", "mass_frame", "factors",
     "starts"],
)


#: The record of ``model = "none"``: a type of its own, holding no arrays, so that the kernels
#: compiled for an undamped model contain no damping code at all (:func:`damping_force`).
NoDamping = namedtuple("NoDamping", ["model"])
#: The record of damping without a mass-proportional part (``alpha = 0``: viscoelastic, and
#: Rayleigh's ``beta`` alone): the Kelvin-Voigt times only, no arrays to pass around.
StrainDamping = namedtuple("StrainDamping", ["model", "tau_a", "tau_b"])

#: The record of ``model = "none"`` (the default of :data:`~flexwing.forces.Forces`).
NO_DAMPING = NoDamping(NONE)


def _coefficient(name: str, value) -> float:
    return finite_number(f"damping.{name}", value, ge=0)


@dataclass(frozen=True)
class DampingModel:
    """A damping model with its coefficients resolved (SI units).

    ``model``: ``"none"`` (the paper), ``"rayleigh"`` (``mass_coefficient`` alpha [1/s],
    ``stiffness_coefficient`` beta [s]) or ``"viscoelastic"`` (``axial_retardation``,
    ``bending_retardation`` [s]). The constructors :meth:`rayleigh_ratio`,
    :meth:`rayleigh_ratios` and :meth:`viscoelastic_ratio` set them from target damping
    ratios.
    """

    model: str = "none"
    mass_coefficient: float = 0.0
    stiffness_coefficient: float = 0.0
    axial_retardation: float = 0.0
    bending_retardation: float = 0.0

    def __post_init__(self) -> None:
        if self.model not in MODELS:
            raise ValueError(
                f"damping.model = {self.model!r} is not known; allowed: {', '.join(MODELS)}"
            )
        for name in ("mass_coefficient", "stiffness_coefficient", "axial_retardation",
                     "bending_retardation"):
            object.__setattr__(self, name, _coefficient(name, getattr(self, name)))
        other = {
            "none": ("mass_coefficient", "stiffness_coefficient", "axial_retardation",
                     "bending_retardation"),
            "rayleigh": ("axial_retardation", "bending_retardation"),
            "viscoelastic": ("mass_coefficient", "stiffness_coefficient"),
        }[self.model]
        for name in other:
            if getattr(self, name) != 0.0:
                raise ValueError(
                    f"damping.{name} = {getattr(self, name)!r}: not a coefficient of "
                    f"damping.model = {self.model!r}"
                )

    # -- constructors from target ratios
    @classmethod
    def rayleigh_ratio(cls, ratio: float, omega: float) -> DampingModel:
        """Stiffness-proportional Rayleigh damping with ratio ``ratio`` at ``omega`` [rad/s]:
        ``beta = 2 zeta / omega``."""
        return cls("rayleigh", 0.0, 2.0 * _ratio("ratio", ratio) / omega)

    @classmethod
    def rayleigh_ratios(cls, ratios, omegas) -> DampingModel:
        """Rayleigh damping with ratios ``(z1, z2)`` at ``(omega_1, omega_2)`` [rad/s]:
        ``alpha / (2 w_i) + beta w_i / 2 = z_i``. Both coefficients must come out >= 0
        (``z2 / z1`` between ``w1 / w2`` and ``w2 / w1``)."""
        z1, z2 = (_ratio("ratios", z) for z in ratios)
        w1, w2 = (float(w) for w in omegas)
        den = w2 * w2 - w1 * w1
        beta = 2.0 * (z2 * w2 - z1 * w1) / den
        alpha = 2.0 * w1 * w2 * (z1 * w2 - z2 * w1) / den
        if alpha < 0 or beta < 0:
            raise ValueError(
                f"damping.ratios = [{z1}, {z2}]: matched at f1 = {w1 / (2 * math.pi):.4g} Hz and "
                f"f2 = {w2 / (2 * math.pi):.4g} Hz they need alpha = {alpha:.4g} 1/s, beta = "
                f"{beta:.4g} s; both must be >= 0 (negative damping): z2 / z1 must be between "
                f"f1 / f2 = {w1 / w2:.4g} and f2 / f1 = {w2 / w1:.4g}"
            )
        return cls("rayleigh", max(alpha, 0.0), max(beta, 0.0))

    @classmethod
    def viscoelastic_ratio(cls, ratio: float, omega: float) -> DampingModel:
        """Kelvin-Voigt bending damping ``tau_b = 2 zeta / omega``: ratio ``ratio`` of the
        bending mode at ``omega`` [rad/s] (exact at the straight wing); the axial strain is
        left undamped (``tau_a = 0``: see the module notes on stiff axial damping)."""
        tau = 2.0 * _ratio("ratio", ratio) / omega
        return cls("viscoelastic", bending_retardation=tau)

    # -- properties
    @property
    def active(self) -> bool:
        return self.model != "none"

    @property
    def code(self) -> int:
        return MODELS[self.model]

    def rayleigh_ratio_at(self, omega) -> np.ndarray:
        """``alpha / (2 omega) + beta omega / 2`` (the modal ratios of Rayleigh damping)."""
        w = np.asarray(omega, dtype=float)
        return self.mass_coefficient / (2.0 * w) + self.stiffness_coefficient * w / 2.0

    def attrs(self) -> dict:
        """Flat description for result attributes."""
        return {
            "damping_model": self.model,
            "damping_mass_coefficient": self.mass_coefficient,
            "damping_stiffness_coefficient": self.stiffness_coefficient,
            "damping_axial_retardation": self.axial_retardation,
            "damping_bending_retardation": self.bending_retardation,
        }

    def record(self, wing, program=None, table=None):
        """The kernel record for ``wing`` (:data:`NO_DAMPING`, :data:`StrainDamping` or
        :data:`Damping`); the rigid frame follows ``program`` (a
        :class:`~flexwing.flapping.Program`; None: the frame at rest at theta = 0), or its
        compiled ``table`` ``(factors, starts)``, used as it is (not copied)."""
        if not self.active:
            return NO_DAMPING
        if self.model == "rayleigh":
            tau_a = tau_b = self.stiffness_coefficient
        else:
            tau_a, tau_b = self.axial_retardation, self.bending_retardation
        if self.mass_coefficient == 0.0:
            return StrainDamping(self.code, tau_a, tau_b)
        if table is not None:  # shared with the joint (a servo updates it in place)
            factors, starts = table
        else:
            if program is None:
                from ..flapping import Constant

                program = Constant(0.0)
            factors, starts = program.table()
        factors = np.ascontiguousarray(factors, dtype=np.float64)
        starts = np.ascontiguousarray(starts, dtype=np.int64)
        n = wing.mesh.coordinates
        alpha = self.mass_coefficient
        mass = np.ascontiguousarray(alpha * wing.mass_band)
        # frame_force relies on M = M0 kron I2 (no coupling of x and y components)
        for i in range(n):
            for c in range(WIDTH):
                if (c - BAND) % 2 and mass[i, c] != 0.0:
                    raise ValueError("the mass matrix couples x and y components")
        g0 = frame_velocity(wing, 0.0, 1.0)
        mass_frame = np.zeros(n)
        for i in range(n):
            for c in range(WIDTH):
                j = i + c - BAND
                if 0 <= j < n:
                    mass_frame[i] += mass[i, c] * g0[j]
        return Damping(self.code, alpha, tau_a, tau_b, float(wing.inner_length), mass,
                       mass_frame, factors, starts)


def frame_velocity(wing, theta: float, theta_dot: float) -> np.ndarray:
    """``v_F``: the nodal velocities of the rigid straight wing at ``theta`` turning at
    ``theta_dot`` about the joint O."""
    n = wing.mesh.coordinates
    v = np.zeros(n)
    nx, ny = -math.sin(theta), math.cos(theta)
    for k in range(wing.mesh.nodes):
        rho = wing.inner_length + k * wing.mesh.element_length
        v[4 * k : 4 * k + 4] = theta_dot * np.array([rho * nx, rho * ny, nx, ny])
    return v


def _ratio(name: str, z) -> float:
    if not is_finite_number(z) or not 0 <= z < 1:
        raise ValueError(f"damping.{name}: {z!r} is not a damping ratio; must be in [0, 1)")
    return float(z)


# --- kernels ------------------------------------------------------------------------------


@njit(cache=True, inline="always")
def frame_force(t, ed, mass, mass_frame, factors, starts, f, kv, want_jacobians):
    """Add ``-alpha M (e_dot - v_F(t))`` into ``f`` (``mass = alpha M`` banded, ``mass_frame
    = alpha M g0``; ``alpha M v_F = theta_dot R(theta) mass_frame``, ``M`` commuting with the
    rotation of every position and slope) and, if ``want_jacobians``, ``-alpha M`` into the
    banded ``kv``."""
    th, thd, _ = evaluate(t, factors, starts)
    c = math.cos(th) * thd
    s = math.sin(th) * thd
    n = ed.shape[0]
    # M = M0 kron I2 (record): the x and y rows of a position or slope share their
    # coefficients, two independent sums (a serial sum over the band is latency-bound)
    for p in range(n // 2):
        i = 2 * p
        yx = 0.0
        yy = 0.0
        for q in range(max(0, p - 3), min(n // 2, p + 4)):
            m = mass[i, BAND + 2 * (q - p)]
            yx += m * ed[2 * q]
            yy += m * ed[2 * q + 1]
        f[i] += c * mass_frame[i] - s * mass_frame[i + 1] - yx
        f[i + 1] += s * mass_frame[i] + c * mass_frame[i + 1] - yy
    if want_jacobians:
        for i in range(n):
            for k in range(WIDTH):
                kv[i, k] -= mass[i, k]


@njit(cache=True, inline="always")
def paper_viscoelastic(e, ed, l, ea_length, bending, tau_a, tau_b, f, kq, kv, want_jacobians):
    """Kelvin-Voigt on the paper model's measures (chord strain, Eq. 15's bending) into ``f``
    and, if ``want_jacobians``, ``kq``, ``kv``; returns the dissipation power."""
    n_e = bending.shape[0]
    dissipation = 0.0
    inv_l = 1.0 / l
    for j in range(n_e):
        o = 4 * j
        # axial: the chord strain of Eq. 13
        dx = e[o + 4] - e[o]
        dy = e[o + 5] - e[o + 1]
        chord = math.sqrt(dx * dx + dy * dy)
        if chord > 0.0 and tau_a > 0.0:
            inv_c = 1.0 / chord
            ux = dx * inv_c
            uy = dy * inv_c
            vx = ed[o + 4] - ed[o]
            vy = ed[o + 5] - ed[o + 1]
            epsd = (ux * vx + uy * vy) * inv_l
            ca = tau_a * ea_length[j]
            dissipation += ca * epsd * epsd
            # d eps_bar / de on the coordinates o, o+1, o+4, o+5
            nx = ca * epsd * ux * inv_l
            ny = ca * epsd * uy * inv_l
            f[o] += nx
            f[o + 1] += ny
            f[o + 4] -= nx
            f[o + 5] -= ny
            if want_jacobians:
                idx = (o, o + 1, o + 4, o + 5)
                g = (-ux / l, -uy / l, ux / l, uy / l)
                # Hessian of eps_bar: P^T (I - u u^T) P / (l chord), P = [-I, I]
                h = 1.0 / (l * chord)
                pu = ux * vx + uy * vy
                hvx = h * (vx - ux * pu)
                hvy = h * (vy - uy * pu)
                hv = (-hvx, -hvy, hvx, hvy)
                hc = ((1.0 - ux * ux) * h, -ux * uy * h, -ux * uy * h, (1.0 - uy * uy) * h)
                for a in range(4):
                    sa = -1.0 if a < 2 else 1.0
                    for b in range(4):
                        sb = -1.0 if b < 2 else 1.0
                        hab = sa * sb * hc[2 * (a % 2) + (b % 2)]
                        ia = idx[a]
                        ib = idx[b]
                        kv[ia, BAND + ib - ia] -= ca * g[a] * g[b]
                        kq[ia, BAND + ib - ia] -= ca * (g[a] * hv[b] + epsd * hab)
        # bending: Eq. 15 is linear, -K_t e, so its Kelvin-Voigt part is -tau_b K_t e_dot
        if tau_b > 0.0:
            # the element's velocities in locals first (the stores into f could alias them)
            vx0, vy0, vx1, vy1 = ed[o], ed[o + 1], ed[o + 2], ed[o + 3]
            vx2, vy2, vx3, vy3 = ed[o + 4], ed[o + 5], ed[o + 6], ed[o + 7]
            for nn in range(4):
                ia = o + 2 * nn
                b0, b1, b2, b3 = (bending[j, nn, 0], bending[j, nn, 1], bending[j, nn, 2],
                                  bending[j, nn, 3])
                yx = b0 * vx0 + b1 * vx1 + b2 * vx2 + b3 * vx3
                yy = b0 * vy0 + b1 * vy1 + b2 * vy2 + b3 * vy3
                f[ia] -= tau_b * yx
                f[ia + 1] -= tau_b * yy
                dissipation += tau_b * (yx * ed[ia] + yy * ed[ia + 1])
                if want_jacobians:
                    for m in range(4):
                        c = BAND + 2 * (m - nn)
                        kv[ia, c] -= tau_b * bending[j, nn, m]
                        kv[ia + 1, c] -= tau_b * bending[j, nn, m]
    return dissipation


@njit(cache=True, inline="always")
def _gauss_rates(e, ed, o, d1, d2):
    """At a Gauss point of the element at ``o`` (shape derivatives ``d1``, ``d2``): ``a = r'``,
    ``c = r''``, ``|a|``, ``1/|a|^2``, ``a x c``, the gradient of ``1/|a|^2`` in ``a``, the
    gradients ``ge``, ``gk`` of ``eps = |a| - 1`` and ``kappa = (a x c)/|a|^2`` in
    ``z = (a, c)``, ``z_dot`` and the rates ``eps_dot``, ``kappa_dot``."""
    ax = 0.0
    ay = 0.0
    cx = 0.0
    cy = 0.0
    vax = 0.0
    vay = 0.0
    vcx = 0.0
    vcy = 0.0
    for nn in range(4):
        ax += d1[nn] * e[o + 2 * nn]
        ay += d1[nn] * e[o + 2 * nn + 1]
        cx += d2[nn] * e[o + 2 * nn]
        cy += d2[nn] * e[o + 2 * nn + 1]
        vax += d1[nn] * ed[o + 2 * nn]
        vay += d1[nn] * ed[o + 2 * nn + 1]
        vcx += d2[nn] * ed[o + 2 * nn]
        vcy += d2[nn] * ed[o + 2 * nn + 1]
    nrm2 = ax * ax + ay * ay
    nrm = math.sqrt(nrm2)
    gg = 1.0 / nrm2
    w = ax * cy - ay * cx
    gax = -2.0 * gg * gg * ax
    gay = -2.0 * gg * gg * ay
    ge = (ax / nrm, ay / nrm, 0.0, 0.0)
    gk = (gg * cy + w * gax, -gg * cx + w * gay, -gg * ay, gg * ax)
    zd = (vax, vay, vcx, vcy)
    epsd = 0.0
    kapd = 0.0
    for a in range(4):
        epsd += ge[a] * zd[a]
        kapd += gk[a] * zd[a]
    return ax, ay, cx, cy, nrm, gg, w, gax, gay, ge, gk, zd, epsd, kapd


@njit(cache=True)
def exact_viscoelastic_jacobians(e, ed, l, gx, gw, ea, ei, tau_a, tau_b, kq, kv):
    """``df/de`` into ``kq`` and ``df/de_dot`` into ``kv`` (banded) of
    :func:`exact_viscoelastic`: the Gauss-point quantities again, then the Hessians of the
    strain measures, assembled element by element."""
    n_e = ea.shape[0]
    # scratch: the Hessians of eps and kappa in z = (r', r''), the local df/dz and
    # df/dz_dot, d(eps_dot)/dz and d(kappa_dot)/dz, a row of each in the shape functions,
    # the element matrices
    size = 4
    loc = np.empty((4, size, size))
    he, hk, lq, lv = loc[0], loc[1], loc[2], loc[3]
    vec = np.empty((4, size))
    dez, dkz, rq_, rv_ = vec[0], vec[1], vec[2], vec[3]
    elm = np.empty((2, 2 * size, 2 * size))
    eq, ev = elm[0], elm[1]
    for j in range(n_e):
        o = 4 * j
        elm[:, :, :] = 0.0
        for gp in range(gx.shape[0]):
            d1, d2 = el.shape_derivatives(gx[gp], l)
            ax, ay, cx, cy, nrm, gg, w, gax, gay, ge, gk, zd, epsd, kapd = _gauss_rates(
                e, ed, o, d1, d2)
            kap_a = tau_a * ea[j, gp]
            kap_b = tau_b * ei[j, gp]
            wl = gw[gp] * l
            # Hessians of eps and kappa in z
            av = (ax, ay)
            gav = (gax, gay)
            jc = (cy, -cx)
            dwc = (-ay, ax)
            for a in range(4):
                for b in range(4):
                    he[a, b] = 0.0
                    hk[a, b] = 0.0
            for i in range(2):
                for k in range(2):
                    delta = 1.0 if i == k else 0.0
                    he[i, k] = (delta - av[i] * av[k] * gg) / nrm
                    gaa = -2.0 * gg * gg * delta + 8.0 * gg * gg * gg * av[i] * av[k]
                    hk[i, k] = jc[i] * gav[k] + gav[i] * jc[k] + w * gaa
                    jm = 0.0
                    if i == 0 and k == 1:
                        jm = 1.0
                    elif i == 1 and k == 0:
                        jm = -1.0
                    hk[i, 2 + k] = gg * jm + gav[i] * dwc[k]
                    hk[2 + k, i] = hk[i, 2 + k]
            # local Jacobians of p = kap_a eps_dot ge + kap_b kappa_dot gk; the Hessians are
            # symmetric, so (H zd)_b = d(rate)/dz_b
            for b in range(4):
                dez[b] = 0.0
                dkz[b] = 0.0
                for a in range(4):
                    dez[b] += he[a, b] * zd[a]
                    dkz[b] += hk[a, b] * zd[a]
            for a in range(4):
                for b in range(4):
                    lq[a, b] = wl * (kap_a * (ge[a] * dez[b] + epsd * he[a, b])
                                     + kap_b * (gk[a] * dkz[b] + kapd * hk[a, b]))
                    lv[a, b] = wl * (kap_a * ge[a] * ge[b] + kap_b * gk[a] * gk[b])
            # into the element matrices: K[2n+i, 2m+k] = sum over (r', r'') of the shape
            # derivatives, contracted in two stages (rows first)
            for nn in range(4):
                p1 = d1[nn]
                p2 = d2[nn]
                for i in range(2):
                    r = 2 * nn + i
                    for c in range(4):
                        rq_[c] = p1 * lq[i, c] + p2 * lq[2 + i, c]
                        rv_[c] = p1 * lv[i, c] + p2 * lv[2 + i, c]
                    for m in range(4):
                        q1 = d1[m]
                        q2 = d2[m]
                        for k in range(2):
                            eq[r, 2 * m + k] += q1 * rq_[k] + q2 * rq_[2 + k]
                            ev[r, 2 * m + k] += q1 * rv_[k] + q2 * rv_[2 + k]
        for a in range(8):
            for b in range(8):
                kq[o + a, BAND + b - a] -= eq[a, b]
                kv[o + a, BAND + b - a] -= ev[a, b]


@njit(cache=True, inline="always")
def exact_viscoelastic(e, ed, l, gx, gw, ea, ei, tau_a, tau_b, fe, ke, f, kq, kv,
                       want_jacobians):
    """Kelvin-Voigt on the exact model's measures (``|r'| - 1`` and Reissner's curvature at
    the Gauss points) into ``f`` and, if ``want_jacobians``, ``kq``, ``kv``
    (:func:`exact_viscoelastic_jacobians`); ``fe``, ``ke`` unused (the signature of the
    element kernels); returns the dissipation power."""
    n_e = ea.shape[0]
    dissipation = 0.0
    for j in range(n_e):
        o = 4 * j
        for gp in range(gx.shape[0]):
            d1, d2 = el.shape_derivatives(gx[gp], l)
            ax, ay, cx, cy, nrm, gg, w, gax, gay, ge, gk, zd, epsd, kapd = _gauss_rates(
                e, ed, o, d1, d2)
            kap_a = tau_a * ea[j, gp]
            kap_b = tau_b * ei[j, gp]
            wl = gw[gp] * l
            dissipation += wl * (kap_a * epsd * epsd + kap_b * kapd * kapd)
            pa = (kap_a * epsd * ge[0] + kap_b * kapd * gk[0],
                  kap_a * epsd * ge[1] + kap_b * kapd * gk[1])
            pc = (kap_b * kapd * gk[2], kap_b * kapd * gk[3])
            for nn in range(4):
                f[o + 2 * nn] -= wl * (d1[nn] * pa[0] + d2[nn] * pc[0])
                f[o + 2 * nn + 1] -= wl * (d1[nn] * pa[1] + d2[nn] * pc[1])
    if want_jacobians:
        exact_viscoelastic_jacobians(e, ed, l, gx, gw, ea, ei, tau_a, tau_b, kq, kv)
    return dissipation


@njit(cache=True, inline="always")
def viscoelastic_force(e, ed, model, l, gx, gw, ea, ei, ea_length, bending, tau_a, tau_b, fe, ke,
                       f, kq, kv, want_jacobians):
    """Add the Kelvin-Voigt force into ``f`` and, if ``want_jacobians``, its ``df/de`` into
    ``kq`` and ``df/de_dot`` into ``kv`` (banded); the elastic model's fields as in
    :func:`~flexwing.forces.elastic.elastic_force`, ``fe`` (8) and ``ke`` (8x8) element
    scratch. Returns the dissipation power ``D = -f_d . e_dot``."""
    if model == el.PAPER:
        return paper_viscoelastic(e, ed, l, ea_length, bending, tau_a, tau_b, f, kq, kv,
                                  want_jacobians)
    return exact_viscoelastic(e, ed, l, gx, gw, ea, ei, tau_a, tau_b, fe, ke, f, kq, kv,
                              want_jacobians)


@njit(cache=True)
def frame_dissipation(t, ed, mass, factors, starts, inner_length, l):
    """``(D, tau_d)`` of the frame-relative term: ``D = w^T (alpha M) w`` with ``w = e_dot -
    v_F`` and the torque ``tau_d = f_d . g`` about O (``g = dv_F/dtheta_dot``) that the
    actuator supplies to hold the rigid frame against the term's reaction."""
    th, thd, _ = evaluate(t, factors, starts)
    nx = -math.sin(th)
    ny = math.cos(th)
    n = ed.shape[0]
    g = np.empty(n)
    w = np.empty(n)
    for q in range(n // 2):
        rho = 1.0 if q % 2 == 1 else inner_length + (q // 2) * l
        g[2 * q] = rho * nx
        g[2 * q + 1] = rho * ny
    for i in range(n):
        w[i] = ed[i] - thd * g[i]
    d = 0.0
    tau = 0.0
    for i in range(n):
        y = 0.0
        for j in range(max(0, i - BAND), min(n, i + BAND + 1)):
            y += mass[i, BAND + j - i] * w[j]
        d += w[i] * y
        tau -= g[i] * y
    return d, tau


def damping_force(t, e, ed, dm, el_, fe, ke, f, kq, kv, want_jacobians):
    """Add the damping term of the record ``dm`` into ``f``, ``kq``, ``kv`` (compiled code
    only: an overload, resolved on the record's type; nothing for :data:`NoDamping`)."""
    raise NotImplementedError("damping_force is called from compiled kernels only")


@overload(damping_force, inline="always")
def _damping_force(t, e, ed, dm, el_, fe, ke, f, kq, kv, want_jacobians):
    if is_record(dm, NoDamping):
        def nothing(t, e, ed, dm, el_, fe, ke, f, kq, kv, want_jacobians):
            return None
        return nothing

    def impl(t, e, ed, dm, el_, fe, ke, f, kq, kv, want_jacobians):
        frame_term(t, ed, dm, f, kv, want_jacobians)
        if dm.tau_a > 0.0 or dm.tau_b > 0.0:  # only the arrays the model needs
            if el_.model == el.PAPER:
                paper_viscoelastic(e, ed, el_.length, el_.ea_length, el_.bending, dm.tau_a,
                                   dm.tau_b, f, kq, kv, want_jacobians)
            else:
                exact_viscoelastic(e, ed, el_.length, el_.gauss_x, el_.gauss_w, el_.ea, el_.ei,
                                   dm.tau_a, dm.tau_b, fe, ke, f, kq, kv, want_jacobians)
        return None
    return impl


def frame_term(t, ed, dm, f, kv, want_jacobians):
    """The mass-proportional, frame-relative part of ``dm`` (compiled code only: nothing but
    for a :data:`Damping` record)."""
    raise NotImplementedError("frame_term is called from compiled kernels only")


@overload(frame_term, inline="always")
def _frame_term(t, ed, dm, f, kv, want_jacobians):
    if not is_record(dm, Damping):
        def nothing(t, ed, dm, f, kv, want_jacobians):
            return None
        return nothing

    def impl(t, ed, dm, f, kv, want_jacobians):
        frame_force(t, ed, dm.mass, dm.mass_frame, dm.factors, dm.starts, f, kv,
                    want_jacobians)
    return impl


def frame_power(t, ed, dm, l):
    """``(D, tau_d)`` of the frame-relative part of ``dm`` (compiled code only)."""
    raise NotImplementedError("frame_power is called from compiled kernels only")


@overload(frame_power)
def _frame_power(t, ed, dm, l):
    if not is_record(dm, Damping):
        def nothing(t, ed, dm, l):
            return 0.0, 0.0
        return nothing

    def impl(t, ed, dm, l):
        return frame_dissipation(t, ed, dm.mass, dm.factors, dm.starts, dm.inner_length, l)
    return impl


def dissipation_samples(ts, es, eds, forces, power, torque):
    """Dissipation power ``D >= 0`` [W] and the damping torque the actuator supplies [N m]
    at every sample (rows of ``es``, ``eds``)."""
    if forces.damping.model == NONE:
        power[:] = 0.0
        torque[:] = 0.0
        return
    _dissipation_samples(ts, es, eds, forces, power, torque)


@njit(cache=True)
def _dissipation_samples(ts, es, eds, forces, power, torque):
    """:func:`dissipation_samples` of a damped model."""
    dm = forces.damping
    el_ = forces.elastic
    n = es.shape[1]
    f = np.zeros(n)
    kq = np.zeros((1, WIDTH))
    fe = np.empty(8)
    ke = np.empty((8, 8))
    for k in range(ts.shape[0]):
        power[k], torque[k] = frame_power(ts[k], eds[k], dm, el_.length)
        if dm.tau_a > 0.0 or dm.tau_b > 0.0:
            power[k] += viscoelastic_force(es[k], eds[k], el_.model, el_.length, el_.gauss_x,
                                           el_.gauss_w, el_.ea, el_.ei, el_.ea_length,
                                           el_.bending, dm.tau_a, dm.tau_b, fe, ke, f, kq, kq,
                                           False)
