"""Static equilibrium of the clamped outer wing under a dead tip load.

The outer wing is clamped at A in the straight configuration of ``theta = 0`` (node A's four
coordinates fixed at ``[L_i, 0, 1, 0]``) and loaded at the tip T by a constant (dead) force
``(F_x, F_y)``. Equilibrium of the free coordinates ``e_f``:

    r(e) = f_el(e)_f + F_tip = 0

with ``f_el`` the elastic force of the wing's model (``paper``, Eq. 16, or ``exact``). The load
is applied in ``steps`` equal increments; at each one Newton's method iterates on the analytic
tangent ``df/de`` (:func:`flexwing.ancf.mesh.assemble_force` with ``want_tangent=True``,
turned dense: the systems are small). It is a validation tool (the large-deflection elastica,
``tests/test_statics.py``), not a general nonlinear static solver: no arc-length control, so
it cannot pass limit points.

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

import numpy as np

from .ancf.mesh import WIDTH, assemble_force, band_to_dense
from .wing import WingModel

__all__ = ["StaticSolveError", "residual", "solve_static", "tip_state"]


class StaticSolveError(RuntimeError):
    """Newton's iteration did not converge (or produced a non-finite state)."""


def residual(wing: WingModel, e: np.ndarray, load: np.ndarray, want_tangent: bool = True):
    """``(r, dr/de_f)`` on the free coordinates: ``r = f_el(e)_f + load``; ``load`` full size."""
    n = e.size
    f = np.empty(n)
    kb = np.empty((n, WIDTH))
    assemble_force(e, *wing.kernel_args(), f, kb, want_tangent)
    r = f[4:] + load[4:]
    if not want_tangent:
        return r, None
    return r, band_to_dense(kb)[4:, 4:]


def solve_static(
    wing: WingModel,
    tip_force: tuple[float, float] = (0.0, 0.0),
    steps: int = 10,
    tol: float = 1e-10,
    max_iterations: int = 25,
    initial: np.ndarray | None = None,
) -> np.ndarray:
    """Static equilibrium under a dead tip force ``(F_x, F_y)`` [N]; full coordinates ``e``.

    ``steps`` load increments, each solved by Newton's method on the analytic tangent until
    the increment ``|de|_inf <= tol * L_o`` and the residual ``|r|_inf <= tol * scale +
    floor`` with ``scale = max(|F|, EI / L_o^2)`` (a force) and the round-off floor
    ``floor = 1000 eps EA`` (the axial force ``EA (|r'| - 1)`` cannot be evaluated more
    accurately than a few ``eps EA``; about 1.5e-6 N for the paper's wing). ``initial`` (full coordinates, node A as
    above) replaces the straight starting configuration. Raises :class:`StaticSolveError` with
    the load step, the iteration count and the residual if an increment does not converge
    within ``max_iterations``.
    """
    fx, fy = (float(v) for v in tip_force)
    if not (math.isfinite(fx) and math.isfinite(fy)):
        raise ValueError(f"tip_force = {tip_force!r}: must be finite numbers [N]")
    if not (isinstance(steps, int) and steps >= 1):
        raise ValueError(f"steps = {steps!r}: must be an integer >= 1")
    if not (math.isfinite(tol) and tol > 0):
        raise ValueError(f"tol = {tol!r}: must be a finite number > 0")
    e = wing.straight(0.0) if initial is None else np.array(initial, dtype=float)
    if e.shape != (wing.mesh.coordinates,):
        raise ValueError(f"initial must have {wing.mesh.coordinates} coordinates")
    e[:4] = wing.straight(0.0)[:4]
    n = e.size
    length = wing.outer_length
    scale = max(math.hypot(fx, fy), wing.ei / length**2)
    r_tol = tol * scale + 1000.0 * np.finfo(float).eps * wing.ea
    for step in range(1, steps + 1):
        load = np.zeros(n)
        load[n - 4] = fx * step / steps
        load[n - 3] = fy * step / steps
        r, _ = residual(wing, e, load, want_tangent=False)
        for it in range(1, max_iterations + 1):
            r, k = residual(wing, e, load)
            try:
                de = np.linalg.solve(k, -r)
            except np.linalg.LinAlgError:
                raise StaticSolveError(
                    f"static solve: singular tangent at load step {step}/{steps}, "
                    f"iteration {it}"
                ) from None
            e[4:] += de
            if not np.all(np.isfinite(e)):
                raise StaticSolveError(
                    f"static solve: non-finite state at load step {step}/{steps}, iteration {it}"
                )
            r, _ = residual(wing, e, load, want_tangent=False)
            if np.abs(de).max() <= tol * length and np.abs(r).max() <= r_tol:
                break
        else:
            raise StaticSolveError(
                f"static solve: Newton did not converge at load step {step}/{steps} "
                f"(load {step / steps:.3g} of the tip force) in {max_iterations} iterations; "
                f"|r|_inf = {np.abs(r).max():.3e} N, |de|_inf = {np.abs(de).max():.3e} m. "
                "Use more load steps or a looser tol."
            )
    return e


def tip_state(wing: WingModel, e: np.ndarray) -> tuple[float, float, float]:
    """Tip ``(x, y, rotation)``: position [m] and slope angle ``atan2(y', x')`` [rad]."""
    x, y, xp, yp = e[-4:]
    return float(x), float(y), float(math.atan2(yp, xp))
