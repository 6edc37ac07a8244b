"""The truncated-ellipsoid finite element (thesis section 4.1-4.2, Eqs. 4.10-4.28).

The shape functions are the 5-term series of Eqs. 4.10/4.11 in the natural
coordinate ξ = z/d; the element matrices are integrated over ξ ∈ [-1, 1] with
the cross-section A(ξ) = π a b (1 - (d/c)² ξ²) by Gauss-Legendre quadrature,
not typed in. With d = 0.95 c this gives (MODEL-NOTES):

    M = π ρ a b d [[0.3921, 0.3071], [0.3071, 0.3921]]
    K = π E a b / (3.6773 d) [[1, -1], [-1, 1]]      (the printed 3.6733 is a typo)
    ∫ ρ N_A dv = ∫ ρ N_B dv = 0.69917 π ρ a b d       (Eq. 4.40)
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from .segments import TRUNCATION

N_TERMS = 5          # terms of the Taylor series of Eq. 4.7
N_GAUSS = 16         # exact for the degree-20 integrands


def _series(xi: np.ndarray, r: float) -> tuple[np.ndarray, np.ndarray]:
    """P(ξ) = Σ r^(2k+1) ξ^(2k+1)/(2k+1) and its derivative P'(ξ)."""
    p = np.zeros_like(xi)
    dp = np.zeros_like(xi)
    for k in range(N_TERMS):
        n = 2 * k + 1
        p += r**n * xi**n / n
        dp += r**n * xi ** (n - 1)
    return p, dp


def shape_functions(xi, r: float = TRUNCATION) -> tuple[np.ndarray, np.ndarray]:
    """N_A(ξ), N_B(ξ) of Eqs. 4.11/4.10; N_A(-1) = N_B(1) = 1, N_A + N_B = 1."""
    xi = np.asarray(xi, float)
    p, _ = _series(xi, r)
    s = 2 * _series(np.array(1.0), r)[0]        # 3.1207 for r = 0.95
    return (s - 2 * p) / (2 * s), (s + 2 * p) / (2 * s)


def strain_factor(xi, r: float = TRUNCATION) -> np.ndarray:
    """d·dN_B/dz (Eq. 4.14 times d): B = strain_factor / d · [-1, 1]."""
    xi = np.asarray(xi, float)
    _, dp = _series(xi, r)
    s = 2 * _series(np.array(1.0), r)[0]
    return 2 * dp / (2 * s)


@dataclass(frozen=True)
class ElementConstants:
    """Dimensionless integrals of the element (for a given truncation d/c).

    mass_diag, mass_off: M = π ρ a b d [[diag, off], [off, diag]];
    stiffness_divisor: K = π E a b / (divisor · d) [[1, -1], [-1, 1]];
    inertia: ∫ A N_A dz / (π a b d).
    """

    mass_diag: float
    mass_off: float
    stiffness_divisor: float
    inertia: float


@lru_cache(maxsize=8)
def element_constants(r: float = TRUNCATION) -> ElementConstants:
    xi, wq = np.polynomial.legendre.leggauss(N_GAUSS)
    area = 1.0 - r * r * xi * xi                 # A(ξ) / (π a b)
    na, nb = shape_functions(xi, r)
    bf = strain_factor(xi, r)
    return ElementConstants(
        mass_diag=float(np.sum(wq * area * na * na)),
        mass_off=float(np.sum(wq * area * na * nb)),
        stiffness_divisor=float(1.0 / np.sum(wq * area * bf * bf)),
        inertia=float(np.sum(wq * area * na)),
    )
