"""The flapping wing: a massless rigid inner wing and a flexible ANCF outer wing (Sec. 2).

:class:`WingModel` holds the physical data (Table 1) and the mesh and builds the constant
matrices. It is plain data: the physics lives in pure kernels (:mod:`flexwing.ancf`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from .ancf import element as el
from .ancf.mesh import Mesh, band_from_element

#: Points of interest (Sec. 2): label -> fraction of the outer-wing length from A.
POINTS = {"A": 0.0, "Q1": 0.2, "Q2": 0.4, "Q3": 0.6, "Q4": 0.8, "T": 1.0}


class ElasticModel:
    """Base of the elastic-force models; subclasses are registered by ``name``."""

    name: str = ""
    code: int = -1
    description: str = ""
    registry: dict[str, type[ElasticModel]] = {}

    def __init_subclass__(cls, **kw):
        super().__init_subclass__(**kw)
        ElasticModel.registry[cls.name] = cls

    @classmethod
    def get(cls, name: str) -> type[ElasticModel]:
        try:
            return cls.registry[name]
        except KeyError:
            raise ValueError(
                f"elastic model {name!r} is not known; allowed: {', '.join(sorted(cls.registry))}"
            ) from None


class PaperElastic(ElasticModel):
    name = "paper"
    code = el.PAPER
    description = "Eq. 16: f = -(K_l(e) + K_t) e, chord axial strain (the paper's model)"


class ExactElastic(ElasticModel):
    name = "exact"
    code = el.EXACT
    description = "geometrically exact cable: eps = |r'|-1, kappa = r' x r'' / |r'|^3, Gauss"


def _positive(name: str, value: float) -> None:
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
        raise ValueError(f"{name} = {value!r}: must be a finite number > 0")


@dataclass(frozen=True)
class WingModel:
    """Table 1 of the paper plus the mesh and the elastic model.

    Lengths in m, ``area`` in m^2, ``inertia`` (second moment of area) in m^4,
    ``youngs_modulus`` in Pa, ``density`` in kg/m^3.
    """

    inner_length: float = 0.55
    outer_length: float = 1.25
    area: float = 9.6e-5
    inertia: float = 8.0e-10
    youngs_modulus: float = 71.7e9
    density: float = 2810.0
    elements: int = 5
    elastic: str = "paper"
    gauss_points: int = 5
    mesh: Mesh = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        for name in ("outer_length", "area", "inertia", "youngs_modulus", "density"):
            _positive(name, getattr(self, name))
        if not (math.isfinite(self.inner_length) and self.inner_length >= 0):
            raise ValueError(f"inner_length = {self.inner_length!r}: must be a finite number >= 0")
        if not isinstance(self.elements, int) or self.elements < 1:
            raise ValueError(f"elements = {self.elements!r}: must be an integer >= 1")
        ElasticModel.get(self.elastic)
        object.__setattr__(self, "mesh", Mesh(self.elements, self.outer_length))

    # -- derived constants
    @property
    def ea(self) -> float:
        return self.youngs_modulus * self.area

    @property
    def ei(self) -> float:
        return self.youngs_modulus * self.inertia

    @property
    def rho_a(self) -> float:
        return self.density * self.area

    @property
    def span(self) -> float:
        return self.inner_length + self.outer_length

    @property
    def elastic_code(self) -> int:
        return ElasticModel.get(self.elastic).code

    @cached_property
    def element_factors(self) -> tuple[np.ndarray, np.ndarray]:
        """4x4 factors of K_t (Eq. 15) and of the bracket of K_l (Eq. 13)."""
        l = self.mesh.element_length
        return el.bending_factor(l, self.ei), el.axial_factor(l)

    @cached_property
    def gauss(self) -> tuple[np.ndarray, np.ndarray]:
        return el.gauss_legendre(self.gauss_points)

    @cached_property
    def mass_band(self) -> np.ndarray:
        """Global consistent mass matrix (Eq. 9), banded."""
        l = self.mesh.element_length
        return band_from_element(self.elements, el.kron2(el.mass_factor(l, self.rho_a)))

    def kernel_args(self) -> tuple:
        """Arguments of :func:`flexwing.ancf.mesh.assemble_force` after ``e``."""
        kt4, ka4 = self.element_factors
        gx, gw = self.gauss
        return (
            self.elements,
            self.mesh.element_length,
            self.ea,
            self.ei,
            self.elastic_code,
            kt4,
            ka4,
            gx,
            gw,
        )

    def straight(self, theta: float = 0.0) -> np.ndarray:
        """Undeformed wing along the inner wing's direction ``theta`` (clamped at A)."""
        c, s = math.cos(theta), math.sin(theta)
        return self.mesh.straight((self.inner_length * c, self.inner_length * s), theta)

    @cached_property
    def point_matrix(self) -> np.ndarray:
        """``P`` with ``[x_A, y_A, x_Q1, ...] = P e`` for the points of interest."""
        return self.mesh.interpolation(list(POINTS.values()))

    def with_(self, **changes) -> WingModel:
        from dataclasses import replace

        return replace(self, **changes)
