"""The kinds of ``flexwing plot --kind`` and what each draws, for ``--help`` without loading
matplotlib; :func:`flexwing.plots.plot_kind` registers only the kinds named here."""

from __future__ import annotations

#: Kinds that draw a run result (.nc or .zarr): name -> what the figure shows.
RUN_KINDS = {
    "timeseries": "height and vertical velocity of A, Q1..Q4, T against time",
    "phase": "phase portrait after the ramp, rigid orbits, Poincare points",
    "xy": "paths of the points, the wing at its highest and lowest tip",
    "energy": "mechanical energy (kinetic + strain) against time",
    "aero": "lift and thrust over the last cycle, spanwise load ([aero])",
}

#: Kinds that draw a sweep store: name -> what the figure shows.
SWEEP_KINDS = {
    "resonance": "an output (--var) against the frequency, a curve per other key",
    "map": "an output (--var) over a two-key sweep, as a heat map",
    "steady": "steady tip amplitude (--steady-state) and the linear response",
}

#: Every kind: name -> what the figure shows.
KINDS = {**RUN_KINDS, **SWEEP_KINDS}
