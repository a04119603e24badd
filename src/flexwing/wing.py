"""The flapping wing: a rigid inner wing and a flexible ANCF outer wing (Sec. 2).

:class:`WingModel` holds the physical data (Table 1, and a design's taper, point masses and
inner-wing mass) and the mesh, and builds the constant matrices and the elastic term's data.
It is plain data: the physics lives in pure kernels (:mod:`flexwing.ancf`,
:mod:`flexwing.forces`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from .ancf import element as el
from .ancf.banded import BAND, band_from_elements
from .limits import elements_problem
from .ancf.family import ANCF_CABLE_2D
from .ancf.mesh import Mesh
from .forces.elastic import Elastic
from .validation import finite_number, is_finite_number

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
    description = "geometrically exact cable (Reissner): eps = |r'|-1, kappa = r' x r'' / |r'|^2"


def _positive(name: str, value: float) -> None:
    finite_number(name, value, gt=0)


def _non_negative(name: str, value: float) -> None:
    finite_number(name, value, ge=0)


@dataclass(frozen=True)
class PointMass:
    """A concentrated mass on the outer wing (a tip mass, a sensor, a motor).

    ``position`` is the fraction of the outer-wing length from A (1.0 = the tip T), ``mass``
    in kg and ``rotary_inertia`` in kg m^2 about the axis normal to the flapping plane. The
    rotary inertia acts on the slope ``r'``: kinetic energy ``J |r'_dot|^2 / 2``, which is
    ``J phi_dot^2 / 2`` for an unstretched section rotating at ``phi_dot``.
    """

    position: float
    mass: float
    rotary_inertia: float = 0.0

    def __post_init__(self) -> None:
        if not is_finite_number(self.position) or not 0.0 <= self.position <= 1.0:
            raise ValueError(f"point_masses.position = {self.position!r}: must be in [0, 1]")
        _non_negative("point_masses.mass", self.mass)
        _non_negative("point_masses.rotary_inertia", self.rotary_inertia)


@dataclass(frozen=True)
class WingModel:
    """Table 1 of the paper plus the mesh, the elastic model and the additions of a design.

    Lengths in m, ``area`` in m^2, ``inertia`` (second moment of area) in m^4,
    ``youngs_modulus`` in Pa, ``density`` in kg/m^3. The section varies linearly from
    ``area``, ``inertia`` at A to ``area_tip``, ``inertia_tip`` at T (each defaults to the root
    value: the paper's uniform wing); ``nodal_areas`` / ``nodal_inertias`` (``n_e + 1`` values,
    linear within each element) give any piecewise-linear distribution instead. The rigid
    inner wing has ``inner_mass`` (kg), ``inner_inertia`` (kg m^2 about O) and its centre of
    mass at ``inner_center`` of its length; both default to 0 (the paper's massless inner
    wing). Under a prescribed theta they do not change the outer wing's motion but enter the
    actuator torque, power and work.
    """

    inner_length: float = 0.55
    outer_length: float = 1.25
    area: float = 9.6e-5
    inertia: float = 8.0e-10
    youngs_modulus: float = 71.7e9
    density: float = 2810.0
    elements: int = 5
    elastic: str = "paper"
    gauss_points: int = 3
    area_tip: float | None = None
    inertia_tip: float | None = None
    nodal_areas: tuple[float, ...] | None = None
    nodal_inertias: tuple[float, ...] | None = None
    point_masses: tuple[PointMass, ...] = ()
    inner_mass: float = 0.0
    inner_inertia: float = 0.0
    inner_center: float = 0.5
    mesh: Mesh = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        for name in ("outer_length", "area", "inertia", "youngs_modulus", "density"):
            _positive(name, getattr(self, name))
        for name in ("area_tip", "inertia_tip"):
            if getattr(self, name) is not None:
                _positive(name, getattr(self, name))
        for name in ("inner_length", "inner_mass", "inner_inertia"):
            _non_negative(name, getattr(self, name))
        if not (isinstance(self.inner_center, (int, float)) and 0.0 <= self.inner_center <= 1.0):
            raise ValueError(f"inner_center = {self.inner_center!r}: must be in [0, 1]")
        if isinstance(self.elements, bool) or not isinstance(self.elements, int) or self.elements < 1:
            raise ValueError(f"elements = {self.elements!r}: must be an integer >= 1")
        too_many = elements_problem(self.elements)
        if too_many:
            raise ValueError(f"elements = {self.elements!r}: {too_many}")
        if not isinstance(self.gauss_points, int) or not 1 <= self.gauss_points <= 20:
            raise ValueError(f"gauss_points = {self.gauss_points!r}: must be an integer 1..20")
        for name in ("nodal_areas", "nodal_inertias"):
            values = getattr(self, name)
            if values is None:
                continue
            if len(values) != self.elements + 1:
                raise ValueError(
                    f"{name} has {len(values)} values: give one per node, n_e + 1 = "
                    f"{self.elements + 1}"
                )
            for v in values:
                _positive(name, v)
        for pm in self.point_masses:
            if not isinstance(pm, PointMass):
                raise ValueError(f"point_masses: {pm!r} is not a PointMass")
        ElasticModel.get(self.elastic)
        object.__setattr__(self, "mesh", Mesh(self.elements, self.outer_length))

    #: the element family of the outer wing (:mod:`flexwing.family`)
    family = ANCF_CABLE_2D

    # -- derived constants (at the root A for a tapered wing)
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

    @property
    def uniform(self) -> bool:
        """True for the paper's uniform section (no taper, no nodal distribution)."""
        a, i = self.nodal_section
        return bool(np.all(a == a[0]) and np.all(i == i[0]))

    @cached_property
    def nodal_section(self) -> tuple[np.ndarray, np.ndarray]:
        """Area and second moment of area at the nodes, ``(n_e + 1,)`` each."""
        frac = np.linspace(0.0, 1.0, self.elements + 1)

        def nodal(given, root, tip):
            if given is not None:
                return np.array(given, dtype=float)
            tip = root if tip is None else tip
            return root + (tip - root) * frac

        return (nodal(self.nodal_areas, self.area, self.area_tip),
                nodal(self.nodal_inertias, self.inertia, self.inertia_tip))

    @cached_property
    def gauss(self) -> tuple[np.ndarray, np.ndarray]:
        return el.gauss_legendre(self.gauss_points)

    @cached_property
    def elastic_data(self) -> Elastic:
        """The elastic force term's record: bending and mass integrals exact for the linear
        variation of the section; the paper model's chord-strain term (Eq. 13) takes each
        element's mean EA, the exact model EA and EI at its Gauss points."""
        l = self.mesh.element_length
        e_mod = self.youngs_modulus
        areas, inertias = self.nodal_section
        gx, gw = self.gauss
        n_e = self.elements
        ea_length = 0.5 * e_mod * l * (areas[:-1] + areas[1:])  # int EA ds, exact
        bending = np.empty((n_e, 4, 4))
        axial = np.empty((n_e, 4, 4))
        for j in range(n_e):
            bending[j] = el.section_integral(l, 2, e_mod * inertias[j], e_mod * inertias[j + 1])
            # Eq. 13's strain is constant over the element, so its axial energy
            # eps_bar^2 int EA ds / 2 sees the element's mean EA only
            axial[j] = ea_length[j] / l**2 * el.axial_factor(l)
        ea = e_mod * (areas[:-1, None] + (areas[1:] - areas[:-1])[:, None] * gx[None, :])
        ei = e_mod * (inertias[:-1, None] + (inertias[1:] - inertias[:-1])[:, None] * gx[None, :])
        return Elastic(self.elastic_code, float(l), gx, gw, ea, ei, ea_length, bending, axial)

    @cached_property
    def element_masses(self) -> list[np.ndarray]:
        """Eq. 9 for each element (8x8), exact for the linear variation of rho A."""
        l = self.mesh.element_length
        areas, _ = self.nodal_section
        rho = self.density
        return [el.kron2(el.section_integral(l, 0, rho * areas[j], rho * areas[j + 1]))
                for j in range(self.elements)]

    @cached_property
    def mass_band(self) -> np.ndarray:
        """Global mass matrix, banded: Eq. 9 assembled, plus the point masses."""
        b = band_from_elements(self.element_masses)
        for pm in self.point_masses:
            j, s = self.mesh.shape_row(pm.position)
            _, ds = self.mesh.shape_row(pm.position, 1)
            m8 = pm.mass * el.kron2(np.outer(s, s)) + pm.rotary_inertia * el.kron2(np.outer(ds, ds))
            o = 4 * j
            for a in range(8):
                for c in range(8):
                    b[o + a, BAND + c - a] += m8[a, c]
        return b

    @property
    def outer_mass(self) -> float:
        """Mass of the outer wing with its point masses [kg]."""
        areas, _ = self.nodal_section
        l = self.mesh.element_length
        beam = self.density * l * 0.5 * float(np.sum(areas[:-1] + areas[1:]))
        return beam + sum(pm.mass for pm in self.point_masses)

    def weight_vector(self, acceleration: np.ndarray) -> np.ndarray:
        """Generalised load of a uniform acceleration field ``acceleration`` (2,) [m/s^2] on
        the outer wing and its point masses: ``int rho A S^T g ds + sum m S(s_k)^T g``."""
        g = np.asarray(acceleration, dtype=float)
        out = np.zeros(self.mesh.coordinates)
        l = self.mesh.element_length
        areas, _ = self.nodal_section
        x, w = el.gauss_legendre(4)
        for j in range(self.elements):
            for xi, wi in zip(x, w):
                rho_a = self.density * (areas[j] + (areas[j + 1] - areas[j]) * xi)
                s = el.shape_functions(xi, l)
                for n in range(4):
                    out[4 * j + 2 * n : 4 * j + 2 * n + 2] += wi * l * rho_a * s[n] * g
        for pm in self.point_masses:
            j, s = self.mesh.shape_row(pm.position)
            for n in range(4):
                out[4 * j + 2 * n : 4 * j + 2 * n + 2] += pm.mass * s[n] * g
        return out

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
