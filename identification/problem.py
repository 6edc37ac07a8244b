"""The fit as a pymoo Problem: the whole population in one kernel call.

Variables are the unit-scaled log-parameters u in [0, 1] (see space.py); the
order constraints are pymoo inequality constraints G = A u + b <= 0.
"""
from __future__ import annotations

import numpy as np
from pymoo.core.problem import Problem

from .monitor import Monitor


class FitProblem(Problem):
    def __init__(self, monitor: Monitor):
        space = monitor.space
        super().__init__(n_var=space.size, n_obj=1, n_ieq_constr=len(space.order),
                         xl=np.zeros(space.size), xu=np.ones(space.size))
        self.monitor = monitor

    def _evaluate(self, u, out, *args, **kwargs):
        out["F"] = self.monitor.evaluate(u)[:, None]
        if self.n_ieq_constr:
            out["G"] = self.monitor.space.order_violation(u)
