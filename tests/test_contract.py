"""Contract tests of the assembled system, over its terms and formulations.

What every implicit integrator relies on, checked on the assembled :class:`System` rather than
term by term (each term's own finite-difference tests are in ``test_element``,
``test_damping`` and ``test_aero``): the step loops solve ``M_iter q_ddot = F(t, q, q_dot)``
with ``M_iter`` the iteration mass (``Mt``, plus the air's added mass ``M_a`` when the air is
on) and take ``K = -dF/dq``, ``C = -dF/dq_dot`` from :func:`flexwing.equations.jacobians`.
So, with ``a(q, v)`` the system's acceleration:

* ``-K = M_iter da/dq`` and ``-C = M_iter da/dv`` (central differences; this holds with the
  air too, whose force is linear in the acceleration: the air's Jacobians are taken at the
  acceleration of the same state);
* ``M_iter`` is symmetric on the free coordinates (the Lagrange form's rows of node A are
  the constraint's);
* the power balance: with the exact elastic model, no damping and no air, ``d(T + V)/dt``
  along ``a`` equals the power of the joint (the only external work), so the forces, the
  results' energies and the joint's reaction agree;
* every registered element family keeps its layout contract (:mod:`flexwing.family`).

The combinations are chosen so that every value of every option (elastic model, damping
model, air, gravity with point masses, formulation) meets every other at least once.
"""

from __future__ import annotations

import numpy as np
import pytest
from numba import njit

import flexwing as fw
from flexwing import flapping
from flexwing.ancf.banded import WIDTH, band_to_dense
from flexwing.equations import System, iteration_mass, jacobians, physical_force_at
from flexwing.family import ElementFamily
from flexwing.forces.aero import AeroModel
from flexwing.forces.damping import DampingModel
from flexwing.forces.loads import Gravity
from flexwing.integrators import Trajectory
from flexwing.results import build_dataset
from flexwing.wing import PointMass

DAMPING = {
    "none": DampingModel(),
    "rayleigh": DampingModel("rayleigh", 0.7, 2e-3),
    "viscoelastic": DampingModel("viscoelastic", axial_retardation=1e-3,
                                 bending_retardation=3e-3),
}
AIR = {"none": AeroModel(), "strip": AeroModel(model="strip", forward_speed=8.0, strips=8,
                                                stall_transition_deg=4.0)}

#: (elastic, damping, air, loads, formulation): every pair of values meets at least once.
CASES = [
    ("paper", "none", "none", "none", "lagrange"),
    ("exact", "none", "strip", "masses", "eliminated"),
    ("paper", "rayleigh", "strip", "none", "eliminated"),
    ("exact", "rayleigh", "none", "masses", "lagrange"),
    ("paper", "viscoelastic", "none", "masses", "eliminated"),
    ("exact", "viscoelastic", "strip", "none", "lagrange"),
    ("paper", "rayleigh", "strip", "masses", "lagrange"),
    ("exact", "none", "none", "none", "eliminated"),
    ("exact", "viscoelastic", "strip", "masses", "eliminated"),
]


@njit
def _iteration_mass(sd):
    return iteration_mass(sd).copy()


def _system(elastic, damping, air, loads, formulation) -> System:
    masses = (PointMass(0.7, 0.02, 1e-5), PointMass(1.0, 0.01)) if loads == "masses" else ()
    wing = fw.WingModel(elements=3, elastic=elastic, area_tip=6e-5, inertia_tip=5e-10,
                        point_masses=masses)
    program = flapping.Ramp(0, 1) * flapping.Harmonic(0.4, 2.0)
    gravity = Gravity(9.81) if loads == "masses" else Gravity()
    return System(wing, program, formulation, gravity=gravity, damping=DAMPING[damping],
                  aero=AIR[air])


def _state(system: System, seed: int = 3):
    """A strongly deformed, moving state off the constraint (the stabilisation acts)."""
    rng = np.random.default_rng(seed)
    q, _ = system.initial_state(0.0)
    return q + 0.03 * rng.standard_normal(q.size), 0.5 * rng.standard_normal(q.size)


def _tangents(system: System, t, q, v):
    n = q.size
    kq, cq = np.zeros((n, WIDTH)), np.zeros((n, WIDTH))
    system.acceleration(t, q, v)  # the air's Jacobians are taken at this state's acceleration
    assert jacobians(t, q, v, system.data, kq, cq)
    mass = band_to_dense(_iteration_mass(system.data))
    return band_to_dense(kq), band_to_dense(cq), mass


@pytest.mark.parametrize("case", CASES, ids=["-".join(c) for c in CASES])
def test_tangents_are_the_derivatives_of_the_acceleration(case):
    system = _system(*case)
    t = 1.3
    q, v = _state(system)
    k, c, mass = _tangents(system, t, q, v)
    free = slice(system.wing.family.node_size if system.lagrange else 0, None)
    block = mass[free, free]  # (the Lagrange form's rows of node A are the constraint's)
    assert np.abs(block - block.T).max() <= 1e-12 * np.abs(block).max()
    for jac, wrt, step in ((k, "q", 1e-6), (c, "v", 1e-5)):
        num = np.empty_like(jac)
        for j in range(q.size):
            d = np.zeros(q.size)
            d[j] = step
            if wrt == "q":
                da = system.acceleration(t, q + d, v) - system.acceleration(t, q - d, v)
            else:
                da = system.acceleration(t, q, v + d) - system.acceleration(t, q, v - d)
            num[:, j] = mass @ da / (2 * step)
        scale = max(np.abs(jac).max(), 1e-300)
        err = np.abs(num + jac).max() / scale
        assert err < 2e-6, (wrt, err)


@pytest.mark.parametrize("loads", ["none", "masses"])
@pytest.mark.parametrize("formulation", ["lagrange", "eliminated"])
def test_forces_do_the_work_of_the_joint(formulation, loads):
    """The exact elastic model (conservative; the paper's Eq. 16 force is not at large
    strain), no damping, no air: along the equations' acceleration, dE/dt (kinetic, strain
    and gravitational energy of the results) is the joint's power, at a strongly strained,
    moving state on the constraint."""
    system = _system("exact", "none", "none", loads, formulation)
    t = 0.8
    q, v = system.initial_state(0.0)
    rng = np.random.default_rng(5)
    q = q + 0.02 * rng.standard_normal(q.size)
    v = v + 0.3 * rng.standard_normal(q.size)
    e, ed, _ = system.full(t, q, v)  # node A on the joint at t: the stabilisation does no work
    e[system.wing.family.root], ed[system.wing.family.root] = system.joint_state(t)
    q, v = system.reduce(e, ed)
    a = system.acceleration(t, q, v)

    def outputs(dt):  # E is quadratic in v: its central difference along a is exact
        qq, vv = q + dt * v, v + dt * a
        ds = build_dataset(system, Trajectory(
            np.array([t + dt]), *(x[None] for x in system.full(t + dt, qq, vv)[:2]), {}, 0.0))
        return float(ds.energy.values[0]), float(ds.joint_power.values[0])

    h = 1e-7
    rate = (outputs(h)[0] - outputs(-h)[0]) / (2 * h)
    power = outputs(0.0)[1]
    assert rate == pytest.approx(power, rel=1e-6)


#: A wing of each registered element family (a new family adds its own here).
FAMILY_WINGS = {"ancf-cable-2d": lambda: fw.WingModel(elements=4, elastic="exact",
                                                      area_tip=6e-5, inertia_tip=5e-10)}


@pytest.mark.parametrize("name", sorted(ElementFamily.registry))
def test_element_family_contract(name):
    """Every registered element family: its layout agrees with its mesh, the straight wing
    at theta sits on the joint, its mass is symmetric positive definite, the (objective)
    elastic force vanishes on any rigid rotation of the straight wing (the paper's Eq. 16 force
    does not: it is not objective), and ``retract(q, 0) = q``."""
    assert name in FAMILY_WINGS, f"no test wing for the element family {name!r}"
    wing = FAMILY_WINGS[name]()
    fam = wing.family
    assert fam.name == name
    n = wing.mesh.coordinates
    assert n % fam.node_size == 0 and fam.nodes(n) == wing.elements + 1
    assert fam.free(n).start == fam.node_size
    assert fam.element(wing.elements - 1).stop == n
    for coordinate in fam.node_names:
        assert fam.tip(coordinate, n) == n - fam.node_size + fam.index(coordinate)
    theta = 0.35
    system = System(wing, flapping.Constant(theta))
    e = wing.straight(theta)
    d, _ = system.joint_state(0.0)
    assert np.allclose(e[fam.root], d, atol=1e-12)
    mass = band_to_dense(wing.mass_band)
    assert np.abs(mass - mass.T).max() <= 1e-12 * np.abs(mass).max()
    assert np.linalg.eigvalsh(mass).min() > 0
    stretched = physical_force_at(system.forces, 1.001 * wing.straight(theta))
    for rotation in (0.0, theta, -1.1):
        f = physical_force_at(system.forces, wing.straight(rotation))
        assert np.abs(f).max() <= 1e-10 * np.abs(stretched).max(), rotation  # round-off
    dq = np.linspace(-1.0, 1.0, n)
    assert np.array_equal(fam.retract(e, np.zeros(n)), e)
    moved = fam.retract(e, 1e-7 * dq)
    assert np.abs(moved - e - 1e-7 * dq).max() <= 1e-12  # first order: the increment
