"""Flapping programs written in the configuration: tables (CSV or inline) and compositions.

The ``[flapping]`` section of a :class:`flexwing.Config` takes, besides the paper's HF, SHF and
RF, two strategies built here on :mod:`flexwing.flapping`:

``strategy = "tabulated"``
    ``table = "theta.csv"`` (a CSV file of time [s] and angle, its path relative to the TOML
    file's folder) or the samples inline, ``time = [...]`` and ``angle = [...]``; the unit is
    stated explicitly, ``angle_unit = "deg"`` or ``"rad"``. The program is the cubic spline
    through the samples (:class:`flexwing.flapping.Tabulated`, ``ends``: ``"natural"`` by
    default, ``"not-a-knot"`` or ``"clamped"``), continued *linearly with the end slope*
    outside them: a table may end in motion (a hub that spins up and keeps turning).

``strategy = "composed"``
    ``[[flapping.terms]]``, each with ``factors = [...]``, a product of factors (a
    discriminated union on ``kind``):

    * ``{ kind = "ramp", start = a, end = b }`` -- s(t; a, b) of Eq. 32;
    * ``{ kind = "ramp_down", start = a, end = b }`` -- 1 - s(t; a, b);
    * ``{ kind = "harmonic", amplitude_deg = 25, frequency_ratio = 0.2, phase_deg = 0 }`` --
      ``amplitude sin(2 pi f t + phase)``; ``frequency_ratio`` (to f_1 of the wing's own mesh)
      or ``frequency_hz``; ``amplitude_deg``, ``amplitude_rad`` or a dimensionless
      ``amplitude``;
    * ``{ kind = "constant", value_deg = 5 }`` -- or ``value_rad``, or a dimensionless
      ``value``;
    * ``{ kind = "table", file = "theta.csv", angle_unit = "deg" }`` -- a table as above
      (``file`` or inline ``time``/``angle``, ``ends``).

    Each term carries the angle in exactly one factor (``*_deg``, ``*_rad`` or a table); the
    other factors are dimensionless (ramps, ``amplitude``, ``value``), so that the product is
    an angle.

When a file is read, the samples replace it in the configuration (``time``, ``angle`` and
``source``, the absolute path it was read from, which is a note and never read again): the
configuration -- and the TOML in a result's attrs -- carries the whole program, and a
``Config`` round-trips through ``to_toml`` and ``model_dump`` without the file.
"""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Annotated, ClassVar, Literal, Union

import numpy as np
from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    ValidationInfo,
    model_validator,
)

from . import flapping as fl
from .validation import FiniteFloat, PositiveFloat

#: Most samples of one table.
MAX_TABLE_SAMPLES = 1_000_000

#: The spline end conditions, those of :class:`flexwing.flapping.Tabulated`.
ENDS = Literal[fl.Tabulated.ENDS]
AngleUnit = Literal["deg", "rad"]
_UNIT_WORDS = {"deg": "deg", "degree": "deg", "degrees": "deg", "°": "deg",
               "rad": "rad", "radian": "rad", "radians": "rad"}


class NestedError(ValueError):
    """A validation message relative to the location of the failing item (a factor or a term
    inside an array): the configuration's error formatter prefixes that location."""


def _samples(value):
    """An array of numbers (not booleans or strings) -> a tuple of floats."""
    if not isinstance(value, (list, tuple)):
        raise ValueError("expected an array of numbers")
    for i, x in enumerate(value):
        if isinstance(x, bool) or not isinstance(x, (int, float)):
            raise ValueError(f"item [{i}] = {x!r} is not a number")
    if len(value) > MAX_TABLE_SAMPLES:
        raise ValueError(f"{len(value)} samples, more than {MAX_TABLE_SAMPLES}")
    return tuple(float(x) for x in value)


Samples = Annotated[tuple[float, ...], BeforeValidator(_samples)]


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


# --- tables ------------------------------------------------------------------------------


def _canonical_unit(header_cell: str) -> str | None:
    m = re.search(r"\[\s*([^\]]+?)\s*\]", header_cell)
    return _UNIT_WORDS.get(m.group(1).lower()) if m else None


def read_table(path: Path, where: str, angle_unit=None) -> tuple[tuple, tuple]:
    """``(times, angles)`` of a CSV table: two comma-separated columns, time [s] and angle
    (in ``angle_unit``), one sample a row; ``#`` comment lines and blank lines are skipped and
    the first row may be a header (a unit written there in brackets, ``theta [deg]``, must
    agree with ``angle_unit``). Raises ``ValueError`` whose message starts with ``where``."""
    try:
        text = path.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise ValueError(f"{where}: no such file") from None
    except UnicodeDecodeError:
        raise ValueError(f"{where}: not a text (UTF-8) CSV file") from None
    except OSError as exc:
        raise ValueError(f"{where}: cannot be read: {exc.strerror or exc}") from None
    times: list[float] = []
    angles: list[float] = []
    header = False
    what = "time [s], angle" + (f" [{angle_unit}]" if angle_unit in ("deg", "rad") else "")
    for lineno, line in enumerate(text.splitlines(), 1):
        row = line.strip()
        if not row or row.startswith("#"):
            continue
        cells = [c.strip() for c in row.split(",")]
        if len(cells) == 3 and cells[2] == "":  # a trailing comma
            cells = cells[:2]
        if len(cells) != 2:
            raise ValueError(f"{where}: line {lineno}: {row[:60]!r}: expected 2 comma-separated "
                             f"columns ({what}), found {len(cells)}")
        try:
            t, a = float(cells[0]), float(cells[1])
        except ValueError:
            if times or header:
                raise ValueError(f"{where}: line {lineno}: {row[:60]!r}: not two numbers "
                                 f"({what})") from None
            header = True  # the first row names the columns
            unit = _canonical_unit(cells[1])
            if unit is not None and angle_unit in ("deg", "rad") and unit != angle_unit:
                raise ValueError(f"{where}: the header says the angles are in {unit} "
                                 f"({cells[1]!r}) but angle_unit = {angle_unit!r}") from None
            continue
        if not (math.isfinite(t) and math.isfinite(a)):
            raise ValueError(f"{where}: line {lineno}: {row[:60]!r}: not finite numbers")
        if times and not t > times[-1]:
            raise ValueError(f"{where}: line {lineno}: time {t!r} s after {times[-1]!r} s: the "
                             "times must increase strictly")
        times.append(t)
        angles.append(a)
        if len(times) > MAX_TABLE_SAMPLES:
            raise ValueError(f"{where}: more than {MAX_TABLE_SAMPLES} samples")
    if len(times) < 2:
        raise ValueError(f"{where}: {len(times)} sample(s); a table needs at least 2 rows of "
                         f"{what}")
    return tuple(times), tuple(angles)


def load_table(data, key: str, where: str, info: ValidationInfo | None):
    """If ``data[key]`` names a file, read it and return ``data`` with the samples (``time``,
    ``angle``) and ``source`` (its absolute path) in place of ``key``; ``where`` names the
    key in messages. Paths are relative to ``info.context["base_dir"]`` (the TOML file's
    folder), else to the current directory."""
    if not isinstance(data, dict) or not isinstance(data.get(key), str):
        return data
    given = data[key]
    if data.get("time") is not None or data.get("angle") is not None:
        raise ValueError(f"{where} = {given!r} and inline time/angle samples: give one of them")
    base = (info.context or {}).get("base_dir") if info is not None else None
    path = Path(given).expanduser()
    if not path.is_absolute() and base is not None:
        path = Path(base) / path
    path = path.absolute()
    label = f"{where} = {given!r}" + (f" ({path})" if str(path) != given else "")
    times, angles = read_table(path, label, data.get("angle_unit"))
    out = {k: v for k, v in data.items() if k != key}
    out.update(time=times, angle=angles, source=str(path))
    return out


def check_samples(time, angle, where: str) -> str | None:
    """Why inline samples are not a table (None if they are); ``where`` prefixes the keys."""
    if time is None or angle is None:
        return (f"give {where}time and {where}angle together (or a file)"
                f" (got time={'...' if time else time}, angle={'...' if angle else angle})")
    if len(time) != len(angle):
        return f"{where}time has {len(time)} samples but {where}angle has {len(angle)}"
    if len(time) < 2:
        return f"{where}time: {len(time)} sample(s); a table needs at least 2"
    t, a = np.asarray(time), np.asarray(angle)
    for name, v in (("time", t), ("angle", a)):
        bad = np.flatnonzero(~np.isfinite(v))
        if bad.size:
            return f"{where}{name}[{bad[0]}] = {float(v[bad[0]])!r}: must be a finite number"
    steps = np.diff(t)
    if np.any(steps <= 0):
        k = int(np.argmax(steps <= 0))
        return (f"{where}time[{k + 1}] = {float(t[k + 1])!r} after {where}time[{k}] = "
                f"{float(t[k])!r}: the times must increase strictly")
    return None


def table_factor(time, angle, angle_unit: str, ends: str | None) -> fl.Tabulated:
    scale = math.pi / 180.0 if angle_unit == "deg" else 1.0
    return fl.Tabulated.from_samples(np.asarray(time), np.asarray(angle) * scale,
                                     ends=ends or "natural")


# --- factors of a composed program ----------------------------------------------------------


def _one_of(model, names: tuple[str, ...], required: bool = True) -> str | None:
    """The one of ``names`` that is given; NestedError unless exactly one is."""
    given = [n for n in names if getattr(model, n) is not None]
    if len(given) > 1 or (required and not given):
        shown = ", ".join(f"{n} = {getattr(model, n)!r}" for n in given) or "none given"
        raise NestedError(f"{'/'.join(names)}: give exactly one of {', '.join(names)} "
                          f"({shown})")
    return given[0] if given else None


class _Interval(_Model):
    kind: str
    start: FiniteFloat = Field(description="a of s(t; a, b) [s]")
    end: FiniteFloat = Field(description="b of s(t; a, b) [s]")

    @model_validator(mode="after")
    def _order(self):
        if not self.end > self.start:
            raise NestedError(f"end = {self.end!r} must be greater than start = "
                              f"{self.start!r} (b > a)")
        return self

    carries_angle: ClassVar[bool] = False


class RampFactor(_Interval):
    """s(t; a, b) of Eq. 32: 0 before ``start``, 1 after ``end``."""

    kind: Literal["ramp"]

    def build(self, f1: float) -> fl.Factor:
        return fl.Ramp(self.start, self.end)


class RampDownFactor(_Interval):
    """1 - s(t; a, b): from flapping to rest."""

    kind: Literal["ramp_down"]

    def build(self, f1: float) -> fl.Factor:
        return fl.RampDown(self.start, self.end)


class HarmonicFactor(_Model):
    """``amplitude sin(2 pi f t + phase)``."""

    kind: Literal["harmonic"]
    amplitude_deg: FiniteFloat | None = Field(None, description="amplitude [deg]")
    amplitude_rad: FiniteFloat | None = Field(None, description="amplitude [rad]")
    amplitude: FiniteFloat | None = Field(None, description="dimensionless amplitude")
    frequency_ratio: PositiveFloat | None = Field(None, description="f / f_1 (own mesh)")
    frequency_hz: PositiveFloat | None = Field(None, description="f [Hz]")
    phase_deg: FiniteFloat = Field(0.0, description="phase [deg]")

    @model_validator(mode="after")
    def _check(self):
        _one_of(self, ("amplitude_deg", "amplitude_rad", "amplitude"))
        _one_of(self, ("frequency_ratio", "frequency_hz"))
        return self

    @property
    def carries_angle(self) -> bool:
        return self.amplitude is None

    def value(self) -> float:
        """The amplitude in rad (or dimensionless)."""
        if self.amplitude_deg is not None:
            return math.radians(self.amplitude_deg)
        return self.amplitude_rad if self.amplitude_rad is not None else self.amplitude

    def frequency(self, f1: float) -> float:
        return self.frequency_hz if self.frequency_hz is not None else self.frequency_ratio * f1

    def build(self, f1: float) -> fl.Factor:
        return fl.Harmonic(self.value(), self.frequency(f1), math.radians(self.phase_deg))


class ConstantFactor(_Model):
    """A constant: an angle offset (``value_deg``, ``value_rad``) or a scale (``value``)."""

    kind: Literal["constant"]
    value_deg: FiniteFloat | None = Field(None, description="angle [deg]")
    value_rad: FiniteFloat | None = Field(None, description="angle [rad]")
    value: FiniteFloat | None = Field(None, description="dimensionless factor")

    @model_validator(mode="after")
    def _check(self):
        _one_of(self, ("value_deg", "value_rad", "value"))
        return self

    @property
    def carries_angle(self) -> bool:
        return self.value is None

    def build(self, f1: float) -> fl.Factor:
        if self.value_deg is not None:
            return fl.Constant(math.radians(self.value_deg))
        return fl.Constant(self.value_rad if self.value_rad is not None else self.value)


class TableFactor(_Model):
    """A table of angles: a CSV ``file`` or inline ``time``/``angle`` samples."""

    kind: Literal["table"]
    file: str | None = Field(None, description="CSV file of time [s], angle (relative to the "
                             "TOML file's folder)")
    time: Samples | None = Field(None, description="sample times [s] (instead of file)")
    angle: Samples | None = Field(None, description="sample angles, in angle_unit")
    angle_unit: AngleUnit = Field(description="unit of the angles: deg or rad (required)")
    ends: ENDS | None = Field(None, description="spline end conditions (default natural)")
    source: str | None = Field(None, description="the file the samples were read from "
                               "(written by flexwing, not read)")

    carries_angle: ClassVar[bool] = True

    @model_validator(mode="before")
    @classmethod
    def _read(cls, data, info: ValidationInfo):
        try:
            return load_table(data, "file", "file", info)
        except ValueError as exc:
            raise NestedError(str(exc)) from None

    @model_validator(mode="after")
    def _check(self):
        why = check_samples(self.time, self.angle, "")
        if why:
            raise NestedError(why)
        return self

    def build(self, f1: float) -> fl.Factor:
        return table_factor(self.time, self.angle, self.angle_unit, self.ends)


Factor = Annotated[
    Union[RampFactor, RampDownFactor, HarmonicFactor, ConstantFactor, TableFactor],
    Field(discriminator="kind"),
]
FACTOR_KINDS = ("ramp", "ramp_down", "harmonic", "constant", "table")


class Term(_Model):
    """One term of a composed program: the product of its factors."""

    factors: tuple[Factor, ...] = Field(description="the factors of the product")

    @model_validator(mode="after")
    def _one_angle(self):
        if not self.factors:
            raise NestedError("factors = []: a term needs at least one factor, e.g. "
                              '{ kind = "harmonic", amplitude_deg = 25, frequency_hz = 1 }')
        angles = [f.kind for f in self.factors if f.carries_angle]
        if len(angles) != 1:
            kinds = ", ".join(f.kind for f in self.factors)
            raise NestedError(
                f"factors ({kinds}): {len(angles)} factors carry an angle "
                f"({', '.join(angles) or 'none'}); exactly one must (amplitude_deg/_rad, "
                "value_deg/_rad or a table), the others are dimensionless (ramps, harmonic "
                "amplitude, constant value)"
            )
        return self


def composed_program(terms, f1: float) -> fl.Program:
    return fl.Sum([[factor.build(f1) for factor in term.factors] for term in terms])


def harmonics(terms) -> list[HarmonicFactor]:
    return [f for term in terms for f in term.factors if isinstance(f, HarmonicFactor)]


def has_table(terms) -> bool:
    return any(isinstance(f, TableFactor) for term in terms for f in term.factors)


def stop_time(terms) -> float:
    """Time after which the composed program is identically zero (inf if never)."""
    ends = []
    for term in terms:
        downs = [f.end for f in term.factors if isinstance(f, RampDownFactor)]
        ends.append(min(downs) if downs else math.inf)
    return max(ends, default=math.inf)


def ramp_end(terms) -> float:
    return max((f.end for t in terms for f in t.factors if isinstance(f, RampFactor)),
               default=0.0)
