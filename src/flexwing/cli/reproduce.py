"""``flexwing reproduce`` (the paper's figures, numbers and a report) and ``flexwing animate``."""

from __future__ import annotations

import shlex
from pathlib import Path

import click

from . import main, user_errors


@main.command(short_help="Reproduce the paper's Figs. 3-6 and write report.html.")
@click.option("--out", "out", default="reproduction", show_default=True,
              type=click.Path(file_okay=False), help="output folder")
@click.option("--models", default="0,1,2,R,3", show_default=True,
              help="comma-separated models of Table 2")
@click.option("--variant", type=click.Choice(["published", "printed", "both"]), default="both",
              show_default=True, help="stiffness: published (I = 8.0e-10, reproduces the paper), "
              "printed (Table 1, I = 5.12e-10) or both")
@click.option("--vector", type=click.Choice(["svg", "pdf", "none"]), default="svg",
              show_default=True, help="vector format written next to each PNG")
@click.option("--no-runs", is_flag=True, help="do not keep the runs' NetCDF files (OUT/runs/)")
@click.option("--t-end", type=float, help="override every run's end time [s] (quick checks only: "
              "the numbers are then not the paper's)")
@click.option("--set", "sets", multiple=True, metavar="KEY=VALUE",
              help="override a config key in every run (quick checks only)")
@click.option("-q", "--quiet", is_flag=True, help="print only the final line")
@click.option("--docs", type=click.Path(file_okay=False),
              help="also write DIR/reproduction.md, DIR/findings.md and the figures of the first "
              "variant to DIR/figures")
@user_errors
def reproduce(out, models, variant, vector, no_runs, t_end, sets, quiet, docs):
    """Reproduce the paper's Figs. 3-6 and headline numbers; write OUT/report.html."""
    from ..destinations import check_folder
    from ..reproduce import reproduce as run_pipeline

    check_folder(out, "--out")
    if docs:
        check_folder(docs, "--docs")
    overrides = list(sets) + ([f"simulation.t_end={t_end!r}"] if t_end is not None else [])
    command = _command_line(click.get_current_context())
    log = (lambda s: None) if quiet else click.echo
    summary = run_pipeline(out=out, models=models, variant=variant, vector=vector,
                           save_runs=not no_runs, overrides=overrides, command=command, log=log,
                           docs=docs)
    if quiet:
        click.echo(f"wrote {Path(out) / 'report.html'} in {summary['total_seconds']:.1f} s")


def _command_line(ctx: click.Context) -> str:
    """The command as given: ``flexwing reproduce`` and the options set on the command line."""
    from click.core import ParameterSource

    parts = ["flexwing", "reproduce"]
    for param in ctx.command.params:
        if ctx.get_parameter_source(param.name) is not ParameterSource.COMMANDLINE:
            continue
        opt = max(param.opts, key=len)
        value = ctx.params[param.name]
        if getattr(param, "is_flag", False):
            parts.append(opt)
        else:
            for v in (value if getattr(param, "multiple", False) else [value]):
                parts += [opt, shlex.quote(str(v))]
    return " ".join(parts)


@main.command(short_help="Animate a result: the deflected wing against the rigid one.")
@click.argument("path", type=click.Path(exists=True, dir_okay=False))
@click.option("--out", type=click.Path(dir_okay=False),
              help="wing.gif or wing.mp4 (mp4 needs ffmpeg); default MODEL.mp4 if ffmpeg is "
              "installed, else MODEL.gif")
@click.option("--fps", type=int, default=25, show_default=True, help="frames per second")
@click.option("--speed", type=float, default=0.5, show_default=True,
              help="simulated seconds per second of animation")
@click.option("--start", type=float, help="first time [s] (default: the start of the run)")
@click.option("--end", type=float, help="last time [s] (default: the end of the run)")
@click.option("--max-frames", type=int, default=400, show_default=True,
              help="cap on the number of frames (the time step between frames grows)")
@user_errors
def animate(path, out, fps, speed, start, end, max_frames):
    """Animate a result file: the deflected wing against the rigid wing over time."""
    from ..animate import animate as make
    from ..results import load

    if out:
        from ..destinations import check_writable

        check_writable(out, "--out")
    ds = load(path)
    written = make(ds, out, fps=fps, speed=speed, start=start, end=end, max_frames=max_frames)
    click.echo(f"wrote {written}")
