"""Constraints Eq. 6.8 (a), (b) and B.5 (the printed 6.8 (c) has a sign slip) and
their Jacobian, evaluated on the first 10 (natural) coordinates."""
from __future__ import annotations

import math

import numpy as np

from .coordinates import C33, S33, X31, X32, X34, Z31, Z32, Z34


def constraints(q, l_sa: float, l_m: float, caster_rad: float, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Φ (3,) and Φ_q (3, n).

    β1 = s² + c² - 1 (unit u33) · β2 = |P32 - G31|² - l_SA² (rigid swing arm) ·
    β3 = P32G34 · p̂ - l with p̂ = (c cosε - s sinε, s cosε + c sinε): G34 on the
    steering axis (Appendix B).
    """
    s, c = q[S33], q[C33]
    dx, dz = q[X32] - q[X31], q[Z32] - q[Z31]
    ex, ez = q[X34] - q[X32], q[Z34] - q[Z32]
    ce, se = math.cos(caster_rad), math.sin(caster_rad)
    px, pz = c * ce - s * se, s * ce + c * se
    phi = np.array([s * s + c * c - 1.0, dx * dx + dz * dz - l_sa * l_sa, ex * px + ez * pz - l_m])
    J = np.zeros((3, n))
    J[0, S33], J[0, C33] = 2 * s, 2 * c
    J[1, X31], J[1, Z31], J[1, X32], J[1, Z32] = -2 * dx, -2 * dz, 2 * dx, 2 * dz
    J[2, X32], J[2, Z32], J[2, X34], J[2, Z34] = -px, -pz, px, pz
    J[2, S33] = -ex * se + ez * ce
    J[2, C33] = ex * ce + ez * se
    return phi, J


def velocity_product(q, v, caster_rad: float) -> np.ndarray:
    """(Φ_q q̇)_q q̇ (3,): the term the constraints add once differentiated twice
    (Eq. 6.33's Q_d = -this)."""
    ce, se = math.cos(caster_rad), math.sin(caster_rad)
    ds, dc = v[S33], v[C33]
    ddx, ddz = v[X32] - v[X31], v[Z32] - v[Z31]
    dex, dez = v[X34] - v[X32], v[Z34] - v[Z32]
    dpx, dpz = dc * ce - ds * se, ds * ce + dc * se
    return np.array([2 * (ds * ds + dc * dc), 2 * (ddx * ddx + ddz * ddz), 2 * (dex * dpx + dez * dpz)])
