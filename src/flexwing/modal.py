"""Modal analysis of the clamped-free outer wing (Eq. 31).

The elastic force is linearised at the straight undeformed configuration ``e~``
(``K = -df/de`` from the analytic tangent), node A's coordinates are removed (clamped), and the
generalised eigenproblem ``K phi = omega^2 M phi`` is solved, ``M`` with the wing's point
masses and its taper. Each mode is classified as
bending (its kinetic energy is mostly in the transverse coordinates y, y') or axial (x, x').
An axial mode's :attr:`Modes.slope_shares` is the part of its kinetic energy in the slopes'
axial components x': near 0 for the bar's axial modes, near 1 for the low "axial" modes of the
paper's elastic model (Eq. 13's chord strain gives x' no axial (EA) stiffness, so on a coarse
mesh they lie below the bar's first axial mode: docs/findings.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .ancf.banded import band_to_dense
from .equations import physical_force_at
from .forces.loads import forces_for
from .wing import WingModel

#: ``beta_n L`` of the clamped-free Euler-Bernoulli beam (roots of cos x cosh x = -1).
CANTILEVER_BETA_L = (1.8751040687, 4.6940911330, 7.8547574382, 10.9955407349, 14.1371683910)


@dataclass(frozen=True)
class Modes:
    """Natural frequencies (Hz), mode shapes (columns, full coordinates) and their kind."""

    frequencies_hz: np.ndarray
    shapes: np.ndarray
    kinds: tuple[str, ...]
    #: per mode, the part of its kinetic energy in the slopes' axial components x'
    slope_shares: tuple[float, ...] = ()

    def bending(self, count: int | None = None) -> np.ndarray:
        """Frequencies (Hz) of the bending modes, lowest first."""
        f = self.frequencies_hz[[k == "bending" for k in self.kinds]]
        return f if count is None else f[:count]

    def axial(self, count: int | None = None) -> np.ndarray:
        """Frequencies (Hz) of the axial (x, x') modes, lowest first."""
        f = self.frequencies_hz[[k == "axial" for k in self.kinds]]
        return f if count is None else f[:count]

    def axial_slope_shares(self, count: int | None = None) -> np.ndarray:
        """:attr:`slope_shares` of the axial modes, as :meth:`axial` orders them."""
        s = np.asarray(self.slope_shares)[[k == "axial" for k in self.kinds]]
        return s if count is None else s[:count]


def stiffness_matrix(wing: WingModel) -> np.ndarray:
    """Dense ``K = -df/de`` at the straight configuration along +x."""
    _, kq, _ = physical_force_at(forces_for(wing), wing.mesh.straight(), jacobians=True)
    return -kq


def modal_analysis(wing: WingModel) -> Modes:
    """Solve Eq. 31 for the clamped-free outer wing."""
    fam = wing.family
    free = fam.free(wing.mesh.coordinates)
    k = stiffness_matrix(wing)[free, free]
    m = band_to_dense(wing.mass_band)[free, free]
    asym = np.abs(k - k.T).max() / np.abs(k).max()
    if asym > 1e-9:
        raise ValueError(f"the linearised stiffness is not symmetric (relative {asym:.1e})")
    import scipy.linalg  # here, not at import: a lean start

    w2, phi = scipy.linalg.eigh(0.5 * (k + k.T), m)
    w2 = np.clip(w2, 0.0, None)
    freqs = np.sqrt(w2) / (2 * math.pi)
    full = np.zeros((wing.mesh.coordinates, phi.shape[1]))
    full[free] = phi
    mm = band_to_dense(wing.mass_band)
    def energy(ph, names) -> float:
        """The kinetic energy (times 2 / omega^2) of shape ``ph``'s components ``names``."""
        part = np.zeros_like(ph)
        for name in names:
            fam.component(part, name)[:] = fam.component(ph, name)
        return float(part @ mm @ part)

    kinds, slopes = [], []
    for j in range(phi.shape[1]):
        ph = full[:, j]
        kinetic = ph @ mm @ ph
        kinds.append("bending" if energy(ph, ("y", "y'")) / kinetic > 0.5 else "axial")
        slopes.append(float(energy(ph, ("x'",)) / kinetic))  # the slopes' axial components
    return Modes(freqs, full, tuple(kinds), tuple(slopes))


def first_bending_frequency(wing: WingModel) -> float:
    """f_1 (Hz) of the wing's own mesh (the mesh changes f_1: docs/findings.md)."""
    return float(modal_analysis(wing).bending(1)[0])


def bar_axial_frequencies(wing: WingModel, count: int = 2) -> np.ndarray:
    """Axial frequencies (Hz) of the uniform clamped-free bar: (2n - 1) c / (4 L),
    c = sqrt(E / rho)."""
    c = math.sqrt(wing.youngs_modulus / wing.density)
    return np.array([(2 * n - 1) * c / (4 * wing.outer_length) for n in range(1, count + 1)])


def cantilever_frequencies(wing: WingModel, count: int = 3) -> np.ndarray:
    """Analytical Euler-Bernoulli clamped-free bending frequencies (Hz)."""
    c = math.sqrt(wing.ei / wing.rho_a) / (2 * math.pi * wing.outer_length**2)
    return np.array([bl**2 * c for bl in CANTILEVER_BETA_L[:count]])


@dataclass(frozen=True)
class DampedModes:
    """Complex eigenvalues of the damped linearisation at the straight configuration, one per
    mode of :attr:`modes` (the undamped analysis, same order): ``lambda = -zeta omega +- i
    omega sqrt(1 - zeta^2)``. An overdamped mode has two real eigenvalues ``l1, l2``:
    ``omega = sqrt(l1 l2)``, ``zeta = -(l1 + l2) / (2 omega)`` and no damped frequency (0)."""

    modes: Modes
    eigenvalues: np.ndarray          # one per mode (the upper one of an underdamped pair)
    damped_frequencies_hz: np.ndarray
    damping_ratios: np.ndarray

    def _pick(self, values: np.ndarray, kind: str, count: int | None) -> np.ndarray:
        f = values[[k == kind for k in self.modes.kinds]]
        return f if count is None else f[:count]

    def bending(self, count: int | None = None) -> tuple[np.ndarray, np.ndarray]:
        """``(damped_frequencies_hz, damping_ratios)`` of the bending modes, lowest first."""
        return (self._pick(self.damped_frequencies_hz, "bending", count),
                self._pick(self.damping_ratios, "bending", count))

    def axial(self, count: int | None = None) -> tuple[np.ndarray, np.ndarray]:
        return (self._pick(self.damped_frequencies_hz, "axial", count),
                self._pick(self.damping_ratios, "axial", count))


def damping_matrix(wing: WingModel, damping) -> np.ndarray:
    """Dense ``C = -df/de_dot`` of ``damping`` (a :class:`~flexwing.forces.damping.DampingModel`)
    at the straight configuration along +x, at rest, the rigid frame at rest."""
    forces = forces_for(wing, damping=damping)
    e0 = wing.mesh.straight()
    _, _, kv = physical_force_at(forces, e0, np.zeros_like(e0), jacobians=True)
    return -kv


def damped_modes(wing: WingModel, damping, modes: Modes | None = None) -> DampedModes:
    """Complex eigenvalues of ``M x_ddot + C x_dot + K x = 0`` for the clamped outer wing, ``M``,
    ``C`` (:func:`damping_matrix`) and ``K`` (:func:`stiffness_matrix`) at the straight
    configuration; ``modes`` is :func:`modal_analysis` of the same wing (computed if None).

    Solved in the basis of the undamped modes (``Phi^T M Phi = I``, ``Phi^T K Phi = Omega^2``),
    as the state-space eigenproblem of ``[Omega eta, eta_dot]``, ``A = [[0, Omega], [-Omega,
    -Phi^T C Phi]]``: balanced mode by mode, so a well-separated stiff axial mode does not cost
    the bending modes accuracy. Each eigenvalue is assigned to the undamped mode whose
    coordinates dominate its eigenvector (two per mode, assigned jointly).
    """
    import scipy.linalg
    from scipy.optimize import linear_sum_assignment

    modes = modal_analysis(wing) if modes is None else modes
    free = wing.family.free(wing.mesh.coordinates)
    phi = modes.shapes[free]
    m = band_to_dense(wing.mass_band)[free, free]
    c = damping_matrix(wing, damping)[free, free]
    scale = np.sqrt(np.einsum("ij,ik,kj->j", phi, m, phi))
    phi = phi / scale
    omega = 2 * math.pi * modes.frequencies_hz
    cm = phi.T @ c @ phi
    nm = omega.size
    a = np.zeros((2 * nm, 2 * nm))
    a[:nm, nm:] = np.diag(omega)
    a[nm:, :nm] = -np.diag(omega)
    a[nm:, nm:] = -cm
    lam, vec = scipy.linalg.eig(a)
    share = np.abs(vec[:nm]) ** 2 + np.abs(vec[nm:]) ** 2  # (mode, eigenvalue)
    # two eigenvalues per mode, assigned jointly (a conjugate pair, or two real ones)
    rows, cols = linear_sum_assignment(-np.log(np.repeat(share, 2, axis=0) + 1e-300))
    eig = np.zeros(nm, dtype=complex)
    fd = np.zeros(nm)
    zeta = np.zeros(nm)
    for j in range(nm):
        pair = lam[cols[rows // 2 == j]]
        upper = pair[pair.imag > 1e-12 * omega[j]]
        if upper.size:
            lj = upper[0]
            eig[j] = lj
            fd[j] = lj.imag / (2 * math.pi)
            zeta[j] = -lj.real / abs(lj)
        else:  # overdamped: two real eigenvalues
            l1, l2 = np.sort(pair.real)
            w = math.sqrt(l1 * l2)
            eig[j] = l2
            zeta[j] = -(l1 + l2) / (2 * w)
    return DampedModes(modes, eig, fd, zeta)
