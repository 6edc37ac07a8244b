"""What each kind of job computes: plain JSON in, plain JSON out.

A kind function is ``fn(spec, progress, should_cancel) -> (result, parameter_set_json | None)``;
``progress(fraction, best_objective)`` reports, ``should_cancel()`` is polled and the
function raises :class:`JobStopped` (or the fit's own FitCancelled) when it turns True.
The functions know nothing of the database or Dask (see app/tasks.py).
"""
from __future__ import annotations

from typing import Callable

from models.params import ParameterSet
from models.subject import Subject

from . import compute


class JobStopped(Exception):
    """Raised by a kind function when should_cancel() said stop."""


def frf_batch(spec: dict, progress: Callable, should_cancel: Callable):
    items = []
    for i, item in enumerate(spec["items"]):
        if should_cancel():
            raise JobStopped()
        items.append(compute.frf(item["model"], Subject.from_dict(item["subject"]),
                                 ParameterSet.from_json(item["parameter_set"]),
                                 item["frequency_hz"], [tuple(o) for o in item["outputs"]]))
        progress((i + 1) / len(spec["items"]), None)
    return {"items": items}, None


def calibration(spec: dict, progress: Callable, should_cancel: Callable):
    from identification import Curve, fit
    from models.model import VibratoryModel

    import numpy as np

    curves = [Curve(c["quantity"], np.asarray(c["frequency_hz"]),
                    np.asarray(c["real"]) + 1j * np.asarray(c["imag"]),
                    None if c.get("weight") is None else np.asarray(c["weight"]),
                    c.get("node"), c.get("name", ""))
              for c in spec["curves"]]
    subject = Subject.from_dict(spec["subject"])
    start = None if spec.get("start") is None else ParameterSet.from_json(spec["start"])
    result = fit(spec["model"], subject, curves, method=spec["method"], seed=spec["seed"],
                 vary=spec.get("vary"), fix=spec.get("fix"), bounds=spec.get("bounds"),
                 max_evaluations=spec.get("max_evaluations"), objective=spec["objective"],
                 curve_weights=spec.get("curve_weights"), start=start,
                 progress=progress, should_cancel=should_cancel)
    out = result.to_json()
    params = dict(out["parameter_set"])
    if spec.get("name"):
        params["name"] = spec["name"]
    return out, params


def ride(spec: dict, progress: Callable, should_cancel: Callable):
    from .rides import run_ride
    return run_ride(spec, progress=progress, should_cancel=should_cancel), None


KINDS: dict[str, Callable] = {"frf-batch": frf_batch, "calibration": calibration, "ride": ride}


def check_calibration(spec: dict) -> None:
    """Raise ModelInputError now for what would only fail once the job runs."""
