"""``flexwing identify``: frequency and damping ratio of a free decay (a result or a CSV)."""

from __future__ import annotations

import click

from . import echo_json, main, user_errors


@main.command(short_help="Frequency and damping ratio of a free decay.")
@click.argument("path", metavar="RESULT.nc|SIGNAL.csv",
                type=click.Path(exists=True))
@click.option("--point", default=None, metavar="LABEL",
              help="point of a flexwing result whose y is identified: A, Q1..Q4 or T "
              "[default: T]; not used for a two-column CSV")
@click.option("--from", "t_from", type=float, metavar="T0",
              help="first time [s]; default for a result: the flapping stop (attribute "
              "flapping_stops), else the start of the record")
@click.option("--to", "t_to", type=float, metavar="T1", help="last time [s] (default: the end)")
@click.option("--json", "as_json", is_flag=True, help="print one JSON object on stdout")
@user_errors
def identify(path, point, t_from, t_to, as_json):
    """Frequency and damping ratio of the free decay in RESULT.nc or SIGNAL.csv.

    RESULT is a flexwing run result (.nc, .zarr, or its .csv export, whose column y_POINT is
    read). A CSV signal holds a header line and two columns, time [s] and displacement (comma,
    semicolon or whitespace separated; lines starting with # are comments). Method:
    logarithmic decrement over the peaks, refined by a least-squares fit of
    A exp(-zeta w_n t) cos(w_d t + phi) + c; the uncertainty is one standard error of that fit.
    """
    from ..identify import IdentificationError, identify_free_decay, load_signal

    signal = load_signal(path, point="T" if point is None else point, t_from=t_from, t_to=t_to)
    notes = list(signal.notes)
    if signal.point is None and point is not None:
        notes.append(f"--point {point} is not used for a two-column CSV (its second column is "
                     "the signal)")
    try:
        result = identify_free_decay(signal.t, signal.x)
    except IdentificationError as exc:  # one message, with what was assumed about the window
        raise IdentificationError("; ".join([str(exc), *notes])) from None
    for message in notes:
        click.echo(f"flexwing: note: {message}", err=True)
    for message in result.warnings:
        click.echo(f"flexwing: warning: {message}", err=True)
    out = result.to_dict()
    out.update(point=signal.point, signal=signal.label, source=signal.source,
               t_from_default=signal.t_from_default)
    if as_json:
        echo_json(out)
        return
    what = f"point {signal.point}" if signal.point else signal.label
    rows = [
        ("damped frequency", f"{result.frequency_hz:.6g} Hz",
         f"± {result.frequency_uncertainty_hz:.2g} Hz"),
        ("undamped frequency", f"{result.undamped_frequency_hz:.6g} Hz", ""),
        ("damping ratio", f"{result.damping_ratio:.4g}",
         f"± {result.damping_ratio_uncertainty:.2g} (1 standard error)"),
        ("log decrement (peaks)", f"{result.log_decrement:.4g}",
         f"zeta {result.decrement_damping_ratio:.4g}, {result.peaks} extrema"),
        ("cycles", f"{result.cycles}",
         f"t = {result.t_from:.6g} .. {result.t_to:.6g} s, {result.samples} samples"),
        ("amplitude, offset", f"{result.amplitude:.4g}", f"about {result.offset:.4g}"),
    ]
    click.echo(f"free decay of {what} in {signal.path}")
    width = max(len(r[0]) for r in rows)
    vwidth = max(len(r[1]) for r in rows)
    for name, value, extra in rows:
        click.echo(f"  {name:<{width}}  {value:>{vwidth}}  {extra}".rstrip())
