"""Acceleration ratios against excitation frequency from a stepped-sine sweep
(the thesis's Figs. 6.3, 6.4): for each frequency f a sine road of wavelength
V/f, simulated past its transient; the ratio is the fundamental (lock-in)
amplitude of an output acceleration over the road's, A (2π f)², at the front.
Pitch ratios are in rad/s² per m/s² (rad/m).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ModelInputError
from .integrator import GeneralizedAlpha
from .ride import DEFAULT_STEP_S, simulate
from .road import SineRoad
from .system import RideModel


@dataclass(frozen=True)
class SweepResult:
    frequency_hz: np.ndarray
    ratios: dict                 # output name -> complex ratio per frequency
    max_constraint_residual: float


def lock_in(signal: np.ndarray, time_s: np.ndarray, frequency_hz: float) -> complex:
    """Complex amplitude of the e^{jωt} component over a whole number of cycles."""
    w = 2 * np.pi * frequency_hz
    return complex(2 * np.mean(signal * np.exp(-1j * w * time_s)))


def sweep(model: RideModel, speed_m_s: float, frequency_hz, amplitude_m: float = 0.005, *,
          settle_s: float = 4.0, cycles: int = 8, step_s: float = DEFAULT_STEP_S,
          scheme: GeneralizedAlpha = GeneralizedAlpha(), progress=None, should_cancel=None) -> SweepResult:
    f = np.atleast_1d(np.asarray(frequency_hz, float))
    if f.size == 0 or np.any(~np.isfinite(f)) or np.any(f <= 0):
        raise ModelInputError("sweep frequency_hz must be finite numbers > 0", field="frequency_hz")
    if not speed_m_s > 0:
        raise ModelInputError(f"sweep speed_m_s must be > 0, got {speed_m_s}", field="speed_m_s")
    names = ["frame_cg", "frame_pitch", "seat"] + (["head"] if model.rider is not None else [])
    ratios = {n: np.zeros(f.size, complex) for n in names}
    worst = 0.0
    for i, fi in enumerate(f):
        settle = np.ceil(settle_s * fi) / fi
        res = simulate(model, SineRoad(amplitude_m, speed_m_s / fi), speed_m_s, settle + cycles / fi,
                       step_s=step_s, scheme=scheme)
        keep = res.time_s >= settle - 1e-12
        t = res.time_s[keep]
        a_in = amplitude_m * (2 * np.pi * fi) ** 2
        sig = dict(res.accelerations_m_s2, frame_pitch=res.pitch_acceleration_rad_s2)
        for n in names:
            # road z = A sin(ωt) has acceleration -A ω² sin(ωt) = A ω² e^{jωt}·j (phase ref)
            ratios[n][i] = lock_in(sig[n][keep], t, fi) / (1j * a_in)
        worst = max(worst, res.max_constraint_residual)
        if progress is not None:
            progress((i + 1) / f.size, float(fi))
        if should_cancel is not None and should_cancel():
            f = f[: i + 1]
            ratios = {n: r[: i + 1] for n, r in ratios.items()}
            break
    return SweepResult(f, ratios, worst)
