"""Aerodynamic loads as a force term: strip theory after DeLaurier (1993).

The wing is cut into ``strips`` spanwise strips (midpoint rule, equal widths on the inner and
on the outer wing, in proportion to their lengths). Each strip's loads come from the section
model of :mod:`flexwing.aero.strip`, with its plunge velocity and acceleration normal to the
*deformed* beam, which is the leading-edge spar (DeLaurier's pitch axis).

**Geometry of the 2D model.** The flapping plane holds the span (x) and the vertical (y); the
flight direction and the chord are normal to it. A strip's in-plane load
``P = N cos(theta) + F_x sin(theta)`` acts along the beam's normal ``n = (-t_y, t_x)`` and
loads the outer wing's dynamics; its thrust ``T = F_x cos(theta) - N sin(theta)`` is normal to
the plane and is an output only (the 2D model has no chordwise motion). The pitch
``theta(s, t)`` of a strip is prescribed: a linear geometric twist plus a dynamic twist tied
to the flapping, ``beta(s) theta_F(t + phi / omega_F) / Theta_F`` (``beta`` linear from 0
at the root to ``dynamic_twist_tip_deg``; for harmonic flapping ``Theta_F sin(omega_F t)``
it is ``beta(s) sin(omega_F t + phi)``). The power that twists the sections is not part of
the model.

**The acceleration.** The apparent mass makes ``P`` depend on the plunge acceleration
``h_ddot = -(a . n + v . n_dot)`` (DeLaurier's lag term takes the rigid wing's, see
:mod:`flexwing.aero.strip`); ``P`` is linear in it with ``P_hdd = (pi/4) rho c^2
cos^2(theta)`` (air moving with the wing normal to it, none along it; half in separated
flow, whose regime does not depend on ``h_ddot``). So ``f_a(a) = f_a(a_k) - M_a (a - a_k)``
with the added mass ``M_a = sum w P_hdd S^T n n^T S``, and
:func:`flexwing.equations.acceleration` solves ``(Mt + M_a) a = F`` exactly, in one banded
Cholesky factorisation of the free block ``M_ff + M_a`` (symmetric positive definite:
``P_hdd >= 0``): the strips are evaluated at the known part ``a_k`` of the acceleration
(node A's: the stabilised constraint's in the Lagrange form, ``b(t)`` in the eliminated
form; zero on the free coordinates) with the lower half of ``M_a`` assembled into the
matrix (:func:`strip_forces_free`), and the force at the solution follows from ``M_a``
(:func:`added_mass_force`). The record keeps that acceleration (``acc``), at which the
Jacobians ``df/de``, ``df/de_dot`` (exact) are taken for the implicit integrators.

The inner wing's strips move with the rigid wing: their loads enter the actuator torque and
the totals (:func:`aero_samples`), not the outer wing's motion.
"""

from __future__ import annotations

import math
from collections import namedtuple
from dataclasses import dataclass

import numpy as np
from numba import njit
from numba.extending import overload

from ..aero.strip import SectionConstants, section
from ..ancf.banded import BAND, WIDTH
from ..flapping import evaluate
from ..limits import strips_problem
from ..validation import is_finite_number
from .records import is_record

LIFT_DEFICIENCIES = ("jones", "theodorsen", "none")

#: The record of no aerodynamics (the paper): a type of its own, for which the kernels
#: contain no aerodynamic code at all.
NoAero = namedtuple("NoAero", ["model"])
NO_AERO = NoAero(0)

#: One strip, a row of a structured array (named fields, one array for the kernels however
#: many strips): ``elem`` (element index; -1 on the rigid inner wing), ``sh``, ``dsh`` (the
#: four shape scalars and their arc-length derivatives at the strip's midpoint), ``span``
#: (its distance from O along the wing) [m], ``width`` [m], ``chord`` [m], ``twist``
#: (geometric, rad), ``dyn`` (dynamic twist per radian of flapping), ``lag_f``, ``lag_gk``
#: (``F`` and ``G/k`` of the lift deficiency); and the kernels' scratch of the last
#: evaluation: ``added`` (``w P_hdd``) and ``normal`` (``n``).
STRIP = np.dtype([
    ("elem", np.int64), ("sh", np.float64, (4,)), ("dsh", np.float64, (4,)),
    ("span", np.float64), ("width", np.float64), ("chord", np.float64), ("twist", np.float64),
    ("dyn", np.float64), ("lag_f", np.float64), ("lag_gk", np.float64),
    ("added", np.float64), ("normal", np.float64, (2,)),
])

#: The kernel record of the strip model: the section constants, the outer wing's ``strips``
#: (:data:`STRIP`), the program table and the dynamic twist's time shift; scratch: ``acc``
#: (the last full acceleration), ``fa`` (the aerodynamic force), ``ma`` (banded added mass,
#: at the last tangent), ``m`` (banded ``M_ff + M_a`` being factorised), ``mt_eff``
#: (``Mt + M_a`` at the last tangent: the implicit integrators' iteration mass). Few arrays
#: on purpose: every array of a record costs a reference count at each compiled call that
#: passes it.
Aero = namedtuple("Aero", [
    "model", "section", "strips", "factors", "starts", "shift", "acc", "fa", "ma", "m",
    "mt_eff",
])


def strip_array(**columns) -> np.ndarray:
    """A :data:`STRIP` array from its columns (missing ones zero; ``elem`` default -1)."""
    n = len(next(iter(columns.values())))
    out = np.zeros(n, dtype=STRIP)
    out["elem"] = -1
    for name, col in columns.items():
        out[name] = col
    return out


def _finite(name: str, value, low=None, high=None, low_open=False) -> float:
    if not is_finite_number(value):
        raise ValueError(f"aero.{name} = {value!r}: must be a finite number")
    v = float(value)
    if low is not None and (v < low or (low_open and v == low)):
        rel = ">" if low_open else ">="
        raise ValueError(f"aero.{name} = {value!r}: must be {rel} {low}")
    if high is not None and v > high:
        raise ValueError(f"aero.{name} = {value!r}: must be <= {high}")
    return v


@dataclass(frozen=True)
class AeroModel:
    """The strip model's settings (the ``[aero]`` section; SI units, angles in degrees).

    ``model``: ``"none"`` (the paper) or ``"strip"``. ``chord`` at the root O and
    ``chord_tip`` at the tip (linear; default the root chord); ``twist_root_deg``,
    ``twist_tip_deg`` the geometric twist (linear); ``dynamic_twist_tip_deg`` and
    ``dynamic_twist_phase_deg`` the dynamic twist (see the module notes);
    ``stall_transition_deg``: 0 (DeLaurier's switch to separated flow at the stall angle)
    or the width of a smooth blend centred on it (:mod:`flexwing.aero.strip`);
    ``lift_deficiency``: ``"jones"`` (DeLaurier's aspect-ratio-corrected form),
    ``"theodorsen"`` (the exact 2D function, no aspect-ratio correction) or ``"none"``
    (quasi-steady, with the aspect-ratio correction).
    """

    model: str = "none"
    air_density: float = 1.225
    forward_speed: float = 5.0
    chord: float = 0.3
    chord_tip: float | None = None
    twist_root_deg: float = 0.0
    twist_tip_deg: float = 0.0
    dynamic_twist_tip_deg: float = 0.0
    dynamic_twist_phase_deg: float = 90.0
    zero_lift_angle_deg: float = 0.0
    suction_efficiency: float = 0.98
    friction_drag_coefficient: float = 0.0
    cross_flow_drag_coefficient: float = 1.98
    stall_angle_deg: float = 13.0
    stall_transition_deg: float = 0.0
    lift_deficiency: str = "jones"
    strips: int = 20

    def __post_init__(self) -> None:
        if self.model not in ("none", "strip"):
            raise ValueError(f"aero.model = {self.model!r} is not known; allowed: none, strip")
        if self.lift_deficiency not in LIFT_DEFICIENCIES:
            raise ValueError(f"aero.lift_deficiency = {self.lift_deficiency!r} is not known; "
                             f"allowed: {', '.join(LIFT_DEFICIENCIES)}")
        _finite("air_density", self.air_density, 0.0)
        _finite("forward_speed", self.forward_speed, 0.0)
        _finite("chord", self.chord, 0.0, low_open=True)
        if self.chord_tip is not None:
            _finite("chord_tip", self.chord_tip, 0.0)
        for name in ("twist_root_deg", "twist_tip_deg", "dynamic_twist_tip_deg",
                     "zero_lift_angle_deg"):
            _finite(name, getattr(self, name), -90.0, 90.0)
        _finite("dynamic_twist_phase_deg", self.dynamic_twist_phase_deg, -360.0, 360.0)
        _finite("suction_efficiency", self.suction_efficiency, 0.0, 1.0)
        _finite("friction_drag_coefficient", self.friction_drag_coefficient, 0.0)
        _finite("cross_flow_drag_coefficient", self.cross_flow_drag_coefficient, 0.0)
        _finite("stall_angle_deg", self.stall_angle_deg, 0.0, 90.0, low_open=True)
        _finite("stall_transition_deg", self.stall_transition_deg, 0.0, self.stall_angle_deg)
        if isinstance(self.strips, bool) or not isinstance(self.strips, int) or self.strips < 2:
            raise ValueError(f"aero.strips = {self.strips!r}: must be an integer >= 2")
        too_many = strips_problem(self.strips)
        if too_many:
            raise ValueError(f"aero.strips = {self.strips!r}: {too_many}")

    @property
    def active(self) -> bool:
        return self.model != "none"

    @property
    def tip_chord(self) -> float:
        return self.chord if self.chord_tip is None else float(self.chord_tip)

    def chord_at(self, y, span: float) -> np.ndarray:
        """Chord [m] at the distances ``y`` from the root along a half-span ``span``."""
        return self.chord + (self.tip_chord - self.chord) * np.asarray(y) / span

    def aspect_ratio(self, span: float) -> float:
        """``(2 span)^2 / S`` of the whole wing (two halves of ``span``, linear taper)."""
        return 2.0 * span / (0.5 * (self.chord + self.tip_chord))

    def strip_layout(self, wing) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(y, width, on_outer)``: midpoints (distance from O along the wing), widths and
        whether each strip is on the outer wing."""
        li, lo = float(wing.inner_length), float(wing.outer_length)
        n_in = int(round(self.strips * li / (li + lo))) if li > 0 else 0
        n_in = min(max(n_in, 1 if li > 0 else 0), self.strips - 1)
        n_out = self.strips - n_in
        y_in = (np.arange(n_in) + 0.5) * li / max(n_in, 1)
        y_out = li + (np.arange(n_out) + 0.5) * lo / n_out
        widths = np.concatenate([np.full(n_in, li / max(n_in, 1)), np.full(n_out, lo / n_out)])
        return (np.concatenate([y_in, y_out]), widths,
                np.concatenate([np.zeros(n_in, bool), np.ones(n_out, bool)]))

    def lag(self, chord, flapping_frequency: float, span: float):
        """``(F, G/k)`` of the lift deficiency at the strips' reduced frequencies
        ``k = omega_F c / (2 U)``; ``(lift_slope_factor, downwash)``."""
        chord = np.asarray(chord, dtype=float)
        ar = self.aspect_ratio(span)
        u = self.forward_speed
        omega = 2.0 * math.pi * flapping_frequency
        k = omega * chord / (2.0 * u) if u > 0 else np.full(chord.shape, np.inf)
        if self.lift_deficiency == "none" or u == 0 or omega == 0:
            f, gk = np.ones_like(chord), np.zeros_like(chord)
            if self.lift_deficiency == "jones" and u > 0:
                # the k -> 0 limit of G/k stays finite: -C1/C2 (only alpha_dot's weight)
                from ..aero.theory import jones_constants

                jc = jones_constants(ar)
                gk = np.full(chord.shape, -jc.c1 / jc.c2)
        elif self.lift_deficiency == "jones":
            from ..aero.theory import jones_lift_deficiency

            cc = jones_lift_deficiency(k, ar)
            f, gk = cc.real, cc.imag / k
        else:
            from ..aero.theory import theodorsen

            cc = theodorsen(k)
            f, gk = cc.real, cc.imag / k
        if self.lift_deficiency == "theodorsen":
            factors = (1.0, 0.0)
        else:
            factors = (ar / (2.0 + ar), 2.0 / (2.0 + ar))
        return np.asarray(f, float), np.asarray(gk, float), factors

    def section_constants(self, factors) -> SectionConstants:
        return SectionConstants(
            float(self.air_density), float(self.forward_speed),
            math.radians(self.zero_lift_angle_deg), float(self.suction_efficiency),
            float(self.friction_drag_coefficient), float(self.cross_flow_drag_coefficient),
            math.radians(self.stall_angle_deg),
            float(factors[0]), float(factors[1]), math.radians(self.stall_transition_deg),
        )

    def strip_data(self, wing, flapping_frequency: float, flapping_amplitude: float | None):
        """Per strip (all of them, inner first): ``y``, ``width``, ``on_outer``, ``chord``,
        ``twist`` [rad], ``dyn`` [rad per rad of flapping], ``lag_f``, ``lag_gk``, and the
        section constants."""
        span = float(wing.inner_length + wing.outer_length)
        y, width, outer = self.strip_layout(wing)
        chord = self.chord_at(y, span)
        if np.any(chord <= 0):
            raise ValueError(f"aero.chord_tip = {self.chord_tip!r}: the chord must stay > 0")
        twist = np.radians(self.twist_root_deg + (self.twist_tip_deg - self.twist_root_deg)
                           * y / span)
        dyn = np.zeros_like(y)
        if self.dynamic_twist_tip_deg != 0.0:
            if not flapping_amplitude:
                raise ValueError(
                    f"aero.dynamic_twist_tip_deg = {self.dynamic_twist_tip_deg!r}: the dynamic "
                    "twist follows the flapping angle scaled by its amplitude; it needs a "
                    "flapping.strategy with an amplitude (HF, SHF or RF)")
            dyn = math.radians(self.dynamic_twist_tip_deg) * y / span / flapping_amplitude
        f, gk, factors = self.lag(chord, flapping_frequency, span)
        return dict(y=y, width=width, outer=outer, chord=chord, twist=twist, dyn=dyn,
                    lag_f=f, lag_gk=gk, section=self.section_constants(factors))

    def record(self, wing, table, flapping_frequency: float = 0.0,
               flapping_amplitude: float | None = None):
        """The kernel record (:data:`NO_AERO` when off); ``table`` is the flapping program's
        ``(factors, starts)``, shared with the joint."""
        if not self.active:
            return NO_AERO
        from ..ancf import element as el

        sd = self.strip_data(wing, flapping_frequency, flapping_amplitude)
        out = sd["outer"]
        mesh = wing.mesh
        s_out = sd["y"][out] - wing.inner_length
        elem = np.empty(s_out.size, dtype=np.int64)
        sh = np.empty((s_out.size, 4))
        dsh = np.empty((s_out.size, 4))
        for i, s in enumerate(s_out):
            j, xi = mesh.locate(float(s))
            elem[i] = j
            sh[i] = el.shape_functions(xi, mesh.element_length)
            dsh[i] = el.shape_derivatives(xi, mesh.element_length)[0]
        n = mesh.coordinates
        omega = 2.0 * math.pi * flapping_frequency
        shift = math.radians(self.dynamic_twist_phase_deg) / omega if omega > 0 else 0.0
        factors, starts = table
        strips = strip_array(
            elem=elem, sh=sh, dsh=dsh, span=sd["y"][out], width=sd["width"][out],
            chord=sd["chord"][out], twist=sd["twist"][out], dyn=sd["dyn"][out],
            lag_f=sd["lag_f"][out], lag_gk=sd["lag_gk"][out])
        return Aero(1, sd["section"], strips, factors, starts, float(shift), np.zeros(n),
                    np.zeros(n), np.zeros((n, WIDTH)), np.zeros((n - 4, WIDTH)),
                    np.zeros((n, WIDTH)))

    def attrs(self) -> dict:
        return {f"aero_{k}": ("" if v is None else v) for k, v in self.__dict__.items()}


# --- kernels -------------------------------------------------------------------------------


@njit(cache=True, inline="always")
def _strip_kinematics(e, ed, acc, sh, dsh, o):
    """At a strip (shape scalars ``sh``, ``dsh`` of the element at ``o``): ``|r'|``, the
    tangent ``t`` and normal ``n = (-t_y, t_x)``, the velocity ``v`` and acceleration ``a``,
    ``r'_dot``, ``t . r'_dot``, ``t_dot``, ``n_dot``, and the plunge ``h_dot = -v . n``,
    ``h_ddot = -(a . n + v . n_dot)``."""
    rx = 0.0
    ry = 0.0
    vx = 0.0
    vy = 0.0
    rdx = 0.0
    rdy = 0.0
    ax = 0.0
    ay = 0.0
    for m in range(4):
        k = o + 2 * m
        s0 = sh[m]
        s1 = dsh[m]
        rx += s1 * e[k]
        ry += s1 * e[k + 1]
        rdx += s1 * ed[k]
        rdy += s1 * ed[k + 1]
        vx += s0 * ed[k]
        vy += s0 * ed[k + 1]
        ax += s0 * acc[k]
        ay += s0 * acc[k + 1]
    ell = math.sqrt(rx * rx + ry * ry)
    tx = rx / ell
    ty = ry / ell
    nx = -ty
    ny = tx
    tr = tx * rdx + ty * rdy
    tdx = (rdx - tx * tr) / ell  # t_dot = (I - t t^T) r'_dot / |r'|
    tdy = (rdy - ty * tr) / ell
    ndx = -tdy
    ndy = tdx
    hd = -(vx * nx + vy * ny)
    hdd = -(ax * nx + ay * ny + vx * ndx + vy * ndy)
    return ell, tx, ty, nx, ny, vx, vy, ax, ay, rdx, rdy, tr, tdx, tdy, ndx, ndy, hd, hdd


@njit(cache=True, inline="always")
def _strip_load(s, e, ed, acc, sc, g, gd, gdd, flap_dd):
    """Strip ``s`` (a :data:`STRIP` row) at the flapping ``g, gd, gdd`` of its dynamic twist and
    the rigid wing's ``flap_dd``: its kinematics (:func:`_strip_kinematics`), section loads
    ``P, P_hd, P_hdd``, its force ``w P n`` and added mass ``w P_hdd n n^T`` (the three
    entries ``xx, xy, yy``); its ``added`` (``w P_hdd``) and ``normal`` recorded."""
    kin = _strip_kinematics(e, ed, acc, s.sh, s.dsh, 4 * s.elem)
    p, p_h, p_hh, _, _, _ = section(sc, s.chord, s.lag_f, s.lag_gk, kin[16], kin[17],
                                    -s.span * flap_dd, s.twist + s.dyn * g, s.dyn * gd,
                                    s.dyn * gdd, s.twist)
    nx = kin[3]
    ny = kin[4]
    mw = s.width * p_hh
    s.added = mw
    s.normal[0] = nx
    s.normal[1] = ny
    force = (s.width * p * nx, s.width * p * ny)
    mass = (mw * nx * nx, mw * nx * ny, mw * ny * ny)
    return kin, p, p_h, p_hh, force, mass


@njit(cache=True)
def strip_forces_free(t, e, ed, acc, sc, strips, factors, starts, shift, fa, m):
    """The outer wing's strip loads at the acceleration ``acc`` for the acceleration solve:
    the force into ``fa`` (zeroed first), each strip's ``added`` and ``normal``, and the
    *lower half* of the added mass on the free coordinates (from 4, rows and columns shifted
    by 4) added into the banded ``m``, all that :func:`flexwing.ancf.banded.band_cholesky`
    reads."""
    fa[:] = 0.0
    g, gd, gdd = evaluate(t + shift, factors, starts)  # the dynamic twist's flapping
    _, _, flap_dd = evaluate(t, factors, starts)  # the rigid wing's, for the lag term
    for i in range(strips.shape[0]):
        s = strips[i]
        _, _, _, _, (fx, fy), (mxx, mxy, myy) = _strip_load(s, e, ed, acc, sc, g, gd, gdd,
                                                            flap_dd)
        sh = s.sh
        o = 4 * s.elem
        for mm in range(4):
            k = o + 2 * mm
            sm = sh[mm]
            fa[k] += sm * fx
            fa[k + 1] += sm * fy
            if k < 4:
                continue
            r = k - 4
            for q in range(mm + 1):
                c = o + 2 * q
                if c < 4:
                    continue
                smq = sm * sh[q]
                m[r, BAND + c - k] += smq * mxx
                m[r + 1, BAND + c - k - 1] += smq * mxy
                m[r + 1, BAND + c - k] += smq * myy
                if q < mm:
                    m[r, BAND + c + 1 - k] += smq * mxy


@njit(cache=True)
def strip_forces(t, e, ed, acc, sc, strips, factors, starts, shift, fa, ma, kq, kv,
                 want_jacobians):
    """The outer wing's strip loads at the acceleration ``acc``: the force into ``fa`` (zeroed
    first), each strip's ``added`` and ``normal``, the added mass
    ``M_a = sum w P_hdd S^T n n^T S`` added into the banded ``ma`` (full coordinates) and,
    if ``want_jacobians``, ``df/de``, ``df/de_dot`` added into ``kq``, ``kv``."""
    fa[:] = 0.0
    g, gd, gdd = evaluate(t + shift, factors, starts)  # the dynamic twist's flapping
    _, _, flap_dd = evaluate(t, factors, starts)  # the rigid wing's, for the lag term
    for i in range(strips.shape[0]):
        s = strips[i]
        (ell, tx, ty, nx, ny, vx, vy, ax, ay, rdx, rdy, tr, tdx, tdy, ndx, ndy, hd,
         hdd), p, p_h, p_hh, (fx, fy), (mxx, mxy, myy) = _strip_load(s, e, ed, acc, sc, g, gd,
                                                                      gdd, flap_dd)
        sh = s.sh
        dsh = s.dsh
        o = 4 * s.elem
        w = s.width
        gr00 = gr01 = gr10 = gr11 = 0.0  # the Jacobian's blocks (if wanted)
        cv00 = cv01 = cv10 = cv11 = cd00 = cd01 = cd10 = cd11 = 0.0
        if want_jacobians:
            # d n / d r' = J P / l (J the rotation by +90 deg, P = I - t t^T)
            pxx = 1.0 - tx * tx
            pxy = -tx * ty
            pyy = 1.0 - ty * ty
            il = 1.0 / ell
            dn00 = -pxy * il
            dn01 = -pyy * il
            dn10 = pxx * il
            dn11 = pxy * il
            # d t_dot / d r' = -[(t.r'_dot) P + t (P r'_dot)^T] / l^2 - t_dot t^T / l
            prx = pxx * rdx + pxy * rdy
            pry = pxy * rdx + pyy * rdy
            il2 = il * il
            dtd00 = -(tr * pxx + tx * prx) * il2 - tdx * tx * il
            dtd01 = -(tr * pxy + tx * pry) * il2 - tdx * ty * il
            dtd10 = -(tr * pxy + ty * prx) * il2 - tdy * tx * il
            dtd11 = -(tr * pyy + ty * pry) * il2 - tdy * ty * il
            # d n_dot / d r' = J d t_dot / d r';  d n_dot / d r'_dot = J P / l = d n / d r'
            dnd0 = -dtd10
            dnd1 = -dtd11
            dnd2 = dtd00
            dnd3 = dtd01
            # h_dot = -v . n;  h_ddot = -(a . n + v . n_dot)
            hd_r0 = -(vx * dn00 + vy * dn10)
            hd_r1 = -(vx * dn01 + vy * dn11)
            hdd_r0 = -(ax * dn00 + ay * dn10 + vx * dnd0 + vy * dnd2)
            hdd_r1 = -(ax * dn01 + ay * dn11 + vx * dnd1 + vy * dnd3)
            hdd_rd0 = hd_r0
            hdd_rd1 = hd_r1
            pr0 = p_h * hd_r0 + p_hh * hdd_r0
            pr1 = p_h * hd_r1 + p_hh * hdd_r1
            pv0 = -p_h * nx - p_hh * ndx
            pv1 = -p_h * ny - p_hh * ndy
            prd0 = p_hh * hdd_rd0
            prd1 = p_hh * hdd_rd1
            # F = w P n: dF/dr' = w (n P_r' + P dn/dr'), dF/dv = w n P_v, dF/dr'_dot = w n P_r'd
            gr00 = w * (nx * pr0 + p * dn00)
            gr01 = w * (nx * pr1 + p * dn01)
            gr10 = w * (ny * pr0 + p * dn10)
            gr11 = w * (ny * pr1 + p * dn11)
            # dF/de_dot = S^T (w n P_v S + w n P_r'd S')
            cv00 = w * nx * pv0
            cv01 = w * nx * pv1
            cv10 = w * ny * pv0
            cv11 = w * ny * pv1
            cd00 = w * nx * prd0
            cd01 = w * nx * prd1
            cd10 = w * ny * prd0
            cd11 = w * ny * prd1
        for m in range(4):
            k = o + 2 * m
            sm = sh[m]
            fa[k] += sm * fx
            fa[k + 1] += sm * fy
            for q in range(4):
                c = o + 2 * q
                smq = sm * sh[q]
                ma[k, BAND + c - k] += smq * mxx
                ma[k, BAND + c + 1 - k] += smq * mxy
                ma[k + 1, BAND + c - k - 1] += smq * mxy
                ma[k + 1, BAND + c - k] += smq * myy
                if want_jacobians:
                    a0 = sm * dsh[q]
                    kq[k, BAND + c - k] += a0 * gr00
                    kq[k, BAND + c + 1 - k] += a0 * gr01
                    kq[k + 1, BAND + c - k - 1] += a0 * gr10
                    kq[k + 1, BAND + c - k] += a0 * gr11
                    kv[k, BAND + c - k] += smq * cv00 + a0 * cd00
                    kv[k, BAND + c + 1 - k] += smq * cv01 + a0 * cd01
                    kv[k + 1, BAND + c - k - 1] += smq * cv10 + a0 * cd10
                    kv[k + 1, BAND + c - k] += smq * cv11 + a0 * cd11


@njit(cache=True, inline="always")
def added_mass_force(strips, da, first, fa):
    """``fa -= M_a da``, strip by strip (their ``added``, ``normal`` of the last evaluation),
    with ``da`` read as zero on the coordinates below ``first``: the change of the force when
    the acceleration changes by ``da``."""
    for i in range(strips.shape[0]):
        st = strips[i]
        o = 4 * st.elem
        sh = st.sh
        nx = st.normal[0]
        ny = st.normal[1]
        s = 0.0
        for m in range(4):
            k = o + 2 * m
            if k >= first:
                s += sh[m] * (da[k] * nx + da[k + 1] * ny)
        s *= st.added
        for m in range(4):
            k = o + 2 * m
            fa[k] -= s * sh[m] * nx
            fa[k + 1] -= s * sh[m] * ny


def aero_force(t, e, ed, ar, f, kq, kv, want_jacobians):
    """Add the aerodynamic term of the record ``ar`` (at its acceleration ``ar.acc``) into
    ``f``, ``kq``, ``kv``, its added mass into ``ar.ma`` (compiled code only; nothing for
    :data:`NoAero`)."""
    raise NotImplementedError("aero_force is called from compiled kernels only")


@overload(aero_force, inline="always")
def _aero_force(t, e, ed, ar, f, kq, kv, want_jacobians):
    if is_record(ar, NoAero):
        def nothing(t, e, ed, ar, f, kq, kv, want_jacobians):
            return None
        return nothing

    def impl(t, e, ed, ar, f, kq, kv, want_jacobians):
        ma = ar.ma
        for i in range(ma.shape[0]):
            for k in range(WIDTH):
                ma[i, k] = 0.0
        strip_forces(t, e, ed, ar.acc, ar.section, ar.strips, ar.factors, ar.starts, ar.shift,
                     ar.fa, ma, kq, kv, want_jacobians)
        for i in range(f.shape[0]):
            f[i] += ar.fa[i]
        return None
    return impl


#: The aerodynamic outputs at the samples (:func:`strip_samples`): the in-plane normal load
#: of each strip [N/m], the wing's lift (y) and in-plane spanwise force (x), its thrust, the
#: power it delivers to the air, the air's moment on the inner wing about O (positive with
#: theta), and the fraction of the span in separated flow.
AeroSamples = namedtuple("AeroSamples", [
    "normal_load", "lift", "side_force", "thrust", "power", "inner_moment", "separated",
])


@njit(cache=True)
def strip_samples(ts, es, eds, accs, theta, thd, thdd, sc, inner, outer, factors, starts, shift,
                  load, lift, side, thrust, power, moment, separated):
    """The loads of every strip (:data:`STRIP` tables of the ``inner`` and ``outer`` wing)
    at every sample; the load columns inner first, then outer."""
    n_in = inner.shape[0]
    total = 0.0  # the half span
    for i in range(n_in):
        total += inner[i].width
    for i in range(outer.shape[0]):
        total += outer[i].width
    for k in range(ts.shape[0]):
        g, gd, gdd = evaluate(ts[k] + shift, factors, starts)
        lf = 0.0
        sf = 0.0
        tt = 0.0
        pw = 0.0
        mo = 0.0
        sep = 0.0
        cth = math.cos(theta[k])
        sth = math.sin(theta[k])
        for i in range(n_in):  # the rigid inner wing: n = (-sin, cos), v = y theta_dot n
            s = inner[i]
            th = s.twist + s.dyn * g
            p, _, _, _, tr, att = section(sc, s.chord, s.lag_f, s.lag_gk, -s.span * thd[k],
                                          -s.span * thdd[k], -s.span * thdd[k], th,
                                          s.dyn * gd, s.dyn * gdd, s.twist)
            w = s.width
            load[k, i] = p
            lf += w * p * cth
            sf -= w * p * sth
            tt += w * tr
            mo += w * p * s.span
            pw -= w * p * s.span * thd[k]
            sep += w * (1.0 - att)
        for i in range(outer.shape[0]):
            s = outer[i]
            (_, _, _, nx, ny, vx, vy, _, _, _, _, _, _, _, _, _, hd,
             hdd) = _strip_kinematics(es[k], eds[k], accs[k], s.sh, s.dsh, 4 * s.elem)
            th = s.twist + s.dyn * g
            p, _, _, _, tr, att = section(sc, s.chord, s.lag_f, s.lag_gk, hd, hdd,
                                          -s.span * thdd[k], th, s.dyn * gd, s.dyn * gdd,
                                          s.twist)
            w = s.width
            load[k, n_in + i] = p
            lf += w * p * ny
            sf += w * p * nx
            tt += w * tr
            pw -= w * p * (nx * vx + ny * vy)
            sep += w * (1.0 - att)
        lift[k] = lf
        side[k] = sf
        thrust[k] = tt
        power[k] = pw
        moment[k] = mo
        separated[k] = sep / total
