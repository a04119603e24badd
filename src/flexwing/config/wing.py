"""The sections of the wing's structure: ``[wing]``, ``[section]``, ``[material]``, ``[mesh]``,
``[[point_masses]]`` and ``[gravity]``."""

from __future__ import annotations

from typing import Annotated

from pydantic import Field, model_validator

from ..forces.loads import Gravity
from .fields import Count, FiniteFloat, NonNegFloat, PositiveFloat, _Number, _Section


class WingSection(_Section):
    inner_length: NonNegFloat = Field(0.55, description="rigid inner wing L_i [m]")
    outer_length: PositiveFloat = Field(1.25, description="flexible outer wing L_o [m]")
    inner_mass: NonNegFloat = Field(0.0, description="mass of the rigid inner wing [kg]")
    inner_inertia: NonNegFloat = Field(
        0.0, description="moment of inertia of the inner wing about the joint O [kg m^2]"
    )
    inner_center: NonNegFloat = Field(
        0.5, le=1.0, description="centre of mass of the inner wing, fraction of L_i from O"
    )


class SectionSection(_Section):
    area: PositiveFloat = Field(9.6e-5, description="cross-section area A at A [m^2]")
    inertia: PositiveFloat = Field(8.0e-10, description="second moment of area I at A [m^4]")
    area_tip: PositiveFloat | None = Field(
        None, description="area at the tip T [m^2]; linear taper from A (default: uniform)"
    )
    inertia_tip: PositiveFloat | None = Field(
        None, description="second moment of area at T [m^4]; linear from A (default: uniform)"
    )


class GravitySection(_Section):
    acceleration: NonNegFloat = Field(0.0, description="gravity [m/s^2] (0: the paper)")
    direction: tuple[FiniteFloat, FiniteFloat] = Field(
        (0.0, -1.0), description="unit vector in the flapping plane (x span, y up)"
    )

    @model_validator(mode="after")
    def _unit(self):
        Gravity(self.acceleration, self.direction)
        return self



class PointMassSection(_Section):
    position: Annotated[float, _Number, Field(ge=0.0, le=1.0, allow_inf_nan=False)] = Field(
        description="fraction of the outer-wing length from A (1.0 = tip)"
    )
    mass: NonNegFloat = Field(description="mass [kg]")
    rotary_inertia: NonNegFloat = Field(
        0.0, description="rotary inertia about the axis normal to the plane [kg m^2]"
    )


class MaterialSection(_Section):
    youngs_modulus: PositiveFloat = Field(71.7e9, description="Young's modulus E [Pa]")
    density: PositiveFloat = Field(2810.0, description="density rho [kg/m^3]")


class MeshSection(_Section):
    elements: Count = Field(5, ge=1, le=2000, description="number of ANCF elements n_e")

