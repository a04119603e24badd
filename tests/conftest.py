"""Shared test helpers: an independent implementation of the element's reference formulas.

The references call nothing of flexwing: the shape functions of Eq. 4 and the Gauss rule are
written out again so that the tests compare the program against a second, independent
evaluation. (One session fixture silences the command line's compile notice.)
"""

from __future__ import annotations

import numpy as np
import pytest


class Reference:
    """Eq. 4 of the paper and Gauss-Legendre quadrature, written out independently."""

    @staticmethod
    def gauss(n: int) -> tuple[np.ndarray, np.ndarray]:
        """``n``-point Gauss-Legendre rule mapped to [0, 1] (exact to degree 2n - 1)."""
        x, w = np.polynomial.legendre.leggauss(n)
        return 0.5 * (x + 1.0), 0.5 * w

    @staticmethod
    def shape(xi: float, l: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Scalar shape functions of Eq. 4 and their first and second derivatives in s."""
        s = np.array(
            [1 - 3 * xi**2 + 2 * xi**3, l * (xi - 2 * xi**2 + xi**3), 3 * xi**2 - 2 * xi**3,
             l * (xi**3 - xi**2)]
        )
        ds = np.array([-6 * xi + 6 * xi**2, l * (1 - 4 * xi + 3 * xi**2), 6 * xi - 6 * xi**2,
                       l * (3 * xi**2 - 2 * xi)]) / l
        dds = np.array([-6 + 12 * xi, l * (-4 + 6 * xi), 6 - 12 * xi, l * (6 * xi - 2)]) / l**2
        return s, ds, dds

    @staticmethod
    def matrix(scalar: np.ndarray) -> np.ndarray:
        """``S = [s1 I2, s2 I2, s3 I2, s4 I2]`` (2 x 8) from the four scalars."""
        out = np.zeros((2, 8))
        for n in range(4):
            out[0, 2 * n] = scalar[n]
            out[1, 2 * n + 1] = scalar[n]
        return out

    @classmethod
    def element_integral(cls, l: float, which: tuple[int, int], points: int = 6) -> np.ndarray:
        """``int_0^l D_i(S)^T D_j(S) ds`` (8 x 8), ``D_0 = S``, ``D_1 = S'``, ``D_2 = S''``."""
        x, w = cls.gauss(points)
        out = np.zeros((8, 8))
        for xi, wi in zip(x, w):
            parts = [cls.matrix(p) for p in cls.shape(xi, l)]
            out += wi * l * parts[which[0]].T @ parts[which[1]]
        return out

    @staticmethod
    def assemble(k8: np.ndarray, elements: int) -> np.ndarray:
        """Dense global matrix of equal elements sharing nodes (4 coordinates a node)."""
        n = 4 * (elements + 1)
        out = np.zeros((n, n))
        for j in range(elements):
            out[4 * j : 4 * j + 8, 4 * j : 4 * j + 8] += k8
        return out


@pytest.fixture(scope="session")
def ref() -> type[Reference]:
    return Reference


@pytest.fixture(autouse=True, scope="session")
def _no_compile_notice():
    """The command line's compile notice (once per process, on stderr) stays out of the
    outputs that the tests read; tests/test_compile_notice.py checks it on its own."""
    from flexwing import compile_notice

    compile_notice.install().said = True
    yield
