"""The ``[simulation]`` section: the integrator, formulation, elastic model and run limits."""

from __future__ import annotations

from typing import Literal

from pydantic import Field, field_validator

from ..constraints import DEFAULT_ALPHA, DEFAULT_BETA
from ..equations import Formulation, System
from ..integrators import DEFAULT as DEFAULT_INTEGRATOR
from ..integrators import Integrator, integrate
from ..integrators.run import UNLIMITED
from ..wing import ElasticModel, WingModel
from .fields import Count, NonNegFloat, PositiveFloat, _Section, default_of


#: The registry that each named choice of ``[simulation]`` is looked up in.
_REGISTRIES = {"integrator": Integrator, "elastic": ElasticModel, "formulation": Formulation}


class SimulationSection(_Section):
    t_end: PositiveFloat | None = Field(
        None, description="end time [s]; default: ramp + 5 cycles (RF: stop + 2 s)"
    )
    integrator: str = Field(DEFAULT_INTEGRATOR, description="one of the registered integrators")
    dt: PositiveFloat | None = Field(None, description="fixed step [s] (rk6, rk4; optional for sdirk4, radau5)")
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

    @field_validator("integrator", "elastic", "formulation")
    @classmethod
    def _registered(cls, v, info):
        _REGISTRIES[info.field_name].get(v)  # a ValueError naming the allowed values
        return v

