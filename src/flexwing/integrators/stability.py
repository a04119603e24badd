"""The step limit of an explicit Runge-Kutta method on the linearised wing: why a fixed step
diverges at once when a stiff damping term (Rayleigh's beta on the axial modes) is added.

An explicit method multiplies a mode of eigenvalue ``lambda`` by ``R(h lambda)`` per step,
``R(z) = 1 + z b^T (I - z A)^-1 1`` its stability function; the step is stable when
``|R(h lambda)| <= 1`` for every eigenvalue of ``M x'' + C x' + K x = 0`` (the clamped outer
wing at the straight configuration, its damping included). With Rayleigh damping the
stiffest axial mode of Model 1 (5 elements) is overdamped, ``lambda ~ -beta w^2 ~ -1e7 1/s``
at ratio 0.043: rk6 at ``dt = 1e-6`` s takes ``h lambda ~ -10``, beyond its interval on the
negative real axis (about -4), and the run blows up in its first steps.
"""

from __future__ import annotations

import math

import numpy as np

#: Above this many free coordinates the eigenvalues are not computed (a dense eigenproblem
#: of twice that size, only to word a message).
MAX_COORDINATES = 800


def stability_polynomial(tableau) -> np.ndarray:
    """Coefficients of ``R(z)`` of an explicit tableau, highest power first (``np.polyval``):
    ``R(z) = sum_k z^k b^T A^(k-1) 1``, ``A`` being nilpotent."""
    a, b = tableau.a, tableau.b
    coefficients, power = [1.0], np.ones(b.size)
    for _ in range(b.size):
        coefficients.append(float(b @ power))
        power = a @ power
    return np.array(coefficients[::-1])


def ray_limits(tableau, directions: np.ndarray) -> np.ndarray:
    """For each unit direction ``d``, the largest ``r`` such that ``|R(r d)| <= 1`` on all of
    ``[0, r]`` (to 0.005; 0 if the ray leaves the region at once, 20 if it never does)."""
    r = np.linspace(0.0, 20.0, 4001)[1:, None]
    bad = np.abs(np.polyval(stability_polynomial(tableau), r * directions)) > 1 + 1e-12
    first = np.where(bad.any(axis=0), bad.argmax(axis=0), r.size)
    return np.where(first > 0, np.append(r[:, 0], 20.0)[first - 1], 0.0)


def wing_eigenvalues(wing, damping) -> np.ndarray | None:
    """Eigenvalues of the linearised clamped outer wing with ``damping`` (None for a mesh
    above :data:`MAX_COORDINATES` free coordinates)."""
    from ..ancf.banded import band_to_dense
    from ..modal import damping_matrix, stiffness_matrix

    free = wing.family.free(wing.mesh.coordinates)
    n = len(range(wing.mesh.coordinates)[free])
    if n > MAX_COORDINATES:
        return None
    m = band_to_dense(wing.mass_band)[free, free]
    k = stiffness_matrix(wing)[free, free]
    c = damping_matrix(wing, damping)[free, free] if damping.active else np.zeros_like(k)
    minv = np.linalg.inv(m)
    state = np.block([[np.zeros((n, n)), np.eye(n)], [-minv @ k, -minv @ c]])
    return np.linalg.eigvals(state)


def stable_step(tableau, eigenvalues: np.ndarray) -> tuple[float, complex]:
    """``(h, lambda)``: the largest step stable for every eigenvalue, and the eigenvalue that
    limits it."""
    lam = np.asarray(eigenvalues, dtype=complex)
    lam = lam[np.abs(lam) > 0]
    if not lam.size:
        return math.inf, 0j
    steps = ray_limits(tableau, lam / np.abs(lam)) / np.abs(lam)
    k = int(np.argmin(steps))
    return float(steps[k]), complex(lam[k])


def fixed_step_hint(integrator, system) -> str | None:
    """Why a fixed-step explicit run diverged, if its step is beyond the stability limit of the
    linearised wing: the step, the limit and the implicit integrators; else None."""
    tableau = getattr(integrator, "tableau", None)
    dt = getattr(integrator, "dt", None)
    if tableau is None or dt is None or not tableau.explicit:
        return None
    try:
        eigenvalues = wing_eigenvalues(system.wing, system.damping)
    except (ValueError, np.linalg.LinAlgError):
        return None
    if eigenvalues is None:
        return None
    h, lam = stable_step(tableau, eigenvalues)
    if not dt > h:
        return None
    what = ("an overdamped mode" if abs(lam.imag) < 1e-9 * abs(lam) else
            f"a mode of {abs(lam.imag) / (2 * math.pi):.4g} Hz")
    damped = f" with its {system.damping.model} damping" if system.damping.active else ""
    return (f"The fixed step simulation.dt = {dt:g} s is too large for {integrator.name}: "
            f"the linearised wing{damped} has {what} with eigenvalue {lam.real:.3g}"
            f"{lam.imag:+.3g}i 1/s, stable only for dt <= {h:.3g} s. Use simulation.dt <= "
            f"{0.9 * h:.2g} s, or an implicit integrator (radau5, sdirk4), which steps over the "
            "stiff modes.")
