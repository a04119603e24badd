"""The ``[aero]`` section: DeLaurier's strip model of the air loads."""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_serializer, model_validator

from ..forces.aero import LIFT_DEFICIENCIES, AeroModel
from ..limits import MAX_STRIPS, strips_problem
from .fields import (Count, FiniteFloat, NonNegFloat, PositiveFloat, _Section, one_of,
                     size_bound)

#: The strip model's defaults, the one place they are set (:class:`~flexwing.forces.aero.AeroModel`).
_AERO = AeroModel()


class AeroSection(_Section):
    """Aerodynamic loads, strip theory after DeLaurier 1993 (:mod:`flexwing.forces.aero`);
    default none, the paper."""

    # forces.aero has no registry of the models: AeroModel checks the same two names
    model: Literal["none", "strip"] = Field(
        _AERO.model, description="none (the paper) or strip (DeLaurier's modified strip theory)"
    )
    air_density: NonNegFloat = Field(_AERO.air_density, description="air density [kg/m^3]")
    forward_speed: NonNegFloat = Field(
        _AERO.forward_speed, description="flight speed U [m/s], normal to the flapping plane (0: hover, "
        "separated flow everywhere)"
    )
    chord: PositiveFloat = Field(_AERO.chord, description="chord at the root O [m]")
    chord_tip: NonNegFloat | None = Field(
        _AERO.chord_tip, description="chord at the tip [m], linear taper (default: the root chord)"
    )
    twist_root_deg: FiniteFloat = Field(_AERO.twist_root_deg, description="geometric twist (pitch) at O [deg]")
    twist_tip_deg: FiniteFloat = Field(_AERO.twist_tip_deg, description="geometric twist at the tip [deg]")
    dynamic_twist_tip_deg: FiniteFloat = Field(
        _AERO.dynamic_twist_tip_deg, description="dynamic twist amplitude at the tip [deg], linear from 0 at O"
    )
    dynamic_twist_phase_deg: FiniteFloat = Field(
        _AERO.dynamic_twist_phase_deg, description="lead of the dynamic twist on the flapping [deg] (90: nose down in "
        "the downstroke for a positive amplitude)"
    )
    zero_lift_angle_deg: FiniteFloat = Field(
        _AERO.zero_lift_angle_deg, description="DeLaurier's alpha_0 [deg]: the zero-lift line's angle above the "
        "chord, positive for positive camber (C_n = 2 pi (alpha' + alpha_0 + theta_bar))"
    )
    suction_efficiency: NonNegFloat = Field(
        _AERO.suction_efficiency, le=1.0, description="leading-edge suction efficiency eta_s"
    )
    friction_drag_coefficient: NonNegFloat = Field(
        _AERO.friction_drag_coefficient, description="skin-friction drag coefficient (C_d)_f of the section"
    )
    cross_flow_drag_coefficient: NonNegFloat = Field(
        _AERO.cross_flow_drag_coefficient, description="cross-flow drag coefficient of separated flow (C_d)_cf"
    )
    stall_angle_deg: PositiveFloat = Field(
        _AERO.stall_angle_deg, le=90.0, description="stall angle of the leading-edge flow [deg]"
    )
    stall_transition_deg: NonNegFloat = Field(
        _AERO.stall_transition_deg, description="0: DeLaurier's switch to separated flow at the "
        "stall angle; else the width [deg] of a smooth (C1) blend centred on it, which the "
        "implicit integrators step through faster (at most stall_angle_deg)"
    )
    lift_deficiency: one_of(LIFT_DEFICIENCIES) = Field(
        _AERO.lift_deficiency, description="jones (DeLaurier's aspect-ratio-corrected C(k)), theodorsen "
        "(exact 2D C(k), no aspect-ratio correction) or none (quasi-steady)"
    )
    strips: Count = Field(
        _AERO.strips, ge=2, le=MAX_STRIPS, description="spanwise strips over the inner and the outer wing, in "
        "proportion to their lengths (Model 1: mean thrust within 0.3 % of 40 strips)"
    )

    _bound = size_bound("strips", strips_problem)

    @model_validator(mode="after")
    def _transition_within_stall(self):
        if self.stall_transition_deg > self.stall_angle_deg:
            raise ValueError(
                f"aero.stall_transition_deg = {self.stall_transition_deg!r}: must be <= "
                f"aero.stall_angle_deg ({self.stall_angle_deg!r})")
        return self

    @model_validator(mode="after")
    def _off_means_off(self):
        if self.model == "none":
            # a value equal to its default is no setting (a written-out configuration holds them)
            given = [k for k in sorted(self.model_fields_set) if k != "model"
                     and getattr(self, k) != type(self).model_fields[k].default]
            if given:
                raise ValueError(
                    f"aero.{given[0]} = {getattr(self, given[0])!r}: aero.model = 'none' takes "
                    "no settings; set aero.model = 'strip'"
                )
        else:
            self.resolve()
        return self

    @model_serializer(mode="wrap")
    def _dump(self, handler):
        """Off (model = none), the model only: none takes no settings, so a dump validates."""
        data = handler(self)
        return {"model": "none"} if self.model == "none" else data

    def resolve(self):
        """The :class:`~flexwing.forces.aero.AeroModel` of the section."""
        return AeroModel(**self.model_dump())

