"""Modal analysis (Eq. 31) against the Euler-Bernoulli cantilever and the bar.

References: beta_n L are computed here as roots of cos x cosh x = -1 (brentq); the cantilever
frequencies f_n = (beta_n L)^2 sqrt(EI / (rho A)) / (2 pi L^2); the clamped-free bar
f_1 = c / (4 L), c = sqrt(E / rho). The published frequencies 5.222, 32.728, 91.650 Hz are
Silva & Bueno 2024, Sec. 4 (n_e = 12; reproduced with I = 8.0e-10 m^4, PAPER_NOTES finding 3).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg
from scipy.optimize import brentq

from flexwing import WingModel, cantilever_frequencies, modal_analysis

PRINTED_I = 5.12e-10  # Table 1 as printed
PUBLISHED_I = 8.0e-10  # the stiffness that reproduces the published results


def beta_l(count: int) -> np.ndarray:
    """Roots of 1 + cos x cosh x = 0, the clamped-free characteristic equation."""
    g = lambda x: 1.0 + math.cos(x) * math.cosh(x)  # noqa: E731
    return np.array([brentq(g, (n - 1) * math.pi, n * math.pi, xtol=1e-15) for n in range(1, count + 1)])


def euler_bernoulli(wing: WingModel, count: int = 3) -> np.ndarray:
    ei = wing.youngs_modulus * wing.inertia
    rho_a = wing.density * wing.area
    return beta_l(count) ** 2 * math.sqrt(ei / rho_a) / (2 * math.pi * wing.outer_length**2)


def test_beta_l_roots():
    # the values quoted in the issue and in textbooks (e.g. Blevins, Formulas for Natural
    # Frequency and Mode Shape, Table 8-1): 1.8751, 4.6941, 7.8548
    np.testing.assert_allclose(beta_l(3), [1.8751, 4.6941, 7.8548], atol=5e-5)
    wing = WingModel(inertia=PRINTED_I)
    np.testing.assert_allclose(cantilever_frequencies(wing, 3), euler_bernoulli(wing), rtol=1e-9)


def test_printed_parameters_match_euler_bernoulli():
    wing = WingModel(inertia=PRINTED_I, elements=12)
    f = modal_analysis(wing).bending(3)
    ref = euler_bernoulli(wing)
    # PAPER_NOTES finding 3: 4.178, 26.18, 73.32 Hz
    np.testing.assert_allclose(ref, [4.178, 26.18, 73.31], rtol=2e-4)
    assert np.all(np.abs(f / ref - 1) < 5e-4), f / ref - 1
    # the ANCF element is a conforming Ritz approximation: frequencies from above
    assert np.all(f >= ref * (1 - 1e-12))


def test_bending_frequencies_converge_at_fourth_order():
    """Cubic Hermite elements: eigenvalue error O(h^(2(p+1-m))) = O(h^4) (p = 3, m = 2)."""
    meshes = np.array([2, 3, 4, 6, 8, 12])
    errors = []
    for n_e in meshes:
        wing = WingModel(inertia=PRINTED_I, elements=int(n_e))
        errors.append(modal_analysis(wing).bending(3) / euler_bernoulli(wing) - 1)
    errors = np.array(errors)  # rows: meshes, columns: modes 1..3
    assert np.all(errors > 0)
    assert np.all(np.diff(errors, axis=0) < 0), errors
    for mode in range(3):
        rate = -np.polyfit(np.log(meshes[2:]), np.log(errors[2:, mode]), 1)[0]
        assert rate == pytest.approx(4.0, abs=0.3), (mode, rate)


def test_published_stiffness_gives_the_published_frequencies():
    f = modal_analysis(WingModel(inertia=PUBLISHED_I, elements=12)).bending(3)
    published = np.array([5.222, 32.728, 91.650])  # Silva & Bueno 2024, Sec. 4
    # every printed digit: within one unit of the last printed decimal. (The third is
    # 91.6506, printed as 91.650: the paper's digits are consistent with truncation.)
    assert np.all(np.abs(f - published) < 1e-3), f
    np.testing.assert_array_equal(np.floor(f * 1000) / 1000, published)
    # and these are not the printed stiffness's frequencies: that one is 20 % lower
    assert np.all(modal_analysis(WingModel(inertia=PRINTED_I, elements=12)).bending(3) < 0.81 * f)


def test_both_elastic_models_give_the_same_bending_frequencies():
    for n_e in (5, 12):
        paper = modal_analysis(WingModel(elements=n_e, elastic="paper")).bending(6)
        exact = modal_analysis(WingModel(elements=n_e, elastic="exact")).bending(6)
        np.testing.assert_allclose(paper, exact, rtol=1e-8)


def test_bending_modes_are_the_independent_transverse_eigenproblem(ref):
    """y, y' decouple from x, x' at the straight configuration: K_yy = assembled EI S''^T S''."""
    n_e = 6
    wing = WingModel(elements=n_e, elastic="exact")
    l = wing.mesh.element_length
    k = ref.assemble(wing.ei * ref.element_integral(l, (2, 2)), n_e)
    m = ref.assemble(wing.rho_a * ref.element_integral(l, (0, 0)), n_e)
    y = np.arange(5, k.shape[0], 2)  # y and y' of the free nodes
    w2 = scipy.linalg.eigh(k[np.ix_(y, y)], m[np.ix_(y, y)], eigvals_only=True)
    np.testing.assert_allclose(modal_analysis(wing).bending(), np.sqrt(w2) / (2 * math.pi), rtol=1e-8)


@pytest.mark.parametrize("model", ["paper", "exact"])
def test_modes_are_classified_by_their_direction(model):
    """Along +x the modes are purely transverse (y, y') or purely axial (x, x')."""
    n_e = 5
    modes = modal_analysis(WingModel(elements=n_e, elastic=model))
    assert modes.kinds.count("bending") == 2 * n_e
    assert modes.kinds.count("axial") == 2 * n_e
    for j, kind in enumerate(modes.kinds):
        ph = modes.shapes[:, j]
        assert np.all(ph[:4] == 0)  # clamped at A
        x_part, y_part = np.abs(ph[0::2]).max(), np.abs(ph[1::2]).max()
        if kind == "bending":
            assert x_part < 1e-8 * y_part, (j, kind)
        else:
            assert y_part < 1e-8 * x_part, (j, kind)
    assert np.all(np.diff(modes.frequencies_hz) >= 0)


def test_first_axial_mode_is_the_clamped_bar(ref):
    """f_1 = c / (4 L), c = sqrt(E / rho), for the exact model (axial strain |r'| - 1).

    Tolerance: the conforming cubic elements with consistent mass are a Ritz method, so the
    discrete f_1 is an upper bound of c / (4 L). The clamp of Eq. 17 fixes r'_A = (1, 0), hence
    also the axial strain at A (zero), which the bar does not have: the error is O(l / L),
    confined to the first element. An explicit upper bound follows from the Ritz minimum
    principle: the Rayleigh quotient of the nodal interpolant of the exact mode sin(pi s / 2L),
    with its slope set to 0 at A, lies in the same discrete space. And the rate: halving l
    halves the error.
    """
    c4l = math.sqrt(71.7e9 / 2810.0) / (4 * 1.25)
    errors = {}
    for n_e in (12, 24):
        wing = WingModel(elements=n_e, elastic="exact")
        f_ax = modal_analysis(wing).axial(1)[0]
        l = wing.mesh.element_length
        # Rayleigh quotient of the trial function, in the axial (x, x') coordinates
        k = ref.assemble(wing.ea * ref.element_integral(l, (1, 1)), n_e)
        m = ref.assemble(wing.rho_a * ref.element_integral(l, (0, 0)), n_e)
        s = np.arange(n_e + 1) * l
        b = math.pi / (2 * wing.outer_length)
        u = np.zeros(k.shape[0])
        u[0::4] = np.sin(b * s)
        u[2::4] = b * np.cos(b * s)
        u[:4] = 0.0  # clamped, slope included
        f_trial = math.sqrt((u @ k @ u) / (u @ m @ u)) / (2 * math.pi)
        assert c4l < f_ax <= f_trial * (1 + 1e-12), (n_e, f_ax, f_trial)
        assert f_ax / c4l - 1 < l / wing.outer_length
        errors[n_e] = f_ax / c4l - 1
    assert errors[12] / errors[24] == pytest.approx(2.0, abs=0.15)
