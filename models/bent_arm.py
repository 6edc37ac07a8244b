"""The bent arm of a seated rider (thesis section 6.1, Fig. 6.1, Table 6.1).

Three rigid masses per arm: hand (H), lower arm (LA), upper arm (UA), each with
horizontal x, vertical z and rotation θ (counter-clockwise, x forward, z up).
Eqs. 6.2-6.4 are garbled in the thesis, so the matrices here are derived from
the spring/damper layout instead (docs/motorcycle.md, "Bent arm"):

* the joint between two segments is the point where their ends meet; each joint
  carries an x spring, a z spring and a rotational spring (and dampers) acting on
  the relative displacement of the two ends and the relative rotation;
* wrist (hand - lower arm) uses the "Hands" row of Table 6.1, elbow (lower arm -
  upper arm) the "Lower Arm" row, shoulder (upper arm - upper torso) the "Upper
  Arm" row, as in the coupling terms of Eqs. 6.2 and 6.4;
* at the shoulder only the vertical spring acts on the upper-torso node 3 (the
  FE torso has vertical motion only); the x and θ shoulder springs act on an
  anchor that moves with the seat (frame) horizontally and in pitch;
* a small rotation θ moves a point at offset r from the segment centre by
  θ (-r_z, r_x); the potential ½ Σ k Δ² with Δ = B u gives K = Bᵀ k B.

The hand grips the handlebar: its centre follows the handlebar in x and z; it
may rotate about the grip against the wrist springs.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import ModelInputError

#: Drillis & Contini (1966) segment lengths, hand 0.108 H and forearm 0.146 H:
#: the hand's share of Table B's forearm-hand length L18.
HAND_FRACTION = 0.108 / (0.108 + 0.146)

ARM_SEGMENTS = ("H", "LA", "UA")
ARM_DOFS = tuple(f"{s}.{d}" for s in ARM_SEGMENTS for d in ("x", "z", "th"))


@dataclass(frozen=True)
class ArmSegment:
    """One row of Table 6.1 in SI: the segment's mass and inertia, and the springs
    and dampers of the joint that row names (hand: wrist, lower arm: elbow,
    upper arm: shoulder)."""

    mass_kg: float
    inertia_kg_m2: float
    k_x_n_per_m: float
    k_z_n_per_m: float
    k_th_n_m_per_rad: float
    c_x_n_s_per_m: float
    c_z_n_s_per_m: float
    c_th_n_m_s_per_rad: float

    def __post_init__(self) -> None:
        for name, value in vars(self).items():
            if not (math.isfinite(value) and value >= 0):
                raise ModelInputError(f"ArmSegment.{name} must be a finite number >= 0, got {value}",
                                      field=name)
        if self.mass_kg <= 0 or self.inertia_kg_m2 <= 0:
            raise ModelInputError("ArmSegment mass_kg and inertia_kg_m2 must be > 0", field="mass_kg")

    def scaled(self, factor: float) -> "ArmSegment":
        """Springs and dampers times ``factor`` (the soft-arm limit of the tests)."""
        return ArmSegment(self.mass_kg, self.inertia_kg_m2, *(factor * v for v in (
            self.k_x_n_per_m, self.k_z_n_per_m, self.k_th_n_m_per_rad,
            self.c_x_n_s_per_m, self.c_z_n_s_per_m, self.c_th_n_m_s_per_rad)))


@dataclass(frozen=True)
class ArmParameters:
    """Table 6.1 (hand, lower arm, upper arm) and the upper-arm angle γ."""

    hand: ArmSegment
    lower_arm: ArmSegment
    upper_arm: ArmSegment
    gamma_rad: float = math.radians(60.0)
    hand_fraction: float = HAND_FRACTION

    def __post_init__(self) -> None:
        if not 0 < self.gamma_rad < math.pi / 2:
            raise ModelInputError(f"ArmParameters.gamma_rad must be in (0, π/2), got {self.gamma_rad}",
                                  field="gamma_rad")
        if not 0 < self.hand_fraction < 1:
            raise ModelInputError(
                f"ArmParameters.hand_fraction must be in (0, 1), got {self.hand_fraction}",
                field="hand_fraction")

    @classmethod
    def table_6_1(cls) -> "ArmParameters":
        """Table 6.1: kN/m, kN m/rad, 1e-3 kg m² converted to SI."""
        return cls(
            hand=ArmSegment(0.45, 0.4e-3, 40.64e3, 48.1e3, 6.4e3, 107.27, 155.0, 66.0),
            lower_arm=ArmSegment(1.15, 8.4e-3, 14e3, 5e3, 3.8e3, 103.0, 91.0, 60.0),
            upper_arm=ArmSegment(1.96, 14.9e-3, 3.5e3, 20e3, 5.3e3, 90.0, 204.0, 100.0),
        )

    def scaled(self, factor: float) -> "ArmParameters":
        return ArmParameters(self.hand.scaled(factor), self.lower_arm.scaled(factor),
                             self.upper_arm.scaled(factor), self.gamma_rad, self.hand_fraction)

    @property
    def segments(self) -> tuple[ArmSegment, ArmSegment, ArmSegment]:
        return self.hand, self.lower_arm, self.upper_arm

    @property
    def mass_kg(self) -> float:
        return sum(s.mass_kg for s in self.segments)


@dataclass(frozen=True)
class ArmGeometry:
    """Half-lengths (m) and the segment axes of the bent arm at rest.

    Upper arm from the shoulder forward and down at γ below the horizontal;
    lower arm and hand horizontal, forward, hand centre on the grip.
    """

    half_length_hand_m: float
    half_length_lower_arm_m: float
    half_length_upper_arm_m: float
    gamma_rad: float

    @classmethod
    def of(cls, upper_arm_d_m: float, lower_arm_d_m: float, arm: ArmParameters) -> "ArmGeometry":
        """From the FE half-lengths d of RUA and RLA (Table B via models.segments):
        l_UA = d_UA; the forearm-hand length 2 d_LA is split hand_fraction : rest."""
        l_h = arm.hand_fraction * lower_arm_d_m
        return cls(l_h, lower_arm_d_m - l_h, upper_arm_d_m, arm.gamma_rad)

    @property
    def axes(self) -> dict[str, np.ndarray]:
        """Unit vector from the torso-side end to the distal end of each segment."""
        g = self.gamma_rad
        return {"H": np.array([1.0, 0.0]), "LA": np.array([1.0, 0.0]),
                "UA": np.array([math.cos(g), -math.sin(g)])}

    @property
    def half_lengths(self) -> dict[str, float]:
        return {"H": self.half_length_hand_m, "LA": self.half_length_lower_arm_m,
                "UA": self.half_length_upper_arm_m}

    def centres_from_shoulder_m(self) -> dict[str, np.ndarray]:
        """Segment centres relative to the shoulder, (x, z) in m."""
        ax, hl = self.axes, self.half_lengths
        ua = hl["UA"] * ax["UA"]
        la = 2 * ua + hl["LA"] * ax["LA"]
        h = la + hl["LA"] * ax["LA"] + hl["H"] * ax["H"]
        return {"UA": ua, "LA": la, "H": h}


def _point_rows(n: int, seg: int, offset: np.ndarray) -> np.ndarray:
    """Rows (2, n) giving the (x, z) displacement of a point of segment ``seg``
    (DOF columns 3 seg .. 3 seg + 2) at ``offset`` from its centre."""
    rows = np.zeros((2, n))
    rows[0, 3 * seg] = 1.0
    rows[0, 3 * seg + 2] = -offset[1]
    rows[1, 3 * seg + 1] = 1.0
    rows[1, 3 * seg + 2] = offset[0]
    return rows


def joint_operators(geom: ArmGeometry) -> list[np.ndarray]:
    """Relative-displacement operators (3, 12) of wrist, elbow and shoulder.

    Columns: the 9 arm DOFs (H, LA, UA × x, z, θ) then the torso side of the
    shoulder: anchor x, torso node-3 z, anchor θ. Rows: Δx, Δz, Δθ.
    """
    n = 12
    ax, hl = geom.axes, geom.half_lengths
    ends = {s: (-hl[s] * ax[s], hl[s] * ax[s]) for s in ARM_SEGMENTS}   # (torso end, distal end)
    h, la, ua = 0, 1, 2
    wrist = np.zeros((3, n)); elbow = np.zeros((3, n)); shoulder = np.zeros((3, n))
    wrist[:2] = _point_rows(n, h, ends["H"][0]) - _point_rows(n, la, ends["LA"][1])
    wrist[2, 3 * h + 2], wrist[2, 3 * la + 2] = 1.0, -1.0
    elbow[:2] = _point_rows(n, la, ends["LA"][0]) - _point_rows(n, ua, ends["UA"][1])
    elbow[2, 3 * la + 2], elbow[2, 3 * ua + 2] = 1.0, -1.0
    shoulder[:2] = _point_rows(n, ua, ends["UA"][0])
    shoulder[0, 9] -= 1.0
    shoulder[1, 10] -= 1.0
    shoulder[2, 3 * ua + 2], shoulder[2, 11] = 1.0, -1.0
    return [wrist, elbow, shoulder]


def arm_matrices(arm: ArmParameters, geom: ArmGeometry) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """K, C, M (12, 12) of one arm on the DOFs of :func:`joint_operators`.

    K = Σ_joints Bᵀ diag(k_x, k_z, k_θ) B, C likewise; M = diag(m, m, I) per
    segment, zero on the torso-side columns (their mass belongs to the torso).
    """
    K = np.zeros((12, 12)); C = np.zeros((12, 12)); M = np.zeros((12, 12))
    for B, seg in zip(joint_operators(geom), arm.segments):
        k = np.array([seg.k_x_n_per_m, seg.k_z_n_per_m, seg.k_th_n_m_per_rad])
        c = np.array([seg.c_x_n_s_per_m, seg.c_z_n_s_per_m, seg.c_th_n_m_s_per_rad])
        K += B.T @ (k[:, None] * B)
        C += B.T @ (c[:, None] * B)
    for i, seg in enumerate(arm.segments):
        M[3 * i, 3 * i] = M[3 * i + 1, 3 * i + 1] = seg.mass_kg
        M[3 * i + 2, 3 * i + 2] = seg.inertia_kg_m2
    return K, C, M
