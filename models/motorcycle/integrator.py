"""Time integration of the constrained equations: generalized-α on the index-3 DAE.

    M Q̈ + Φ_Qᵀ λ = F(Q, Q̇, t),   Φ(Q) = 0

Method: the generalized-α scheme of Chung & Hulbert (1993) in the form of
Arnold & Brüls (2007) for index-3 multibody DAEs. Each step solves the
equilibrium at t_{n+1} and Φ(Q_{n+1}) = 0 *exactly* (Newton to round-off), so
the position-level constraint residual stays at round-off for the whole ride.
ρ∞ = 1 is Newmark's average-acceleration rule (β = 1/4, γ = 1/2), the
Newmark-β scheme of the thesis; ρ∞ < 1 damps numerically only the modes far
above 1/(2 h) (the rider's ~100-700 Hz local modes), second-order accurate.

Newton uses a frozen iteration matrix S = M β' + C_t γ' + K_t (tangents by finite
differences), one per force regime that ``force`` returns with F (damper compressing or
extending, tyre airborne or its load in halves of the static load), cached
and refreshed if an iteration stalls, with the
constraint rows solved by the Schur complement Φ_Q S⁻¹ Φ_Qᵀ (3 × 3): because
M β' dominates S at millisecond steps, even a tyre leaving the ground only
costs an extra iteration.
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..errors import ModelInputError


@dataclass(frozen=True)
class GeneralizedAlpha:
    rho_inf: float = 0.9
    newton_tol: float = 1e-9           # on the error left in Q (m, rad): ~1e-3 m/s² in Q̈
    max_iter: int = 8

    def __post_init__(self) -> None:
        if not 0.0 <= self.rho_inf <= 1.0:
            raise ModelInputError(f"rho_inf must be within [0, 1], got {self.rho_inf}", field="rho_inf")

    @property
    def coefficients(self) -> tuple[float, float, float, float]:
        r = self.rho_inf
        am, af = (2 * r - 1) / (r + 1), r / (r + 1)
        g = 0.5 + af - am
        return am, af, g, 0.25 * (g + 0.5) ** 2


@dataclass(frozen=True)
class Trajectory:
    """States at t_k = k h: q, v, a (n_steps + 1, n), λ (n_steps + 1, 3)."""

    time_s: np.ndarray
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    multipliers: np.ndarray
    residual: np.ndarray             # max |Φ| per step
    tyre_loads_n: np.ndarray         # (n_steps + 1, 2): rear, front
    iterations: int
    refreshes: int
    wall_time_s: float
    cancelled: bool = False


def _solve3(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """3 × 3 solve by Cramer's rule (np.linalg.solve's overhead dominates at this size)."""
    (a, b_, c), (d, e, f), (g, h, i) = A.tolist()
    x, y, z = b.tolist()
    co = (e * i - f * h, f * g - d * i, d * h - e * g)
    det = a * co[0] + b_ * co[1] + c * co[2]
    return np.array([
        (x * co[0] + b_ * (f * z - y * i) + c * (y * h - e * z)) / det,
        (a * (y * i - f * z) + x * co[1] + c * (d * z - y * g)) / det,
        (a * (e * z - y * h) + b_ * (y * g - d * z) + x * co[2]) / det,
    ])


def tangents(force: Callable, q, v, k: int, eps: float = 1e-7,
             columns: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """K_t = -∂F/∂Q and C_t = -∂F/∂Q̇ by central differences (first ``columns``
    columns only; the rest left zero for a caller that knows them)."""
    n = q.size
    K = np.zeros((n, n)); C = np.zeros((n, n))
    for j in range(n if columns is None else columns):
        for X, y, w in ((K, q, 0), (C, v, 1)):
            d = np.zeros(n); d[j] = eps
            if w == 0:
                X[:, j] = -(force(q + d, v, k) - force(q - d, v, k)) / (2 * eps)
            else:
                X[:, j] = -(force(q, v + d, k) - force(q, v - d, k)) / (2 * eps)
    return K, C


def integrate(mass: np.ndarray, force: Callable, constraints: Callable, velocity_product: Callable,
              q0, v0, step_s: float, n_steps: int, scheme: GeneralizedAlpha = GeneralizedAlpha(),
              tangent: Callable | None = None, constrained_columns: int | None = None,
              progress: Callable | None = None, should_cancel: Callable | None = None,
              progress_every: int = 500) -> Trajectory:
    """Integrate from (q0, v0); ``force(q, v, k) -> (F, regime)`` is F at step k (time
    k h) with the regime it found: ``regime.mode`` (hashable) keys the iteration matrix,
    ``regime.tyre_loads_n`` (rear, front) is recorded (forces.ForceRegime);
    ``constraints(q) -> (Φ, Φ_q)``, ``velocity_product(q, v) -> (Φ_q q̇)_q q̇``."""
    start = time.perf_counter()
    h = step_s
    am, af, g, b = scheme.coefficients
    bp = (1 - am) / (b * h * h * (1 - af))
    gp = g / (b * h)
    n = q0.size
    nc = n if constrained_columns is None else constrained_columns   # Φ depends on Q[:nc] only
    Q = np.empty((n_steps + 1, n)); V = np.empty_like(Q); A = np.empty_like(Q)
    L = np.empty((n_steps + 1, 3)); R = np.empty(n_steps + 1); T = np.zeros((n_steps + 1, 2))
    q, v = np.array(q0, float), np.array(v0, float)
    phi, J = constraints(q)
    f, regime = force(q, v, 0)
    kkt = np.block([[mass, J.T], [J, np.zeros((3, 3))]])
    sol = np.linalg.solve(kkt, np.concatenate([f, -velocity_product(q, v)]))
    acc, lam = sol[:n], sol[n:]
    aux = acc.copy()
    Q[0], V[0], A[0], L[0], R[0] = q, v, acc, lam, np.abs(phi).max()
    T[0] = regime.tyre_loads_n
    force_only = lambda q, v, k: force(q, v, k)[0]

    def iteration_inverse(q, v, k):
        Kt, Ct = tangents(force_only, q, v, k) if tangent is None else tangent(q, v, k)
        return np.linalg.inv(mass * bp + Ct * gp + Kt)

    active = regime.mode             # regime of the last force evaluation, kept locally
    S_inv = iteration_inverse(q, v, 0)
    cache = {active: S_inv}
    iters = refreshes = 0
    theta = 1.0                      # observed Newton contraction, for the stopping test
    cancelled = False
    k = 0
    for k in range(1, n_steps + 1):
        aux_new = (af * acc - am * aux) / (1 - am) + (1 - af) / (1 - am) * acc
        qn = q + h * v + h * h * ((0.5 - b) * aux + b * aux_new)
        vn = v + h * ((1 - g) * aux + g * aux_new)
        accn, lamn = acc.copy(), lam.copy()
        state = np.array([qn, vn, accn, aux_new])       # updated together: one op
        coef = np.array([1.0, gp, bp, 1.0 / (b * h * h)])[:, None]
        for attempt in range(2):
            prev = np.inf
            for it in range(scheme.max_iter):
                phi, J = constraints(state[0])
                f, regime = force(state[0], state[1], k)
                r = mass @ state[2] + J.T @ lamn - f
                key = regime.mode
                if key != active:            # damper direction / tyre regime changed
                    if key not in cache:
                        cache[key] = iteration_inverse(state[0], state[1], k)
                        theta, prev = 1.0, np.inf    # a cached regime keeps its contraction
                    active, S_inv = key, cache[key]
                y = S_inv @ r
                X = S_inv[:, :nc] @ J[:, :nc].T
                dl = _solve3(J[:, :nc] @ X[:nc], phi - J[:, :nc] @ y[:nc])
                dq = -y - X @ dl
                state += coef * dq
                lamn = lamn + dl
                iters += 1
                size = np.abs(dq).max()
                if prev < np.inf:
                    theta = min(1.0, size / prev) if prev > 0 else 0.0
                prev = size
                # error left after this correction ≈ θ/(1-θ) |ΔQ| (linear convergence)
                if size < scheme.newton_tol or (theta < 0.5 and size * theta / (1 - theta)
                                                < scheme.newton_tol):
                    break
            else:
                if attempt == 0:
                    theta = 1.0
                    S_inv = cache[active] = iteration_inverse(state[0], state[1], k)
                    refreshes += 1
                    continue
                raise RuntimeError(f"generalized-α: Newton did not converge at step {k} "
                                   f"(t = {k * h:.4f} s)")
            break
        qn, vn, accn, aux_new = state
        q, v, acc, aux, lam = qn, vn, accn, aux_new, lamn
        phi, _ = constraints(q)
        Q[k], V[k], A[k], L[k], R[k] = q, v, acc, lam, np.abs(phi).max()
        T[k] = regime.tyre_loads_n       # from the last Newton evaluation (|ΔQ| < tol away)
        if k % progress_every == 0:
            if progress is not None:
                progress(k / n_steps, k * h)
            if should_cancel is not None and should_cancel():
                cancelled = True
                break
    m = k + 1
    return Trajectory(np.arange(m) * h, Q[:m], V[:m], A[:m], L[:m], R[:m], T[:m], iters,
                      refreshes + len(cache),
                      time.perf_counter() - start, cancelled)
