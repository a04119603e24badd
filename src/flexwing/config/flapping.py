"""The ``[flapping]`` section: the strategy that sets theta(t), one class per strategy.

A :class:`Strategy` subclass is registered by its ``name``; it declares the fields it brings
to the section (``own``) and the keys of other strategies it uses too (``shared``), checks a
section of its kind, and builds what the run needs: theta(t) (:meth:`Strategy.program`), its
frequency and amplitude, and the default end time. :data:`FlappingSection` is made from the
registry when this module is imported (so a strategy is defined here, above it): its
``strategy`` allows the registered names, its fields are the strategies' own in the order of
registration, and a key of another strategy is refused.
"""

from __future__ import annotations

import math
from typing import Annotated, ClassVar

from pydantic import Field, ValidationInfo, create_model, model_serializer, model_validator

from .. import flapping as fl
from .. import programs as pg
from ..servo import TRACKING, ResonantServo
from .errors import ConfigError
from .fields import FiniteFloat, PositiveFloat, _Number, _Section, bounded, default_of, one_of


def _first_bending(config, f1: float | None) -> float:
    """``f1``, or f_1 of the model's own mesh where it is None (a modal analysis)."""
    if f1 is None:
        from ..modal import first_bending_frequency

        f1 = first_bending_frequency(config.wing_model())
    return f1


class Strategy:
    """Base of the ``[flapping]`` strategies; defining a subclass registers it by ``name``."""

    name: ClassVar[str] = ""
    #: the description of the strategy in that of ``flapping.strategy``
    summary: ClassVar[str] = ""
    #: the fields the strategy brings to [flapping]: name -> (annotation, Field)
    own: ClassVar[dict] = {}
    #: the keys of other strategies that it uses too
    shared: ClassVar[tuple[str, ...]] = ()
    registry: ClassVar[dict[str, type[Strategy]]] = {}

    def __init_subclass__(cls, **kw):
        super().__init_subclass__(**kw)
        if cls.name:
            Strategy.registry[cls.name] = cls

    @classmethod
    def keys(cls) -> tuple[str, ...]:
        """Every [flapping] key the strategy uses (the others are refused)."""
        return tuple(cls.own) + cls.shared

    @classmethod
    def prepare(cls, data: dict, info: ValidationInfo) -> dict:
        """The section's raw data before validation (a table file is read here)."""
        return data

    @classmethod
    def check(cls, fp) -> None:
        """Raise ValueError (one message) if the section ``fp`` is not a valid program."""

    @classmethod
    def check_config(cls, config) -> None:
        """Raise ValueError if the rest of ``config`` does not suit the strategy."""

    @classmethod
    def frequency(cls, config, f1: float | None) -> float:
        """f_F [Hz]; 0.0 where no flapping period is defined."""
        raise NotImplementedError

    @classmethod
    def amplitude(cls, fp) -> float:
        """a_F [rad] (Eq. 36's scale); 0.0 where there is none."""
        return 0.0

    @classmethod
    def program(cls, config, f1: float | None) -> fl.Program:
        raise NotImplementedError

    @classmethod
    def fixed_end(cls, config, f1: float | None) -> float | None:
        """An end time the strategy sets whatever ``simulation.t_end`` (None: none)."""
        return None

    @classmethod
    def default_end(cls, config, f1: float | None) -> float:
        """The end time when ``simulation.t_end`` is not given (and one is defined)."""
        raise NotImplementedError

    @classmethod
    def no_period(cls, fp) -> str | None:
        """Why the program has no flapping period to set the default end (None: it has)."""
        return None

    @classmethod
    def end_undefined(cls, fp) -> str | None:
        """Why the program has no default end time (None if it has one)."""
        what = cls.no_period(fp)
        if not what:
            return None
        return (f"simulation.t_end: required for flapping.strategy = {fp.strategy!r} ({what} "
                "to set the default end, ramp + 5 cycles); give simulation.t_end (--t-end)")

    @classmethod
    def servo(cls, fp):
        raise ConfigError(f"flapping.strategy = {fp.strategy!r}: only 'CRF' has a servo")


def _one_frequency(fp) -> None:
    if (fp.frequency_ratio is None) == (fp.frequency_hz is None):
        raise ValueError(
            "give exactly one of flapping.frequency_ratio and flapping.frequency_hz "
            f"(got frequency_ratio={fp.frequency_ratio}, frequency_hz={fp.frequency_hz})"
        )


def _given_frequency(config, f1: float | None) -> float:
    """flapping.frequency_hz, or frequency_ratio times f_1."""
    fp = config.flapping
    if fp.frequency_hz is not None:
        return fp.frequency_hz
    return fp.frequency_ratio * _first_bending(config, f1)


def _servo(name: str):
    """The default of a :class:`~flexwing.servo.ResonantServo` setting."""
    return default_of(ResonantServo, name)


_RAMP = (default_of(fl.smooth_harmonic_flapping, "start"),
         default_of(fl.smooth_harmonic_flapping, "end"))
_STOP = default_of(fl.resonant_flapping, "down")


class Parametric(Strategy):
    """a_F sin(2 pi f_F t), with a smooth start (SHF) and stop (RF): Eqs. 33-35."""

    summary = "HF, SHF, RF (Eqs. 33-35)"
    own = {
        "amplitude_deg": (FiniteFloat, Field(25.0, description="flapping amplitude a_F [deg]")),
        "frequency_ratio": (PositiveFloat | None, Field(
            None, description="f_F / f_1, f_1 from the modal analysis of the same mesh (CRF too: "
            "its frequency, the start frequency with frequency_tracking = phase; CRF without "
            "frequency_ratio or frequency_hz starts at f_1 and tracks the phase)"
        )),
        "frequency_hz": (PositiveFloat | None, Field(None, description="f_F [Hz] (CRF too)")),
        "ramp_start": (FiniteFloat, Field(_RAMP[0], description="a of s(t; a, b) [s] (SHF, RF)")),
        "ramp_end": (FiniteFloat, Field(_RAMP[1], description="b of s(t; a, b) [s] (SHF, RF)")),
        "stop_start": (FiniteFloat, Field(_STOP[0],
                                          description="a of 1 - s(t; a, b) [s] (RF)")),
        "stop_end": (FiniteFloat, Field(_STOP[1], description="b of 1 - s(t; a, b) [s] (RF)")),
    }

    @classmethod
    def check(cls, fp) -> None:
        _one_frequency(fp)
        if not abs(fp.amplitude_deg) < 90:
            raise ValueError(
                f"flapping.amplitude_deg = {fp.amplitude_deg}: must be between -90 and 90"
            )

    @classmethod
    def frequency(cls, config, f1):
        return _given_frequency(config, f1)

    @classmethod
    def amplitude(cls, fp) -> float:
        return abs(math.radians(fp.amplitude_deg))

    @classmethod
    def program(cls, config, f1):
        fp = config.flapping
        return cls.build(fp, math.radians(fp.amplitude_deg), cls.frequency(config, f1))

    @classmethod
    def build(cls, fp, amplitude: float, frequency: float) -> fl.Program:
        raise NotImplementedError

    @classmethod
    def ramp(cls, fp) -> float:
        """When the start of the flapping ends [s] (0: none)."""
        return 0.0

    @classmethod
    def default_end(cls, config, f1):
        return cls.ramp(config.flapping) + 5.0 / cls.frequency(config, f1)


def _check_ramp(fp) -> None:
    if not fp.ramp_end > fp.ramp_start:
        raise ValueError(
            f"flapping.ramp_end = {fp.ramp_end} must be greater than "
            f"flapping.ramp_start = {fp.ramp_start} (b > a)"
        )


class HF(Parametric):
    """a_F sin(2 pi f_F t) from t = 0 (Eq. 33 without its ramp)."""

    name = "HF"

    @classmethod
    def build(cls, fp, amplitude, frequency):
        return fl.harmonic_flapping(amplitude, frequency)


class SHF(Parametric):
    """s(t; a, b) a_F sin(2 pi f_F t): the smooth start of Eq. 32."""

    name = "SHF"

    @classmethod
    def check(cls, fp) -> None:
        super().check(fp)
        _check_ramp(fp)

    @classmethod
    def build(cls, fp, amplitude, frequency):
        return fl.smooth_harmonic_flapping(amplitude, frequency, fp.ramp_start, fp.ramp_end)

    @classmethod
    def ramp(cls, fp) -> float:
        return max(fp.ramp_end, 0.0)


class RF(Parametric):
    """s(t; a1, b1) (1 - s(t; a2, b2)) a_F sin(2 pi f_F t): flapping that stops (Model R)."""

    name = "RF"

    @classmethod
    def check(cls, fp) -> None:
        super().check(fp)
        _check_ramp(fp)
        if not fp.stop_end > fp.stop_start:
            raise ValueError(
                f"flapping.stop_end = {fp.stop_end} must be greater than "
                f"flapping.stop_start = {fp.stop_start} (b > a)"
            )

    @classmethod
    def build(cls, fp, amplitude, frequency):
        return fl.resonant_flapping(amplitude, frequency, (fp.ramp_start, fp.ramp_end),
                                    (fp.stop_start, fp.stop_end))

    @classmethod
    def default_end(cls, config, f1):
        return max(config.flapping.stop_end, 0.0) + 2.0


class Tabulated(Strategy):
    """A cubic spline through a table of (t, theta), a CSV file or inline samples."""

    name = "tabulated"
    summary = "tabulated: a table of theta(t)"
    own = {
        "table": (str | None, Field(
            None, description="tabulated: CSV file of time [s], angle (relative to the TOML file)"
        )),
        "time": (pg.Samples | None, Field(None, description="tabulated: sample times [s]")),
        "angle": (pg.Samples | None,
                  Field(None, description="tabulated: sample angles (angle_unit)")),
        "angle_unit": (pg.AngleUnit | None, Field(
            None, description="tabulated: unit of the angles, deg or rad (required)"
        )),
        "ends": (pg.ENDS | None, Field(
            None, description="tabulated: spline end conditions (natural, the default)"
        )),
        "source": (str | None, Field(
            None, description="tabulated: the file the samples were read from (a note, not read)"
        )),
    }

    @classmethod
    def prepare(cls, data, info):
        return pg.load_table(data, "table", "flapping.table", info)

    @classmethod
    def check(cls, fp) -> None:
        if fp.angle_unit is None:
            raise ValueError("flapping.angle_unit: required for flapping.strategy = "
                             "'tabulated'; allowed: 'deg', 'rad'")
        why = pg.check_samples(fp.time, fp.angle, "flapping.")
        if why:
            raise ValueError(f"flapping.strategy = 'tabulated': {why}; e.g. flapping.table"
                             " = \"theta.csv\"")

    @classmethod
    def frequency(cls, config, f1):
        return 0.0

    @classmethod
    def program(cls, config, f1):
        fp = config.flapping
        return pg.table_factor(fp.time, fp.angle, fp.angle_unit, fp.ends)

    @classmethod
    def no_period(cls, fp):
        return "a table has no flapping period"


class Composed(Strategy):
    """A sum of ``[[flapping.terms]]``, each the product of its factors (flexwing.programs)."""

    name = "composed"
    summary = "composed: a sum of products of factors (flexwing.programs)"
    own = {
        "terms": (tuple[pg.Term, ...] | None, Field(
            None, description="composed: the terms, each a product of factors"
        )),
    }

    @classmethod
    def check(cls, fp) -> None:
        if not fp.terms:
            raise ValueError(f"flapping.terms = {fp.terms!r}: flapping.strategy = "
                             "'composed' needs at least one [[flapping.terms]] with "
                             "factors = [...]")

    @staticmethod
    def _f1(config, f1):
        """f1 where a harmonic is given as a ratio to it (else as given, maybe None)."""
        if f1 is None and any(h.frequency_hz is None for h in pg.harmonics(config.flapping.terms)):
            return _first_bending(config, f1)
        return f1

    @classmethod
    def frequency(cls, config, f1):
        harmonics = pg.harmonics(config.flapping.terms)
        if not harmonics:
            return 0.0
        f1 = _first_bending(config, f1)
        return max(h.frequency(f1) for h in harmonics)

    @classmethod
    def amplitude(cls, fp):
        return max((abs(h.value()) for h in pg.harmonics(fp.terms) if h.carries_angle),
                   default=0.0)

    @classmethod
    def program(cls, config, f1):
        return pg.composed_program(config.flapping.terms, cls._f1(config, f1))

    @classmethod
    def default_end(cls, config, f1):
        terms = config.flapping.terms
        stop = pg.stop_time(terms)
        if math.isfinite(stop):
            return max(stop, 0.0) + 2.0
        f1 = cls._f1(config, f1)
        slowest = min(h.frequency(f1) for h in pg.harmonics(terms))
        return max(pg.ramp_end(terms), 0.0) + 5.0 / slowest

    @classmethod
    def no_period(cls, fp):
        if not math.isfinite(pg.stop_time(fp.terms)) and (
                pg.has_table(fp.terms) or not pg.harmonics(fp.terms)):
            return ("a composed program with a table or without a harmonic, that does not "
                    "ramp down in every term, has no flapping period")
        return None


class CRF(Strategy):
    """Controlled resonant flapping: a servo sets the amplitude (and frequency) cycle by
    cycle during the run (:mod:`flexwing.resonance`)."""

    name = "CRF"
    summary = ("CRF: controlled resonant flapping, a servo sets the amplitude (and frequency) "
               "cycle by cycle (flexwing.resonance; needs [damping])")
    own = {
        "target_tip_amplitude": (PositiveFloat | None, Field(
            None, description="CRF: the tip amplitude to reach and hold, half the peak-to-peak "
            "of the tip height over a cycle [m] (required)"
        )),
        "max_amplitude_deg": (bounded(gt=0, le=45) | None, Field(
            None, description="CRF: the largest input (flapping) amplitude [deg], at most 45 "
            f"(default {_servo('max_amplitude_deg'):g})"
        )),
        "max_change_deg": (PositiveFloat | None, Field(
            None, description="CRF: the largest change of the input amplitude per cycle [deg] "
            "(default max_amplitude_deg / 4)"
        )),
        "frequency_tracking": (one_of(TRACKING) | None, Field(
            None, description="CRF: none (the frequency stays at frequency_ratio / frequency_hz; "
            "the default where one is given) or phase (a phase-locked loop follows the "
            "resonance, holding the tip deflection's lag behind theta at 90 degrees; the "
            "default without a frequency, which then starts at f_1)"
        )),
        "cycles": (Annotated[int, _Number, Field(ge=2, le=100_000)] | None, Field(
            None, description="CRF: the run length in flapping cycles; without it, the whole "
            "cycles that end by simulation.t_end (one of the two is required; cycles wins)"
        )),
        "deadbeat": (bounded(ge=0, le=1) | None, Field(
            None, description="CRF: fraction of the correction that would reach the target in "
            "one cycle that the servo adds to the holding amplitude (default "
            f"{_servo('deadbeat'):g}; 0.5 overshoots)"
        )),
        "phase_gain": (bounded(ge=0, le=5) | None, Field(
            None, description="CRF, frequency_tracking = phase: relative frequency change per "
            "radian of phase error, in units of the damping ratio (default "
            f"{_servo('phase_gain'):g})"
        )),
        "max_frequency_change": (bounded(gt=0, le=0.2) | None, Field(
            None, description="CRF, frequency_tracking = phase: largest relative frequency "
            f"change per cycle (default {_servo('max_frequency_change'):g})"
        )),
        "frequency_range": (bounded(gt=0, le=0.9) | None, Field(
            None, description="CRF, frequency_tracking = phase: the frequency stays within "
            f"this fraction of the start frequency (default {_servo('frequency_range'):g})"
        )),
    }
    shared = ("frequency_ratio", "frequency_hz")

    @classmethod
    def check(cls, fp) -> None:
        if fp.target_tip_amplitude is None:
            raise ValueError("flapping.target_tip_amplitude: required for flapping.strategy "
                             "= 'CRF' (the tip amplitude to hold [m], half peak-to-peak)")
        limit = (_servo("max_amplitude_deg") if fp.max_amplitude_deg is None
                 else fp.max_amplitude_deg)
        if fp.max_change_deg is not None and fp.max_change_deg > limit:
            raise ValueError(f"flapping.max_change_deg = {fp.max_change_deg!r}: must be at "
                             f"most flapping.max_amplitude_deg = {limit!r}")
        if fp.frequency_ratio is not None and fp.frequency_hz is not None:
            _one_frequency(fp)

    @staticmethod
    def at_resonance(fp) -> bool:
        """No frequency is given: CRF starts at f_1 and tracks the phase (by default)."""
        return fp.frequency_ratio is None and fp.frequency_hz is None

    @classmethod
    def check_config(cls, config) -> None:
        if config.damping.model == "none":
            raise ValueError(
                "flapping.strategy = 'CRF' needs damping: without it the resonant "
                "amplitude grows without bound and there is nothing to replace; add a "
                "[damping] section, e.g. damping.model = 'rayleigh', damping.ratio = 0.02")
        if config.simulation.initial_state != "straight":
            raise ValueError(
                f"simulation.initial_state = {config.simulation.initial_state!r}: "
                "flapping.strategy = 'CRF' starts from the straight wing at rest; allowed: "
                "'straight'")

    @classmethod
    def frequency(cls, config, f1):
        """The start frequency: the given one, or f_1 (:meth:`at_resonance`)."""
        if cls.at_resonance(config.flapping):
            return _first_bending(config, f1)
        return _given_frequency(config, f1)

    @classmethod
    def program(cls, config, f1):
        raise ConfigError("flapping.strategy = 'CRF': theta(t) is decided by the servo "
                          "during the run (flexwing.simulate or "
                          "flexwing.resonance.controlled_resonance); it has no program")

    @classmethod
    def fixed_end(cls, config, f1):
        cycles = config.flapping.cycles
        if cycles is None:
            return None
        return cycles / cls.frequency(config, f1)  # nominal: the servo may retune f

    @classmethod
    def end_undefined(cls, fp):
        if fp.cycles is None:
            return ("simulation.t_end: required for flapping.strategy = 'CRF' unless "
                    "flapping.cycles is given (the run length: flapping.cycles cycles, or "
                    "the whole cycles that end by simulation.t_end)")
        return None

    @classmethod
    def servo(cls, fp):
        given = {k: getattr(fp, k) for k in cls.own if k != "cycles"}
        if given["frequency_tracking"] is None and cls.at_resonance(fp):
            given["frequency_tracking"] = "phase"
        return ResonantServo(**{k: v for k, v in given.items() if v is not None})


STRATEGIES = Strategy.registry
#: The keys of [flapping] that the parametric strategies (HF, SHF, RF) use.
PARAMETRIC_KEYS = Parametric.keys()
#: The own keys of each other strategy.
STRATEGY_KEYS = {name: tuple(cls.own) for name, cls in STRATEGIES.items()
                 if not issubclass(cls, Parametric)}
#: Keys of the parametric strategies that another strategy uses too.
SHARED_KEYS = {name: cls.shared for name, cls in STRATEGIES.items() if cls.shared}
#: Every key of [flapping] but ``strategy``, in the order of the section's fields.
ALL_KEYS = tuple(dict.fromkeys(k for cls in STRATEGIES.values() for k in cls.own))


def strategy_keys(strategy: str) -> tuple[str, ...]:
    """Every [flapping] key that ``strategy`` uses (the others are refused)."""
    cls = STRATEGIES.get(strategy) if isinstance(strategy, str) else None
    return PARAMETRIC_KEYS if cls is None else cls.keys()


class _Flapping(_Section):
    """The validators of :data:`FlappingSection` (whose fields the strategies declare)."""

    @property
    def strategy_type(self) -> type[Strategy]:
        """The :class:`Strategy` subclass of ``strategy``."""
        return STRATEGIES[self.strategy]

    @model_validator(mode="before")
    @classmethod
    def _prepare(cls, data, info: ValidationInfo):
        if isinstance(data, dict):
            name = data.get("strategy")
            if isinstance(name, str) and name in STRATEGIES:
                return STRATEGIES[name].prepare(data, info)
        return data

    @model_serializer(mode="wrap")
    def _dump(self, handler):
        """Only the keys of the strategy (a table or composed program drops the HF/SHF/RF
        defaults, which it does not use)."""
        data = handler(self)
        used = strategy_keys(self.strategy)
        return {k: v for k, v in data.items() if k in used or k not in ALL_KEYS}

    @model_validator(mode="after")
    def _check(self):
        used = strategy_keys(self.strategy)
        alien = [k for k in ALL_KEYS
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
        self.strategy_type.check(self)
        return self


FlappingSection = create_model(
    "FlappingSection",
    __base__=_Flapping,
    __module__=__name__,
    strategy=(one_of(STRATEGIES), Field(
        "SHF", description="; ".join(dict.fromkeys(c.summary for c in STRATEGIES.values())))),
    **{k: v for cls in STRATEGIES.values() for k, v in cls.own.items()},
)
