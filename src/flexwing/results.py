"""Results as a labelled xarray Dataset (the file I/O is in :mod:`flexwing.io`).

:func:`build_result` computes them as numpy arrays (a :class:`Result`, no xarray needed);
:func:`build_dataset` and :meth:`Result.to_dataset` give the Dataset.

Dimensions ``time``, ``point`` (A, Q1..Q4, T) and ``coordinate``. Variables: positions and
velocities of the points (flexible and rigid wing), the flapping angle, energies (Eq. 11),
joint reaction (Lambda of Eq. 24), force and torque, joint power and actuator work, the
constraint residual |Phi| and the nodal coordinates. ``attrs`` carry the full configuration
as TOML text, the flexwing version and the integrator statistics.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numba import njit

from .ancf.banded import BAND
from .constraints import joint_loads
from .equations import LAGRANGE, System, acceleration
from .flapping import evaluate
from .aero.outputs import aero_outputs, strip_table, with_aero
from .forces.damping import dissipation_samples
from .forces.elastic import elastic_energy
from .wing import POINTS

if TYPE_CHECKING:
    import xarray as xr

#: Names re-exported from :mod:`flexwing.io` (an older import path), imported on first use.
_FROM_IO = ("ENGINE", "load", "save")


def __getattr__(name: str):
    if name in _FROM_IO:
        from . import io

        return getattr(io, name)
    raise AttributeError(f"module 'flexwing.results' has no attribute {name!r}")


@dataclass(frozen=True)
class Variable:
    """One variable (or coordinate) of a :class:`Result`: its dims, values and attrs;
    ``v[k]`` indexes the values."""

    dims: tuple[str, ...]
    values: np.ndarray
    attrs: dict

    def __getitem__(self, key):
        return self.values[key]

    def __len__(self) -> int:
        return len(self.values)

    def __array__(self, dtype=None, copy=None):
        return np.asarray(self.values, dtype=dtype)


def _variable(spec) -> Variable:
    dims, data, *attrs = spec
    return Variable((dims,) if isinstance(dims, str) else tuple(dims), np.asarray(data),
                    dict(attrs[0]) if attrs else {})


class Result:
    """A run's result as numpy arrays: the variables, coordinates and attrs of the Dataset
    that :meth:`to_dataset` builds, without importing xarray (a lean start).

    It reads as the Dataset does for plain lookups: ``r.attrs``, ``"y" in r``,
    ``r["y"].values``, ``r.time.values``, ``r.time[-1]`` (positional indexing only; no
    ``sel``). Built from the same ``name: (dims, data, attrs)`` mappings as ``xr.Dataset``.
    """

    def __init__(self, data_vars: dict, coords: dict | None = None, attrs: dict | None = None):
        self.variables = {k: _variable(v) for k, v in data_vars.items()}
        self.coords = {k: _variable(v) for k, v in (coords or {}).items()}
        self.attrs = dict(attrs or {})

    def __contains__(self, name) -> bool:
        return name in self.variables or name in self.coords

    @property
    def dims(self) -> dict[str, int]:
        """The size of each dimension (as ``Dataset.sizes``)."""
        sizes = {}
        for v in (*self.coords.values(), *self.variables.values()):
            sizes.update(zip(v.dims, v.values.shape))
        return sizes

    def __getitem__(self, name: str) -> Variable:
        if name in self.variables:
            return self.variables[name]
        if name in self.coords:
            return self.coords[name]
        raise KeyError(f"{name!r} is not a variable or coordinate of the result")

    def __getattr__(self, name: str) -> Variable:
        if name.startswith("_") or name in ("variables", "coords", "attrs"):
            raise AttributeError(name)
        try:
            return self[name]
        except KeyError as exc:
            raise AttributeError(str(exc)) from None

    def assign(self, **variables) -> Result:
        """A new result with these variables added (``name=(dims, data, attrs)``, as
        ``Dataset.assign``)."""
        out = Result({}, attrs=self.attrs)
        out.variables = {**self.variables, **{k: _variable(v) for k, v in variables.items()}}
        out.coords = dict(self.coords)
        return out

    def assign_coords(self, **coords) -> Result:
        """A new result with these coordinates added (as ``Dataset.assign_coords``)."""
        out = Result({}, attrs=self.attrs)
        out.variables = dict(self.variables)
        out.coords = {**self.coords, **{k: _variable(v) for k, v in coords.items()}}
        return out

    @classmethod
    def from_dataset(cls, ds: xr.Dataset) -> Result:
        """The arrays of a Dataset (the inverse of :meth:`to_dataset`)."""
        def spec(v):
            return v.dims, v.values, dict(v.attrs)

        return cls({k: spec(v) for k, v in ds.data_vars.items()},
                   coords={k: spec(v) for k, v in ds.coords.items()}, attrs=dict(ds.attrs))

    def to_dataset(self) -> xr.Dataset:
        """The labelled Dataset (imports xarray)."""
        import xarray as xr

        def spec(v: Variable):
            return v.dims, v.values, v.attrs

        return xr.Dataset({k: spec(v) for k, v in self.variables.items()},
                          coords={k: spec(v) for k, v in self.coords.items()},
                          attrs=dict(self.attrs))


def as_dataset(result: Result | xr.Dataset) -> xr.Dataset:
    """The Dataset of a :class:`Result` (a Dataset is returned as it is)."""
    return result.to_dataset() if isinstance(result, Result) else result


@njit(cache=True)
def _derived(t, es, eds, sd, theta, thd, thdd, ua, ub, vload, ke, lam, resid, accs):
    """Flapping angle and rates, energies, the multiplier, |Phi| and the full acceleration
    (into the rows of ``accs``, if it has as many) at every sample.

    One acceleration per sample; the rest is written out here on arrays (compiled calls that
    take the system record take a reference count per array of it).
    """
    n = es.shape[1]
    lagrange = sd.formulation == LAGRANGE
    off = 0 if lagrange else 4
    a = np.empty(n - off)
    acc = np.empty(n)
    w = sd.work
    f, d, b, scratch = w.f, w.d, w.b, w.scratch
    mass = sd.mass
    factors, starts = sd.joint.factors, sd.joint.starts
    el = sd.forces.elastic
    dead_load = sd.forces.load
    for k in range(t.shape[0]):
        e = es[k]
        ed = eds[k]
        theta[k], thd[k], thdd[k] = evaluate(t[k], factors, starts)
        # fills sd.work: the physical force f and node A's target d, b
        acceleration(t[k], e[off:], ed[off:], sd, a)
        if lagrange:
            for i in range(n):
                acc[i] = a[i]
        else:
            for i in range(4):
                acc[i] = b[i]
            for i in range(4, n):
                acc[i] = a[i - 4]
        if accs.shape[0] == t.shape[0]:
            for i in range(n):
                accs[k, i] = acc[i]
        ua[k], ub[k] = elastic_energy(e, el.model, el.length, el.gauss_x, el.gauss_w, el.ea,
                                      el.ei, el.ea_length, el.bending, scratch.fe, scratch.ke)
        s = 0.0  # 1/2 e_dot^T M e_dot, and the load's potential -load . e
        v = 0.0
        for i in range(n):
            row = 0.0
            for j in range(max(0, i - BAND), min(n, i + BAND + 1)):
                row += mass[i, BAND + j - i] * ed[j]
            s += ed[i] * row
            v -= dead_load[i] * e[i]
        ke[k] = 0.5 * s
        vload[k] = v
        # Lambda = f_A - (M e_ddot)_A  (A rows of Eq. 24)
        r2 = 0.0
        for i in range(4):
            row = 0.0
            for j in range(0, min(n, i + BAND + 1)):
                row += mass[i, BAND + j - i] * acc[j]
            lam[k, i] = f[i] - row
            r2 += (e[i] - d[i]) ** 2
        resid[k] = np.sqrt(r2)


def build_dataset(system: System, traj, *, attrs: dict | None = None) -> xr.Dataset:
    """Post-process a :class:`~flexwing.integrators.Trajectory` into the result Dataset
    (:func:`build_result`, then :meth:`Result.to_dataset`)."""
    return as_dataset(build_result(system, traj, attrs=attrs))


def build_result(system: System, traj, *, attrs: dict | None = None) -> Result:
    """Post-process a :class:`~flexwing.integrators.Trajectory` into the result's arrays, a
    :class:`Result` (with the aerodynamic outputs where the model has air).

    With a massive inner wing (``inner_mass``, ``inner_inertia``) the actuator torque adds
    ``I_O theta_ddot`` and the moment that holds the inner wing against gravity, and the
    energies add its kinetic and gravitational energy, so that the actuator work balances the
    change of the whole wing's mechanical energy. With damping, the actuator work balances the
    change of mechanical energy plus ``dissipated_energy``.
    """
    wing = system.wing
    e, ed = traj.e, traj.e_dot
    nt = traj.t.size
    theta, thd, thdd = np.empty(nt), np.empty(nt), np.empty(nt)
    ua, ub, vload, ke = np.empty(nt), np.empty(nt), np.empty(nt), np.empty(nt)
    lam = np.empty((nt, 4))
    resid = np.empty(nt)
    aero = system.aero.active
    # the loads' accelerations: the dense output's (traj.e_ddot), else the equations' at the
    # samples (a stiff wing magnifies the interpolation error of the state in those)
    accs = np.empty((nt if aero and traj.e_ddot is None else 0, e.shape[1]))
    _derived(traj.t, e, ed, system.data, theta, thd, thdd, ua, ub, vload, ke, lam, resid, accs)
    # the rigid inner wing: I_O theta_ddot, and gravity at its centre of mass r_c
    g = system.gravity.vector
    r_c = wing.inner_center * wing.inner_length
    cx, cy = r_c * np.cos(theta), r_c * np.sin(theta)
    inner_torque = wing.inner_inertia * thdd - wing.inner_mass * (cx * g[1] - cy * g[0])
    ke = ke + 0.5 * wing.inner_inertia * thd**2
    gravitational = vload - wing.inner_mass * (cx * g[0] + cy * g[1])
    pm = wing.point_matrix
    pos = e @ pm.T
    vel = ed @ pm.T
    labels = list(POINTS)
    fx, fy, moment, torque = joint_loads(theta, lam, wing.inner_length)
    # damping: its dissipation D >= 0, and the torque that holds the rigid flapping frame
    # against the reaction of frame-relative (Rayleigh) damping (0 for internal damping)
    dissipation, damping_torque = np.zeros(nt), np.zeros(nt)
    dissipation_samples(traj.t, e, ed, system.data.forces, dissipation, damping_torque)
    torque = torque + inner_torque + damping_torque
    if aero:
        strips = strip_table(system)
        air = aero_outputs(system, strips, traj.t, e, ed,
                           accs if traj.e_ddot is None else traj.e_ddot, theta, thd, thdd)
        torque = torque - air.inner_moment  # the actuator holds the inner wing's air load
    power = torque * thd
    work = np.concatenate([[0.0], np.cumsum(0.5 * (power[1:] + power[:-1]) * np.diff(traj.t))])
    dissipated = np.concatenate(
        [[0.0], np.cumsum(0.5 * (dissipation[1:] + dissipation[:-1]) * np.diff(traj.t))])
    radius = wing.inner_length + np.array(list(POINTS.values())) * wing.outer_length
    c, s = np.cos(theta)[:, None], np.sin(theta)[:, None]
    strain = ua + ub
    tp = ("time", "point")
    ds = Result(
        {
            "x": (tp, pos[:, 0::2], {"units": "m", "long_name": "x position"}),
            "y": (tp, pos[:, 1::2], {"units": "m", "long_name": "y position"}),
            "vx": (tp, vel[:, 0::2], {"units": "m/s", "long_name": "x velocity"}),
            "vy": (tp, vel[:, 1::2], {"units": "m/s", "long_name": "y velocity"}),
            "rigid_x": (tp, radius * c, {"units": "m", "long_name": "rigid-wing x (Eq. 1)"}),
            "rigid_y": (tp, radius * s, {"units": "m", "long_name": "rigid-wing y (Eq. 1)"}),
            "rigid_vx": (tp, -radius * thd[:, None] * s, {"units": "m/s", "long_name": "rigid-wing x velocity (Eq. 2)"}),
            "rigid_vy": (tp, radius * thd[:, None] * c, {"units": "m/s", "long_name": "rigid-wing y velocity (Eq. 2)"}),
            "theta": ("time", theta, {"units": "rad", "long_name": "flapping angle"}),
            "theta_dot": ("time", thd, {"units": "rad/s", "long_name": "flapping rate"}),
            "kinetic_energy": ("time", ke, {"units": "J", "long_name": "kinetic energy of the wing (Eq. 11)"}),
            "axial_strain_energy": ("time", ua, {"units": "J"}),
            "bending_strain_energy": ("time", ub, {"units": "J"}),
            "strain_energy": ("time", strain, {"units": "J"}),
            "gravitational_energy": ("time", gravitational, {"units": "J", "long_name": "potential energy of gravity (0 at the origin)"}),
            "energy": ("time", ke + strain + gravitational, {"units": "J", "long_name": "mechanical energy (Eq. 11, with gravity)"}),
            "joint_force_x": ("time", fx, {"units": "N", "long_name": "force of the joint on the wing at A, x"}),
            "joint_force_y": ("time", fy, {"units": "N", "long_name": "force of the joint on the wing at A, y"}),
            "joint_moment": ("time", moment, {"units": "N m", "long_name": "clamping moment on the wing at A"}),
            "joint_torque": ("time", torque, {"units": "N m", "long_name": "actuator torque about O (with the inner wing's inertia and weight, and the reaction of frame-relative damping)"}),
            "joint_power": ("time", power, {"units": "W", "long_name": "actuator power, torque * theta_dot"}),
            "actuator_work": ("time", work, {"units": "J", "long_name": "cumulative actuator work (trapezoid on the samples)"}),
            "dissipation_power": ("time", dissipation, {"units": "W", "long_name": "power dissipated by the damping (>= 0)"}),
            "dissipated_energy": ("time", dissipated, {"units": "J", "long_name": "cumulative dissipated energy (trapezoid on the samples)"}),
            "joint_reaction": (("time", "reaction"), lam, {"units": "N", "long_name": "Lagrange multiplier Lambda (Eq. 24)"}),
            "constraint_residual": ("time", resid, {"units": "m", "long_name": "|Phi|, Eq. 17"}),
            "e": (("time", "coordinate"), e, {"long_name": "nodal coordinates (Eq. 5)"}),
            "e_dot": (("time", "coordinate"), ed, {"long_name": "nodal velocities"}),
        },
        coords={
            "time": ("time", traj.t, {"units": "s"}),
            "point": ("point", labels),
            "point_fraction": ("point", np.array(list(POINTS.values())), {"long_name": "fraction of L_o from A"}),
            "reaction": ("reaction", ["x", "y", "dx/ds", "dy/ds"]),
            "coordinate": ("coordinate", np.arange(e.shape[1])),
        },
        attrs=dict(attrs or {}),
    )
    if aero:
        ds = with_aero(ds, system, strips, air)
    return ds
