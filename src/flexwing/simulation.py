"""Run a configured model end to end: config -> wing, program, system -> trajectory -> Dataset."""

from __future__ import annotations

import time
from pathlib import Path
from typing import TYPE_CHECKING, Callable

from . import __version__
from dataclasses import dataclass

import numpy as np

from .config import Config, ConfigError, load_config
from .equations import System
from .integrators import integrate
from .modal import Modes, modal_analysis
from .results import Result, as_dataset, build_result
from .statics import StaticSolveError, solve_static

if TYPE_CHECKING:
    import xarray as xr


@dataclass(frozen=True)
class Prepared:
    """What a run needs before it integrates: the :class:`System`, the modes of the wing's
    own mesh (f_1 sets the flapping frequency of a ratio), the end time and the initial
    full coordinates (None: the straight wing)."""

    config: Config
    system: System
    modes: Modes
    t_end: float
    initial_shape: np.ndarray | None

    @property
    def f1(self) -> float:
        return float(self.modes.bending(1)[0])


def prepare(config: Config) -> Prepared:
    """Build a run from its configuration; the modal analysis runs here, once."""
    wing = config.wing_model()
    modes = modal_analysis(wing)
    f1 = float(modes.bending(1)[0])
    program = config.program(f1)
    s = config.simulation
    gravity = config.gravity_field()
    system = System(wing, program, s.formulation, s.baumgarte_alpha, s.baumgarte_beta, gravity,
                    config.damping_model(modes), config.aero.resolve())
    shape = None
    if s.initial_state == "static":
        th0 = float(program(0.0)[0][0])
        try:
            shape = solve_static(wing, gravity=gravity, theta=th0, aero=config.aero.resolve())
        except StaticSolveError as exc:
            raise ConfigError(
                f"simulation.initial_state = 'static': the static equilibrium was not found "
                f"({exc})"
            ) from None
    t_end = config.end_time(f1)
    too_many = config.samples_problem(t_end)  # a default end time, known only now
    if too_many:
        raise ConfigError(too_many)
    return Prepared(config, system, modes, t_end, shape)


def simulate(
    config: Config | str | Path,
    *,
    overrides: list[str] | dict | None = None,
    progress: Callable[[float, float], None] | None = None,
    prepared: Prepared | None = None,
) -> xr.Dataset:
    """Simulate a model (a :class:`Config`, a preset name or a TOML path).

    ``progress(t, t_end)`` is called after each chunk of the run; ``prepared`` (from
    :func:`prepare` of the same configuration) skips the preparation. ``flapping.strategy =
    "CRF"`` runs :func:`flexwing.resonance.controlled_resonance` (``prepared`` unused). Raises
    :class:`flexwing.SimulationError` (with the time and the reason) if the run diverges.
    """
    return as_dataset(simulate_result(config, overrides=overrides, progress=progress,
                                      prepared=prepared))


def simulate_result(
    config: Config | str | Path,
    *,
    overrides: list[str] | dict | None = None,
    progress: Callable[[float, float], None] | None = None,
    prepared: Prepared | None = None,
) -> Result:
    """:func:`simulate` without building the Dataset: the same variables and attrs as numpy
    arrays, a :class:`~flexwing.results.Result` (``as_dataset`` gives the Dataset), for
    callers that need the numbers and not xarray's import (``flexwing run`` without
    ``--out``)."""
    from .checks import run_warnings

    if not isinstance(config, Config) or overrides:
        config = load_config(config if not isinstance(config, Config) else config.model_dump(),
                             overrides)
    if config.flapping.strategy == "CRF":  # the servo decides theta(t) cycle by cycle
        from .resonance import controlled_resonance

        ds = controlled_resonance(config, progress=progress)  # built on a Dataset
        ds.attrs["warnings"] = "\n".join(run_warnings(ds, config))
        return Result.from_dataset(ds)
    t_start = time.perf_counter()
    if prepared is None or prepared.config != config:
        prepared = prepare(config)
    system, t_end = prepared.system, prepared.t_end
    integrator = config.integrator()
    report = None if progress is None else (lambda t: progress(t, t_end))
    shape = prepared.initial_shape
    traj = integrate(
        system,
        integrator,
        t_end,
        config.simulation.output_interval,
        strain_limit=config.simulation.strain_limit,
        max_steps=config.simulation.max_steps,
        progress=report,
        chunks=50 if progress is not None else 1,
        initial=None if shape is None else (shape, np.zeros_like(shape)),
    )
    attrs = run_attributes(config, system, prepared.modes, integrator, traj, t_end=t_end,
                           total_seconds=time.perf_counter() - t_start)
    ds = build_result(system, traj, attrs=attrs)
    # what the run can tell about itself, one sentence a line ("" if nothing)
    ds.attrs["warnings"] = "\n".join(run_warnings(ds, config))
    return ds


def run_attributes(config: Config, system: System, modes: Modes, integrator, traj,
                   **values) -> dict:
    """The result's attributes of a run of ``config`` (its ``system``, the wing's ``modes``,
    the ``integrator`` and the trajectory ``traj``): the configuration, the wing, the flapping
    program, the damping, the integrator's settings and statistics. ``values`` add or replace
    attributes (``t_end`` is required)."""
    program = system.program
    attrs = {
        "title": f"flexwing simulation of {config.name}",
        "model": config.name,
        "description": config.description,
        "config_toml": config.to_toml(),
        "flexwing_version": __version__,
        "f1_hz": float(modes.bending(1)[0]),
        "f2_hz": float(modes.bending(2)[-1]),
        "initial_state": config.simulation.initial_state,
        "gravity": float(system.gravity.acceleration),
        "flapping_frequency_hz": program.max_frequency,
        "flapping_amplitude_rad": config.flapping_amplitude(),
        "ramp_end": program.ramp_end(),
        "flapping_stops": min(program.active_until(), 1e300),
        "inner_length": system.wing.inner_length,
        "outer_length": system.wing.outer_length,
        "formulation": config.simulation.formulation,
        "elastic": config.simulation.elastic,
        **system.damping.attrs(),
        "t_end": values.pop("t_end"),
        "wall_seconds": traj.wall_seconds,
    }
    attrs.update(values)
    attrs.update({f"integrator_{k}": v for k, v in integrator.describe().items()})
    attrs.update({f"stats_{k}": v for k, v in traj.stats.items()})
    return attrs
