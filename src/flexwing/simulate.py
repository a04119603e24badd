"""Run a configured model end to end: config -> wing, program, system -> trajectory -> Dataset."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Callable

import xarray as xr

from . import __version__
from .config import Config, load_config
from .equations import System
from .integrate import integrate
from .modal import first_bending_frequency
from .results import build_dataset


def prepare(config: Config) -> tuple[System, float, float]:
    """The :class:`System`, f_1 (Hz) of the model's mesh and the end time."""
    wing = config.wing_model()
    f1 = first_bending_frequency(wing)
    program = config.program(f1)
    s = config.simulation
    system = System(wing, program, s.formulation, s.baumgarte_alpha, s.baumgarte_beta)
    return system, f1, config.end_time(f1)


def simulate(
    config: Config | str | Path,
    *,
    overrides: list[str] | dict | None = None,
    progress: Callable[[float, float], None] | None = None,
) -> xr.Dataset:
    """Simulate a model (a :class:`Config`, a preset name or a TOML path).

    ``progress(t, t_end)`` is called after each chunk of the run. Raises
    :class:`flexwing.SimulationError` (with the time and the reason) if the run diverges.
    """
    if not isinstance(config, Config) or overrides:
        config = load_config(config if not isinstance(config, Config) else config.model_dump(),
                             overrides)
    t_start = time.perf_counter()
    system, f1, t_end = prepare(config)
    integrator = config.integrator()
    report = None if progress is None else (lambda t: progress(t, t_end))
    traj = integrate(
        system,
        integrator,
        t_end,
        config.simulation.output_interval,
        strain_limit=config.simulation.strain_limit,
        progress=report,
        chunks=50 if progress is not None else 1,
    )
    attrs = {
        "title": f"flexwing simulation of {config.name}",
        "model": config.name,
        "description": config.description,
        "config_toml": config.to_toml(),
        "flexwing_version": __version__,
        "f1_hz": f1,
        "flapping_frequency_hz": system.program.max_frequency,
        "flapping_amplitude_rad": system.program.max_amplitude,
        "ramp_end": system.program.ramp_end(),
        "flapping_stops": min(system.program.active_until(), 1e300),
        "inner_length": system.wing.inner_length,
        "outer_length": system.wing.outer_length,
        "formulation": config.simulation.formulation,
        "elastic": config.simulation.elastic,
        "t_end": t_end,
        "wall_seconds": traj.wall_seconds,
        "total_seconds": time.perf_counter() - t_start,
        **{f"integrator_{k}": v for k, v in integrator.describe().items()},
        **{f"stats_{k}": v for k, v in traj.stats.items()},
    }
    return build_dataset(system, traj, attrs=attrs)
