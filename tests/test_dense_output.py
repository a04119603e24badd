"""The step loops' dense output (quintic Hermite on q, v, a at both ends of a step)."""

import numpy as np
import pytest

from flexwing.integrators._common import Samples, hermite_output


def _interpolate(q, v, a, t0, h, times):
    """hermite_output over one step [t0, t0 + h] for the exact end values of ``q(t)``."""
    ts = np.asarray(times, dtype=float)
    n = 1
    samples = Samples(ts, np.empty((ts.size, n)), np.empty((ts.size, n)),
                      np.empty((ts.size, n)), np.zeros(1, dtype=np.int64))
    ends = [np.array([f(t)]) for t in (t0, t0 + h) for f in (q, v, a)]
    hermite_output(t0, h, *ends, samples, t0 + h)
    return samples


def test_a_quintic_is_reproduced_with_its_derivatives():
    c = np.array([0.3, -1.2, 0.7, 2.1, -0.4, 0.9])  # q(t) = sum c_k t^k
    p = np.polynomial.Polynomial(c)
    t0, h = 0.4, 0.25
    times = t0 + h * np.array([0.0, 0.1, 0.37, 0.5, 0.81, 1.0])
    s = _interpolate(p, p.deriv(), p.deriv(2), t0, h, times)
    assert int(s.count[0]) == times.size
    assert np.allclose(s.q[:, 0], p(times), rtol=0, atol=1e-14)
    assert np.allclose(s.v[:, 0], p.deriv()(times), rtol=0, atol=1e-13)
    assert np.allclose(s.a[:, 0], p.deriv(2)(times), rtol=0, atol=1e-12)


def test_only_the_samples_inside_the_step_are_filled():
    t0, h = 1.0, 0.1
    s = _interpolate(np.sin, np.cos, lambda t: -np.sin(t), t0, h, [1.02, 1.07, 1.2])
    assert int(s.count[0]) == 2


@pytest.mark.parametrize("derivative, order", [(0, 6), (1, 5), (2, 4)])
def test_the_error_on_a_smooth_motion_falls_at_the_interpolation_order(derivative, order):
    """q = sin(3 t): the error of q is O(h^6), of v O(h^5) and of a O(h^4)."""
    w = 3.0
    q = (lambda t: np.sin(w * t), lambda t: w * np.cos(w * t), lambda t: -w * w * np.sin(w * t))
    errors = []
    hs = (0.2, 0.1, 0.05)
    for h in hs:
        times = 0.3 + h * np.linspace(0.05, 0.95, 7)
        s = _interpolate(*q, 0.3, h, times)
        got = (s.q, s.v, s.a)[derivative][:, 0]
        errors.append(np.abs(got - q[derivative](times)).max())
    rates = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(rates > order - 0.3), rates
