"""Population methods through pymoo: ``ga`` (pymoo's GA) and ``jaya`` (jaya.py).

Both run on :class:`~identification.problem.FitProblem`, so they share pymoo's
termination (``n_eval``), constraint handling and callbacks. The initial
population is a Latin hypercube in the unit box plus the start set's point, so
a good start (e.g. the thesis's values) is never lost.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pymoo.algorithms.soo.nonconvex.ga import GA
from pymoo.optimize import minimize

from .jaya import Jaya
from .monitor import Monitor
from .problem import FitProblem

GA_POP_SIZE = 200
JAYA_POP_SIZE = 50
#: Candidates handed on to IPOPT by ``hybrid`` must differ by this much in unit space.
DISTINCT_UNIT = 0.05


@dataclass(frozen=True)
class StageOutcome:
    """Best points of a stage, best first, (k, size) in unit space; iterations run."""

    candidates: np.ndarray
    iterations: int


def initial_population(n: int, start_u: np.ndarray, seed: int) -> np.ndarray:
    """The start set's point and n - 1 Latin-hypercube points in the unit box, (n, size)."""
    rng = np.random.default_rng(seed)
    p = len(start_u)
    strata = rng.permuted(np.tile(np.arange(n - 1), (p, 1)), axis=1).T
    return np.vstack([start_u, (strata + rng.random((n - 1, p))) / (n - 1)])


def algorithm_for(method: str, start_u: np.ndarray, seed: int):
    if method == "ga":
        X = initial_population(GA_POP_SIZE, start_u, seed)
        return GA(pop_size=GA_POP_SIZE, sampling=X, eliminate_duplicates=True)
    if method == "jaya":
        return Jaya(pop_size=JAYA_POP_SIZE, sampling=initial_population(JAYA_POP_SIZE, start_u, seed))
    raise ValueError(f"not a pymoo method: {method}")


def distinct_best(X: np.ndarray, F: np.ndarray, k: int) -> np.ndarray:
    """Up to k rows of X, best F first, pairwise at least DISTINCT_UNIT apart (max-norm)."""
    chosen: list[np.ndarray] = []
    for i in np.argsort(F):
        if all(np.max(np.abs(X[i] - c)) >= DISTINCT_UNIT for c in chosen):
            chosen.append(X[i])
        if len(chosen) == k:
            break
    return np.array(chosen)


def run(method: str, monitor: Monitor, *, budget: int, seed: int, keep: int = 1) -> StageOutcome:
    """Run ``ga`` or ``jaya`` for ``budget`` evaluations."""
    start_u = monitor.space.to_unit(monitor.space.start_values)
    res = minimize(FitProblem(monitor), algorithm_for(method, start_u, seed), ("n_eval", budget),
                   seed=seed, copy_algorithm=False, verbose=False)
    pop = res.algorithm.pop
    X, F, cv = pop.get("X"), pop.get("F")[:, 0], pop.get("cv").reshape(-1)
    F = np.where(cv > 0, np.inf, F)
    candidates = distinct_best(X, F, keep)
    if monitor.best_u is not None:
        candidates = np.vstack([monitor.best_u, candidates])
        candidates = distinct_best(candidates, np.arange(len(candidates), dtype=float), keep)
    return StageOutcome(candidates, int(res.algorithm.n_iter))
