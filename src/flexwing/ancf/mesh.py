"""A straight mesh of ``n_e`` equal ANCF elements and global assembly.

Global coordinates: node ``k`` (0 at the clamp A, ``n_e`` at the tip) owns
``e[4k:4k+4] = [x, y, dx/ds, dy/ds]``. Element ``j`` spans nodes ``j`` and ``j+1``, so its
eight coordinates are the contiguous slice ``e[4j:4j+8]`` and every global matrix is banded
with half-bandwidth ``BAND = 7``. Banded matrices are stored as ``B[i, BAND + j - i] = A[i, j]``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numba import njit

from . import element as el

BAND = 7
WIDTH = 2 * BAND + 1


@njit(cache=True)
def assemble_force(e, n_e, l, ea, ei, model, kt4, ka4, gx, gw, f, kband, want_tangent):
    """Global elastic force ``f`` (Eq. 16 or the exact model) and banded tangent ``df/de``.

    ``f`` and ``kband`` are zeroed and filled. ``model`` is ``element.PAPER`` or
    ``element.EXACT``. Returns the largest axial strain magnitude over the elements, in the
    model's own measure (the chord strain of Eq. 13, or ``|r'| - 1`` at the Gauss points), for
    the divergence check.
    """
    fe = np.empty(8)
    ke = np.empty((8, 8))
    return assemble_force_ws(
        e, n_e, l, ea, ei, model, kt4, ka4, gx, gw, f, kband, want_tangent, fe, ke
    )


@njit(cache=True)
def assemble_force_ws(e, n_e, l, ea, ei, model, kt4, ka4, gx, gw, f, kband, want_tangent, fe, ke):
    """:func:`assemble_force` with caller-provided element scratch ``fe`` (8), ``ke`` (8x8)."""
    f[:] = 0.0
    if want_tangent:
        kband[:, :] = 0.0
    worst = 0.0
    for j in range(n_e):
        o = 4 * j
        ee = e[o : o + 8]
        fe[:] = 0.0
        if want_tangent:
            ke[:, :] = 0.0
        if model == 0:
            eps = el.paper_force(ee, l, ea, kt4, ka4, fe, ke, want_tangent)
        else:
            el.exact_force(ee, l, ea, ei, gx, gw, fe, ke, want_tangent)
            eps = el.max_axial_strain(ee, l, gx)
        if abs(eps) > worst:
            worst = abs(eps)
        for a in range(8):
            f[o + a] += fe[a]
        if want_tangent:
            for a in range(8):
                for b in range(8):
                    kband[o + a, BAND + b - a] += ke[a, b]
    return worst


@njit(cache=True)
def strain_energy(e, n_e, l, ea, ei, model, kt4, gx, gw):
    """``(U_axial, U_bending)`` summed over the elements (Eq. 10)."""
    ua = 0.0
    ub = 0.0
    f = np.zeros(8)
    k = np.zeros((1, 1))
    for j in range(n_e):
        ee = e[4 * j : 4 * j + 8]
        if model == 0:
            a, b = el.paper_energy(ee, l, ea, kt4)
        else:
            a, b = el.exact_force(ee, l, ea, ei, gx, gw, f, k, False)
        ua += a
        ub += b
    return ua, ub


def band_from_element(n_e: int, k8: np.ndarray) -> np.ndarray:
    """Banded global matrix assembled from one constant 8x8 element matrix."""
    n = 4 * (n_e + 1)
    b = np.zeros((n, WIDTH))
    for j in range(n_e):
        o = 4 * j
        for a in range(8):
            for c in range(8):
                b[o + a, BAND + c - a] += k8[a, c]
    return b


def band_to_dense(b: np.ndarray) -> np.ndarray:
    n = b.shape[0]
    kb = (b.shape[1] - 1) // 2
    out = np.zeros((n, n))
    for i in range(n):
        for d in range(-kb, kb + 1):
            j = i + d
            if 0 <= j < n:
                out[i, j] = b[i, kb + d]
    return out


@njit(cache=True)
def band_matvec(b, x, out):
    """``out = B x`` for a banded ``B``."""
    n = b.shape[0]
    kb = (b.shape[1] - 1) // 2
    for i in range(n):
        s = 0.0
        lo = max(0, i - kb)
        hi = min(n, i + kb + 1)
        for j in range(lo, hi):
            s += b[i, kb + j - i] * x[j]
        out[i] = s


@njit(cache=True)
def band_lu(b):
    """In-place LU factorisation of a banded matrix without pivoting.

    Used on iteration matrices ``M - h gamma C - (h gamma)^2 K`` and on ``M``, which are
    dominated by symmetric positive definite parts. Returns False on a zero pivot.
    """
    n = b.shape[0]
    kb = (b.shape[1] - 1) // 2
    for k in range(n):
        piv = b[k, kb]
        if piv == 0.0 or not np.isfinite(piv):
            return False
        hi = min(n, k + kb + 1)
        for i in range(k + 1, hi):
            lik = b[i, kb + k - i] / piv
            b[i, kb + k - i] = lik
            if lik != 0.0:
                for j in range(k + 1, hi):
                    b[i, kb + j - i] -= lik * b[k, kb + j - k]
    return True


@njit(cache=True)
def band_solve(lu, x):
    """Solve in place with the factors of :func:`band_lu`."""
    n = lu.shape[0]
    kb = (lu.shape[1] - 1) // 2
    for i in range(n):
        s = x[i]
        for j in range(max(0, i - kb), i):
            s -= lu[i, kb + j - i] * x[j]
        x[i] = s
    for i in range(n - 1, -1, -1):
        s = x[i]
        for j in range(i + 1, min(n, i + kb + 1)):
            s -= lu[i, kb + j - i] * x[j]
        x[i] = s / lu[i, kb]


@dataclass(frozen=True)
class Mesh:
    """``n_e`` equal elements on a straight line of length ``length``."""

    elements: int
    length: float
    element_length: float = field(init=False)

    def __post_init__(self) -> None:
        if self.elements < 1:
            raise ValueError(f"mesh.elements = {self.elements}: must be an integer >= 1")
        if not self.length > 0:
            raise ValueError(f"mesh length = {self.length}: must be > 0")
        object.__setattr__(self, "element_length", self.length / self.elements)

    @property
    def nodes(self) -> int:
        return self.elements + 1

    @property
    def coordinates(self) -> int:
        return 4 * self.nodes

    def straight(self, origin=(0.0, 0.0), angle: float = 0.0) -> np.ndarray:
        """Coordinates of the undeformed straight configuration."""
        c, s = np.cos(angle), np.sin(angle)
        e = np.zeros(self.coordinates)
        for k in range(self.nodes):
            sk = k * self.element_length
            e[4 * k : 4 * k + 4] = (origin[0] + sk * c, origin[1] + sk * s, c, s)
        return e

    def locate(self, s: float) -> tuple[int, float]:
        """Element index and local ``xi`` of arc-length position ``s`` (0 <= s <= length)."""
        if not 0.0 <= s <= self.length * (1 + 1e-12):
            raise ValueError(f"arc length {s} outside [0, {self.length}]")
        j = min(int(s / self.element_length), self.elements - 1)
        return j, s / self.element_length - j

    def interpolation(self, fractions) -> np.ndarray:
        """Matrix ``P`` (2 n_p x n) with ``[x_0, y_0, x_1, ...] = P e`` at the fractions of L."""
        fractions = np.asarray(fractions, dtype=float)
        p = np.zeros((2 * fractions.size, self.coordinates))
        for i, fr in enumerate(fractions):
            j, xi = self.locate(fr * self.length)
            s = el.shape_functions(xi, self.element_length)
            for n in range(4):
                p[2 * i, 4 * j + 2 * n] = s[n]
                p[2 * i + 1, 4 * j + 2 * n + 1] = s[n]
        return p
