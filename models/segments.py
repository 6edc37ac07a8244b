"""Truncated-ellipsoid body segments (thesis section 3.1, Table A, Eq. 3.1).

All lengths returned here are in metres, masses in kg.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .subject import Subject

#: The 15 segments in the thesis's order (Fig. 3.1, Table 4.1).
SEGMENT_NAMES: tuple[str, ...] = (
    "H", "N", "UT", "RUA", "LUA", "RLA", "LLA", "CT", "LT",
    "RUL", "LUL", "RLL", "LLL", "RF", "LF",
)

#: Symmetry groups (Eqs. 3.12, 4.43): the right/left pairs share parameters.
SYMMETRY_GROUPS: dict[str, tuple[str, ...]] = {
    "H": ("H",), "N": ("N",), "UT": ("UT",), "UA": ("RUA", "LUA"),
    "LA": ("RLA", "LLA"), "CT": ("CT",), "LT": ("LT",), "UL": ("RUL", "LUL"),
    "LL": ("RLL", "LLL"), "F": ("RF", "LF"),
}

#: Truncation ratio d/c for every ellipsoid (section 3.1, 4.1).
TRUNCATION = 0.95

TWO_PI = 2.0 * math.pi


def _semi_axes_cm(s: Subject) -> dict[str, tuple[float, float, float]]:
    """Table A: semi-axes (a, b, c) of each segment in cm."""
    L = s.length_cm
    head = (L(7) / 2, L(7) / 2, L(6) / 2)
    neck = (L(9) / TWO_PI, L(9) / TWO_PI, (L(1) - L(2) - L(6)) / 2)
    upper_torso = (L(12) / 2, L(11) / 2, L(17) / 2)
    upper_arm = (L(19) / TWO_PI, L(19) / TWO_PI, L(17) / 2)
    lower_arm = (L(21) / TWO_PI, L(21) / TWO_PI, L(18) / 2)
    central_torso = (L(14) / 2, L(13) / 2, (L(17) + L(18)) / 4)
    lower_torso = (L(16) / 2, L(15) / 2, L(18) / 4)
    upper_leg = (L(25) / TWO_PI, L(25) / TWO_PI, (L(2) - L(17) - L(23)) / 2)
    lower_leg = (L(27) / TWO_PI, L(27) / TWO_PI, (L(23) - L(29)) / 2)
    foot = (L(30) / 2, L(31) / 2, L(29) / 2)
    return {
        "H": head, "N": neck, "UT": upper_torso, "RUA": upper_arm, "LUA": upper_arm,
        "RLA": lower_arm, "LLA": lower_arm, "CT": central_torso, "LT": lower_torso,
        "RUL": upper_leg, "LUL": upper_leg, "RLL": lower_leg, "LLL": lower_leg,
        "RF": foot, "LF": foot,
    }


@dataclass(frozen=True)
class Segment:
    """One truncated ellipsoid: semi-axes a, b, c and half-length d, in metres."""

    name: str
    a_m: float
    b_m: float
    c_m: float

    @property
    def d_m(self) -> float:
        """Half-length of the truncated ellipsoid, d = 0.95 c."""
        return TRUNCATION * self.c_m

    @property
    def volume_m3(self) -> float:
        """Volume of the full ellipsoid, 4/3 π a b c (Eq. 3.1)."""
        return 4.0 / 3.0 * math.pi * self.a_m * self.b_m * self.c_m

    @property
    def truncated_volume_m3(self) -> float:
        """Volume between z = -d and +d: π a b (2d - 2d³/(3c²))."""
        d, c = self.d_m, self.c_m
        return math.pi * self.a_m * self.b_m * (2 * d - 2 * d**3 / (3 * c**2))

    def axial_stiffness_n_per_m(self, elastic_modulus_pa):
        """Eq. 3.3: S = π E a b / (c ln((c+d)/(c-d))); E may be an array."""
        c, d = self.c_m, self.d_m
        return (math.pi * np.asarray(elastic_modulus_pa) * self.a_m * self.b_m
                / (c * math.log((c + d) / (c - d))))


@dataclass(frozen=True)
class Body:
    """The 15 segments of one subject with their masses.

    ``lumped_mass_kg`` follows Eq. 3.1 (full-ellipsoid volume fractions);
    ``fe_mass_kg`` is the truncated volume times the FE density (ch. 4, 5).
    """

    subject: Subject
    segments: tuple[Segment, ...]

    @classmethod
    def of(cls, subject: Subject) -> "Body":
        axes = _semi_axes_cm(subject)
        segs = tuple(
            Segment(n, axes[n][0] / 100, axes[n][1] / 100, axes[n][2] / 100)
            for n in SEGMENT_NAMES)
        return cls(subject, segs)

    def __getitem__(self, name: str) -> Segment:
        return self.segments[SEGMENT_NAMES.index(name)]

    @property
    def total_mass_kg(self) -> float:
        return float(self.subject.mass_kg)

    @property
    def lumped_mass_kg(self) -> np.ndarray:
        """Eq. 3.1: M_i = V_i / Σ V · M_total, shape (15,)."""
        v = np.array([s.volume_m3 for s in self.segments])
        return v / v.sum() * self.total_mass_kg

    @property
    def density_kg_per_m3(self) -> float:
        """FE density ρ = M_total / Σ V_trunc (section 4.4)."""
        return self.total_mass_kg / sum(s.truncated_volume_m3 for s in self.segments)

    @property
    def fe_mass_kg(self) -> np.ndarray:
        """Mass of each truncated ellipsoid, ρ V_trunc, shape (15,)."""
        return self.density_kg_per_m3 * np.array(
            [s.truncated_volume_m3 for s in self.segments])
