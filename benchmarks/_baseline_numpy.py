"""A plain numpy + scipy implementation of the paper's model: the speed baseline of issue 4.

Independent of flexwing's kernels: only the *parameters* are taken from a flexwing
:class:`~flexwing.Config` (Table 1 data, n_e, the flapping program, Baumgarte alpha/beta).
Everything else is written here again from the paper (see /work/shared/PAPER_NOTES.md):

* element matrices of Eqs. 9, 13 and 15 (4x4 factors, each entry times I2);
* the elastic force of Eq. 16, ``f = -(K_l(e) + K_t) e`` with the chord strain of Eq. 13,
  vectorised over the elements with numpy and scattered with ``np.bincount``;
* the flapping programs of Eqs. 32-35 and the joint target ``d, d_dot, b`` of Eqs. 17-20;
* the Lagrange-multiplier form of Eq. 30 with Baumgarte stabilisation (Eq. 26), with a dense
  precomputed ``M^-1`` and ``S = (A M^-1 A^T)^-1``;
* f_1 from a dense generalised eigenproblem (Eq. 31) on the analytic tangent of that force.

The ODE is integrated by ``scipy.integrate.solve_ivp(method="DOP853")``. No numba.

Run ``python benchmarks/_baseline_numpy.py [--horizon 0.1]`` for the agreement check against
flexwing (right-hand side at random states, f_1, and a short trajectory).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
import scipy.integrate
import scipy.linalg

# --- element matrices (PAPER_NOTES, "Element matrices") ----------------------------------


def mass_factor(l: float, m: float) -> np.ndarray:
    """Eq. 9 / m; entries times I2."""
    return m * np.array(
        [
            [13 / 35, 11 * l / 210, 9 / 70, -13 * l / 420],
            [11 * l / 210, l**2 / 105, 13 * l / 420, -(l**2) / 140],
            [9 / 70, 13 * l / 420, 13 / 35, -11 * l / 210],
            [-13 * l / 420, -(l**2) / 140, -11 * l / 210, l**2 / 105],
        ]
    )


def bending_factor(l: float, ei: float) -> np.ndarray:
    """Eq. 15; entries times I2."""
    return ei / l**3 * np.array(
        [
            [12, 6 * l, -12, 6 * l],
            [6 * l, 4 * l**2, -6 * l, 2 * l**2],
            [-12, -6 * l, 12, -6 * l],
            [6 * l, 2 * l**2, -6 * l, 4 * l**2],
        ]
    )


def axial_factor(l: float) -> np.ndarray:
    """The bracket of Eq. 13 (times EA/l * eps_bar); entries times I2."""
    return np.array(
        [
            [6 / 5, l / 10, -6 / 5, l / 10],
            [l / 10, 2 * l**2 / 15, -l / 10, -(l**2) / 30],
            [-6 / 5, -l / 10, 6 / 5, -l / 10],
            [l / 10, -(l**2) / 30, -l / 10, 2 * l**2 / 15],
        ]
    )


# --- flapping programs (Eqs. 32-35) ---------------------------------------------------------


def _s(t: float, a: float, b: float) -> tuple[float, float, float]:
    """s(t; a, b) of Eq. 32 and its first two time derivatives."""
    if t <= a:
        return 0.0, 0.0, 0.0
    if t >= b:
        return 1.0, 0.0, 0.0
    d = b - a
    x = (t - a) / d
    return 3 * x * x - 2 * x**3, (6 * x - 6 * x * x) / d, (6 - 12 * x) / d**2


def _product(*factors):
    v0, v1, v2 = 1.0, 0.0, 0.0
    for g0, g1, g2 in factors:
        v0, v1, v2 = v0 * g0, v1 * g0 + v0 * g1, v2 * g0 + 2 * v1 * g1 + v0 * g2
    return v0, v1, v2


# --- the model ------------------------------------------------------------------------------


@dataclass
class NumpyWing:
    """The paper's model (Eq. 16 force, Eq. 30 Lagrange form) in plain numpy."""

    n_e: int
    inner: float
    outer: float
    ea: float
    ei: float
    rho_a: float
    strategy: str
    amplitude: float  # rad
    frequency_ratio: float | None
    frequency_hz: float | None
    ramp: tuple[float, float]
    stop: tuple[float, float]
    alpha: float
    beta: float

    @classmethod
    def from_config(cls, cfg) -> NumpyWing:
        if cfg.simulation.elastic != "paper":
            raise ValueError("the numpy baseline implements the paper's Eq. 16 force only")
        return cls(
            n_e=cfg.mesh.elements,
            inner=cfg.wing.inner_length,
            outer=cfg.wing.outer_length,
            ea=cfg.material.youngs_modulus * cfg.section.area,
            ei=cfg.material.youngs_modulus * cfg.section.inertia,
            rho_a=cfg.material.density * cfg.section.area,
            strategy=cfg.flapping.strategy,
            amplitude=math.radians(cfg.flapping.amplitude_deg),
            frequency_ratio=cfg.flapping.frequency_ratio,
            frequency_hz=cfg.flapping.frequency_hz,
            ramp=(cfg.flapping.ramp_start, cfg.flapping.ramp_end),
            stop=(cfg.flapping.stop_start, cfg.flapping.stop_end),
            alpha=cfg.simulation.baumgarte_alpha,
            beta=cfg.simulation.baumgarte_beta,
        )

    def __post_init__(self) -> None:
        ne = self.n_e
        self.n = n = 4 * (ne + 1)
        self.l = l = self.outer / ne
        self.kt4 = bending_factor(l, self.ei)
        self.ka4 = axial_factor(l)
        self.idx = 4 * np.arange(ne)[:, None] + np.arange(8)[None, :]  # (n_e, 8)
        self.flat = self.idx.ravel()
        m8 = np.kron(mass_factor(l, self.rho_a * l), np.eye(2))
        m = np.zeros((n, n))
        for j in range(ne):
            m[np.ix_(self.idx[j], self.idx[j])] += m8
        self.mass = m
        self.minv = np.linalg.inv(m)
        s = np.linalg.inv(self.minv[:4, :4])  # (A M^-1 A^T)^-1 with A = [I4 0]
        self.g = self.minv[:, :4] @ s  # M^-1 A^T S
        self.f1 = self.first_frequency()
        self.f_flap = (
            self.frequency_hz if self.frequency_hz is not None else self.frequency_ratio * self.f1
        )
        self.omega = 2 * math.pi * self.f_flap
        self.rhs_calls = 0

    # -- physics
    def force(self, e: np.ndarray) -> np.ndarray:
        """Eq. 16, vectorised over the elements."""
        el = e[self.idx]  # (n_e, 8)
        chord = np.hypot(el[:, 4] - el[:, 0], el[:, 5] - el[:, 1])
        c = self.ea / self.l * (chord / self.l - 1.0)
        ex, ey = el[:, 0::2], el[:, 1::2]  # (n_e, 4) each
        fe = np.empty_like(el)
        fe[:, 0::2] = -(ex @ self.kt4.T + c[:, None] * (ex @ self.ka4.T))
        fe[:, 1::2] = -(ey @ self.kt4.T + c[:, None] * (ey @ self.ka4.T))
        return np.bincount(self.flat, weights=fe.ravel(), minlength=self.n)

    def stiffness(self, e: np.ndarray) -> np.ndarray:
        """Dense ``-df/de`` of Eq. 16: ``K_t + K_l(e) + (EA/l) (K_a e) (d eps_bar/d e)^T``."""
        k = np.zeros((self.n, self.n))
        i2 = np.eye(2)
        kt8, ka8 = np.kron(self.kt4, i2), np.kron(self.ka4, i2)
        for j in range(self.n_e):
            ee = e[self.idx[j]]
            d = ee[4:6] - ee[0:2]
            chord = float(np.hypot(*d))
            c = self.ea / self.l * (chord / self.l - 1.0)
            grad = np.zeros(8)
            grad[0:2] = -d / (chord * self.l)
            grad[4:6] = d / (chord * self.l)
            k[np.ix_(self.idx[j], self.idx[j])] += (
                kt8 + c * ka8 + self.ea / self.l * np.outer(ka8 @ ee, grad))
        return k

    def first_frequency(self) -> float:
        """f_1 (Hz) of Eq. 31: clamped at A, linearised at the straight state."""
        k = self.stiffness(self.straight(0.0))
        kf = 0.5 * (k + k.T)[4:, 4:]
        w2 = scipy.linalg.eigh(kf, self.mass[4:, 4:], eigvals_only=True)
        return float(math.sqrt(max(w2[0], 0.0)) / (2 * math.pi))

    def theta(self, t: float) -> tuple[float, float, float]:
        w, a = self.omega, self.amplitude
        harm = (a * math.sin(w * t), a * w * math.cos(w * t), -a * w * w * math.sin(w * t))
        if self.strategy == "HF":
            return harm
        if self.strategy == "SHF":
            return _product(_s(t, *self.ramp), harm)
        d0, d1, d2 = _s(t, *self.stop)
        return _product(_s(t, *self.ramp), (1.0 - d0, -d1, -d2), harm)

    def straight(self, th: float) -> np.ndarray:
        c, s = math.cos(th), math.sin(th)
        e = np.zeros(self.n)
        for k in range(self.n_e + 1):
            r = self.inner + k * self.l
            e[4 * k : 4 * k + 4] = (r * c, r * s, c, s)
        return e

    def initial_state(self) -> np.ndarray:
        th, thd, _ = self.theta(0.0)
        e = self.straight(th)
        ed = np.zeros(self.n)
        c, s = math.cos(th), math.sin(th)
        ed[:4] = (-self.inner * thd * s, self.inner * thd * c, -thd * s, thd * c)
        return np.concatenate([e, ed])

    def acceleration(self, t: float, e: np.ndarray, ed: np.ndarray) -> np.ndarray:
        """Eq. 30: ``e_ddot = M^-1 (f - A^T Lambda)``, Lambda from Eq. 29 with Baumgarte."""
        th, thd, thdd = self.theta(t)
        c, s = math.cos(th), math.sin(th)
        li = self.inner
        d = np.array([li * c, li * s, c, s])
        dd = np.array([-li * thd * s, li * thd * c, -thd * s, thd * c])
        b = np.array(
            [
                -li * (thdd * s + thd * thd * c),
                li * (thdd * c - thd * thd * s),
                -(thdd * s + thd * thd * c),
                thdd * c - thd * thd * s,
            ]
        )
        mf = self.minv @ self.force(e)
        r = mf[:4] - b + 2 * self.alpha * (ed[:4] - dd) + self.beta**2 * (e[:4] - d)
        return mf - self.g @ r

    def rhs(self, t: float, y: np.ndarray) -> np.ndarray:
        self.rhs_calls += 1
        n = self.n
        return np.concatenate([y[n:], self.acceleration(t, y[:n], y[n:])])

    # -- a run
    def run(self, t_end: float, rtol: float, atol: float, output_interval: float = 1e-3) -> dict:
        """DOP853 from the straight wing at rest to ``t_end``; tip y at the output times."""
        n_out = int(math.floor(t_end / output_interval + 1e-9)) + 1
        t_eval = np.arange(n_out) * output_interval
        t_eval = t_eval[t_eval <= t_end]
        self.rhs_calls = 0
        w0 = time.perf_counter()
        sol = scipy.integrate.solve_ivp(
            self.rhs, (0.0, t_end), self.initial_state(), method="DOP853",
            t_eval=t_eval, rtol=rtol, atol=atol,
        )
        wall = time.perf_counter() - w0
        if not sol.success:
            raise RuntimeError(f"DOP853 failed: {sol.message}")
        tip_y = sol.y[4 * self.n_e + 1]
        return {
            "t": sol.t,
            "tip_y": tip_y,
            "wall_seconds": wall,
            "nfev": int(sol.nfev),
            "steps_estimate": int(sol.nfev // 12),
            "rtol": rtol,
            "atol": atol,
        }


# --- the agreement check against flexwing ---------------------------------------------------


def rhs_agreement(cfg, samples: int = 20, seed: int = 0) -> dict:
    """Max relative difference of ``e_ddot`` (numpy baseline vs flexwing) at random states."""
    from flexwing.simulation import prepare

    system, f1, _ = prepare(cfg)
    if system.code != 1:
        raise ValueError("rhs_agreement needs the lagrange formulation")
    base = NumpyWing.from_config(cfg)
    rng = np.random.default_rng(seed)
    worst = 0.0
    for _ in range(samples):
        t = float(rng.uniform(0.0, 3.0))
        th = base.theta(t)[0]
        e = base.straight(th) + 0.02 * rng.standard_normal(base.n)
        ed = 0.5 * rng.standard_normal(base.n)
        a_fw = system.acceleration(t, e, ed)
        a_np = base.acceleration(t, e, ed)
        worst = max(worst, float(np.max(np.abs(a_fw - a_np)) / np.max(np.abs(a_fw))))
    return {"rhs_max_rel_diff": worst, "samples": samples, "f1_flexwing": f1,
            "f1_numpy": base.f1, "f1_rel_diff": abs(base.f1 / f1 - 1.0)}


def trajectory_agreement(cfg, horizon: float, rtol: float = 1e-8, atol: float = 1e-10,
                         ref_rtol: float = 1e-10, ref_atol: float = 1e-12) -> dict:
    """Tip y of the baseline (DOP853 at rtol/atol) against flexwing (rk65 at ref_rtol/ref_atol)."""
    import flexwing as fw

    c = fw.load_config(cfg.model_dump(), [
        f"simulation.t_end={horizon}", "simulation.integrator=rk65",
        f"simulation.rtol={ref_rtol}", f"simulation.atol={ref_atol}",
    ])
    ds = fw.simulate(c)
    y_fw = ds.y.sel(point="T").values
    res = NumpyWing.from_config(cfg).run(horizon, rtol, atol, c.simulation.output_interval)
    m = min(y_fw.size, res["tip_y"].size)
    return {"horizon_s": horizon, "numpy_rtol": rtol, "numpy_atol": atol,
            "flexwing_rk65_rtol": ref_rtol, "flexwing_rk65_atol": ref_atol,
            "tip_y_max_abs_diff": float(np.max(np.abs(y_fw[:m] - res["tip_y"][:m]))),
            "tip_y_max_abs": float(np.max(np.abs(y_fw))), "numpy_wall_s": res["wall_seconds"],
            "numpy_nfev": res["nfev"]}


def main() -> None:
    import argparse
    import json

    import flexwing as fw

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--model", default="model-1")
    p.add_argument("--horizon", type=float, default=0.1, help="simulated seconds [0.1]")
    p.add_argument("--rtol", type=float, default=1e-8, help="DOP853 rtol [1e-8]")
    p.add_argument("--atol", type=float, default=1e-10, help="DOP853 atol [1e-10]")
    args = p.parse_args()
    cfg = fw.load_config(args.model)
    out = {"model": args.model, **rhs_agreement(cfg),
           **trajectory_agreement(cfg, args.horizon, args.rtol, args.atol)}
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
