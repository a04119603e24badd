"""The text that ``flexwing run`` and ``modes`` print without ``--json``: a line per answer."""

from __future__ import annotations

import math


def _number(value, fmt: str, unit: str) -> str:
    """``value`` formatted, or ``undefined`` (a NaN metric: see the README)."""
    return f"{value:{fmt}} {unit}".rstrip() if math.isfinite(value) else "undefined"


def _wing(config) -> str:
    masses = len(config.point_masses)
    return ("this wing" + (f" with its {masses} point mass{'es' if masses > 1 else ''}"
                           if masses else "") + f", n_e = {config.mesh.elements}")


def frequency_line(summary: dict, config) -> str:
    """f_F in Hz and where it came from: ``frequency_ratio`` x f_1 of this wing (its point
    masses included), ``frequency_hz``, or CRF's default start at f_1 with phase tracking."""
    fp = config.flapping
    name, f1, ff = summary["model"], summary["f1_hz"], summary["flapping_frequency_hz"]
    ratio = getattr(fp, "frequency_ratio", None)
    modal = f"f1 = {f1:.4f} Hz ({_wing(config)})"
    if fp.strategy == "CRF":
        start = config.flapping_frequency(f1)
        if ratio is None and fp.frequency_hz is None:
            origin = ("= f1, CRF's default without flapping.frequency_ratio or frequency_hz; "
                      f"frequency tracking {config.servo().frequency_tracking}")
        else:
            origin = (f"= {ratio:g} x f1" if ratio is not None else "flapping.frequency_hz"
                      ) + f"; frequency tracking {config.servo().frequency_tracking}"
        return (f"{name}: f_F = {ff:.4f} Hz in the last cycle, started at {start:.4f} Hz "
                f"({origin}); {modal}")
    if ratio is not None:
        return f"{name}: f_F = {ff:.4f} Hz = {ratio:g} x f1, {modal}"
    return f"{name}: f_F = {ff:.4f} Hz, {modal}"


def air_line(summary: dict) -> str | None:
    """The air's means over the last full cycles, or None for a run without air."""
    if "mean_lift" not in summary:
        return None
    return (f"  air: mean lift {_number(summary['mean_lift'], '.4g', 'N')}, mean thrust "
            f"{_number(summary['mean_thrust'], '.4g', 'N')}, mean positive actuator power "
            f"{_number(summary['mean_actuator_power'], '.4g', 'W')}, propulsive efficiency "
            f"{_number(summary['propulsive_efficiency'], '.4g', '')}")


def damping_line(summary: dict, config) -> str | None:
    """The energy the damping dissipated over the run, or None without damping."""
    if config.damping.model == "none":
        return None
    return (f"  damping {config.damping.model}: dissipated energy "
            f"{_number(summary['energy_dissipated'], '.4g', 'J')}")


def axial_lines(modes, bar, count: int = 2) -> list[str]:
    """The lowest axial (x, x') modes against the clamped bar's ``bar`` (Hz); a mode whose
    kinetic energy is mostly in the slopes' axial components x' (the paper's elastic model:
    :mod:`flexwing.modal`) is starred and explained: it is not one of the bar's."""
    freqs, shares = modes.axial(count), modes.axial_slope_shares(count)
    if not freqs.size:
        return []
    starred = shares > 0.5
    listed = ", ".join(f"{f:.1f} Hz" + ("*" if s else "") for f, s in zip(freqs, starred))
    lines = [f"axial: {listed} (a clamped bar: {', '.join(f'{f:.0f}' for f in bar)} Hz)"]
    if starred.any():
        import textwrap

        pct = ", ".join(f"{100 * s:.0f} %" for s in shares[starred])
        one = starred.sum() == 1
        note = (f"* not {'an axial mode' if one else 'axial modes'} of the bar: {pct} of "
                f"{'its' if one else 'their'} kinetic energy is in the slopes' axial components "
                "x', to which Eq. 13's chord strain gives no axial (EA) stiffness "
                "(simulation.elastic = exact, or more elements, gives the bar's modes)")
        lines.extend(textwrap.wrap(note, 92, initial_indent="  ", subsequent_indent="    "))
    return lines
