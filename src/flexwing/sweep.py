"""Parameter sweeps: a grid of configurations, run in parallel, stored incrementally (Zarr).

A sweep is a base model (a preset or a TOML file, with ``--set`` overrides) and one
:class:`Axis` per varied config key. Every point of the grid is one :func:`flexwing.simulate`
run, reduced to a few numbers by :mod:`flexwing.analysis` (:data:`METRICS`).

* :func:`parse_vary` reads ``KEY=SPEC``: ``start:stop:count`` (``count`` values, linearly
  spaced, ends included) or a comma list (``5,15,25``; words such as ``exact`` are strings).
* :class:`Sweep` validates every point's configuration before anything runs, so a bad key or
  value fails at once with a :class:`~flexwing.ConfigError` naming it.
* :class:`SweepStore` is a Zarr (format 2) directory with one dimension per varied key. It is
  created complete (every point ``pending``) and each finished point is written into it as
  soon as it arrives (points finishing less than :data:`WRITE_INTERVAL` after the last write
  are written with the next ones, and always before the driver exits, Ctrl-C and SIGTERM
  included): its numbers first, then ``completed_at``, then ``status`` (``ok`` or ``failed``,
  with ``message``). Zarr writes each chunk atomically, so an interrupted sweep loses only the
  points that were running (a SIGKILL, also at most the last 0.5 s of finished points). The sweep's definition is kept in the store's attrs;
  running the same sweep again computes only the points that are still pending, and a
  different sweep is refused rather than mixed in.
* :func:`run_sweep` runs the pending points: in this process (``workers=1``), on a local
  process pool (``workers=N``, default all cores) or on an existing dask.distributed cluster
  (``scheduler="tcp://HOST:PORT"``). Workers load the package and the compiled kernels once:
  the local :class:`WarmPool` warms the driver on a tiny run of the sweep's kind
  (:func:`warm`) and forks the workers from it before it starts any thread (they inherit
  what it loaded); on dask, :class:`WarmWorkers`, a worker plugin, warms each worker once.
* :class:`SteadyState` (``--steady-state``) runs each point until its tip amplitude is steady
  (:func:`run_steady`): damped resonance curves, :data:`STEADY`.

The steady-state runner is :mod:`flexwing.steady` and the executors (serial, :class:`WarmPool`,
dask, the warm-up) are :mod:`flexwing.sweep_workers`; this module re-exports their names.

Duration: unless the sweep sets ``simulation.t_end`` (``--t-end``, ``--set`` or ``--vary``),
every point runs for the default of its own frequency, ramp + 5 flapping cycles (RF: stop +
2 s), or until it is steady (``--steady-state``); a ``t_end`` in the model file is dropped,
since it was chosen for one frequency.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import shutil
import socket
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterable

import numpy as np

from .destinations import remove_stale_temporaries, temporary_name
from .limits import points_problem
from .config import Config, ConfigError, apply_overrides, load_config, parse_override, validate
from .config.errors import closest_key
from .sweep_extremes import point_label

# The steady-state runner and the executors live in their own modules; their names are
# re-exported here (``from flexwing.sweep import SteadyState, WarmPool, ...`` keeps working).
from .steady import (  # noqa: F401 - re-exported
    STEADY,
    STEADY_STRATEGIES,
    SteadyRun,
    SteadyState,
    half_peak_to_peak,
    run_steady,
    transient_left,
)
from .sweep_workers import (  # noqa: F401 - re-exported
    WarmPool,
    _dask,
    _serial,
    connect,
    register_warm_plugin,
    start_method,
    warm,
    warm_config,
    warmups,
)

#: Store layout version (attrs ``flexwing_sweep_format``).
FORMAT = 1

#: Per-point metrics: name -> (units, description). Each is the function of the same name
#: in :mod:`flexwing.analysis` applied to the point's result Dataset.
METRICS: dict[str, tuple[str, str]] = {
    "tip_peak_to_peak": ("m", "peak-to-peak height of the tip T after the ramp"),
    "max_tip_height": ("m", "maximum height of the tip T after the ramp"),
    "rigid_tip_peak_to_peak": ("m", "peak-to-peak height of the rigid wing's tip after the ramp"),
    "rigid_max_tip_height": ("m", "maximum height of the rigid wing's tip after the ramp"),
    "peak_torque": ("N m", "peak |joint torque| after the ramp"),
    "mean_power": ("W", "mean joint power over the whole cycles after the ramp"),
    "work_per_cycle": ("J", "actuator work per flapping cycle after the ramp"),
    "peak_energy": ("J", "peak mechanical energy after the ramp"),
    "phase_lag": ("deg", "phase lag of the tip T behind A (fundamental, after the ramp)"),
}

#: Other per-point numbers: name -> (units, description).
EXTRAS: dict[str, tuple[str, str]] = {
    "f1_hz": ("Hz", "first bending frequency of the point's mesh"),
    "f2_hz": ("Hz", "second bending frequency of the point's mesh"),
    "flapping_frequency_hz": ("Hz", "flapping frequency f_F"),
    "t_end": ("s", "end time of the run"),
    "failed_at": ("s", "simulated time at which a failed run stopped (nan if ok)"),
    "wall_seconds": ("s", "wall time of the point (modal analysis, run, metrics)"),
    "completed_at": ("s", "Unix time at which the point was finished"),
}

#: The aerodynamic means per point, in a sweep whose points have ``[aero] model = "strip"``:
#: name -> (units, description), from the result's ``aero_<name>`` attrs (the last two full
#: flapping cycles, :mod:`flexwing.aero.outputs`).
AERO: dict[str, tuple[str, str]] = {
    "mean_lift": ("N", "mean lift of the wing over the last two full cycles"),
    "mean_thrust": ("N", "mean thrust of the wing over the last two full cycles"),
    "mean_actuator_power": ("W", "positive actuator work per second over the last cycles (2 "
                                 "with aerodynamics, 5 under CRF)"),
    "propulsive_efficiency": ("1", "mean thrust x forward speed / mean_actuator_power"),
}

#: Per-point numbers of controlled resonant flapping (``flapping.strategy = "CRF"``, the
#: ``flexwing run --json`` keys): name -> (units, description); stored if a point is CRF.
SERVO: dict[str, tuple[str, str]] = {
    "final_tip_amplitude": ("m", "CRF: the tip amplitude of the last cycle"),
    "final_input_amplitude_deg": ("deg", "CRF: the flapping amplitude of the last cycle"),
    "mean_actuator_power": AERO["mean_actuator_power"],
}

#: Text per point: name -> (numpy dtype, description).
TEXTS: dict[str, tuple[str, str]] = {
    "status": ("<U7", "pending, ok or failed"),
    "message": ("<U400", "why the point failed (empty if ok)"),
    "worker": ("<U80", "host:pid of the process that computed the point"),
}

PENDING, OK, FAILED = "pending", "ok", "failed"

#: Finished points that arrive less than this many seconds after the last write are written
#: together with the next ones (a write of all the variables costs some 30 ms).
WRITE_INTERVAL = 0.5
_FREQUENCY_KEYS = ("flapping.frequency_ratio", "flapping.frequency_hz")


class SweepError(RuntimeError):
    """The sweep could not be completed (points that could not be run stay pending)."""


# --- axes --------------------------------------------------------------------------------


@dataclass(frozen=True)
class Axis:
    """One varied config key and its values (Python scalars)."""

    key: str
    values: tuple
    spec: str = ""

    @property
    def section(self) -> str:
        return self.key.split(".")[0]

    @property
    def field(self) -> str:
        return self.key.split(".")[-1]


#: Most values of one ``start:stop:count`` range.
MAX_COUNT = 100_000


def _finite(value) -> bool:
    try:
        return math.isfinite(value)
    except OverflowError:  # an integer beyond the range of a double
        return False


def _value(text: str, what: str):
    """One TOML value, or a bare word (as --set reads it)."""
    try:
        return parse_override(f"v={text}")[1]
    except ConfigError:
        raise ConfigError(f"{what}: {text!r} is not one value") from None


def _number(text: str, what: str) -> float | int:
    value = _value(text, what)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(f"{what}: {text!r} is not a number")
    if not _finite(value):
        raise ConfigError(f"{what}: {text!r} is not a finite number")
    return value


def parse_spec(key: str, spec: str) -> tuple:
    """The values of ``start:stop:count`` (linear, ends included) or of a comma list."""
    where = f"--vary {key}={spec}"
    spec = spec.strip()
    if not spec:
        raise ConfigError(f"{where}: no values; use start:stop:count (e.g. 0.1:2.0:40) "
                          "or a comma list (e.g. 5,15,25)")
    if ":" in spec:
        parts = [p.strip() for p in spec.split(":")]
        if len(parts) != 3 or not all(parts):
            raise ConfigError(f"{where}: a range is start:stop:count with three parts, "
                              "e.g. 0.1:2.0:40")
        start = _number(parts[0], f"{where}: start")
        stop = _number(parts[1], f"{where}: stop")
        count = _number(parts[2], f"{where}: count")
        if not isinstance(count, int) or count < 2 or count > MAX_COUNT:
            raise ConfigError(f"{where}: count = {parts[2]!r} must be an integer >= 2 and <= "
                              f"{MAX_COUNT} (for a single value write just the value)")
        if start == stop:
            raise ConfigError(f"{where}: start and stop are equal; give a single value instead")
        values = np.linspace(start, stop, count)
        if (isinstance(start, int) and isinstance(stop, int)
                and (stop - start) % (count - 1) == 0):
            return tuple(int(round(v)) for v in values)
        return tuple(float(v) for v in values)
    items = [p.strip() for p in spec.split(",")]
    if not all(items):
        raise ConfigError(f"{where}: empty item in the comma list")
    values = []
    for item in items:
        value = _value(item, where)
        if isinstance(value, (int, float)) and not isinstance(value, bool) \
                and not _finite(value):
            raise ConfigError(f"{where}: {item!r} is not a finite number")
        if isinstance(value, (list, dict)):
            raise ConfigError(f"{where}: {item!r} is not a scalar")
        values.append(value)
    numeric = [isinstance(v, (int, float)) and not isinstance(v, bool) for v in values]
    if any(numeric) and not all(numeric):
        raise ConfigError(f"{where}: mixes numbers and words")
    if all(numeric) and any(isinstance(v, float) for v in values):
        values = [float(v) for v in values]
    if len(set(values)) != len(values):
        raise ConfigError(f"{where}: a value is repeated")
    return tuple(values)


def _config_field(key: str) -> None:
    """Raise a :class:`ConfigError` unless ``key`` names a config field (section.field)."""
    parts = key.split(".")
    if len(parts) != 2 or not all(parts):
        sections = [n for n, f in Config.model_fields.items() if _section_model(f.annotation)]
        raise ConfigError(f"--vary {key!r}: expected section.field, e.g. "
                          f"flapping.frequency_ratio (sections: {', '.join(sections)})")
    section, name = parts
    info = Config.model_fields.get(section)
    model = _section_model(info.annotation) if info is not None else None
    if model is None:
        sections = [n for n, f in Config.model_fields.items() if _section_model(f.annotation)]
        raise ConfigError(f"--vary {key}: unknown section {section!r}; "
                          f"allowed: {', '.join(sections)}")
    if name not in model.model_fields:
        close = closest_key(name, model.model_fields)
        hint = f"did you mean {section}.{close}?" if close else \
            f"allowed: {', '.join(model.model_fields)}"
        raise ConfigError(f"--vary {key}: unknown key {name!r} in [{section}]; {hint}")


def _section_model(annotation):
    try:
        from pydantic import BaseModel

        return annotation if isinstance(annotation, type) and issubclass(annotation, BaseModel) \
            else None
    except TypeError:
        return None


def parse_vary(item: str) -> Axis:
    """``'flapping.frequency_ratio=0.1:2.0:40'`` -> :class:`Axis`."""
    if "=" not in item:
        raise ConfigError(f"--vary {item!r}: expected KEY=SPEC, e.g. "
                          "flapping.frequency_ratio=0.1:2.0:40 or flapping.amplitude_deg=5,15,25")
    key, spec = item.split("=", 1)
    key = key.strip()
    _config_field(key)
    return Axis(key, parse_spec(key, spec), spec.strip())


def dimension_names(axes: Iterable[Axis]) -> list[str]:
    """Dimension names: the field name (``frequency_ratio``), or ``section_field`` if two
    varied keys share a field name."""
    axes = list(axes)
    fields = [a.field for a in axes]
    return [a.field if fields.count(a.field) == 1 else a.key.replace(".", "_") for a in axes]


# --- the sweep ---------------------------------------------------------------------------


def _flatten(d: dict, prefix: str = "") -> dict:
    out = {}
    for k, v in d.items():
        if isinstance(v, dict):
            out.update(_flatten(v, f"{prefix}{k}."))
        else:
            out[f"{prefix}{k}"] = v
    return out


@dataclass
class Sweep:
    """A validated sweep: base configuration, axes and the configuration of every point.

    ``model`` is a preset name or a TOML path, ``sets`` fixed ``KEY=VALUE`` overrides, ``axes``
    :class:`Axis` objects or ``KEY=SPEC`` strings, ``t_end`` an optional end time for every point;
    ``steady`` (a :class:`SteadyState`) runs every point to its steady state instead.

    A base that is incomplete without the varied keys (``--set damping.model=rayleigh
    --vary damping.ratio=0.01,0.02``) takes the first value of each.
    """

    model: str
    axes: list
    sets: tuple = ()
    t_end: float | None = None
    steady: SteadyState | None = None
    base: dict = field(init=False)
    configs: dict = field(init=False, repr=False)

    def __post_init__(self):
        self.model = str(self.model)
        self.axes = [a if isinstance(a, Axis) else parse_vary(a) for a in self.axes]
        if not self.axes:
            raise ConfigError("a sweep needs at least one --vary KEY=SPEC")
        too_many = points_problem(len(a.values) for a in self.axes)
        if too_many:
            raise ConfigError(too_many)
        keys = [a.key for a in self.axes]
        for k in keys:
            if keys.count(k) > 1:
                raise ConfigError(f"--vary {k}: given twice")
        if len(set(keys) & set(_FREQUENCY_KEYS)) > 1:
            raise ConfigError("--vary: vary only one of flapping.frequency_ratio and "
                              "flapping.frequency_hz")
        set_keys = [".".join(parse_override(s)[0]) for s in self.sets]
        both = sorted(set(set_keys) & set(keys))
        if set(keys) & set(_FREQUENCY_KEYS) and set(set_keys) & set(_FREQUENCY_KEYS):
            both = sorted(set(both) | ((set(keys) | set(set_keys)) & set(_FREQUENCY_KEYS)))
        if both:
            raise ConfigError(f"--set and --vary both give {', '.join(both)}")
        if self.t_end is not None:
            if not (isinstance(self.t_end, (int, float)) and math.isfinite(self.t_end)
                    and self.t_end > 0):
                raise ConfigError(f"--t-end = {self.t_end!r}: must be a finite number > 0")
            if "simulation.t_end" in keys or "simulation.t_end" in set_keys:
                raise ConfigError("--t-end and simulation.t_end in --vary/--set: give one")
        if self.steady is not None:
            if not isinstance(self.steady, SteadyState):
                raise ConfigError(f"steady = {self.steady!r}: must be a SteadyState")
            given = [k for k in ("simulation.t_end",) if k in keys or k in set_keys]
            if self.t_end is not None or given:
                raise ConfigError("--steady-state runs each point until it is steady (at most "
                                  "--max-cycles cycles after the ramp): give no --t-end or "
                                  "simulation.t_end")
        try:
            base_config = load_config(self.model, list(self.sets))
        except ConfigError as exc:  # the varied keys may complete the base
            first = {".".join(parse_override(x)[0]): parse_override(x)[1] for x in self.sets}
            first.update({a.key: a.values[0] for a in self.axes})
            try:
                base_config = load_config(self.model, first)
            except ConfigError:
                raise exc from None
        base = base_config.model_dump(exclude_none=True)
        if self.t_end is not None:
            base["simulation"]["t_end"] = float(self.t_end)
        elif "simulation.t_end" not in set_keys:
            base["simulation"].pop("t_end", None)  # ramp + 5 cycles of each point's frequency
        self.base = base
        self.configs = {}
        for index in np.ndindex(*self.shape):
            over = {a.key: a.values[i] for a, i in zip(self.axes, index)}
            data = apply_overrides(base, over)
            point = ", ".join(f"{k}={v!r}" for k, v in over.items())
            try:
                self.configs[index] = validate(data, "sweep")
            except ConfigError as exc:
                raise ConfigError(f"sweep point {point}: "
                                  f"{str(exc).removeprefix('sweep: ')}") from None
            strategy = self.configs[index].flapping.strategy
            if self.steady is not None and strategy not in STEADY_STRATEGIES:
                raise ConfigError(f"sweep point {point}: --steady-state needs a periodic "
                                  f"flapping program; flapping.strategy = {strategy!r} is not "
                                  f"one (allowed: {', '.join(STEADY_STRATEGIES)})")

    @property
    def aero(self) -> bool:
        """Whether any point has aerodynamic loads (the store then holds :data:`AERO`)."""
        return any(c.aero.model != "none" for c in self.configs.values())

    @property
    def servo(self) -> bool:
        """Whether any point is controlled resonant flapping (the store then holds
        :data:`SERVO`)."""
        return any(c.flapping.strategy == "CRF" for c in self.configs.values())

    @property
    def point_numbers(self) -> dict[str, tuple[str, str]]:
        """The optional per-point numbers this sweep stores: :data:`AERO`, :data:`SERVO`."""
        return {**(AERO if self.aero else {}), **(SERVO if self.servo else {})}

    @property
    def dims(self) -> list[str]:
        return dimension_names(self.axes)

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(len(a.values) for a in self.axes)

    @property
    def size(self) -> int:
        return int(np.prod(self.shape))

    def point(self, index: tuple[int, ...]) -> dict:
        """``{key: value}`` of the point at ``index``."""
        return {a.key: a.values[i] for a, i in zip(self.axes, index)}

    def definition(self) -> dict:
        """What identifies the sweep (kept in the store, compared on resume): the resolved base
        configuration (not the path it came from, nor its description) and the axes."""
        out = {
            "format": FORMAT,
            "base": {k: v for k, v in self.base.items() if k != "description"},
            "axes": [{"key": a.key, "values": list(a.values)} for a in self.axes],
        }
        if self.steady is not None:  # (absent otherwise: stores made before it still match)
            out["steady"] = self.steady.as_dict()
        return out

    def definition_json(self) -> str:
        return json.dumps(self.definition(), sort_keys=True)

    @property
    def sweep_id(self) -> str:
        return hashlib.sha256(self.definition_json().encode()).hexdigest()[:16]


def describe_difference(stored: dict, requested: dict) -> str:
    """A short human description of how two sweep definitions differ."""
    out = []
    sa = [(a["key"], a["values"]) for a in stored.get("axes", [])]
    ra = [(a["key"], a["values"]) for a in requested.get("axes", [])]
    if [k for k, _ in sa] != [k for k, _ in ra]:
        out.append(f"varied keys {[k for k, _ in sa]} -> {[k for k, _ in ra]}")
    else:
        for (k, sv), (_, rv) in zip(sa, ra):
            if sv != rv:
                out.append(f"values of {k}: {_short(sv)} -> {_short(rv)}")
    fs, fr = _flatten(stored.get("base", {})), _flatten(requested.get("base", {}))
    for k in sorted(set(fs) | set(fr)):
        if fs.get(k) != fr.get(k):
            out.append(f"{k} {fs.get(k, '(default)')!r} -> {fr.get(k, '(default)')!r}")
    if stored.get("steady") != requested.get("steady"):
        out.append(f"--steady-state {stored.get('steady', 'off')} -> "
                   f"{requested.get('steady', 'off')}")
    if stored.get("format") != requested.get("format"):
        out.append(f"store format {stored.get('format')} -> {requested.get('format')}")
    return "; ".join(out) or "the definitions differ"


def _short(values: list) -> str:
    if len(values) <= 4:
        return "[" + ", ".join(f"{v:g}" if isinstance(v, float) else str(v) for v in values) + "]"
    return f"{len(values)} values {values[0]:g}..{values[-1]:g}" if all(
        isinstance(v, (int, float)) for v in values) else f"{len(values)} values"


# --- one point (runs in a worker process) -----------------------------------------------------


def run_point(config: dict, steady: dict | None = None) -> dict:
    """Simulate one point and reduce it to :data:`METRICS` and :data:`EXTRAS`; with
    ``steady`` (:meth:`SteadyState.as_dict`), run it to its steady state (:func:`run_steady`),
    add :data:`STEADY` and ``steady``, and take the metrics over the steady window.

    Top level and pure so that it pickles (process pools, dask). Never raises for a point
    that fails: a diverging run (or any other error) comes back with status ``failed`` and the
    message.
    """
    start = time.perf_counter()
    out: dict[str, Any] = {k: math.nan for k in (*METRICS, *EXTRAS)}
    if steady is not None:
        out.update({k: math.nan for k in STEADY}, steady=False)
    out["worker"] = f"{socket.gethostname()}:{os.getpid()}"
    try:
        from . import analysis
        from .integrators import SimulationError
        from .modal import modal_analysis
        from .simulation import prepare, simulate

        cfg = validate(config, "sweep")
        servo = cfg.flapping.strategy == "CRF"  # theta(t) decided in the run: no program
        prepared = None if servo else prepare(cfg)
        modes = modal_analysis(cfg.wing_model()) if servo else prepared.modes
        bending = modes.bending(2)
        out["f1_hz"], out["f2_hz"] = float(bending[0]), float(bending[-1])
        out["flapping_frequency_hz"] = float(cfg.flapping_frequency(out["f1_hz"]))
        out["t_end"] = float(prepared.t_end) if steady is None and not servo else math.nan
        try:
            if servo:
                ds = simulate(cfg)
                out["t_end"] = float(ds.time[-1])
                for name in SERVO:
                    out[name] = float(ds.attrs[name])
            elif steady is None:
                ds = simulate(cfg, prepared=prepared)
            else:
                run = run_steady(prepared, SteadyState(**steady))
                ds = run.window
                out.update(steady_tip_amplitude=run.steady_tip_amplitude, steady=run.steady,
                           settling_time=run.settling_time, steady_cycles=float(run.cycles),
                           t_end=run.t_end)
        except SimulationError as exc:
            out.update(status=FAILED, message=str(exc), failed_at=float(exc.time))
        else:
            for name in METRICS:
                out[name] = float(getattr(analysis, name)(ds))
            if not servo:
                for name in AERO:
                    out[name] = float(ds.attrs.get(f"aero_{name}", math.nan))
            out.update(status=OK, message="")
    except Exception as exc:  # noqa: BLE001 - a point's failure must not stop the sweep
        last = traceback.extract_tb(exc.__traceback__)[-1:]
        where = f" ({Path(last[0].filename).name}:{last[0].lineno})" if last else ""
        out.update(status=FAILED, message=f"{type(exc).__name__}: {exc}{where}")
    out["wall_seconds"] = time.perf_counter() - start
    out["warmups"] = warmups()  # of this process (not stored): once per pool worker
    return out


# --- the store ---------------------------------------------------------------------------


def _zarr():
    try:
        import zarr
    except ModuleNotFoundError:  # pragma: no cover - optional dependency
        raise ConfigError("sweeps need zarr: pip install 'flexwing[sweep]'") from None
    return zarr


class SweepStore:
    """The Zarr directory of a sweep; see the module docstring for the layout."""

    def __init__(self, path: str | Path, sweep: Sweep):
        self.path = Path(path)
        self.sweep = sweep
        self._group = None

    # creation and checks
    @classmethod
    def open(cls, path: str | Path, sweep: Sweep, create: bool = True) -> "SweepStore":
        """Open the store of ``sweep`` at ``path``, creating it if absent (and ``create``);
        refuse a store that holds another sweep or is not a sweep store."""
        store = cls(path, sweep)
        p = store.path
        if p.exists() and not p.is_dir():
            raise ConfigError(f"--out {p}: exists and is not a directory (a sweep store is a "
                              "Zarr directory)")
        if p.is_dir() and any(p.iterdir()):
            store._check()
        elif create:
            store._create()
        return store

    @property
    def exists(self) -> bool:
        return self.path.is_dir() and any(self.path.iterdir())

    def _attrs(self) -> dict:
        zarr = _zarr()
        try:
            return dict(zarr.open_group(str(self.path), mode="r", zarr_format=2).attrs)
        except Exception:  # noqa: BLE001
            return {}

    def _check(self) -> None:
        attrs = self._attrs()
        if "sweep_definition" not in attrs:
            raise ConfigError(f"--out {self.path}: exists and is not a flexwing sweep store; "
                              "choose another path or delete it")
        stored = json.loads(attrs["sweep_definition"])
        requested = json.loads(self.sweep.definition_json())
        if stored != requested:
            diff = describe_difference(stored, requested)
            raise ConfigError(
                f"--out {self.path} holds a different sweep ({diff}); "
                "rerun with the same model, --set, --t-end, --vary and --steady-state "
                "options to resume it, or choose another --out"
            )

    def template(self):
        """The Dataset of a sweep with every point pending."""
        import xarray as xr

        sw = self.sweep
        dims, shape = sw.dims, sw.shape
        coords = {}
        for dim, axis in zip(dims, sw.axes):
            coords[dim] = xr.Variable(dim, np.asarray(axis.values),
                                      {"config_key": axis.key, "spec": axis.spec})
        data = {}
        for name, (units, desc) in {**METRICS, **EXTRAS}.items():
            data[name] = xr.Variable(dims, np.full(shape, np.nan),
                                     {"units": units, "long_name": desc})
        for name, (units, desc) in sw.point_numbers.items():
            data[name] = xr.Variable(dims, np.full(shape, np.nan),
                                     {"units": units, "long_name": desc})
        if sw.steady is not None:
            for name, (units, desc) in STEADY.items():
                data[name] = xr.Variable(dims, np.full(shape, np.nan),
                                         {"units": units, "long_name": desc})
            data["steady"] = xr.Variable(dims, np.zeros(shape, dtype=bool), {
                "long_name": "the tip amplitude settled within the tolerance (false: it did "
                             "not by --max-cycles, or the point is not ok)"})
        for name, (dtype, desc) in TEXTS.items():
            fill = PENDING if name == "status" else ""
            data[name] = xr.Variable(dims, np.full(shape, fill, dtype=dtype), {"long_name": desc})
        base_cfg = validate(sw.base, "sweep")
        attrs = {
            "title": f"flexwing sweep of {base_cfg.name}",
            "flexwing_sweep_format": FORMAT,
            "model": base_cfg.name,
            "source": sw.model,
            "sweep_id": sw.sweep_id,
            "sweep_definition": sw.definition_json(),
            "sweep_keys": json.dumps([a.key for a in sw.axes]),
            "sweep_dims": json.dumps(dims),
            "base_config_toml": base_cfg.to_toml(),
            "t_end_rule": ("steady state" if sw.steady is not None else "simulation.t_end"
                           if "t_end" in sw.base["simulation"]
                           or "simulation.t_end" in [a.key for a in sw.axes]
                           else "ramp + 5 flapping cycles (RF: stop + 2 s)"),
            "created": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        }
        from . import __version__

        attrs["flexwing_version"] = __version__
        return xr.Dataset(data, coords=coords, attrs=attrs)

    def _chunks(self) -> tuple[int, ...]:
        shape = self.sweep.shape
        return (1,) * (len(shape) - 1) + (shape[-1],)

    def _create(self) -> None:
        ds = self.template()
        enc = {name: {"chunks": self._chunks()} for name in ds.data_vars}
        # write next to the target, then rename: a store is either complete or absent
        self.path.parent.mkdir(parents=True, exist_ok=True)
        remove_stale_temporaries(self.path)  # of a sweep killed while it created the store
        tmp = temporary_name(self.path)
        try:
            ds.to_zarr(str(tmp), mode="w", zarr_format=2, consolidated=True, encoding=enc)
        except BaseException:
            shutil.rmtree(tmp, ignore_errors=True)
            raise
        if self.path.is_dir():
            self.path.rmdir()  # empty (checked by open)
        os.replace(tmp, self.path)

    # reading and writing
    @property
    def group(self):
        if self._group is None:
            self._group = _zarr().open_group(str(self.path), mode="r+", zarr_format=2)
        return self._group

    def status(self) -> np.ndarray:
        """``status`` of every point (array of str, the sweep's shape)."""
        return np.asarray(self.group["status"][...])

    def pending(self, retry_failed: bool = False) -> list[tuple[int, ...]]:
        st = self.status()
        todo = (st != OK) & (st != FAILED) if not retry_failed else (st != OK)
        return [tuple(int(i) for i in idx) for idx in np.argwhere(todo)]

    def write(self, index: tuple[int, ...], result: dict) -> None:
        """Write one point (see :meth:`write_many`)."""
        self.write_many([(index, result)])

    def write_many(self, items: list[tuple[tuple[int, ...], dict]]) -> None:
        """Write finished points: their numbers and texts, then ``completed_at``, then
        ``status`` last, so that a point counts as done only once all of it is written."""
        if not items:
            return
        g = self.group
        coords = tuple(np.array([idx[d] for idx, _ in items]) for d in range(len(items[0][0])))

        def put(name, values):
            g[name].set_coordinate_selection(coords, np.asarray(values))

        steady = (*STEADY,) if self.sweep.steady is not None else ()
        for name in (*METRICS, *EXTRAS, *steady, *self.sweep.point_numbers):
            if name != "completed_at":
                put(name, [float(r.get(name, math.nan)) for _, r in items])
        if steady:
            put("steady", np.array([bool(r.get("steady", False)) for _, r in items]))
        for name in ("message", "worker"):
            width = int(TEXTS[name][0][2:])
            put(name, np.array([str(r.get(name, ""))[:width] for _, r in items],
                               dtype=TEXTS[name][0]))
        put("completed_at", np.full(len(items), time.time()))
        put("status", np.array([r["status"] for _, r in items], dtype=TEXTS["status"][0]))

    def load(self):
        """The whole store as an in-memory Dataset."""
        return open_sweep(self.path)

    def lock(self) -> "_Lock":
        """Refuse a second ``flexwing sweep`` writing this store at the same time."""
        return _Lock(self.path / ".flexwing-sweep.lock")


class _Lock:
    """A lock file holding ``host pid``; a stale one (its process gone) is taken over."""

    def __init__(self, path: Path):
        self.path = path
        me = f"{socket.gethostname()} {os.getpid()}"
        for _ in range(2):
            try:
                fd = os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
            except FileExistsError:
                holder = path.read_text().strip() if path.exists() else ""
                host, _, pid = holder.partition(" ")
                if host == socket.gethostname() and pid.isdigit() and not _alive(int(pid)):
                    path.unlink(missing_ok=True)  # stale: that sweep was killed
                    continue
                if not holder:
                    continue
                raise ConfigError(f"--out {path.parent}: another flexwing sweep ({holder}) is "
                                  f"writing this store; wait for it, or delete {path} if that "
                                  "process is gone") from None
            with os.fdopen(fd, "w") as f:
                f.write(me)
            return
        raise ConfigError(f"--out {path.parent}: cannot take the lock {path}")

    def release(self) -> None:
        self.path.unlink(missing_ok=True)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def open_sweep(path: str | Path):
    """A sweep store as an in-memory xarray Dataset."""
    import xarray as xr

    return xr.open_zarr(str(path), consolidated=True).load()


def __getattr__(name: str):
    if name == "WarmWorkers":  # the dask worker plugin, built on first use (sweep_workers)
        from .sweep_workers import _warm_plugin_class

        return _warm_plugin_class()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


# --- the driver --------------------------------------------------------------------------


@dataclass
class SweepSummary:
    """What :func:`run_sweep` did."""

    path: Path
    total: int
    skipped: int = 0
    computed: int = 0
    ok: int = 0
    failed: int = 0
    errors: list = field(default_factory=list)
    wall_seconds: float = 0.0
    executor: str = ""
    notes: list = field(default_factory=list)

    @property
    def remaining(self) -> int:
        return self.total - self.skipped - self.computed

    def as_dict(self) -> dict:
        return {
            "path": str(self.path), "total": self.total, "skipped": self.skipped,
            "computed": self.computed, "ok": self.ok, "failed": self.failed,
            "remaining": self.remaining, "errors": [str(e) for e in self.errors],
            "wall_seconds": self.wall_seconds, "executor": self.executor,
        }


def default_workers() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def run_sweep(
    sweep: Sweep,
    out: str | Path,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    retry_failed: bool = False,
    on_start: Callable[[SweepSummary], None] | None = None,
    on_result: Callable[[tuple, dict, SweepSummary], None] | None = None,
) -> SweepSummary:
    """Run the pending points of ``sweep`` into the store ``out`` (created if needed).

    ``workers``: 1 runs in this process, N > 1 on a local :class:`WarmPool` (default: all
    cores); ``scheduler``: the address of a dask.distributed scheduler (then ``workers`` is
    ignored: the cluster's workers run the points). ``on_start(summary)`` is called once the
    store is open, ``on_result(index, result, summary)`` after each point is written.
    Points that could not be run (a worker that died, a lost connection) stay pending and
    are listed in ``summary.errors``; rerunning the same sweep computes them.
    """
    if workers is not None and (not isinstance(workers, int) or workers < 1):
        raise ConfigError(f"--workers = {workers!r}: must be an integer >= 1")
    start = time.perf_counter()
    # The local pool first: its workers fork from this process before zarr starts its threads
    # here, and warm up (package and kernels, once each) while the store is opened.
    pool = None
    if not scheduler and max(1, min(workers or default_workers(), sweep.size)) > 1:
        first = sweep.configs[next(iter(sweep.configs))].model_dump(exclude_none=True)
        pool = WarmPool(min(workers or default_workers(), sweep.size), first)
    client = None
    try:
        store = SweepStore.open(out, sweep, create=False)  # refuse another sweep's store first
        client = connect(scheduler) if scheduler else None
        if not store.exists:
            store = SweepStore.open(out, sweep)
        lock = store.lock()
    except BaseException:
        if client is not None:
            client.close()
        if pool is not None:
            pool.close()
        raise
    # Finished points are written at once, or, when they finish faster than WRITE_INTERVAL,
    # in batches at most WRITE_INTERVAL apart (and always before returning or raising).
    batch: list = []
    results = iter(())
    summary = SweepSummary(path=store.path, total=sweep.size)
    try:
        st = store.status()
        todo = store.pending(retry_failed)
        summary = SweepSummary(path=store.path, total=sweep.size, skipped=sweep.size - len(todo))
        summary.ok = int(np.sum(st == OK))
        summary.failed = 0 if retry_failed else int(np.sum(st == FAILED))
        tasks = [(idx, sweep.configs[idx].model_dump(exclude_none=True)) for idx in todo]
        steady = sweep.steady.as_dict() if sweep.steady is not None else None
        if steady and tasks and all(sweep.configs[i].damping.model == "none" for i in todo):
            summary.notes.append("--steady-state without damping: a transient never decays, "
                                 f"so the points run {sweep.steady.max_cycles} cycles and are "
                                 "flagged steady = false (add a [damping] section)")
        if scheduler:
            summary.executor = f"dask {scheduler}"
            if tasks and not client.scheduler_info().get("workers"):
                summary.notes.append(f"no dask workers are connected to {scheduler} yet; the "
                                     "points wait for them (start some with `dask worker "
                                     f"{scheduler} --nthreads 1`)")
            results = _dask(tasks, client, sweep.sweep_id, steady) if tasks else iter(())
        else:
            n = max(1, min(pool.workers if pool is not None else 1, len(tasks)))
            if n == 1 and pool is not None:
                pool.close()
            summary.executor = "serial" if n == 1 else f"process pool ({n} workers)"
            results = _serial(tasks, steady) if n == 1 else pool.run(tasks, steady)
        if on_start is not None:
            on_start(summary)
        last_write = time.monotonic()
        for index, result in results:
            if isinstance(result, BaseException):
                summary.errors.append(f"point {point_label(sweep.point(index))}: "
                                      f"{type(result).__name__}: {result}")
                continue
            batch.append((index, result))
            if time.monotonic() - last_write >= WRITE_INTERVAL:
                store.write_many(batch)
                batch, last_write = [], time.monotonic()
            summary.computed += 1
            if result["status"] == OK:
                summary.ok += 1
            else:
                summary.failed += 1
            if on_result is not None:
                on_result(index, result, summary)
    finally:
        store.write_many(batch)
        close = getattr(results, "close", None)
        if close is not None:
            close()
        if pool is not None:
            pool.close()  # a pool whose run never started
        if client is not None:
            client.close()
        lock.release()
        summary.wall_seconds = time.perf_counter() - start
    return summary
