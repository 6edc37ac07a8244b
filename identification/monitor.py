"""Counting, progress, cancellation and the best point seen, shared by every method.

Every objective evaluation of every method goes through :meth:`Monitor.evaluate`
(one call per batch), so evaluation counts, the progress callback and the
cancel hook behave the same for GA, Jaya, CMA-ES and IPOPT.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from .objectives import Objective
from .space import ParameterSpace

#: Minimum time between two progress calls (the final call is always made).
PROGRESS_INTERVAL_S = 0.2
#: Order constraints count as met within this margin of ln a - ln b.
FEASIBILITY_TOL = 1e-9


class FitCancelled(Exception):
    """Raised by :func:`identification.fit` when ``should_cancel()`` returned True."""


@dataclass
class Monitor:
    """Mutable bookkeeping of one fit. ``stage`` maps this stage's evaluations to a
    fraction of the whole fit: fraction = start + span · min(1, evals / budget)."""

    space: ParameterSpace
    objective: Objective
    progress: Callable[[float, float], None] | None = None
    should_cancel: Callable[[], bool] | None = None
    evaluations: int = 0
    best_value: float = np.inf
    best_u: np.ndarray | None = None
    stage_start: float = 0.0
    stage_span: float = 1.0
    stage_budget: int = 1
    stage_evaluations: int = 0
    _last_report_s: float = field(default=-np.inf, repr=False)

    def begin_stage(self, start: float, span: float, budget: int) -> None:
        self.stage_start, self.stage_span = start, span
        self.stage_budget, self.stage_evaluations = max(int(budget), 1), 0

    def check_cancel(self) -> None:
        if self.should_cancel is not None and self.should_cancel():
            raise FitCancelled(f"fit cancelled after {self.evaluations} evaluations")

    def evaluate(self, u: np.ndarray) -> np.ndarray:
        """Objective values (B,) for unit-space points u (B, size)."""
        self.check_cancel()
        u = np.atleast_2d(u)
        values = self.objective.values(self.space.batch(self.space.from_unit(u)))
        self.record(u, values)
        return values

    def record(self, u: np.ndarray, values: np.ndarray, count: int | None = None) -> None:
        n = len(values) if count is None else count
        self.evaluations += n
        self.stage_evaluations += n
        ok = self.feasible(u)
        if np.any(ok):
            i = np.flatnonzero(ok)[np.argmin(values[ok])]
            if values[i] < self.best_value:
                self.best_value, self.best_u = float(values[i]), np.array(u[i], float)
        self.report()

    def feasible(self, u: np.ndarray) -> np.ndarray:
        if not self.space.order:
            return np.ones(len(u), bool)
        return np.all(self.space.order_violation(u) <= FEASIBILITY_TOL, axis=1)

    @property
    def fraction(self) -> float:
        done = min(1.0, self.stage_evaluations / self.stage_budget)
        return self.stage_start + self.stage_span * done

    def report(self, force: bool = False, current: float = np.inf) -> None:
        """Call ``progress`` (at most every PROGRESS_INTERVAL_S unless forced); ``current``
        is an objective value seen but not recorded (an IPOPT iterate)."""
        now = time.perf_counter()
        if self.progress is None or not (force or now - self._last_report_s >= PROGRESS_INTERVAL_S):
            return
        self._last_report_s = now
        self.progress(min(self.fraction, 1.0), float(min(self.best_value, current)))
