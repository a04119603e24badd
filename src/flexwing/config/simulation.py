"""The ``[simulation]`` section: the integrator, formulation, elastic model and run limits."""

from __future__ import annotations

from typing import Literal

from pydantic import Field, field_validator

from ..constraints import DEFAULT_ALPHA, DEFAULT_BETA
from ..equations import Formulation, System
from ..integrators import DEFAULT as DEFAULT_INTEGRATOR
from ..integrators import Integrator, integrate
from ..integrators.base import UNLIMITED
from ..wing import ElasticModel, WingModel
from .fields import Count, NonNegFloat, PositiveFloat, _Section, default_of


class SimulationSection(_Section):
    t_end: PositiveFloat | None = Field(
        None, description="end time [s]; default: ramp + 5 cycles (RF: stop + 2 s)"
    )
    integrator: str = Field(DEFAULT_INTEGRATOR, description="one of the registered integrators")
    dt: PositiveFloat | None = Field(None, description="fixed step [s] (rk6, rk4, sdirk4)")
    rtol: PositiveFloat | None = Field(None, description="relative tolerance (adaptive)")
    atol: PositiveFloat | None = Field(None, description="absolute tolerance (adaptive)")
    formulation: str = Field(default_of(System, "formulation"),
                             description="one of the registered formulations")
    elastic: str = Field(default_of(WingModel, "elastic"),
                         description="one of the registered elastic models")
    initial_state: Literal["straight", "static"] = Field(
        "straight",
        description="straight: the undeformed wing at rest (the paper); static: the static "
        "equilibrium under the constant loads (and the steady air of [aero]) at theta(0)",
    )
    max_steps: Count | None = Field(
        None, ge=1, le=UNLIMITED, description="most step attempts of the integrator (default: no "
        "limit)"
    )
    output_interval: PositiveFloat = Field(1e-3, description="output sampling interval [s]")
    baumgarte_alpha: NonNegFloat = Field(DEFAULT_ALPHA, description="alpha_bg of Eq. 26 [1/s]")
    baumgarte_beta: NonNegFloat = Field(DEFAULT_BETA, description="beta_bg of Eq. 26 [1/s]")
    strain_limit: PositiveFloat = Field(
        default_of(integrate, "strain_limit"),
        description="axial strain beyond which the run is declared diverged"
    )

    @field_validator("integrator")
    @classmethod
    def _integrator(cls, v):
        Integrator.get(v)
        return v

    @field_validator("elastic")
    @classmethod
    def _elastic(cls, v):
        ElasticModel.get(v)
        return v

    @field_validator("formulation")
    @classmethod
    def _formulation(cls, v):
        Formulation.get(v)
        return v

