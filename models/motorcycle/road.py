"""Road profiles z(s) along the travelled distance s (m) and the wheel inputs.

The front wheel meets the road at s = V t and the rear wheel at s = V t - wheelbase:
the rear sees the front's input delayed by wheelbase / V. Ahead of s = 0 the
road is flat (both wheels start on it in static equilibrium).

ISO 8608 random profiles: one-sided displacement PSD G_d(n) = G_d(n0) (n/n0)^-w,
n0 = 0.1 cycle/m, w = 2, G_d(n0) the geometric mean of the class (A: 16e-6 m³,
x4 per class to H), over ISO 8608's band 0.011 <= n <= 2.83 cycle/m, as a sum
of cosines with uniform random phases from the seed (amplitudes sqrt(2 G_d Δn),
Δn = 1 / profile length), faded in over the first ``fade_m`` metres.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import ModelInputError

ISO8608_CLASSES = "ABCDEFGH"
ISO8608_N0_CYCLES_PER_M = 0.1
ISO8608_WAVINESS = 2.0
ISO8608_BAND_CYCLES_PER_M = (0.011, 2.83)


def iso8608_gd_m3(road_class: str) -> float:
    """Geometric-mean G_d(n0) of class A..H in m³ (16e-6 x 4^i)."""
    if road_class not in ISO8608_CLASSES:
        raise ModelInputError(f"ISO 8608 road class must be one of A..H, got {road_class!r}",
                              field="road")
    return 16e-6 * 4.0 ** ISO8608_CLASSES.index(road_class)


def _positive(name: str, value: float) -> float:
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
        raise ModelInputError(f"{name} must be a finite number > 0, got {value!r}", field=name)
    return float(value)


@dataclass(frozen=True)
class SineRoad:
    """z = A sin(2π s / L) for s >= 0."""

    amplitude_m: float
    wavelength_m: float

    def __post_init__(self) -> None:
        _positive("road amplitude_m", self.amplitude_m)
        _positive("road wavelength_m", self.wavelength_m)

    def profile(self, s_m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        k = 2 * math.pi / self.wavelength_m
        on = s_m >= 0
        return (np.where(on, self.amplitude_m * np.sin(k * s_m), 0.0),
                np.where(on, self.amplitude_m * k * np.cos(k * s_m), 0.0))


@dataclass(frozen=True)
class BumpRoad:
    """A (1 - cos) bump of height H and length L starting ``start_m`` ahead."""

    height_m: float
    length_m: float
    start_m: float = 2.0

    def __post_init__(self) -> None:
        _positive("bump height_m", self.height_m)
        _positive("bump length_m", self.length_m)

    def profile(self, s_m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        x = (s_m - self.start_m) / self.length_m
        on = (x >= 0) & (x <= 1)
        k = 2 * math.pi / self.length_m
        return (np.where(on, 0.5 * self.height_m * (1 - np.cos(2 * math.pi * x)), 0.0),
                np.where(on, 0.5 * self.height_m * k * np.sin(2 * math.pi * x), 0.0))


@dataclass(frozen=True)
class Iso8608Road:
    road_class: str
    seed: int
    length_m: float
    spacing_m: float = 0.01
    fade_m: float = 5.0
    _grid: tuple = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        gd0 = iso8608_gd_m3(self.road_class)
        _positive("road length_m", self.length_m)
        n = int(2 ** math.ceil(math.log2(self.length_m / self.spacing_m + 2)))
        span = n * self.spacing_m
        k = np.arange(n // 2 + 1)
        nu = k / span
        lo, hi = ISO8608_BAND_CYCLES_PER_M
        band = (nu >= lo) & (nu <= hi)
        amp = np.zeros_like(nu)
        amp[band] = np.sqrt(2 * gd0 * (nu[band] / ISO8608_N0_CYCLES_PER_M) ** -ISO8608_WAVINESS / span)
        phase = np.random.default_rng(self.seed).uniform(0, 2 * math.pi, nu.size)
        X = 0.5 * n * amp * np.exp(1j * phase)
        z = np.fft.irfft(X, n)
        dz = np.fft.irfft(X * 2j * math.pi * nu, n)
        object.__setattr__(self, "_grid", (np.arange(n) * self.spacing_m, z, dz))

    def profile(self, s_m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        s_grid, z, dz = self._grid
        if np.max(s_m) > s_grid[-1]:
            raise ModelInputError(f"ISO 8608 profile is {s_grid[-1]:.1f} m long; asked at "
                                  f"s = {np.max(s_m):.1f} m", field="duration_s")
        zi, dzi = np.interp(s_m, s_grid, z), np.interp(s_m, s_grid, dz)
        x = np.clip(s_m / self.fade_m, 0.0, 1.0)           # the fade-in window, not the input
        w = 0.5 * (1 - np.cos(math.pi * x))
        dw = np.where((s_m > 0) & (s_m < self.fade_m),
                      0.5 * math.pi / self.fade_m * np.sin(math.pi * x), 0.0)
        on = s_m >= 0
        return np.where(on, w * zi, 0.0), np.where(on, w * dzi + dw * zi, 0.0)


def wheel_inputs(road, speed_m_s: float, wheelbase_m: float, time_s: np.ndarray) -> np.ndarray:
    """(n_t, 4): z_rear, ż_rear, z_front, ż_front at the given times."""
    s_front = speed_m_s * np.asarray(time_s, float)
    zf, sf = road.profile(s_front)
    zr, sr = road.profile(s_front - wheelbase_m)
    return np.column_stack([zr, speed_m_s * sr, zf, speed_m_s * sf])


def parse_road(text: str, *, seed: int = 0, length_m: float = 1000.0):
    """'sine:A,L' (m) | 'bump:H,L' (m) | 'iso8608:C' (class A..H)."""
    kind, _, args = str(text).partition(":")
    try:
        if kind == "sine":
            a, wl = (float(x) for x in args.split(","))
            return SineRoad(a, wl)
        if kind == "bump":
            hh, ll = (float(x) for x in args.split(","))
            return BumpRoad(hh, ll)
    except ValueError as exc:
        if isinstance(exc, ModelInputError):
            raise
        raise ModelInputError(f"road {text!r}: expected {kind}:<number>,<number> in metres",
                              field="road") from None
    if kind == "iso8608":
        return Iso8608Road(args.strip(), seed, length_m)
    raise ModelInputError(f"road must be sine:A,L | bump:H,L | iso8608:<A..H>, got {text!r}",
                          field="road")
