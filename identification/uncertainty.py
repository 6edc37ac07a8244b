"""How well the data determine the fitted parameters (linearised at the optimum).

J is the Jacobian of the weighted residuals with respect to the natural
log-parameters ln x, by central differences (all 2p perturbed sets in one batch
call of the kernel). With s² = Q / (m - p) the covariance of ln x is
s² (JᵀJ)⁻¹, taken through the SVD of J: a direction whose singular value is
below SINGULAR_RTOL · σ_max has infinite variance, and so has every parameter
with a component along it.

*Undetermined* (docs/identification.md): a parameter is undetermined when its
standard error of ln x, computed with the residual scale
σ_ref = max(s, REFERENCE_NOISE · RMS(weighted |measured|)), exceeds
UNDETERMINED_LOG_SE = ln 2; that is, even with 1 % measurement noise the
data could not pin it within a factor of two. The criterion does not depend on
how small the residual happens to be, so it means the same for noise-free
synthetic data and for measurements.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .objectives import Objective
from .space import ParameterSpace

STEP_LOG = 1e-6
SINGULAR_RTOL = 1e-10
REFERENCE_NOISE = 0.01
UNDETERMINED_LOG_SE = math.log(2.0)
#: A parameter within this distance of a bound (unit space) is reported at the bound.
AT_BOUND_UNIT = 1e-6


@dataclass(frozen=True)
class Uncertainty:
    """Standard errors of ln x (p,), correlation (p, p) (NaN where undefined),
    names judged undetermined and names at a bound."""

    standard_errors: np.ndarray
    reference_standard_errors: np.ndarray
    correlation: np.ndarray
    undetermined: tuple[str, ...]
    at_bounds: tuple[str, ...]
    residual_scale: float


def log_jacobian(space: ParameterSpace, objective: Objective, x: np.ndarray) -> np.ndarray:
    """d r / d ln x_j at physical x (p,), shape (m, p)."""
    p = space.size
    steps = np.exp(np.vstack([np.eye(p), -np.eye(p)]) * STEP_LOG)
    r = objective.residuals(space.batch(x[None, :] * steps))
    return (r[:p] - r[p:]).T / (2 * STEP_LOG)


def log_covariance_unit(J: np.ndarray) -> np.ndarray:
    """(JᵀJ)⁻¹ with infinite diagonal (and NaN couplings) along null directions."""
    _, sv, Vt = np.linalg.svd(J, full_matrices=False)
    ok = sv > SINGULAR_RTOL * (sv[0] if sv.size and sv[0] > 0 else 1.0)
    V = Vt.T
    cov = (V[:, ok] / sv[ok] ** 2) @ V[:, ok].T
    null = np.any(np.abs(V[:, ~ok]) > 1e-8, axis=1) if np.any(~ok) else np.zeros(len(V), bool)
    cov[null, :] = np.nan
    cov[:, null] = np.nan
    cov[null, null] = np.inf
    return cov


def assess(space: ParameterSpace, objective: Objective, x: np.ndarray) -> Uncertainty:
    J = log_jacobian(space, objective, x)
    r = objective.residuals(space.batch(x[None, :]))[0]
    m, p = J.shape
    s = math.sqrt(float(r @ r) / (m - p)) if m > p else math.nan
    sigma_ref = max(s if math.isfinite(s) else 0.0, REFERENCE_NOISE * _data_scale(objective))
    cov = log_covariance_unit(J)
    diag = np.diag(cov)
    se = np.sqrt(diag) * s if math.isfinite(s) else np.full(p, np.nan)
    se_ref = np.sqrt(diag) * sigma_ref
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = cov / np.sqrt(np.outer(diag, diag))
    corr[~np.isfinite(corr)] = np.nan
    np.fill_diagonal(corr, np.where(np.isfinite(diag), 1.0, np.nan))
    u = space.to_unit(x)
    names = space.names
    undetermined = tuple(n for n, v in zip(names, se_ref) if not v <= UNDETERMINED_LOG_SE)
    at_bounds = tuple(n for n, v in zip(names, u)
                      if v <= AT_BOUND_UNIT or v >= 1 - AT_BOUND_UNIT)
    return Uncertainty(se, se_ref, corr, undetermined, at_bounds, s)


def _data_scale(objective: Objective) -> float:
    """RMS of the weighted measured moduli over all points."""
    total = count = 0.0
    for c, cw in zip(objective.curves, objective.curve_weights):
        total += float(np.sum(cw * c.weight * np.abs(c.value) ** 2))
        count += len(c.value)
    return math.sqrt(total / count)
