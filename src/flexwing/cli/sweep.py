"""``flexwing sweep``: a parameter sweep on all cores or on a dask cluster, resumable."""

from __future__ import annotations

import signal
import sys

import click

from ..config import ConfigError
from . import echo_json, main, user_errors


class SweepProgress:
    """A rich bar on stderr: points done of total, ok / failed / remaining, elapsed and ETA."""

    def __init__(self, enabled: bool = True):
        self.enabled = enabled
        self.bar = None
        self.task = None

    def start(self, summary, label: str) -> None:
        if not self.enabled:
            return
        from rich.console import Console
        from rich.progress import (BarColumn, MofNCompleteColumn, Progress, TextColumn,
                                   TimeElapsedColumn, TimeRemainingColumn)

        self.bar = Progress(
            TextColumn("{task.description}"),
            BarColumn(),
            MofNCompleteColumn(),
            TextColumn("[green]ok {task.fields[ok]}[/] [red]failed {task.fields[failed]}[/] "
                       "remaining {task.fields[remaining]}"),
            TimeElapsedColumn(),
            TextColumn("ETA"),
            TimeRemainingColumn(),
            console=Console(stderr=True),
            transient=False,
        )
        self.bar.start()
        self.task = self.bar.add_task(label, total=summary.total, completed=summary.skipped,
                                      **self._fields(summary))

    @staticmethod
    def _fields(s) -> dict:
        return {"ok": s.ok, "failed": s.failed, "remaining": s.remaining}

    def update(self, summary) -> None:
        if self.bar is not None:
            self.bar.update(self.task, completed=summary.skipped + summary.computed,
                            **self._fields(summary))

    def echo(self, text: str) -> None:
        if self.bar is not None:
            self.bar.console.print(text, markup=False, highlight=False)
        else:
            click.echo(text, err=True)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.stop()
            self.bar = None


def _point_label(sweep, index) -> str:
    from ..sweep_extremes import point_label

    return point_label(dict(zip(sweep.dims, (a.values[i] for a, i in zip(sweep.axes, index)))))


def _store_complete() -> None:
    """The store holds every result: Ctrl-C or a kill from here on has nothing left to stop,
    so the summary is printed and the exit status is the sweep's (0 when all points ran)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)


def _check_store_path(out: str) -> None:
    """A sweep store is a Zarr directory: ``--out`` ends in ``.zarr`` (or has no suffix), and
    it can be written (:func:`~flexwing.destinations.check_store`)."""
    from pathlib import Path

    from ..destinations import check_store

    suffix = Path(out).suffix
    if suffix.lower() not in ("", ".zarr"):
        raise ConfigError(f"--out {out!r}: a sweep store is a Zarr directory, not a {suffix} "
                          "file; name it NAME.zarr (or without a suffix)")
    check_store(out, "--out")


@main.command(short_help="Sweep a model over a grid of config values (resumable).")
@click.argument("model")
@click.option("--vary", "varies", multiple=True, metavar="KEY=SPEC",
              help="a varied config key: start:stop:count or a comma list (repeatable), e.g. "
                   "flapping.frequency_ratio=0.1:2.0:40, flapping.amplitude_deg=5,15,25")
@click.option("--set", "sets", multiple=True, metavar="KEY=VALUE",
              help="a fixed config override for every point (repeatable)")
@click.option("--t-end", type=float,
              help="end time of every point [s]; default: ramp + 5 cycles of each point's "
                   "frequency (RF: stop + 2 s)")
@click.option("--steady-state", "steady_state", is_flag=True,
              help="run each point (HF or SHF) cycle by cycle after the ramp until its tip "
                   "amplitude is steady; adds steady_tip_amplitude, settling_time, "
                   "steady_cycles and steady")
@click.option("--steady-tolerance", type=float, metavar="TOL",
              help="with --steady-state: relative transient left and amplitude spread "
                   "[default: 1e-3]")
@click.option("--steady-cycles", type=int, metavar="N",
              help="with --steady-state: consecutive settled cycles [default: 5]")
@click.option("--max-cycles", type=int, metavar="N",
              help="with --steady-state: most cycles after the ramp; a point not settled by "
                   "then is flagged steady = false [default: 1000]")
@click.option("--workers", type=int, help="local worker processes [default: all cores; 1 runs "
                                          "in this process]")
@click.option("--scheduler", metavar="ADDRESS",
              help="run on an existing dask.distributed cluster, e.g. tcp://HOST:8786")
@click.option("--out", required=True, type=click.Path(), help="the sweep store (a Zarr directory)")
@click.option("--retry-failed", is_flag=True, help="recompute the points recorded as failed")
@click.option("--progress/--no-progress", default=True, show_default=True,
              help="progress bar on stderr")
@click.option("--json", "as_json", is_flag=True, help="print one JSON summary on stdout")
@user_errors
def sweep(model, varies, sets, t_end, steady_state, steady_tolerance, steady_cycles, max_cycles,
          workers, scheduler, out, retry_failed, progress, as_json):
    """Sweep MODEL (a preset or a TOML file) over a grid of config values.

    Every point is one run; the store at --out gets, per point, the tip's peak-to-peak
    amplitude and maximum height after the ramp (flexible and rigid wing), peak |joint
    torque|, mean joint power, actuator work per cycle, peak energy, the phase lag of T behind
    A and the status (ok, or failed with the message). Points are written as they finish:
    running the same command again computes only the missing points. With --steady-state,
    each point runs until its transient has decayed, and the numbers are those of its
    steady cycles (damped resonance curves).
    """
    from ..sweep import Sweep, SteadyState, run_sweep

    if not varies:
        raise ConfigError("give at least one --vary KEY=SPEC, e.g. "
                          "--vary flapping.frequency_ratio=0.1:2.0:40")
    if scheduler and workers is not None:
        raise ConfigError("--workers is for the local pool; with --scheduler the cluster's "
                          "workers run the points (start them with `dask worker`)")
    if workers is not None and workers < 1:
        raise ConfigError(f"--workers = {workers}: must be an integer >= 1")
    steady = None
    tuning = {"--steady-tolerance": steady_tolerance, "--steady-cycles": steady_cycles,
              "--max-cycles": max_cycles}
    if steady_state:
        given = {"tolerance": steady_tolerance, "cycles": steady_cycles,
                 "max_cycles": max_cycles}
        steady = SteadyState(**{k: v for k, v in given.items() if v is not None})
    elif any(v is not None for v in tuning.values()):
        name = next(k for k, v in tuning.items() if v is not None)
        raise ConfigError(f"{name} = {tuning[name]}: only with --steady-state")
    _check_store_path(out)
    sw = Sweep(model, list(varies), sets=tuple(sets), t_end=t_end, steady=steady)
    bar = SweepProgress(enabled=progress and not as_json)
    state = {}
    shape = " x ".join(f"{d} {n}" for d, n in zip(sw.dims, sw.shape))

    def on_start(summary):
        state["summary"] = summary
        todo = summary.total - summary.skipped
        click.echo(f"sweep {sw.model}: {summary.total} points ({shape}); "
                   + (f"{summary.skipped} already done, " if summary.skipped else "")
                   + (f"{todo} to compute on {summary.executor}" if todo else "nothing to compute")
                   + (f", each to its steady state (tolerance {steady.tolerance:g}, at most "
                      f"{steady.max_cycles} cycles)" if steady is not None and todo else "")
                   + f"; store {summary.path}", err=True)
        for note in summary.notes:
            click.echo(f"flexwing: note: {note}", err=True)
        if todo:
            bar.start(summary, "sweep")

    def on_result(index, result, summary):
        bar.update(summary)
        if result["status"] != "ok":
            bar.echo(f"failed: {_point_label(sw, index)}: {result['message']}")

    def terminate(signum, frame):
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGTERM, terminate)  # kill PID: stop as cleanly as Ctrl-C
    complete = False
    try:
        summary = run_sweep(sw, out, workers=workers, scheduler=scheduler,
                            retry_failed=retry_failed, on_start=on_start, on_result=on_result)
        _store_complete()
        complete = True
    except KeyboardInterrupt:
        bar.close()
        s = state.get("summary")
        if s is not None:
            done = s.skipped + s.computed
            click.echo(f"flexwing: interrupted: {done} of {s.total} points are saved in {s.path};"
                       " run the same command again to compute the other "
                       f"{s.total - done}", err=True)
        else:
            click.echo("flexwing: interrupted", err=True)
        sys.exit(130)
    finally:
        if not complete:
            signal.signal(signal.SIGTERM, previous)
        bar.close()
    from ..sweep import open_sweep
    from ..sweep_extremes import extremes, extremes_table

    table = extremes(open_sweep(summary.path))
    if as_json:
        echo_json({**summary.as_dict(), "extremes": table})
    else:
        click.echo(f"{summary.total} points: {summary.ok} ok, {summary.failed} failed"
                   f" ({summary.computed} computed, {summary.skipped} already done) in "
                   f"{summary.wall_seconds:.1f} s; written to {summary.path}")
        if summary.ok:
            click.echo("\n".join(extremes_table(table)))
    if summary.errors:
        for err in summary.errors[:5]:
            click.echo(f"flexwing: could not run {err}", err=True)
        more = len(summary.errors) - 5
        click.echo(("flexwing: error: " + (f"(and {more} more) " if more > 0 else "")
                    + f"{len(summary.errors)} points could not be run and stay pending; run the "
                    "same command again to compute them"), err=True)
        sys.exit(1)

