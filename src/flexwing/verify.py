"""Is a run converged? Rerun it with an independent integrator and compare (``--verify``).

:func:`verify` reruns the configuration with another integrator at a tighter tolerance and
compares the tip T of the two runs sample by sample:

* a run by an implicit integrator (radau5, the default; sdirk4) or a fixed-step one is rerun
  with the explicit ``rk65`` (Prince-Dormand 6(5)) at ``rtol = min(1e-8, rtol / 100)``,
  ``atol = min(1e-10, atol / 100)``: explicit steps resolve every mode of the mesh, where the
  L-stable implicit methods damp the stiff ones -- the damping that keeps Model R with the
  paper's force bounded after t ~ 1.42 s although the converged solution diverges at
  1.58 s. (radau5 at rtol / 100 does not reveal it: it stays bounded too.)
* a run by ``rk65`` is rerun with ``dopri5``, one by ``dopri5`` with ``rk65``, at the same
  tightened tolerances.

The result is *verified* when the largest distance between the two tips,
``max_t |r_T(t) - r_T,ref(t)|``, is within :data:`RELATIVE_THRESHOLD` (1e-3) of the tip's
largest excursion from its start in the run (Model 1: 0.8 mm; the default radau5 is within
1.1e-5 m of the reference on Model 1, 6.4e-5 m on Model R up to the stop). If the
verification run diverges where the run did not, the result is not verified and the message
says so plainly: the bounded result is an artefact of the integrator; the tips are then
compared up to just before the divergence (a second, shorter verification run).

The explicit rerun costs what the stiffness of the axial modes imposes (steps of ~1e-5 s):
about 1.2 s of wall time per simulated second for n_e = 5 with the paper's force, ~5 s
with the exact one, growing with the mesh.
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass

import numpy as np
import xarray as xr

from .config import Config, validate
from .integrators import SimulationError
from .integrators._common import NONFINITE, STATUS_TEXT, STRAIN_LIMIT

#: The tips agree when they differ by at most this fraction of the tip's largest excursion.
RELATIVE_THRESHOLD = 1e-3
#: Tightest tolerances the verification asks for.
FLOOR_RTOL, FLOOR_ATOL = 1e-13, 1e-15
_DIVERGED = {STATUS_TEXT[STRAIN_LIMIT], STATUS_TEXT[NONFINITE]}


@dataclass(frozen=True)
class Verification:
    """The outcome of :func:`verify` (``summary()`` gives the ``verify_*`` JSON keys)."""

    verified: bool
    integrator: str
    rtol: float
    atol: float
    tip_difference_m: float      # max over the compared samples (nan if none compared)
    threshold_m: float
    time_of_difference_s: float  # where the difference is largest
    compared_until_s: float
    diverged_at_s: float | None  # the verification run diverged there (the run did not)
    message: str
    wall_seconds: float

    def summary(self) -> dict:
        d = asdict(self)
        out = {"verified": d.pop("verified")}
        out.update({f"verify_{k}": _json(v) for k, v in d.items()})
        return out


def _json(v):
    return None if isinstance(v, float) and not math.isfinite(v) else v


def settings(config: Config) -> tuple[str, float, float]:
    """``(integrator, rtol, atol)`` of the verification run of ``config``."""
    main = config.simulation.integrator
    described = config.integrator().describe()
    rtol = described.get("rtol")
    atol = described.get("atol")
    name = {"rk65": "dopri5", "dopri5": "rk65"}.get(main, "rk65")
    v_rtol = max(FLOOR_RTOL, min(1e-8, rtol / 100)) if rtol else 1e-8
    v_atol = max(FLOOR_ATOL, min(1e-10, atol / 100)) if atol else 1e-10
    return name, v_rtol, v_atol


def _rerun(config: Config, name: str, rtol: float, atol: float, t_end: float) -> xr.Dataset:
    from .simulation import simulate

    data = config.model_dump(exclude_none=True)
    sim = data["simulation"]
    for key in ("dt", "max_steps"):
        sim.pop(key, None)
    sim.update(integrator=name, rtol=rtol, atol=atol, t_end=t_end)
    return simulate(validate(data, "verification"))


def _tip(ds: xr.Dataset) -> np.ndarray:
    return np.stack([ds.x.sel(point="T").values, ds.y.sel(point="T").values], axis=1)


def verify(config: Config, ds: xr.Dataset) -> Verification:
    """Verify the run ``ds`` of ``config`` (see the module docstring)."""
    start = time.perf_counter()
    name, rtol, atol = settings(config)
    t_end = float(ds.attrs["t_end"])
    tip = _tip(ds)
    excursion = float(np.max(np.hypot(*(tip - tip[0]).T)))
    threshold = max(RELATIVE_THRESHOLD * excursion, 1e-12)
    label = f"{name} at rtol {rtol:g}"
    diverged_at = None
    try:
        ref = _rerun(config, name, rtol, atol, t_end)
    except SimulationError as exc:
        if exc.reason not in _DIVERGED:
            return Verification(False, name, rtol, atol, math.nan, threshold, math.nan, 0.0,
                                None, f"not verified: the verification run ({label}) could not "
                                f"be completed: {exc}", time.perf_counter() - start)
        diverged_at = float(exc.time)
        dt = config.simulation.output_interval
        until = math.floor(diverged_at / dt - 2.0) * dt  # two samples before the divergence
        ref = None
        if until >= dt:
            try:
                ref = _rerun(config, name, rtol, atol, until)
            except SimulationError:
                ref = None
    if ref is not None:
        t_ref, t = ref.time.values, ds.time.values
        mine = tip if np.array_equal(t, t_ref) else np.stack(
            [np.interp(t_ref, t, tip[:, 0]), np.interp(t_ref, t, tip[:, 1])], axis=1)
        diff = np.hypot(*(mine - _tip(ref)).T)
        k = int(np.nanargmax(diff))
        largest, at, compared = float(diff[k]), float(t_ref[k]), float(t_ref[-1])
        above = np.flatnonzero(diff > threshold)
        first = float(t_ref[above[0]]) if above.size else math.nan
    else:
        largest = at = first = math.nan
        compared = 0.0
    wall = time.perf_counter() - start
    if diverged_at is not None:
        since = (f"; the tips differ by more than {threshold:.2g} m from t = {first:.4g} s"
                 if math.isfinite(first) else "")
        upto = (f", up to {largest:.3g} m by t = {compared:.4g} s" if math.isfinite(largest)
                else "")
        message = (f"NOT verified: the verification run ({label}) diverged at t = "
                   f"{diverged_at:.4g} s while this run did not: the converged solution of these "
                   "equations diverges there, and this run's bounded result is an artefact of "
                   f"its integrator (numerical damping){since}{upto}")
        return Verification(False, name, rtol, atol, largest, threshold, at, compared,
                            diverged_at, message, wall)
    ok = largest <= threshold
    if ok:
        message = (f"verified: the tip agrees with {label} to {largest:.2g} m (within "
                   f"{threshold:.2g} m, 1e-3 of its largest excursion) up to t = {compared:g} s")
    else:
        message = (f"NOT verified: the tip differs from {label} by up to {largest:.3g} m at t = "
                   f"{at:.4g} s (more than {threshold:.2g} m, 1e-3 of its largest excursion, "
                   f"from t = {first:.4g} s): the result is not converged; tighten "
                   "simulation.rtol or use another integrator")
    return Verification(ok, name, rtol, atol, largest, threshold, at, compared, None, message,
                        wall)
