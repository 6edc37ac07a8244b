"""The Jaya algorithm (Rao 2016) as a pymoo Algorithm, vectorised over the population.

Each generation moves every candidate towards the best and away from the worst:

    x' = x + r1 (x_best - |x|) - r2 (x_worst - |x|),   r1, r2 ~ U(0, 1) per variable,

and keeps x' only if it is better (feasibility first, then objective, the rule
pymoo's single-objective survival uses). No algorithm-specific parameters
besides the population size. Points leaving the box are set to its bounds.
"""
from __future__ import annotations

import numpy as np
from pymoo.core.algorithm import Algorithm
from pymoo.core.initialization import Initialization
from pymoo.core.population import Population
from pymoo.operators.repair.to_bound import set_to_bounds_if_outside
from pymoo.operators.sampling.rnd import FloatRandomSampling
from pymoo.util.display.single import SingleObjectiveOutput


def _rank_keys(pop: Population) -> tuple[np.ndarray, np.ndarray]:
    F, cv = pop.get("F", "cv")
    return F[:, 0], cv.reshape(-1)


def _better(new: Population, old: Population) -> np.ndarray:
    """Elementwise: new[i] beats old[i] by constraint violation, then objective."""
    f_new, cv_new = _rank_keys(new)
    f_old, cv_old = _rank_keys(old)
    return (cv_new < cv_old) | ((cv_new == cv_old) & (f_new < f_old))


class Jaya(Algorithm):
    def __init__(self, pop_size: int = 50, sampling=FloatRandomSampling(),
                 output=SingleObjectiveOutput(), **kwargs):
        super().__init__(output=output, **kwargs)
        self.pop_size = pop_size
        self.initialization = Initialization(sampling)

    def _initialize_infill(self):
        return self.initialization.do(self.problem, self.pop_size, algorithm=self,
                                      random_state=self.random_state)

    def _infill(self):
        X = self.pop.get("X")
        f, cv = _rank_keys(self.pop)
        order = np.lexsort([f, cv])
        best, worst = X[order[0]], X[order[-1]]
        r1, r2 = self.random_state.random((2, *X.shape))
        Xn = X + r1 * (best - np.abs(X)) - r2 * (worst - np.abs(X))
        return Population.new(X=set_to_bounds_if_outside(Xn, self.problem.xl, self.problem.xu))

    def _advance(self, infills=None, **kwargs):
        keep = _better(infills, self.pop)
        n = len(self.pop)
        both = Population.merge(self.pop, infills)
        self.pop = both[np.where(keep, np.arange(n) + n, np.arange(n))]
