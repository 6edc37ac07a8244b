"""The ride model linearised about steady rolling on a flat road.

With N a basis of the null space of Φ_Q (the 7 + 23 independent motions), the
small-motion equations are, in η with δQ = N η,

    Nᵀ M N η̈ + Nᵀ C_t N η̇ + Nᵀ (K_t + Σ λ_i ∂²Φ_i) N η = Nᵀ (b_k + jω b_c) z_road,

K_t, C_t the force tangents (system.RideModel.tangent), λ the static multipliers
and b_k, b_c the tyre stiffness/damping seen by each wheel's road input.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from .coordinates import N_COORDS, Z31, Z34
from .system import RideModel


@dataclass(frozen=True)
class LinearModel:
    basis: np.ndarray            # N (n, n - 3)
    mass: np.ndarray
    damping: np.ndarray
    stiffness: np.ndarray
    input_rear: tuple[np.ndarray, np.ndarray]    # (b_k, b_c) reduced
    input_front: tuple[np.ndarray, np.ndarray]

    def natural_frequencies_hz(self, floor_hz: float = 0.05) -> np.ndarray:
        """Undamped natural frequencies above ``floor_hz`` (drops the rolling and
        translation modes), ascending."""
        lam = scipy.linalg.eigvals(self.stiffness, self.mass)
        lam = lam[np.isfinite(lam)].real
        f = np.sqrt(np.clip(lam, 0, None)) / (2 * np.pi)
        return np.sort(f[f > floor_hz])

    def response(self, row_full: np.ndarray, frequency_hz, delay_s: float) -> np.ndarray:
        """Acceleration of output ``row_full·Q̈`` per unit road displacement at the
        front wheel, with the rear's input delayed by ``delay_s``, (n_f,) complex."""
        out = []
        r = row_full @ self.basis
        for f in np.atleast_1d(np.asarray(frequency_hz, float)):
            w = 2 * np.pi * f
            D = self.stiffness + 1j * w * self.damping - w * w * self.mass
            b = (self.input_front[0] + 1j * w * self.input_front[1]
                 + (self.input_rear[0] + 1j * w * self.input_rear[1]) * np.exp(-1j * w * delay_s))
            out.append(-w * w * (r @ np.linalg.solve(D, b)))
        return np.array(out)


def constraint_hessian_product(model: RideModel, q, lam, eps: float = 1e-6) -> np.ndarray:
    """Σ λ_i ∂²Φ_i/∂Q² by differences of the analytic Jacobian."""
    n = model.n
    H = np.zeros((n, n))
    for j in range(N_COORDS):
        d = np.zeros(n); d[j] = eps
        H[:, j] = (model.constraints(q + d)[1] - model.constraints(q - d)[1]).T @ lam / (2 * eps)
    return 0.5 * (H + H.T)


def static_multipliers(model: RideModel, q, v) -> np.ndarray:
    """λ at rest from Φ_Qᵀ λ = F (least squares; exact at the equilibrium)."""
    f = model.generalized_force_q(q, v, (0.0, 0.0, 0.0, 0.0))
    _, J = model.constraints(q)
    return np.linalg.lstsq(J.T, f, rcond=None)[0]


def linearise(model: RideModel, speed_m_s: float) -> LinearModel:
    q = model.q_static
    v = model.rolling_velocity(speed_m_s)
    K, C = model.tangent(q, v, (0.0, 0.0, 0.0, 0.0))
    lam = static_multipliers(model, q, v)
    K = K + constraint_hessian_product(model, q, lam)
    _, J = model.constraints(q)
    N = scipy.linalg.null_space(J)
    p = model.params
    inputs = []
    for z, k, c in ((Z31, p.stiffness_rear_tyre_n_per_m, p.damping_rear_tyre_n_s_per_m),
                    (Z34, p.stiffness_front_tyre_n_per_m, p.damping_front_tyre_n_s_per_m)):
        e = np.zeros(model.n); e[z] = 1.0
        inputs.append((N.T @ (k * e), N.T @ (c * e)))
    return LinearModel(N, N.T @ model.mass @ N, N.T @ C @ N, N.T @ K @ N, inputs[0], inputs[1])
