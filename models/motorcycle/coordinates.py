"""Natural coordinates (Eq. 6.10), the constant mass matrix (Eqs. 6.11-6.17)
and frame points as linear maps of the coordinates.

q = (x31, z31, θ31, x32, z32, s33, c33, x34, z34, θ34): rear wheel centre and
rotation, swing-arm pivot P32, direction cosines of the frame axis u33, front
wheel centre and rotation. Rotations are counter-clockwise (x forward, z up):
a wheel rolling forward has θ̇ = -V/r, as in Eq. 6.28.

A frame point with frame-axis coordinates (X, Z) from P32 is
    x = x32 + c33 X - s33 Z,   z = z32 + s33 X + c33 Z,
linear in q: this is why the mass matrix is constant.
"""
from __future__ import annotations

import numpy as np

N_COORDS = 10
X31, Z31, TH31, X32, Z32, S33, C33, X34, Z34, TH34 = range(N_COORDS)
NAMES = ("x31", "z31", "th31", "x32", "z32", "s33", "c33", "x34", "z34", "th34")


def frame_point_rows(local_m, n: int = N_COORDS) -> tuple[np.ndarray, np.ndarray]:
    """Rows a_x, a_z (n,) with x = a_x·q, z = a_z·q for frame point (X, Z)."""
    X, Z = float(local_m[0]), float(local_m[1])
    ax = np.zeros(n); az = np.zeros(n)
    ax[X32], ax[C33], ax[S33] = 1.0, X, -Z
    az[Z32], az[S33], az[C33] = 1.0, X, Z
    return ax, az


def pitch_row(theta0_rad: float, n: int = N_COORDS) -> np.ndarray:
    """Row giving sin(θ33 - θ0) = s33 cos θ0 - c33 sin θ0, linear in q: the frame
    pitch from the reference used for rotational springs to the frame."""
    r = np.zeros(n)
    r[S33], r[C33] = np.cos(theta0_rad), -np.sin(theta0_rad)
    return r


def mass_matrix(m31: float, i31: float, i32: float, l_sa: float, m33: float, i33: float,
                a33: float, b33: float, m34: float, i34: float) -> np.ndarray:
    """M (10, 10) with T = ½ q̇ᵀ M q̇ (Eqs. 6.11, 6.13, 6.15, 6.17).

    Swing arm: rotational inertia only, θ̇32² = |ṗ32 - ṗ31|²/l_SA² (its mass is
    shared by the rear wheel and frame). Frame: ½ m33 |Ġ33|² + ½ I33 (ṡ² + ċ²).
    """
    M = np.zeros((N_COORDS, N_COORDS))
    M[X31, X31] = M[Z31, Z31] = m31
    M[TH31, TH31] = i31
    M[X34, X34] = M[Z34, Z34] = m34
    M[TH34, TH34] = i34
    for a, b in ((X31, X32), (Z31, Z32)):
        d = np.zeros(N_COORDS); d[b], d[a] = 1.0, -1.0
        M += i32 / l_sa**2 * np.outer(d, d)
    ax, az = frame_point_rows((a33, b33))
    M += m33 * (np.outer(ax, ax) + np.outer(az, az))
    M[S33, S33] += i33
    M[C33, C33] += i33
    return M
