"""Constant (dead) loads: gravity on the outer wing and its point masses, a tip force.

They enter the dynamics as the constant generalised load vector of :data:`~flexwing.forces.Forces`
(``f += load``), whose potential energy is ``-load . e`` (exact: positions are linear in
``e``). Gravity acts on the rigid inner wing too, through the actuator torque
(:func:`flexwing.results.build_dataset`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import Forces
from ..validation import is_finite_number
from .damping import NO_DAMPING


@dataclass(frozen=True)
class Gravity:
    """A uniform gravity field: ``acceleration`` [m/s^2] along the unit ``direction`` (in the
    flapping plane). Default: none (the paper)."""

    acceleration: float = 0.0
    direction: tuple[float, float] = (0.0, -1.0)

    def __post_init__(self) -> None:
        a = self.acceleration
        if not is_finite_number(a) or a < 0:
            raise ValueError(f"gravity.acceleration = {a!r}: must be a finite number >= 0 [m/s^2]")
        d = tuple(self.direction)
        if len(d) != 2 or not all(isinstance(x, (int, float)) and math.isfinite(x) for x in d):
            raise ValueError(f"gravity.direction = {self.direction!r}: must be two finite numbers")
        if abs(math.hypot(*d) - 1.0) > 1e-6:
            raise ValueError(
                f"gravity.direction = {list(d)}: must be a unit vector (its length is "
                f"{math.hypot(*d):.6g})"
            )
        object.__setattr__(self, "direction", (float(d[0]), float(d[1])))

    @property
    def vector(self) -> np.ndarray:
        """The acceleration of gravity (2,) [m/s^2]."""
        return self.acceleration * np.array(self.direction)


def forces_for(wing, gravity: Gravity | None = None, tip_force=(0.0, 0.0), damping=None,
               program=None, table=None, aero=None) -> Forces:
    """The :data:`~flexwing.forces.Forces` record of ``wing`` under gravity and a dead tip
    force ``(F_x, F_y)`` [N], with a :class:`~flexwing.forces.damping.DampingModel` (None:
    none) whose rigid frame follows the flapping ``program`` or its compiled ``table``
    ``(factors, starts)``, shared, not copied (None: at rest at theta = 0), and an
    :class:`~flexwing.forces.aero.AeroModel` (None: none) whose dynamic twist follows the
    same program (its highest harmonic's frequency and amplitude)."""
    load = np.zeros(wing.mesh.coordinates)
    if gravity is not None and gravity.acceleration > 0:
        load += wing.weight_vector(gravity.vector)
    fx, fy = (float(v) for v in tip_force)
    if not (math.isfinite(fx) and math.isfinite(fy)):
        raise ValueError(f"tip_force = {tuple(tip_force)!r}: must be finite numbers [N]")
    load[-4] += fx
    load[-3] += fy
    record = NO_DAMPING if damping is None else damping.record(wing, program, table)
    if aero is None or not aero.active:
        return Forces(wing.elastic_data, load, record)
    if program is None:
        from ..flapping import Constant

        program = Constant(0.0)
    if table is None:
        table = program.table()
    factors = np.ascontiguousarray(table[0], dtype=np.float64)
    starts = np.ascontiguousarray(table[1], dtype=np.int64)
    arec = aero.record(wing, (factors, starts), program.max_frequency,
                       program.max_amplitude or None)
    return Forces(wing.elastic_data, load, record, arec)
