"""The ``exact`` element is Reissner's extensible elastica (Gerstmayr & Irschik 2008).

Each case is compared with an independent boundary-value solution of Reissner's equations
(``reference_solutions.extensible_elastica``: shooting on x' = (1 + eps) cos th,
y' = (1 + eps) sin th, EI th' = M, eps = N / EA, converged to ~1e-13 L), on a stocky steel
section whose axial strain reaches 1e-4..1e-3, where the deformed-length curvature measure
r' x r'' / |r'|^3 converged to a tip 1.2e-3 m away.
"""

from __future__ import annotations

import numpy as np
import pytest
import reference_solutions as rs

from flexwing import Gravity, WingModel
from flexwing.statics import static_solution

E, B, L = 2.07e11, 0.1, 2.0
AREA, INERTIA = B * B, B**4 / 12
EI, EA = E * INERTIA, E * AREA


def stocky(elements: int, gauss: int = 3) -> WingModel:
    return WingModel(inner_length=0.0, outer_length=L, area=AREA, inertia=INERTIA,
                     youngs_modulus=E, density=7850.0, elements=elements, elastic="exact",
                     gauss_points=gauss)


def tip_error(wing, ref, **loads) -> float:
    sol = static_solution(wing, steps=20, **loads)
    return float(np.hypot(sol.tip_x - ref.tip_x, sol.tip_y - ref.tip_y))


@pytest.mark.slow
@pytest.mark.parametrize("load", [1.0, 3.0, 10.0])
def test_tip_load_converges_to_reissner(load):
    p = load * EI / L**2
    ref = rs.extensible_elastica(L, EA, EI, tip_force=(0.0, -p))
    errors = [tip_error(stocky(n), ref, tip_force=(0.0, -p)) for n in (8, 16, 32, 64)]
    rates = np.log2(np.array(errors[:-1]) / errors[1:])
    # measured (3-point Gauss): P L^2/EI = 3: 4.2e-5, 8.8e-7, 4.4e-8, 3.3e-9 m, rates 5.6 4.3 3.7
    assert errors[-1] < 1e-6 * (1 + load / 3), errors
    assert rates[-1] > 3.2, rates
    if load == 3.0:  # the case: within 1e-6 m at n_e = 64
        assert errors[-1] < 1e-6


@pytest.mark.slow
def test_gauss_rule_is_deliberate():
    """3 Gauss points integrate the linearised element exactly (axial integrand of degree 4,
    bending of degree 2) and lock less than 5 on coarse meshes; both converge alike."""
    p = 3.0 * EI / L**2
    ref = rs.extensible_elastica(L, EA, EI, tip_force=(0.0, -p))
    coarse3, coarse5 = (tip_error(stocky(8, g), ref, tip_force=(0.0, -p)) for g in (3, 5))
    fine3, fine5 = (tip_error(stocky(32, g), ref, tip_force=(0.0, -p)) for g in (3, 5))
    assert coarse3 < 0.8 * coarse5  # measured 4.2e-5 against 5.9e-5 m
    assert fine3 == pytest.approx(fine5, rel=0.1)  # 4.4e-8 both
    assert WingModel().gauss_points == 3


@pytest.mark.slow
@pytest.mark.parametrize("q_l3_ei", [3.0, 10.0])
def test_distributed_load_converges_to_reissner(q_l3_ei):
    """Gravity as the distributed dead load: q = rho A g."""
    wing = stocky(32)
    g = q_l3_ei * EI / L**3 / wing.rho_a
    ref = rs.extensible_elastica(L, EA, EI, distributed=(0.0, -wing.rho_a * g))
    err = tip_error(wing, ref, gravity=Gravity(g))
    assert err < 2e-7 * q_l3_ei, err
