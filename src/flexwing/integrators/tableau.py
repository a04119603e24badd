"""Butcher tableaux as data, checked when built (sum(b) = 1, row sums of A equal c).

:func:`order_conditions` evaluates the rooted-tree order conditions, so a tableau's claimed
order is verified, not trusted (the tests do this for every tableau below).
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction as Fr
from functools import lru_cache

import numpy as np


@dataclass(frozen=True)
class ButcherTableau:
    """``A`` (s x s), ``b`` (s), ``c`` (s); ``b_hat`` the embedded weights (optional)."""

    name: str
    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    order: int
    b_hat: np.ndarray | None = None
    embedded_order: int | None = None
    reference: str = ""

    def __post_init__(self) -> None:
        s = self.b.size
        if self.a.shape != (s, s) or self.c.size != s:
            raise ValueError(f"tableau {self.name}: inconsistent shapes")
        if not np.allclose(self.a.sum(axis=1), self.c, atol=1e-14):
            raise ValueError(f"tableau {self.name}: row sums of A differ from c")
        if abs(self.b.sum() - 1) > 1e-14:
            raise ValueError(f"tableau {self.name}: sum(b) = {self.b.sum()} != 1")
        if self.b_hat is not None and abs(self.b_hat.sum() - 1) > 1e-14:
            raise ValueError(f"tableau {self.name}: sum(b_hat) != 1")

    @property
    def stages(self) -> int:
        return self.b.size

    @property
    def explicit(self) -> bool:
        return bool(np.all(np.triu(self.a) == 0))

    @property
    def diagonal(self) -> float:
        """The common diagonal gamma of an SDIRK tableau."""
        d = np.diag(self.a)
        if not np.allclose(d, d[0]):
            raise ValueError(f"tableau {self.name} is not singly diagonally implicit")
        return float(d[0])

    @property
    def error_weights(self) -> np.ndarray:
        if self.b_hat is None:
            raise ValueError(f"tableau {self.name} has no embedded method")
        return self.b - self.b_hat


def _tab(name, rows, b, order, b_hat=None, embedded_order=None, reference=""):
    s = len(b)
    a = np.zeros((s, s))
    for i, row in enumerate(rows):
        for j, v in enumerate(row):
            a[i, j] = float(Fr(v))
    b = np.array([float(Fr(x)) for x in b])
    bh = None if b_hat is None else np.array([float(Fr(x)) for x in b_hat])
    return ButcherTableau(name, a, b, a.sum(axis=1), order, bh, embedded_order, reference)


#: The classical 4th-order method.
RK4 = _tab(
    "rk4",
    [[], ["1/2"], [0, "1/2"], [0, 0, 1]],
    ["1/6", "1/3", "1/3", "1/6"],
    4,
    reference="Kutta 1901",
)

#: Dormand & Prince 5(4), 7 stages, FSAL (J. Comput. Appl. Math. 6, 1980).
DOPRI5 = _tab(
    "dopri5",
    [
        [],
        ["1/5"],
        ["3/40", "9/40"],
        ["44/45", "-56/15", "32/9"],
        ["19372/6561", "-25360/2187", "64448/6561", "-212/729"],
        ["9017/3168", "-355/33", "46732/5247", "49/176", "-5103/18656"],
        ["35/384", 0, "500/1113", "125/192", "-2187/6784", "11/84"],
    ],
    ["35/384", 0, "500/1113", "125/192", "-2187/6784", "11/84", 0],
    5,
    ["5179/57600", 0, "7571/16695", "393/640", "-92097/339200", "187/2100", "1/40"],
    4,
    "Dormand & Prince 1980",
)

#: Prince & Dormand RK6(5)8M, the paper's ref. [34] (J. Comput. Appl. Math. 7, 1981).
RK6 = _tab(
    "rk6",
    [
        [],
        ["1/10"],
        ["-2/81", "20/81"],
        ["615/1372", "-270/343", "1053/1372"],
        ["3243/5500", "-54/55", "50949/71500", "4998/17875"],
        ["-26492/37125", "72/55", "2808/23375", "-24206/37125", "338/459"],
        ["5561/2376", "-35/11", "-24117/31603", "899983/200772", "-5225/1836", "3925/4056"],
        [
            "465467/266112",
            "-2945/1232",
            "-5610201/14158144",
            "10513573/3212352",
            "-424325/205632",
            "376225/454272",
            0,
        ],
    ],
    ["61/864", 0, "98415/321776", "16807/146016", "1375/7344", "1375/5408", "-37/1120", "1/10"],
    6,
    ["821/10800", 0, "19683/71825", "175273/912600", "395/3672", "785/2704", "3/50", 0],
    5,
    "Prince & Dormand 1981, RK6(5)8M",
)

#: L-stable, stiffly accurate SDIRK of order 4 with an embedded order-3 method
#: (Hairer & Wanner, Solving ODEs II, Sec. IV.6, Table 6.5; gamma = 1/4).
SDIRK4 = _tab(
    "sdirk4",
    [
        ["1/4"],
        ["1/2", "1/4"],
        ["17/50", "-1/25", "1/4"],
        ["371/1360", "-137/2720", "15/544", "1/4"],
        ["25/24", "-49/48", "125/16", "-85/12", "1/4"],
    ],
    ["25/24", "-49/48", "125/16", "-85/12", "1/4"],
    4,
    ["59/48", "-17/96", "225/32", "-85/12", 0],
    3,
    "Hairer & Wanner 1996, SDIRK4",
)


# --- order conditions -------------------------------------------------------------------


@lru_cache(maxsize=None)
def rooted_trees(order: int) -> tuple:
    """All rooted trees with ``order`` nodes, each a sorted tuple of its subtrees."""
    if order == 1:
        return ((),)
    out = set()

    def graft(tree):
        yield tuple(sorted(tree + ((),)))
        for i, child in enumerate(tree):
            for g in graft(child):
                yield tuple(sorted(tree[:i] + (g,) + tree[i + 1 :]))

    for t in rooted_trees(order - 1):
        out.update(graft(t))
    return tuple(sorted(out))


def _density(tree) -> int:
    n = 1 + sum(_size(c) for c in tree)
    p = n
    for c in tree:
        p *= _density(c)
    return p


def _size(tree) -> int:
    return 1 + sum(_size(c) for c in tree)


def order_conditions(a: np.ndarray, b: np.ndarray, max_order: int) -> dict[int, float]:
    """Largest residual ``|b . Phi(t) - 1/gamma(t)|`` over the trees of each order."""

    def g(tree):
        v = np.ones(b.size)
        for child in tree:
            v = v * (a @ g(child))
        return v

    return {
        p: max(abs(b @ g(t) - 1.0 / _density(t)) for t in rooted_trees(p))
        for p in range(1, max_order + 1)
    }


@dataclass(frozen=True)
class RadauIIA5:
    """Radau IIA, 3 stages, order 5, stiffly accurate and L-stable (Hairer & Wanner IV.5).

    The Newton system is decoupled by ``T``, with ``T^-1 A^-1 T`` = diag(gamma, [[alpha,
    beta], [-beta, alpha]]): one real shift ``mu_real = gamma`` and one complex shift
    ``mu_complex = alpha - i beta``, both computed here from ``A``. ``e`` are the weights of
    the embedded order-3 error estimate (Hairer & Wanner IV.8, Eq. 8.20); ``d`` the last row
    of ``A^-1``, the derivative of the collocation polynomial at the step's end (``Z = h A G``:
    ``G_3 = d^T Z / h``).
    """

    a: np.ndarray
    c: np.ndarray
    t: np.ndarray
    t_inv: np.ndarray
    mu_real: float
    mu_complex: complex
    e: np.ndarray
    d: np.ndarray

    @classmethod
    def build(cls) -> "RadauIIA5":
        s6 = np.sqrt(6.0)
        a = np.array(
            [
                [(88 - 7 * s6) / 360, (296 - 169 * s6) / 1800, (-2 + 3 * s6) / 225],
                [(296 + 169 * s6) / 1800, (88 + 7 * s6) / 360, (-2 - 3 * s6) / 225],
                [(16 - s6) / 36, (16 + s6) / 36, 1 / 9],
            ]
        )
        c = np.array([(4 - s6) / 10, (4 + s6) / 10, 1.0])
        lam, vec = np.linalg.eig(np.linalg.inv(a))
        k_real = int(np.argmin(np.abs(lam.imag)))
        k_cplx = int(np.argmax(lam.imag))
        vr = vec[:, k_real].real
        vc = vec[:, k_cplx]
        t = np.column_stack([vr / vr[2], (vc / vc[2]).real, (vc / vc[2]).imag])
        if abs(t[2, 2]) < 1e-14:  # normalise so that the last row is (1, 1, 0)
            pass
        t_inv = np.linalg.inv(t)
        mu_r = float(lam[k_real].real)
        mu_c = complex(lam[k_cplx].real, -lam[k_cplx].imag)
        e = np.array([-13 - 7 * s6, -13 + 7 * s6, -1.0]) / 3.0
        return cls(a, c, t, t_inv, mu_r, mu_c, e, np.linalg.inv(a)[2].copy())


RADAU5 = RadauIIA5.build()
