"""Static equilibrium of the clamped outer wing under constant loads.

The outer wing is clamped at A at the end of the inner wing held at ``theta`` (node A's four
coordinates fixed at ``[L_i cos th, L_i sin th, cos th, sin th]``) and loaded by gravity on
the wing and its point masses and by a dead tip force ``(F_x, F_y)``: the constant load of
:func:`flexwing.forces.loads.forces_for`; with an :class:`~flexwing.forces.aero.AeroModel`,
also by the air of steady forward flight, the flapping stopped (the strips at rest in the
flow ``U``, their geometric twist and camber: a follower load normal to the deformed wing;
the dynamic twist does not apply). Equilibrium of the free coordinates ``e_f``:

    r(e) = f(e)_f = f_el(e)_f + load_f + f_air(e)_f = 0

with ``f_el`` the elastic force of the wing's model (``paper``, Eq. 16, or ``exact``). The load
(and the air's density) is applied in ``steps`` equal increments; at each one Newton's method iterates on the analytic
tangent (turned dense: the systems are small). No arc-length control, so it cannot pass limit
points.

Example::

    from flexwing import WingModel
    from flexwing.statics import solve_static, tip_state

    wing = WingModel(elements=16, elastic="exact")
    p = wing.ei / wing.outer_length**2          # P L^2 / EI = 1
    e = solve_static(wing, tip_force=(0.0, -p))
    x, y, angle = tip_state(wing, e)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from .ancf.family import ANCF_CABLE_2D
from .equations import physical_force_at
from .family import ElementFamily
from .flapping import Constant
from .forces import Forces
from .forces.aero import AeroModel
from .forces.loads import Gravity, forces_for
from .wing import WingModel

__all__ = ["StaticSolution", "StaticSolveError", "residual", "solve_static", "static_solution",
           "tip_state"]


class StaticSolveError(RuntimeError):
    """Newton's iteration did not converge (or produced a non-finite state)."""


def residual(forces: Forces, e: np.ndarray, want_tangent: bool = True,
             family: ElementFamily = ANCF_CABLE_2D):
    """``(r, dr/de_f)`` on the free coordinates (all but node A's): ``r = f(e)_f`` (elastic
    force plus load)."""
    free = family.free(e.shape[0])
    if not want_tangent:
        return physical_force_at(forces, e)[free], None
    f, kq, _ = physical_force_at(forces, e, jacobians=True)
    return f[free], kq[free, free]


@dataclass(frozen=True)
class StaticSolution:
    """The equilibrium ``e`` (full coordinates), the Newton iterations it took in all, the
    tip position [m] and slope angle [rad], and the air's force on the outer wing there
    ``(F_x, F_y)`` [N] (zero without air)."""

    e: np.ndarray
    iterations: int
    tip_x: float
    tip_y: float
    tip_slope_rad: float
    air_force: tuple[float, float] = (0.0, 0.0)


def solve_static(wing: WingModel, tip_force=(0.0, 0.0), steps: int = 10, tol: float = 1e-10,
                 max_iterations: int = 25, initial: np.ndarray | None = None,
                 gravity: Gravity | None = None, theta: float = 0.0,
                 aero: AeroModel | None = None) -> np.ndarray:
    """The equilibrium coordinates ``e``; see :func:`static_solution`."""
    return static_solution(wing, tip_force, steps, tol, max_iterations, initial, gravity,
                           theta, aero).e


def static_solution(
    wing: WingModel,
    tip_force=(0.0, 0.0),
    steps: int = 10,
    tol: float = 1e-10,
    max_iterations: int = 25,
    initial: np.ndarray | None = None,
    gravity: Gravity | None = None,
    theta: float = 0.0,
    aero: AeroModel | None = None,
) -> StaticSolution:
    """Static equilibrium under gravity and a dead tip force ``(F_x, F_y)`` [N], the inner
    wing at ``theta`` [rad], and with ``aero`` the air of steady forward flight.

    ``steps`` load increments, each solved by Newton's method on the analytic tangent until
    the increment ``|de|_inf <= tol * L_o`` and the residual ``|r|_inf <= tol * scale +
    floor`` with ``scale = max(|load|, EI / L_o^2)`` (a force) and the round-off floor
    ``floor = 1000 eps EA`` (the axial force ``EA (|r'| - 1)`` cannot be evaluated more
    accurately than a few ``eps EA``). ``initial`` (full coordinates) replaces the straight
    starting configuration. Raises :class:`StaticSolveError` with the load step, the
    iteration count and the residual if an increment does not converge.
    """
    if not (isinstance(steps, int) and steps >= 1):
        raise ValueError(f"steps = {steps!r}: must be an integer >= 1")
    if not (math.isfinite(tol) and tol > 0):
        raise ValueError(f"tol = {tol!r}: must be a finite number > 0")
    if not math.isfinite(theta):
        raise ValueError(f"theta = {theta!r}: must be a finite angle [rad]")
    air = None if aero is None or not aero.active else replace(aero, dynamic_twist_tip_deg=0.0)
    full = forces_for(wing, gravity, tip_force, program=Constant(float(theta)), aero=air)

    def loads(share: float) -> Forces:
        """The constant load and the air (its density) times ``share``."""
        if air is None:
            return full._replace(load=full.load * share)
        sc = full.aero.section
        return full._replace(load=full.load * share, aero=full.aero._replace(
            section=sc._replace(air_density=sc.air_density * share)))
    straight = wing.straight(theta)
    e = straight.copy() if initial is None else np.array(initial, dtype=float)
    if e.shape != (wing.mesh.coordinates,):
        raise ValueError(f"initial must have {wing.mesh.coordinates} coordinates")
    fam = wing.family
    root, free = fam.root, fam.free(e.shape[0])
    e[root] = straight[root]
    length = wing.outer_length
    scale = max(float(np.abs(full.load).max()), wing.ei / length**2)
    r_tol = tol * scale + 1000.0 * np.finfo(float).eps * wing.ea
    total = 0
    for step in range(1, steps + 1):
        forces = loads(step / steps)
        for it in range(1, max_iterations + 1):
            r, k = residual(forces, e, family=fam)
            try:
                de = np.linalg.solve(k, -r)
            except np.linalg.LinAlgError:
                raise StaticSolveError(
                    f"static solve: singular tangent at load step {step}/{steps}, "
                    f"iteration {it}"
                ) from None
            e[free] += de
            total += 1
            if not np.all(np.isfinite(e)):
                raise StaticSolveError(
                    f"static solve: non-finite state at load step {step}/{steps}, iteration {it}"
                )
            r, _ = residual(forces, e, want_tangent=False, family=fam)
            if np.abs(de).max() <= tol * length and np.abs(r).max() <= r_tol:
                break
        else:
            raise StaticSolveError(
                f"static solve: Newton did not converge at load step {step}/{steps} "
                f"(load {step / steps:.3g} of the full load) in {max_iterations} iterations; "
                f"|r|_inf = {np.abs(r).max():.3e} N, |de|_inf = {np.abs(de).max():.3e} m. "
                "Use more load steps or a looser tol."
            )
    x, y, slope = tip_state(wing, e)
    air_force = (0.0, 0.0)
    if air is not None:  # the strips' force at the equilibrium (its last residual), by node
        fa = forces.aero.fa
        air_force = (float(fam.component(fa, "x").sum()), float(fam.component(fa, "y").sum()))
    return StaticSolution(e, total, x, y, slope, air_force)


def tip_state(wing: WingModel, e: np.ndarray) -> tuple[float, float, float]:
    """Tip ``(x, y, rotation)``: position [m] and slope angle ``atan2(y', x')`` [rad]."""
    x, y, xp, yp = e[-4:]
    return float(x), float(y), float(math.atan2(yp, xp))
