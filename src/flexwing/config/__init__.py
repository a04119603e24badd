"""The TOML configuration schema (pydantic), SI units, unknown keys rejected.

A configuration is a :class:`Config`; :func:`load_config` reads a preset name or a TOML file,
applies ``--set`` style overrides and validates. Every error is a :class:`ConfigError` whose
message names the field, the value given and what is allowed.

The modules, one job each: :mod:`.fields` (the number types of the fields and the readers of
the domain's defaults and registries), :mod:`.wing` (``[wing]``, ``[section]``,
``[material]``, ``[mesh]``, ``[[point_masses]]``, ``[gravity]``), :mod:`.damping`,
:mod:`.aero`, :mod:`.flapping` (the strategies of ``[flapping]``), :mod:`.simulation`,
:mod:`.model` (:class:`Config`), :mod:`.presets`, :mod:`.overrides` (``--set``),
:mod:`.errors` (:class:`ConfigError` and its messages), :mod:`.toml` (the writer) and
:mod:`.load` (:func:`load_config`, :func:`validate`). Everything is importable from here.
"""

from __future__ import annotations

from .. import flapping as fl
from .. import programs as pg
from ..equations import Formulation
from ..forces.aero import AeroModel
from ..forces.damping import DampingModel
from ..forces.loads import Gravity
from ..integrators import DEFAULT as DEFAULT_INTEGRATOR
from ..integrators import Integrator
from ..validation import MAX_SAMPLES
from ..wing import ElasticModel, PointMass, WingModel
from .aero import AeroSection
from .damping import DAMPING_WAYS, DampingSection
from .errors import ConfigError
from .fields import Count, FiniteFloat, NonNegFloat, PositiveFloat, Ratio
from .flapping import (PARAMETRIC_KEYS, SHARED_KEYS, STRATEGIES, STRATEGY_KEYS,
                       FlappingSection, Strategy, strategy_keys)
from .load import load_config, validate
from .model import Config
from .overrides import apply_overrides, parse_override
from .presets import preset_names
from .simulation import SimulationSection
from .toml import dumps_toml
from .wing import (GravitySection, MaterialSection, MeshSection, PointMassSection,
                   SectionSection, WingSection)

__all__ = [
    "AeroSection", "Config", "ConfigError", "DAMPING_WAYS", "DampingSection", "FlappingSection",
    "GravitySection", "MAX_SAMPLES", "MaterialSection", "MeshSection", "PARAMETRIC_KEYS",
    "PointMassSection", "SHARED_KEYS", "STRATEGIES", "STRATEGY_KEYS", "SectionSection",
    "SimulationSection", "Strategy", "WingSection", "apply_overrides", "dumps_toml",
    "load_config", "parse_override", "preset_names", "strategy_keys", "validate",
    # the types of the fields
    "Count", "FiniteFloat", "NonNegFloat", "PositiveFloat", "Ratio",
    # the domain objects the configuration builds, importable from here too
    "AeroModel", "DEFAULT_INTEGRATOR", "DampingModel", "ElasticModel", "Formulation", "Gravity",
    "Integrator", "PointMass", "WingModel", "fl", "pg",
]
