#!/usr/bin/env python
"""Regression of the results between two source trees (the refactors' check).

    PYTHONPATH=OLD/src python benchmarks/regression.py store before.npz [--rtol 1e-9] [--only G..]
    python benchmarks/regression.py store after.npz [--rtol 1e-9] [--only G..]
    python benchmarks/regression.py compare before.npz after.npz

``store`` runs every preset in both formulations and both elastic models (Model 0 to 1 s),
Model 1 for 0.3 s with every integrator in both formulations (rk6 and rk4 at dt 1e-5), and
the designs of :data:`DESIGNS` on Model 1 (2 s: gravity, point masses, taper, a massive inner
wing, a static start, both damping models, the air with DeLaurier's switch, attached and
blended, controlled resonant flapping) and the steady-state runs of :data:`STEADY`, and saves
the tip x, y, the joint torque and the energy of each, with the run's scalar outputs (``flexwing run --json``); and the scalar
outputs of ``flexwing statics`` and ``flexwing modes`` for the designs where they apply.
``--rtol`` sets ``simulation.rtol`` of the adaptive runs (``atol = rtol / 100``), e.g. 1e-9
for a comparison that the integrator's error does not blur. ``compare`` prints the largest
differences (tip in m, torque and energy relative to their peaks, scalars relative) and the
worst of each kind. ``--only`` stores some of the groups (:data:`GROUPS`).
"""

from __future__ import annotations

import contextlib
import io
import json

import numpy as np

_AIR = ["aero.model=strip", "aero.forward_speed=8"]
_RAYLEIGH = ["damping.model=rayleigh", "damping.ratio=0.02"]
#: Model 1 designs (overrides), each run for 2 s in the Lagrange form.
DESIGNS = {
    "gravity": ["gravity.acceleration=9.81"],
    "point_masses": ["point_masses=[{position=1.0, mass=0.02}, {position=0.5, mass=0.01, "
                     "rotary_inertia=1e-5}]"],
    "taper": ["section.area_tip=4.8e-5", "section.inertia_tip=2e-10"],
    "inner_wing": ["wing.inner_mass=0.05", "wing.inner_inertia=0.002"],
    "static_start": ["gravity.acceleration=9.81", "simulation.initial_state=static"],
    "rayleigh": _RAYLEIGH,
    "rayleigh_two_ratios": ["damping.model=rayleigh", "damping.ratios=[0.02, 0.02]"],
    "viscoelastic": ["damping.model=viscoelastic", "damping.ratio=0.02",
                     "simulation.elastic=exact"],
    "air_switch": _AIR,
    "air_attached": _AIR + ["aero.stall_angle_deg=89"],
    "air_blend": _AIR + ["aero.stall_transition_deg=2"],
    "air_rayleigh_exact": _AIR + _RAYLEIGH + ["simulation.elastic=exact",
                                              "simulation.formulation=eliminated"],
    "crf": _RAYLEIGH + ["flapping.strategy=CRF", "flapping.frequency_ratio=1.0",
                        "flapping.target_tip_amplitude=0.3", "flapping.cycles=6"],
}
#: Steady-state runs (``flexwing sweep --steady-state``) of Model 1 designs (overrides).
STEADY = {
    "hf_rayleigh": _RAYLEIGH + ["flapping.strategy=HF", "flapping.frequency_ratio=0.8"],
    "shf_air": _AIR + ["flapping.frequency_ratio=0.5"],
}
#: Designs whose statics (gravity, a tip force) and modes are compared too.
STATIC_DESIGNS = ("gravity", "point_masses", "taper", "air_switch", "rayleigh")


def _cli_json(args: list[str]) -> dict:
    """``flexwing ARGS --json`` in this process."""
    from flexwing.cli import main

    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        main(args + ["--json"], standalone_mode=False)
    return json.loads(out.getvalue())


def _scalars(summary: dict) -> np.ndarray:
    """The numbers of a JSON summary, in key order (lists flattened; not numbers dropped)."""
    vals = []
    for key in sorted(summary):
        if key in ("wall_seconds", "steps") or key.startswith("verify"):
            continue
        v = summary[key]
        for x in (v if isinstance(v, list) else [v]):
            if isinstance(x, (int, float)) and not isinstance(x, bool):
                vals.append(float(x))
    return np.array(vals)


def _tolerance(rtol):
    return [] if rtol is None else [f"simulation.rtol={rtol}", f"simulation.atol={rtol / 100}"]


def _presets(fw, tight):
    """Every preset in both formulations and both elastic models."""
    for p in fw.preset_names():
        for form in ("lagrange", "eliminated"):
            for el in ("paper", "exact"):
                ov = [f"simulation.formulation={form}", f"simulation.elastic={el}"] + tight
                if p.startswith("model-0"):
                    ov.append("simulation.t_end=1.0")
                try:
                    ds = fw.simulate(p, overrides=ov)
                except fw.SimulationError as exc:
                    print(p, form, el, "failed:", exc)
                    continue
                yield f"{p}__{form}__{el}", _series(ds)


def _integrators(fw, tight):
    """Model 1 for 0.3 s with every integrator in both formulations (default tolerances)."""
    for integ in ("rk6", "rk4", "dopri5", "rk65", "sdirk4", "radau5"):
        for form in ("lagrange", "eliminated"):
            ov = [f"simulation.formulation={form}", f"simulation.integrator={integ}",
                  "simulation.t_end=0.3"]
            if integ in ("rk6", "rk4"):
                ov.append("simulation.dt=1e-5")
            yield f"integ__{integ}__{form}", _series(fw.simulate("model-1", overrides=ov))


def _designs(fw, tight):
    """The designs of :data:`DESIGNS` on Model 1 for 2 s: series and ``run --json`` scalars."""
    from flexwing.cli import run_summary
    from flexwing.results import as_dataset
    try:
        from flexwing.simulation import simulate_result
    except ImportError:  # older trees
        from flexwing.simulate import simulate_result

    for name, ov in DESIGNS.items():
        result = simulate_result(fw.load_config("model-1", ["simulation.t_end=2"] + ov + tight))
        yield f"design__{name}", _series(as_dataset(result))
        yield f"design__{name}__scalars", _scalars(run_summary(result))


def _statics(fw, tight):
    """``flexwing statics`` and ``flexwing modes`` of :data:`STATIC_DESIGNS`."""
    for name in STATIC_DESIGNS:
        sets = [a for o in DESIGNS[name] for a in ("--set", o)]
        yield f"statics__{name}", _scalars(_cli_json(
            ["statics", "model-1", "--tip-force", "0,-2", "--set", "gravity.acceleration=9.81"]
            + sets))
        yield f"modes__{name}", _scalars(_cli_json(["modes", "model-1"] + sets))


def _steady(fw, tight):
    """The steady-state runs of :data:`STEADY`: the steady window and the per-cycle
    amplitudes."""
    try:
        from flexwing.simulation import prepare
    except ImportError:  # older trees
        from flexwing.simulate import prepare
    from flexwing.steady import SteadyState, run_steady

    for name, ov in STEADY.items():
        try:
            point = run_steady(prepare(fw.load_config("model-1", ov + tight)),
                               SteadyState(tolerance=1e-3, cycles=3, max_cycles=12))
        except fw.SimulationError as exc:
            print("steady", name, "failed:", exc)
            continue
        yield f"steady__{name}", _series(point.window)
        yield f"steady__{name}__scalars", np.array(
            [point.steady_tip_amplitude, float(point.cycles), point.t_end, *point.amplitudes])


#: The groups of runs that ``store`` saves, by name (``--only``).
GROUPS = {"presets": _presets, "integrators": _integrators, "designs": _designs,
          "statics": _statics, "steady": _steady}


def store(path: str, rtol: float | None = None, only: list[str] | None = None) -> None:
    import flexwing as fw

    tight = _tolerance(rtol)
    res = {}
    for group in only or GROUPS:
        res.update(GROUPS[group](fw, tight))
    np.savez(path, **res)


def _series(ds) -> np.ndarray:
    return np.stack([ds.x.sel(point="T").values, ds.y.sel(point="T").values,
                     ds.joint_torque.values, ds.energy.values])


def compare(before: str, after: str) -> None:
    a, b = np.load(before), np.load(after)
    worst = {"tip": 0.0, "torque": 0.0, "energy": 0.0, "scalars": 0.0}
    for k in a.files:
        if k not in b.files or a[k].shape != b[k].shape:
            print(f"{k:45s} missing or of another shape")
            worst["scalars"] = np.inf
            continue
        x, y = a[k], b[k]
        if x.ndim == 1:  # scalar outputs
            rel = np.abs(x - y) / np.maximum(np.abs(x), 1e-12)
            d = float(rel.max()) if rel.size else 0.0
            worst["scalars"] = max(worst["scalars"], d)
            print(f"{k:45s} scalars (relative) {d:.1e}")
            continue
        dtip = np.abs(x[:2] - y[:2]).max()
        dtq = np.abs(x[2] - y[2]).max() / max(np.abs(x[2]).max(), 1e-300)
        de = np.abs(x[3] - y[3]).max() / max(np.abs(x[3]).max(), 1e-300)
        for key, val in (("tip", dtip), ("torque", dtq), ("energy", de)):
            worst[key] = max(worst[key], float(val))
        print(f"{k:45s} tip {dtip:.2e} m  torque {dtq:.1e}  energy {de:.1e}")
    print("worst: " + ", ".join(f"{k} {v:.2e}" for k, v in worst.items()))


if __name__ == "__main__":
    import argparse

    cli = argparse.ArgumentParser(description=__doc__.split("\n")[1],
                                  formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = cli.add_subparsers(dest="command", required=True)
    st = sub.add_parser("store", help="run the regression cases and save them")
    st.add_argument("path")
    st.add_argument("--rtol", type=float, help="simulation.rtol of the adaptive runs")
    st.add_argument("--only", nargs="+", choices=list(GROUPS), help="these groups only")
    cmp = sub.add_parser("compare", help="the largest differences of two stores")
    cmp.add_argument("before")
    cmp.add_argument("after")
    args = cli.parse_args()
    if args.command == "store":
        store(args.path, args.rtol, args.only)
    else:
        compare(args.before, args.after)
