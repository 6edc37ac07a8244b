"""Modal damping from transmissibility peaks (thesis section 3.5, Eqs. 3.20-3.29).

Three tools: the iterative scheme of section 3.5.2 exactly as written, a
least-squares fit of the single-DOF transmissibility (Eq. 3.20) to measured
points around a peak, and Rayleigh α, β from two (f, ξ) pairs (Eq. 3.29 with
f in Hz, the thesis's convention).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from .errors import ModelInputError


def sdof_transmissibility(r, damping_ratio):
    """|TR| of a single-DOF system under support motion (Eq. 3.20), r = ω/ω_n."""
    r = np.asarray(r, float)
    two_xi_r = 2.0 * damping_ratio * r
    return np.sqrt((1 + two_xi_r**2) / ((1 - r * r) ** 2 + two_xi_r**2))


def peak_frequency_ratio(damping_ratio: float) -> float:
    """r at the peak of |TR| (Eq. 3.21/3.25): sqrt(sqrt(1 + 8ξ²) - 1) / (2ξ)."""
    xi = damping_ratio
    return math.sqrt(math.sqrt(1 + 8 * xi * xi) - 1) / (2 * xi)


def natural_frequency_from_peak(peak_frequency_hz: float, damping_ratio: float) -> float:
    """Eq. 3.26: ω_n = ω_pk / r_pk(ξ)."""
    return peak_frequency_hz / peak_frequency_ratio(damping_ratio)


def peak_transmissibility(damping_ratio: float) -> float:
    """|TR| at its peak for damping ratio ξ (Eq. 3.20 at Eq. 3.21)."""
    return float(sdof_transmissibility(peak_frequency_ratio(damping_ratio), damping_ratio))


@dataclass(frozen=True)
class PeakDamping:
    damping_ratio: float
    natural_frequency_hz: float
    iterations: int
    peak_transmissibility: float       # Eq. 3.20 at the estimated ξ (the post-hoc check)


def _point(name: str, point) -> tuple[float, float]:
    try:
        f, tr = (float(v) for v in point)
    except (TypeError, ValueError):
        raise ModelInputError(f"{name} must be a pair (frequency_hz, TR), got {point!r}",
                              field=name) from None
    if not (math.isfinite(f) and f > 0):
        raise ModelInputError(f"{name} frequency must be > 0 Hz, got {f}", field=name)
    if not (math.isfinite(tr) and tr > 1):
        raise ModelInputError(f"{name} transmissibility must be > 1 (a resonance peak), got {tr}",
                              field=name)
    return f, tr


def _side_ratio(r: float, tr: float) -> float:
    """Eq. 3.24: ξ = |1/(2r) · sqrt(((1 - r²)² TR² - 1) / (1 - TR²))|."""
    return abs(math.sqrt(abs(((1 - r * r) ** 2 * tr * tr - 1) / (1 - tr * tr))) / (2 * r))


def iterative_peak_damping(peak, left, right, *, initial_damping_ratio: float = 0.1,
                           tolerance: float = 1e-3, max_iterations: int = 500) -> PeakDamping:
    """Section 3.5.2, Eqs. 3.24-3.28, as written: from ξ⁽ᵏ⁾ get ω_n (Eq. 3.26), then ξ
    at each side point (Eq. 3.27, each with its own TR), and their mean (Eq. 3.28),
    until successive ξ differ by less than ``tolerance``.
    """
    f_pk, _ = _point("peak", peak)
    f1, tr1 = _point("left", left)
    f2, tr2 = _point("right", right)
    if not f1 < f_pk < f2:
        raise ModelInputError(
            f"expected left frequency < peak frequency < right frequency, got "
            f"{f1} < {f_pk} < {f2}", field="left")
    if not initial_damping_ratio > 0:
        raise ModelInputError(f"initial_damping_ratio must be > 0, got {initial_damping_ratio}",
                              field="initial_damping_ratio")
    xi = initial_damping_ratio
    for k in range(1, max_iterations + 1):
        fn = natural_frequency_from_peak(f_pk, xi)
        new = 0.5 * (_side_ratio(f1 / fn, tr1) + _side_ratio(f2 / fn, tr2))
        if abs(new - xi) < tolerance:
            xi = new
            return PeakDamping(xi, natural_frequency_from_peak(f_pk, xi), k, peak_transmissibility(xi))
        xi = new
    raise ModelInputError(f"the iterative scheme did not converge in {max_iterations} iterations "
                          f"(last ξ = {xi:.4g}); check that the points surround one peak")


def fit_sdof_peak(frequency_hz, transmissibility, *, initial_damping_ratio: float = 0.3) -> PeakDamping:
    """Least-squares fit of |TR| of Eq. 3.20 (ξ and f_n) to points around one peak."""
    f = np.asarray(frequency_hz, float)
    tr = np.asarray(transmissibility, float)
    if f.shape != tr.shape or f.ndim != 1 or f.size < 3:
        raise ModelInputError("fit_sdof_peak needs at least 3 (frequency_hz, TR) points",
                              field="points")
    if not (np.all(np.isfinite(f)) and np.all(f > 0) and np.all(np.isfinite(tr)) and np.all(tr > 0)):
        raise ModelInputError("fit_sdof_peak: frequencies and TR values must be finite and > 0",
                              field="points")
    from scipy.optimize import least_squares          # imported here: keeps the CLI start fast

    f0 = float(f[np.argmax(tr)])

    def residual(p):
        xi, fn = np.exp(p)
        return sdof_transmissibility(f / fn, xi) - tr

    sol = least_squares(residual, np.log([initial_damping_ratio, f0]), method="lm")
    xi, fn = (float(v) for v in np.exp(sol.x))
    return PeakDamping(xi, fn, int(sol.nfev), peak_transmissibility(xi))


def rayleigh_from_modes(modes) -> tuple[float, float]:
    """α, β of Eq. 3.29 (f in Hz) through two (frequency_hz, damping_ratio) pairs."""
    modes = [tuple(float(v) for v in m) for m in modes]
    if len(modes) != 2:
        raise ModelInputError(f"Rayleigh α, β need exactly two (frequency_hz, ξ) pairs, got {len(modes)}; "
                              "use identification.rayleigh_least_squares for three or more",
                              field="mode")
    (f1, x1), (f2, x2) = modes
    for f, x in modes:
        if not (math.isfinite(f) and f > 0 and math.isfinite(x) and x >= 0):
            raise ModelInputError(f"mode (frequency_hz, ξ) must have f > 0 and ξ >= 0, got ({f}, {x})",
                                  field="mode")
    if f1 == f2:
        raise ModelInputError(f"the two modes must have different frequencies, got {f1} twice",
                              field="mode")
    A = np.array([[1 / (2 * f1), f1 / 2], [1 / (2 * f2), f2 / 2]])
    alpha, beta = np.linalg.solve(A, [x1, x2])
    return float(alpha), float(beta)
