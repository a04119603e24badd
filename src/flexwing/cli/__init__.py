"""The ``flexwing`` command line: run, modes, presets, plot (and reproduce, sweep, animate).

User mistakes exit with code 2 and one message naming the field, the value and what is
allowed; a run that diverges exits with code 1 and says when and what to try. Neither prints
a traceback.
"""

from __future__ import annotations

import functools
import json
import math
import os
import sys
import time

import click
import numpy as np

from .. import __version__
from ..config import ConfigError, load_config, preset_names
from ..equations import Formulation
from ..integrators import SimulationError
from ..wing import ElasticModel


def _finite_or_none(value):
    """``value`` with every NaN or infinite number (an undefined metric) replaced by None."""
    if isinstance(value, dict):
        return {k: _finite_or_none(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_finite_or_none(v) for v in value]
    if isinstance(value, (float, np.floating)):
        return float(value) if math.isfinite(value) else None
    return value


def strict_json(obj) -> str:
    """``obj`` as one line of strict JSON (RFC 8259): an undefined number is null."""
    return json.dumps(_finite_or_none(obj), allow_nan=False)


def echo_json(obj) -> None:
    """Print ``obj`` as :func:`strict_json`."""
    click.echo(strict_json(obj))


def _fail(message: str, code: int) -> None:
    click.echo(f"flexwing: error: {message}", err=True)
    sys.exit(code)


def user_errors(func):
    """Turn user-input and divergence errors into messages and exit codes 2 and 1."""

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        try:
            return func(*args, **kwargs)
        except SimulationError as exc:
            _fail(str(exc), 1)
        except BrokenPipeError:
            raise  # the reader of stdout has gone: not a user error (see _Main)
        except (ConfigError, ValueError, FileNotFoundError, OSError) as exc:
            _fail(str(exc), 2)
        except MemoryError as exc:  # a size the limits let through, on a smaller machine
            from ..limits import out_of_memory

            _fail(out_of_memory(exc), 2)

    return wrapper


class Progress:
    """A rich progress bar on stderr that appears only for runs longer than ``delay`` s."""

    def __init__(self, label: str, enabled: bool = True, delay: float = 1.0):
        self.label, self.enabled, self.delay = label, enabled, delay
        self.start = time.perf_counter()
        self.bar = None
        self.task = None

    def __call__(self, done: float, total: float) -> None:
        if not self.enabled:
            return
        if self.bar is None:
            if time.perf_counter() - self.start < self.delay:
                return
            from rich.console import Console
            from rich.progress import BarColumn, Progress as RichProgress, TextColumn, TimeRemainingColumn

            self.bar = RichProgress(
                TextColumn("{task.description}"),
                BarColumn(),
                TextColumn("{task.fields[status]}"),
                TimeRemainingColumn(),
                console=Console(stderr=True),
                transient=False,
            )
            self.bar.start()
            self.task = self.bar.add_task(self.label, total=total, status="")
        self.bar.update(self.task, completed=done, total=total, status=self.status(done, total))

    def status(self, done, total) -> str:
        return f"t = {done:.3f} / {total:.3f} s"

    def close(self) -> None:
        if self.bar is not None:
            self.bar.stop()


def _stdout_closed():
    """The reader of stdout has gone (``flexwing presets | head -1``): end quietly, as Unix
    tools do, with 141 (128 + SIGPIPE); stdout goes to /dev/null so that the flush at exit
    cannot fail again."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError):
        pass
    sys.exit(141)


class _Main(click.Group):
    """The command group; a broken pipe on stdout ends the program quietly (exit 141)."""

    def make_context(self, *args, **kwargs):
        try:
            return super().make_context(*args, **kwargs)
        except BrokenPipeError:  # --help into a closed pipe
            _stdout_closed()

    def invoke(self, ctx):
        try:
            return super().invoke(ctx)
        except BrokenPipeError:
            _stdout_closed()


@click.group(cls=_Main, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="flexwing")
def main() -> None:
    """Flexible flapping wings with 2D ANCF beams (Silva & Bueno, Drones 2024)."""
    from .. import compile_notice

    compile_notice.install()  # a compilation of more than 2 s is announced on stderr


def _overrides(t_end, integrator, formulation, elastic, sets) -> list[str]:
    out = list(sets)
    if t_end is not None:
        out.append(f"simulation.t_end={t_end}")
    if integrator is not None:
        out.append(f"simulation.integrator={integrator}")
    if formulation is not None:
        out.append(f"simulation.formulation={formulation}")
    if elastic is not None:
        out.append(f"simulation.elastic={elastic}")
    return out


#: The ``--json`` keys of a controlled resonant flapping run (absent for other strategies).
CRF_KEYS = ("final_tip_amplitude", "final_input_amplitude_deg", "mean_actuator_power")
#: The ``--json`` keys of a run with aerodynamics (absent without), over its last full
#: flapping cycles (:data:`flexwing.aero.outputs.SUMMARY_CYCLES`): ``mean_actuator_power`` is
#: the positive actuator work per second, ``propulsive_efficiency`` mean thrust x U over it.
AERO_KEYS = ("mean_lift", "mean_thrust", "mean_actuator_power", "mean_net_actuator_power",
             "propulsive_efficiency")


def _tip_max(ds, name: str) -> float:
    """Largest value of ``name`` at the tip point T over the run (NaN skipped, as xarray)."""
    var = ds[name]
    values = np.asarray(var.values)
    tip = list(np.asarray(ds["point"].values)).index("T")
    return float(np.nanmax(np.take(values, tip, axis=list(var.dims).index("point"))))


def run_summary(ds) -> dict:
    """The ``--json`` object of ``flexwing run``; a CRF run adds :data:`CRF_KEYS`
    (``mean_actuator_power``: positive actuator work per second over the last cycles).
    ``ds``: the result Dataset or a :class:`flexwing.results.Result` (numpy, no xarray)."""
    crf = {k: float(ds.attrs[k]) for k in CRF_KEYS if "cycle" in ds.dims}
    aero = {k: float(ds.attrs[f"aero_{k}"]) for k in AERO_KEYS if f"aero_{k}" in ds.attrs}
    return {
        "model": ds.attrs["model"],
        "f1_hz": float(ds.attrs["f1_hz"]),
        "flapping_frequency_hz": float(ds.attrs["flapping_frequency_hz"]),
        "tip_y_max": _tip_max(ds, "y"),
        "rigid_tip_y_max": _tip_max(ds, "rigid_y"),
        "max_constraint_residual": float(np.nanmax(np.asarray(ds["constraint_residual"].values))),
        "energy_final": float(ds.energy[-1]),
        "energy_dissipated": float(ds.dissipated_energy[-1]) if "dissipated_energy" in ds else 0.0,
        "steps": int(ds.attrs["stats_steps"]),
        "wall_seconds": float(ds.attrs["wall_seconds"]),
        "warnings": [w for w in str(ds.attrs.get("warnings", "")).splitlines() if w],
        **crf,
        **aero,
    }


@main.command(short_help="Simulate a preset or TOML model; print or write its results.")
@click.argument("model")
@click.option("--out", type=click.Path(), help="write the results here: .nc (NetCDF), .zarr (Zarr "
              "directory) or .csv (a flat table, export only)")
@click.option("--t-end", type=float, help="end time [s]")
@click.option("--integrator", help="integrator name (flexwing presets lists them)")
@click.option("--formulation", type=click.Choice(list(Formulation.registry)))
@click.option("--elastic", type=click.Choice(list(ElasticModel.registry)))
@click.option("--set", "sets", multiple=True, metavar="KEY=VALUE", help="override a config key")
@click.option("--json", "as_json", is_flag=True, help="print one JSON object on stdout")
@click.option("--verify", is_flag=True, help="rerun with an independent integrator at a tighter "
              "tolerance (rk65; see flexwing.verify) and report whether the result is converged")
@user_errors
def run(model, out, t_end, integrator, formulation, elastic, sets, as_json, verify):
    """Simulate MODEL (a preset name or a TOML file).

    Warnings the run detects (e.g. energy not conserved after the flapping stops) go to
    stderr and into the result's attrs and --json (warnings). --verify adds verified,
    verify_tip_difference_m, verify_integrator, ... to --json; the exit status stays 0."""
    from ..simulation import simulate_result

    if out:  # xarray and the file formats only for a run that writes a file (a lean start)
        from ..destinations import check_writable
        from ..io import output_format, save

        # an unknown suffix or a folder that takes no file fails before the run
        check_writable(out, "--out", directory=output_format(out) == ".zarr")
    config = load_config(model, _overrides(t_end, integrator, formulation, elastic, sets))
    bar = Progress(config.name)
    try:
        ds = simulate_result(config, progress=bar)  # numpy arrays (a Result)
    finally:
        bar.close()
    if out or verify:
        from ..results import as_dataset

        ds = as_dataset(ds)
    checked = None
    if verify:
        from ..verify import verify as verify_run

        checked = verify_run(config, ds)
        ds.attrs["verification"] = strict_json(checked.summary())
        if not checked.verified:
            ds.attrs["warnings"] = "\n".join(
                w for w in (ds.attrs.get("warnings", ""), checked.message) if w)
    written = [out] if out else []
    if out:
        save(ds, out)
        if "cycle" in ds.dims and output_format(out) == ".csv":  # the per-cycle table too
            from ..resonance import write_cycles_csv

            written.append(str(write_cycles_csv(ds, out)))
    summary = run_summary(ds)
    if checked is not None:
        summary.update(checked.summary())
    for warning in summary["warnings"]:
        click.echo(f"flexwing: warning: {warning}", err=True)
    if as_json:
        echo_json(summary)
        return
    from .report import air_line, damping_line, frequency_line

    click.echo(frequency_line(summary, config))
    click.echo(f"  tip y max {summary['tip_y_max']:.4f} m (rigid wing {summary['rigid_tip_y_max']:.4f} m)")
    click.echo(f"  max |Phi| {summary['max_constraint_residual']:.2e} m, final energy "
               f"{summary['energy_final']:.4g} J")
    for line in (air_line(summary), damping_line(summary, config)):
        if line is not None:
            click.echo(line)
    if "final_tip_amplitude" in summary:
        click.echo(f"  CRF: {int(ds.attrs['cycles'])} cycles, final tip amplitude "
                   f"{summary['final_tip_amplitude']:.4g} m at input amplitude "
                   f"{summary['final_input_amplitude_deg']:.4g} deg, mean positive actuator "
                   f"power {summary['mean_actuator_power']:.4g} W (last "
                   f"{int(ds.attrs['mean_actuator_power_cycles'])} cycles)")
    click.echo(f"  {summary['steps']} steps in {summary['wall_seconds']:.3f} s"
               + (f"; written to {' and '.join(written)}" if out else ""))
    if checked is not None:
        click.echo(f"  {checked.message} ({checked.wall_seconds:.1f} s)")


@main.command(short_help="Natural frequencies of the clamped outer wing (Eq. 31).")
@click.argument("model")
@click.option("--elements", type=int, help="override mesh.elements")
@click.option("--count", type=int, default=3, show_default=True, help="bending modes to list")
@click.option("--set", "sets", multiple=True, metavar="KEY=VALUE", help="override a config key")
@click.option("--json", "as_json", is_flag=True, help="print one JSON object on stdout")
@user_errors
def modes(model, elements, count, sets, as_json):
    """Natural frequencies of MODEL's clamped outer wing (Eq. 31), with its point masses and
    taper; compared with Euler-Bernoulli where the wing is uniform and bare."""
    import numpy as np

    from ..modal import cantilever_frequencies, damped_modes, modal_analysis

    if count < 1:
        raise ConfigError(f"--count = {count}: must be an integer >= 1")
    overrides = list(sets) + ([] if elements is None else [f"mesh.elements={elements}"])
    config = load_config(model, overrides)
    wing = config.wing_model()
    m = modal_analysis(wing)
    bending = m.bending(count)
    damping = config.damping_model(m)
    if damping.active:  # complex eigenvalues of the damped linearisation
        damped, ratios = damped_modes(wing, damping, m).bending(count)
    else:
        damped, ratios = bending, np.zeros(bending.size)
    aero = config.aero.resolve()
    air = None
    if aero.active:  # in forward flight, the flapping stopped: the aeroelastic eigenvalues
        from ..aero.modes import aeroelastic_modes

        air = aeroelastic_modes(wing, aero, count, damping if damping.active else None)
    if as_json:
        out = {
            "model": config.name,
            "elements": wing.elements,
            "frequencies_hz": [float(f) for f in bending],
            "damped_frequencies_hz": [float(f) for f in damped],
            "damping_ratios": [float(z) for z in ratios],
            "axial_frequencies_hz": [float(f) for f in m.axial(min(count, 3))],
            # the part of each one's kinetic energy in the slopes' axial components x'
            "axial_slope_shares": [float(s) for s in m.axial_slope_shares(min(count, 3))],
        }
        if air is not None:
            out["aeroelastic_frequencies_hz"] = [float(f) for f in air.damped_frequencies_hz]
            out["aeroelastic_damping_ratios"] = [float(z) for z in air.damping_ratios]
        echo_json(out)
        return
    if damping.active:
        click.echo(f"damping {damping.model}: " + ", ".join(
            f"mode {i + 1} f_d = {f:.4f} Hz, zeta = {z:.4g}"
            for i, (f, z) in enumerate(zip(damped, ratios))))
    if air is not None:
        click.echo(f"in air at U = {aero.forward_speed:g} m/s"
                   + (f" (with the {damping.model} damping)" if damping.active else "") + ": "
                   + ", ".join(f"mode {i + 1} f_d = {f:.4f} Hz, zeta = {z:.4g}" for i, (f, z)
                               in enumerate(zip(air.damped_frequencies_hz,
                                                air.damping_ratios))))
    click.echo(f"{config.name}, n_e = {wing.elements}, EI = {wing.ei:.4g} N m^2")
    if not wing.uniform or wing.point_masses:
        click.echo(f"{'mode':>6} {'f [Hz]':>12}   (tapered or with point masses: no "
                   "Euler-Bernoulli column)")
        for i, f in enumerate(bending):
            click.echo(f"{i + 1:>6} {f:>12.4f}")
        return
    ref = cantilever_frequencies(wing, min(count, 5))
    click.echo(f"{'mode':>6} {'f [Hz]':>12} {'Euler-Bernoulli':>16} {'diff':>9}")
    for i, f in enumerate(bending):
        if i < ref.size:
            click.echo(f"{i + 1:>6} {f:>12.4f} {ref[i]:>16.4f} {100 * (f / ref[i] - 1):>8.3f}%")
        else:
            click.echo(f"{i + 1:>6} {f:>12.4f}")
    from ..modal import bar_axial_frequencies
    from .report import axial_lines

    for line in axial_lines(m, bar_axial_frequencies(wing, 2)):
        click.echo(line)


@main.command(short_help="List the preset models (Table 2) and the integrators.")
@click.option("--json", "as_json", is_flag=True, help="print one JSON object on stdout")
@user_errors
def presets(as_json):
    """List the preset models (Table 2 of the paper) with one-line descriptions."""
    from ..integrators import Integrator

    rows = {name: load_config(name).description for name in preset_names()}
    if as_json:
        echo_json({"presets": rows, "integrators": sorted(Integrator.registry)})
        return
    width = max(map(len, rows))
    for name, desc in rows.items():
        click.echo(f"{name:<{width}}  {desc}")
    click.echo("\nintegrators: " + ", ".join(sorted(Integrator.registry)))


def _kinds_help() -> str:
    """The plot kinds for ``flexwing plot --help`` (click keeps the \\b paragraphs as they are)."""
    from ..plot_kinds import KINDS, RUN_KINDS, SWEEP_KINDS

    width = max(map(len, KINDS))

    def block(title, kinds):
        return "\b\n" + title + "\n" + "\n".join(f"  {k:<{width}}  {v}" for k, v in kinds.items())

    return (block("Kinds for a run result (.nc, .zarr):", RUN_KINDS) + "\n\n"
            + block("Kinds for a sweep store (flexwing sweep --out):", SWEEP_KINDS))


@main.command(short_help="Plot a run result or a sweep store (--kind; see plot --help).",
              epilog=_kinds_help())
@click.argument("path", type=click.Path(exists=True))
@click.option("--kind", required=True, help="plot kind (listed below)")
@click.option("--var", "variable", metavar="NAME",
              help="resonance, map: the stored output to draw (default tip_peak_to_peak); "
                   "flexwing sweep --json lists them under extremes")
@click.option("--out", type=click.Path(dir_okay=False), help="image file (png, svg or pdf)")
@user_errors
def plot(path, kind, variable, out):
    """Plot a run result (.nc or .zarr) or a sweep store."""
    from ..plot_kinds import KINDS, SWEEP_KINDS

    if kind not in KINDS:
        raise ConfigError(f"--kind {kind!r} is not known; allowed: {', '.join(sorted(KINDS))}")
    if variable is not None and kind not in ("resonance", "map"):
        raise ConfigError(f"--var {variable}: only with --kind resonance or map (not {kind})")
    from ..io import is_sweep
    from ..plots import PLOT_KINDS, open_any

    if out:
        from ..destinations import check_writable

        check_writable(out, "--out")
    ds = open_any(path)
    if is_sweep(ds) != (kind in SWEEP_KINDS):
        what, kinds = (("a sweep store", SWEEP_KINDS) if is_sweep(ds) else
                       ("a run result", sorted(set(KINDS) - set(SWEEP_KINDS))))
        raise ConfigError(f"--kind {kind}: {path} is {what}; its kinds: {', '.join(kinds)}")
    options = {} if variable is None else {"variable": variable}
    written = PLOT_KINDS[kind](ds, out, **options)
    click.echo(f"wrote {written}")


def _register_optional() -> None:
    """Commands that live in their own modules (reproduce, animate, sweep, identify)."""
    from . import identify, reproduce, statics, sweep  # noqa: F401


_register_optional()
