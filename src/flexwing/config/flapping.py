"""The ``[flapping]`` section: the strategy that sets theta(t) and its keys."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, ValidationInfo, model_serializer, model_validator

from .. import programs as pg
from .fields import FiniteFloat, PositiveFloat, _Number, _Section

#: The keys of [flapping] that each kind of strategy uses (the others are refused).
PARAMETRIC_KEYS = ("amplitude_deg", "frequency_ratio", "frequency_hz", "ramp_start",
                   "ramp_end", "stop_start", "stop_end")
STRATEGY_KEYS = {
    "tabulated": ("table", "time", "angle", "angle_unit", "ends", "source"),
    "composed": ("terms",),
    "CRF": ("target_tip_amplitude", "max_amplitude_deg", "max_change_deg",
            "frequency_tracking", "cycles", "deadbeat", "phase_gain", "max_frequency_change",
            "frequency_range"),
}
#: Keys of the parametric strategies that another strategy uses too.
SHARED_KEYS = {"CRF": ("frequency_ratio", "frequency_hz")}


def strategy_keys(strategy: str) -> tuple[str, ...]:
    """Every [flapping] key that ``strategy`` uses (the others are refused)."""
    return STRATEGY_KEYS.get(strategy, PARAMETRIC_KEYS) + SHARED_KEYS.get(strategy, ())


class FlappingSection(_Section):
    strategy: Literal["HF", "SHF", "RF", "tabulated", "composed", "CRF"] = Field(
        "SHF", description="HF, SHF, RF (Eqs. 33-35); tabulated: a table of theta(t); "
        "composed: a sum of products of factors (flexwing.programs); CRF: controlled resonant "
        "flapping, a servo sets the amplitude (and frequency) cycle by cycle "
        "(flexwing.resonance; needs [damping])"
    )
    amplitude_deg: FiniteFloat = Field(25.0, description="flapping amplitude a_F [deg]")
    frequency_ratio: PositiveFloat | None = Field(
        None, description="f_F / f_1, f_1 from the modal analysis of the same mesh (CRF too: "
        "its frequency, the start frequency with frequency_tracking = phase)"
    )
    frequency_hz: PositiveFloat | None = Field(None, description="f_F [Hz] (CRF too)")
    ramp_start: FiniteFloat = Field(0.0, description="a of s(t; a, b) [s] (SHF, RF)")
    ramp_end: FiniteFloat = Field(1.0, description="b of s(t; a, b) [s] (SHF, RF)")
    stop_start: FiniteFloat = Field(0.4, description="a of 1 - s(t; a, b) [s] (RF)")
    stop_end: FiniteFloat = Field(1.4, description="b of 1 - s(t; a, b) [s] (RF)")
    table: str | None = Field(
        None, description="tabulated: CSV file of time [s], angle (relative to the TOML file)"
    )
    time: pg.Samples | None = Field(None, description="tabulated: sample times [s]")
    angle: pg.Samples | None = Field(None, description="tabulated: sample angles (angle_unit)")
    angle_unit: pg.AngleUnit | None = Field(
        None, description="tabulated: unit of the angles, deg or rad (required)"
    )
    ends: pg.ENDS | None = Field(
        None, description="tabulated: spline end conditions (natural, the default)"
    )
    source: str | None = Field(
        None, description="tabulated: the file the samples were read from (a note, not read)"
    )
    terms: tuple[pg.Term, ...] | None = Field(
        None, description="composed: the terms, each a product of factors"
    )
    target_tip_amplitude: PositiveFloat | None = Field(
        None, description="CRF: the tip amplitude to reach and hold, half the peak-to-peak of "
        "the tip height over a cycle [m] (required)"
    )
    max_amplitude_deg: Annotated[float, _Number, Field(gt=0, le=45, allow_inf_nan=False)] | None = Field(
        None, description="CRF: the largest input (flapping) amplitude [deg], at most 45 "
        "(default 5)"
    )
    max_change_deg: PositiveFloat | None = Field(
        None, description="CRF: the largest change of the input amplitude per cycle [deg] "
        "(default max_amplitude_deg / 4)"
    )
    frequency_tracking: Literal["none", "phase"] | None = Field(
        None, description="CRF: none (the default: the frequency stays at frequency_ratio / "
        "frequency_hz) or phase (a phase-locked loop follows the resonance, holding the tip "
        "deflection's lag behind theta at 90 degrees)"
    )
    cycles: Annotated[int, _Number, Field(ge=2, le=100_000)] | None = Field(
        None, description="CRF: the run length in flapping cycles; without it, the whole cycles "
        "that end by simulation.t_end (one of the two is required; cycles wins)"
    )
    deadbeat: Annotated[float, _Number, Field(ge=0, le=1, allow_inf_nan=False)] | None = Field(
        None, description="CRF: fraction of the correction that would reach the target in one "
        "cycle that the servo adds to the holding amplitude (default 0.2; 0.5 overshoots)"
    )
    phase_gain: Annotated[float, _Number, Field(ge=0, le=5, allow_inf_nan=False)] | None = Field(
        None, description="CRF, frequency_tracking = phase: relative frequency change per "
        "radian of phase error, in units of the damping ratio (default 0.2)"
    )
    max_frequency_change: Annotated[float, _Number, Field(gt=0, le=0.2, allow_inf_nan=False)] | None = Field(
        None, description="CRF, frequency_tracking = phase: largest relative frequency change "
        "per cycle (default 0.01)"
    )
    frequency_range: Annotated[float, _Number, Field(gt=0, le=0.9, allow_inf_nan=False)] | None = Field(
        None, description="CRF, frequency_tracking = phase: the frequency stays within this "
        "fraction of the start frequency (default 0.2)"
    )

    @model_validator(mode="before")
    @classmethod
    def _read_table(cls, data, info: ValidationInfo):
        if isinstance(data, dict) and data.get("strategy") == "tabulated":
            return pg.load_table(data, "table", "flapping.table", info)
        return data

    @model_serializer(mode="wrap")
    def _dump(self, handler):
        """Only the keys of the strategy (a table or composed program drops the HF/SHF/RF
        defaults, which it does not use)."""
        data = handler(self)
        used = strategy_keys(self.strategy)
        unused = {k for keys in (PARAMETRIC_KEYS, *STRATEGY_KEYS.values()) for k in keys}
        return {k: v for k, v in data.items() if k in used or k not in unused}

    @model_validator(mode="after")
    def _check(self):
        used = strategy_keys(self.strategy)
        alien = [k for keys in (PARAMETRIC_KEYS, *STRATEGY_KEYS.values()) for k in keys
                 if k not in used and (k in self.model_fields_set if k in PARAMETRIC_KEYS
                                       else getattr(self, k) is not None)]
        if alien:
            k = alien[0]
            value = getattr(self, k)
            shown = f"{value!r}" if not isinstance(value, tuple) else f"({len(value)} items)"
            raise ValueError(
                f"flapping.{k} = {shown} is not a key of flapping.strategy = "
                f"{self.strategy!r}; its keys: {', '.join(used)}"
            )
        if self.strategy == "tabulated":
            if self.angle_unit is None:
                raise ValueError("flapping.angle_unit: required for flapping.strategy = "
                                 "'tabulated'; allowed: 'deg', 'rad'")
            why = pg.check_samples(self.time, self.angle, "flapping.")
            if why:
                raise ValueError(f"flapping.strategy = 'tabulated': {why}; e.g. flapping.table"
                                 " = \"theta.csv\"")
            return self
        if self.strategy == "composed":
            if not self.terms:
                raise ValueError(f"flapping.terms = {self.terms!r}: flapping.strategy = "
                                 "'composed' needs at least one [[flapping.terms]] with "
                                 "factors = [...]")
            return self
        if self.strategy == "CRF":
            if self.target_tip_amplitude is None:
                raise ValueError("flapping.target_tip_amplitude: required for flapping.strategy "
                                 "= 'CRF' (the tip amplitude to hold [m], half peak-to-peak)")
            limit = 5.0 if self.max_amplitude_deg is None else self.max_amplitude_deg
            if self.max_change_deg is not None and self.max_change_deg > limit:
                raise ValueError(f"flapping.max_change_deg = {self.max_change_deg!r}: must be at "
                                 f"most flapping.max_amplitude_deg = {limit!r}")
        if (self.frequency_ratio is None) == (self.frequency_hz is None):
            raise ValueError(
                "give exactly one of flapping.frequency_ratio and flapping.frequency_hz "
                f"(got frequency_ratio={self.frequency_ratio}, frequency_hz={self.frequency_hz})"
            )
        if not abs(self.amplitude_deg) < 90:
            raise ValueError(
                f"flapping.amplitude_deg = {self.amplitude_deg}: must be between -90 and 90"
            )
        if self.strategy in ("SHF", "RF") and not self.ramp_end > self.ramp_start:
            raise ValueError(
                f"flapping.ramp_end = {self.ramp_end} must be greater than "
                f"flapping.ramp_start = {self.ramp_start} (b > a)"
            )
        if self.strategy == "RF" and not self.stop_end > self.stop_start:
            raise ValueError(
                f"flapping.stop_end = {self.stop_end} must be greater than "
                f"flapping.stop_start = {self.stop_start} (b > a)"
            )
        return self

