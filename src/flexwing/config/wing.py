"""The sections of the wing's structure: ``[wing]``, ``[section]``, ``[material]``, ``[mesh]``,
``[[point_masses]]`` and ``[gravity]``.

Their defaults are those of the domain objects they build (:class:`~flexwing.wing.WingModel`,
:class:`~flexwing.wing.PointMass`, :class:`~flexwing.forces.loads.Gravity`), read from them.
"""

from __future__ import annotations

from pydantic import Field, model_validator

from ..forces.loads import Gravity
from ..limits import MAX_ELEMENTS, elements_problem
from ..wing import PointMass, WingModel
from .fields import (Count, FiniteFloat, NonNegFloat, PositiveFloat, _Section, bounded,
                     default_of, size_bound)


def _wing(name: str):
    """The default of a :class:`~flexwing.wing.WingModel` field."""
    return default_of(WingModel, name)


class WingSection(_Section):
    inner_length: NonNegFloat = Field(_wing("inner_length"),
                                      description="rigid inner wing L_i [m]")
    outer_length: PositiveFloat = Field(_wing("outer_length"),
                                        description="flexible outer wing L_o [m]")
    inner_mass: NonNegFloat = Field(_wing("inner_mass"),
                                    description="mass of the rigid inner wing [kg]")
    inner_inertia: NonNegFloat = Field(
        _wing("inner_inertia"),
        description="moment of inertia of the inner wing about the joint O [kg m^2]"
    )
    inner_center: NonNegFloat = Field(
        _wing("inner_center"), le=1.0,
        description="centre of mass of the inner wing, fraction of L_i from O"
    )


class SectionSection(_Section):
    area: PositiveFloat = Field(_wing("area"), description="cross-section area A at A [m^2]")
    inertia: PositiveFloat = Field(_wing("inertia"),
                                   description="second moment of area I at A [m^4]")
    area_tip: PositiveFloat | None = Field(
        _wing("area_tip"),
        description="area at the tip T [m^2]; linear taper from A (default: uniform)"
    )
    inertia_tip: PositiveFloat | None = Field(
        _wing("inertia_tip"),
        description="second moment of area at T [m^4]; linear from A (default: uniform)"
    )


class GravitySection(_Section):
    acceleration: NonNegFloat = Field(default_of(Gravity, "acceleration"),
                                      description="gravity [m/s^2] (0: the paper)")
    direction: tuple[FiniteFloat, FiniteFloat] = Field(
        default_of(Gravity, "direction"),
        description="unit vector in the flapping plane (x span, y up)"
    )

    @model_validator(mode="after")
    def _unit(self):
        Gravity(self.acceleration, self.direction)
        return self


class PointMassSection(_Section):
    position: bounded(ge=0.0, le=1.0) = Field(
        description="fraction of the outer-wing length from A (1.0 = tip)"
    )
    mass: NonNegFloat = Field(description="mass [kg]")
    rotary_inertia: NonNegFloat = Field(
        default_of(PointMass, "rotary_inertia"),
        description="rotary inertia about the axis normal to the plane [kg m^2]"
    )


class MaterialSection(_Section):
    youngs_modulus: PositiveFloat = Field(_wing("youngs_modulus"),
                                          description="Young's modulus E [Pa]")
    density: PositiveFloat = Field(_wing("density"), description="density rho [kg/m^3]")


class MeshSection(_Section):
    elements: Count = Field(_wing("elements"), ge=1, le=MAX_ELEMENTS,
                            description="number of ANCF elements n_e (flexwing.limits)")

    _bound = size_bound("elements", elements_problem)
