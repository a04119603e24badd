"""The configuration's single sources of truth: its defaults are the domain objects', its
allowed values the registries', the [flapping] section is made from the strategy classes, and
one number check (:mod:`flexwing.validation`) serves the schema and the domain objects.
No simulation runs here."""

from __future__ import annotations

import inspect
import math
import typing

import numpy as np
import pytest

from flexwing.cli import run
from flexwing.config import (STRATEGIES, Config, ConfigError, FlappingSection, Strategy,
                             load_config, strategy_keys)
from flexwing.constraints import DEFAULT_ALPHA, DEFAULT_BETA
from flexwing.equations import Formulation
from flexwing.forces.damping import MODELS, DampingModel
from flexwing.forces.loads import Gravity
from flexwing.integrators import integrate
from flexwing.servo import TRACKING, ResonantServo
from flexwing.validation import finite_number, is_finite_number
from flexwing.wing import ElasticModel, WingModel


def test_the_default_wing_is_the_domain_default():
    cfg = Config()
    assert cfg.wing_model() == WingModel()
    assert cfg.gravity_field() == Gravity()
    assert cfg.damping_model() == DampingModel()
    s = cfg.simulation
    assert (s.baumgarte_alpha, s.baumgarte_beta) == (DEFAULT_ALPHA, DEFAULT_BETA)
    assert s.strain_limit == inspect.signature(integrate).parameters["strain_limit"].default


def test_allowed_values_are_the_registries():
    fields = Config.model_fields
    damping = fields["damping"].annotation.model_fields["model"].annotation
    assert typing.get_args(damping) == tuple(MODELS)
    strategy = FlappingSection.model_fields["strategy"].annotation
    assert typing.get_args(strategy) == tuple(STRATEGIES) == (
        "HF", "SHF", "RF", "tabulated", "composed", "CRF")
    tracking, _ = typing.get_args(FlappingSection.model_fields["frequency_tracking"].annotation)
    assert typing.get_args(tracking) == TRACKING
    options = {p.name: p for p in run.params}
    assert list(options["formulation"].type.choices) == list(Formulation.registry)
    assert list(options["elastic"].type.choices) == list(ElasticModel.registry)


def test_flapping_fields_are_the_strategies_keys():
    for name, cls in STRATEGIES.items():
        assert issubclass(cls, Strategy) and cls.name == name
        assert strategy_keys(name) == cls.keys()
        assert set(cls.keys()) <= set(FlappingSection.model_fields)
    every = {k for cls in STRATEGIES.values() for k in cls.keys()}
    assert every | {"strategy"} == set(FlappingSection.model_fields)


def test_crf_defaults_are_the_servos():
    cfg = load_config({"flapping": {"strategy": "CRF", "frequency_hz": 2.0,
                                    "target_tip_amplitude": 0.1, "cycles": 4},
                       "damping": {"model": "rayleigh", "ratio": 0.02}})
    assert cfg.servo() == ResonantServo(0.1)
    limit = ResonantServo.__dataclass_fields__["max_amplitude_deg"].default
    with pytest.raises(ConfigError, match=f"at most flapping.max_amplitude_deg = {limit!r}"):
        load_config({"flapping": {"strategy": "CRF", "frequency_hz": 2.0, "cycles": 4,
                                  "target_tip_amplitude": 0.1, "max_change_deg": limit + 1},
                     "damping": {"model": "rayleigh", "ratio": 0.02}})


@pytest.mark.parametrize("value, ok", [
    (1, True), (0.5, True), (np.float64(2.0), True), (-3, True), (True, False),
    (False, False), (math.nan, False), (math.inf, False), ("1", False), (None, False),
])
def test_is_finite_number(value, ok):
    assert is_finite_number(value) is ok


def test_finite_number_message():
    assert finite_number("x", 2, gt=0) == 2.0
    for value, bound, text in ((0.0, {"gt": 0}, "x = 0.0: must be a finite number > 0"),
                               (True, {"ge": 0}, "x = True: must be a finite number >= 0"),
                               (math.nan, {}, "x = nan: must be a finite number")):
        with pytest.raises(ValueError) as err:
            finite_number("x", value, **bound)
        assert str(err.value) == text
