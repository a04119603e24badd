"""The ``[damping]`` section: the structural damping model and the ways of setting it."""

from __future__ import annotations

import math

from pydantic import Field, model_validator

from ..forces.damping import MODELS, DampingModel
from .fields import NonNegFloat, PositiveFloat, Ratio, _Section, default_of, one_of

#: The ways of setting each damping model (the keys of each way).
DAMPING_WAYS = {
    "rayleigh": {
        "coefficients": ("mass_coefficient", "stiffness_coefficient"),
        "ratio": ("ratio", "frequency_hz"),
        "ratios": ("ratios",),
    },
    "viscoelastic": {
        "retardation times": ("axial_retardation", "bending_retardation"),
        "ratio": ("ratio", "frequency_hz"),
    },
}


class DampingSection(_Section):
    """Structural damping (:mod:`flexwing.forces.damping`); default none, the paper."""

    model: one_of(MODELS) = Field(
        default_of(DampingModel, "model"), description="none (the paper), rayleigh or viscoelastic (Kelvin-Voigt)"
    )
    mass_coefficient: NonNegFloat | None = Field(
        None, description="Rayleigh alpha [1/s], on the motion relative to the rigid wing"
    )
    stiffness_coefficient: NonNegFloat | None = Field(
        None, description="Rayleigh beta [s], K the elastic tangent of the straight wing"
    )
    ratio: Ratio | None = Field(
        None, description="damping ratio at f1 (or at frequency_hz): rayleigh beta = 2 zeta / "
        "omega; viscoelastic tau_b = 2 zeta / omega (tau_a = 0)"
    )
    frequency_hz: PositiveFloat | None = Field(
        None, description="frequency [Hz] at which ratio is matched (default f1)"
    )
    ratios: tuple[Ratio, Ratio] | None = Field(
        None, description="rayleigh: damping ratios at f1 and f2 (alpha and beta)"
    )
    axial_retardation: NonNegFloat | None = Field(
        None, description="viscoelastic tau_a [s] (Kelvin-Voigt on the axial strain rate)"
    )
    bending_retardation: NonNegFloat | None = Field(
        None, description="viscoelastic tau_b [s] (Kelvin-Voigt on the curvature rate)"
    )

    @model_validator(mode="after")
    def _one_way(self):
        given = {k: v for k, v in self.model_dump().items() if k != "model" and v is not None}
        shown = ", ".join(f"damping.{k} = {v!r}" for k, v in given.items())
        if self.model == "none":
            if given:
                raise ValueError(
                    f"{shown}: damping.model = 'none' takes no coefficients; set damping.model "
                    "= 'rayleigh' or 'viscoelastic'"
                )
            return self
        ways = DAMPING_WAYS[self.model]
        allowed = {k for keys in ways.values() for k in keys}
        alien = [k for k in given if k not in allowed]
        describe = "; ".join(f"{w}: {', '.join(keys)}" for w, keys in ways.items())
        if alien:
            k = alien[0]
            raise ValueError(
                f"damping.{k} = {given[k]!r} is not a key of damping.model = "
                f"{self.model!r}; allowed: {describe}"
            )
        used = [w for w, keys in ways.items() if any(k in given and k != "frequency_hz"
                                                     for k in keys)]
        if len(used) != 1:
            raise ValueError(
                f"damping.model = {self.model!r} ({shown or 'no coefficients'}): give exactly "
                f"one way of setting it; allowed: {describe}"
            )
        if "frequency_hz" in given and "ratio" not in given:
            raise ValueError(
                f"damping.frequency_hz = {self.frequency_hz!r}: only with damping.ratio (the "
                "frequency at which the ratio is matched)"
            )
        return self

    def resolve(self, f1: float, f2: float) -> DampingModel:
        """The :class:`DampingModel` with its coefficients, ratios matched at the bending
        frequencies ``f1``, ``f2`` [Hz] of the wing's own mesh."""
        if self.model == "none":
            return DampingModel()
        at = 2 * math.pi * (self.frequency_hz or f1)
        if self.model == "rayleigh":
            if self.ratio is not None:
                return DampingModel.rayleigh_ratio(self.ratio, at)
            if self.ratios is not None:
                return DampingModel.rayleigh_ratios(self.ratios, (2 * math.pi * f1,
                                                                  2 * math.pi * f2))
            return DampingModel("rayleigh", self.mass_coefficient or 0.0,
                                self.stiffness_coefficient or 0.0)
        if self.ratio is not None:
            return DampingModel.viscoelastic_ratio(self.ratio, at)
        return DampingModel("viscoelastic", axial_retardation=self.axial_retardation or 0.0,
                            bending_retardation=self.bending_retardation or 0.0)

