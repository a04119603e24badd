"""Banded matrices of the mesh: storage, assembly, matrix-vector product, LU and solve.

Node ``k`` owns coordinates ``4k .. 4k+3`` and element ``j`` the contiguous slice
``4j .. 4j+7``, so every global matrix has half-bandwidth ``BAND = 7``. A banded matrix is
stored as ``B[i, BAND + j - i] = A[i, j]`` (``WIDTH = 2 BAND + 1`` columns).
"""

from __future__ import annotations

import numpy as np
from numba import njit

BAND = 7
WIDTH = 2 * BAND + 1


def band_from_elements(k8s) -> np.ndarray:
    """Banded global matrix assembled from one 8x8 matrix per element."""
    n_e = len(k8s)
    b = np.zeros((4 * (n_e + 1), WIDTH))
    for j, k8 in enumerate(k8s):
        o = 4 * j
        for a in range(8):
            for c in range(8):
                b[o + a, BAND + c - a] += k8[a, c]
    return b


@njit(cache=True)
def band_add(b, o, k8, scale):
    """``B[o:o+8, o:o+8] += scale k8`` for a dense 8x8 ``k8``."""
    for a in range(8):
        for c in range(8):
            b[o + a, BAND + c - a] += scale * k8[a, c]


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




@njit(cache=True)
def band_cholesky(b):
    """In-place Cholesky factorisation ``A = L L^T`` of a symmetric positive definite banded
    matrix assembled from elements, i.e. block tridiagonal in 4x4 node blocks (``A`` of
    coordinates ``4K .. 4K+3`` and ``4L .. 4L+3`` zero for ``|K - L| > 1``; the size a multiple
    of 4): ``L`` (of the same blocks) overwrites the lower half, the upper half is not read.
    Node block by node block, ``D_K = A_KK - L_K,K-1 L_K,K-1^T = L_KK L_KK^T`` and
    ``L_K+1,K = A_K+1,K L_KK^-T``, in loops of fixed length that the compiler unrolls
    (faster than the scalar banded algorithm at this band: benchmarks/term_cost.py). Returns
    False if ``A`` is not positive definite."""
    n = b.shape[0]
    for o in range(0, n, 4):
        if o > 0:
            for i in range(4):
                for j in range(i + 1):
                    s = b[o + i, BAND + j - i]
                    for m in range(4):
                        s -= b[o + i, BAND + m - 4 - i] * b[o + j, BAND + m - 4 - j]
                    b[o + i, BAND + j - i] = s
        for j in range(4):
            s = b[o + j, BAND]
            for m in range(j):
                s -= b[o + j, BAND + m - j] ** 2
            if not s > 0.0:
                return False
            d = np.sqrt(s)
            b[o + j, BAND] = d
            for i in range(j + 1, 4):
                t = b[o + i, BAND + j - i]
                for m in range(j):
                    t -= b[o + i, BAND + m - i] * b[o + j, BAND + m - j]
                b[o + i, BAND + j - i] = t / d
        if o + 4 < n:
            for r in range(4):
                for j in range(4):
                    t = b[o + 4 + r, BAND + j - 4 - r]
                    for m in range(j):
                        t -= b[o + 4 + r, BAND + m - 4 - r] * b[o + j, BAND + m - j]
                    b[o + 4 + r, BAND + j - 4 - r] = t / b[o + j, BAND]
    return True


@njit(cache=True)
def band_cholesky_solve(ll, x):
    """Solve in place with the factor of :func:`band_cholesky`."""
    n = ll.shape[0]
    kb = (ll.shape[1] - 1) // 2
    for i in range(n):
        s = x[i]
        for j in range(max(0, i - kb), i):
            s -= ll[i, kb + j - i] * x[j]
        x[i] = s / ll[i, kb]
    for i in range(n - 1, -1, -1):
        s = x[i]
        for j in range(i + 1, min(n, i + kb + 1)):
            s -= ll[j, kb + i - j] * x[j]
        x[i] = s / ll[i, kb]
