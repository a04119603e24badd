"""The flapping joint: rheonomic constraints on node A (Eqs. 17-21) and the joint reaction.

The outer wing is clamped at A to the end of the rigid inner wing:

    Phi(t, e) = A e - d(t),   d(t) = [L_i cos th, L_i sin th, cos th, sin th],   A = [I4 0]

(Eq. 17, 21). Differentiating twice gives ``A e_ddot = b(t) = d_ddot(t)`` (Eq. 19-20; Eq. 18's
last two rows are garbled in the paper, Eq. 20 is the consistent form). With Baumgarte
stabilisation (Eq. 26) the constrained coordinates obey
``A e_ddot = b - 2 alpha Phi_dot - beta^2 Phi``.

Default Baumgarte parameters: ``alpha = beta = 100 1/s`` (critical damping of the constraint
error, time constant 10 ms: twenty times faster than the first bending period of the paper's
wing, 0.19 s, and far slower than the axial modes, so it adds no stiffness an explicit
integrator would notice). Any drift from truncation error decays within a few 10 ms.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .flapping import evaluate

DEFAULT_ALPHA = 100.0
DEFAULT_BETA = 100.0


@njit(cache=True)
def joint_target(t, factors, starts, inner_length, d, dd, ddd):
    """Fill ``d, d_dot, d_ddot`` (4 each) of node A at time ``t``; return ``theta``.

    ``ddd`` is ``b(t)`` of Eq. 20.
    """
    th, thd, thdd = evaluate(t, factors, starts)
    c = math.cos(th)
    s = math.sin(th)
    d[0] = inner_length * c
    d[1] = inner_length * s
    d[2] = c
    d[3] = s
    dd[0] = -inner_length * thd * s
    dd[1] = inner_length * thd * c
    dd[2] = -thd * s
    dd[3] = thd * c
    ddd[0] = -inner_length * (thdd * s + thd * thd * c)
    ddd[1] = inner_length * (thdd * c - thd * thd * s)
    ddd[2] = -(thdd * s + thd * thd * c)
    ddd[3] = thdd * c - thd * thd * s
    return th


def joint_loads(theta, reaction, inner_length):
    """Force on the wing at A, and the actuator torque about O, from ``Lambda``.

    ``reaction`` (..., 4) is the multiplier of Eq. 24 (``M e_ddot + A^T Lambda = f``), so the
    joint exerts ``-Lambda`` on A's coordinates: ``-Lambda[0:2]`` is the force (N) and
    ``-Lambda[2:4]`` the generalised force on the slope, whose component along the rotation
    of the slope, ``(-sin th, cos th)``, is the clamping moment (N m). The massless inner wing
    transmits both to O: torque = (r_A x F) + moment.
    Returns ``(force_x, force_y, moment_at_A, torque_at_O)``.
    """
    c, s = np.cos(theta), np.sin(theta)
    fx, fy = -reaction[..., 0], -reaction[..., 1]
    moment = -reaction[..., 2] * (-s) - reaction[..., 3] * c
    torque = inner_length * (c * fy - s * fx) + moment
    return fx, fy, moment, torque
