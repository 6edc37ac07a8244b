"""Local refinement without CasADi: scipy's trust-region least squares with
Jacobians by batched central differences (all 2p perturbed sets in one kernel
call). ``hybrid`` uses it where the CasADi backend cannot express the model
(Rayleigh damping with per-mode factors); order constraints are not enforced
here, so a result that violates them is discarded.
"""
from __future__ import annotations

import numpy as np
from scipy.optimize import least_squares

from .ipopt import LocalOutcome
from .monitor import Monitor

STEP_UNIT = 1e-7
MAX_NFEV = 200


def _jacobian(monitor: Monitor, u: np.ndarray) -> np.ndarray:
    space, obj = monitor.space, monitor.objective
    p = space.size
    E = np.eye(p) * STEP_UNIT
    U = np.vstack([u + E, u - E])
    monitor.check_cancel()
    r = obj.residuals(space.batch(space.from_unit(U)))
    monitor.evaluations += 2 * p
    return (r[:p] - r[p:]).T / (2 * STEP_UNIT)


def _residuals(monitor: Monitor, u: np.ndarray) -> np.ndarray:
    monitor.check_cancel()
    r = monitor.objective.residuals(monitor.space.batch(monitor.space.from_unit(u[None, :])))
    monitor.record(u[None, :], np.array([r[0] @ r[0]]))
    return r[0]


def solve(monitor: Monitor, starts: np.ndarray) -> LocalOutcome:
    best, iterations, before = None, 0, monitor.evaluations
    for u0 in np.atleast_2d(starts):
        sol = least_squares(lambda u: _residuals(monitor, u), u0, lambda u: _jacobian(monitor, u),
                            bounds=(0.0, 1.0), method="trf", x_scale="jac", max_nfev=MAX_NFEV,
                            xtol=1e-15, ftol=1e-15, gtol=1e-15)
        iterations += int(sol.nfev)
        value = float(2 * sol.cost)
        feasible = bool(monitor.feasible(sol.x[None, :])[0])
        if feasible and (best is None or value < best[0]):
            best = (value, sol.x)
    if best is None:
        best = (float(monitor.best_value), monitor.best_u)
    return LocalOutcome(best[1], best[0], iterations, monitor.evaluations - before)
