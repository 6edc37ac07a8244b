"""Motorcycle data: Table C of the thesis (Appendix B) and tyre defaults.

SI throughout. The longitudinal-force defaults are the Evangelou (2004) tyre set
at nominal load quoted in MODEL-NOTES (E = 0: no curvature factor given).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace

from ..errors import ModelInputError


def _check_positive(obj, allow_zero: tuple[str, ...] = ()) -> None:
    for f in fields(obj):
        v = getattr(obj, f.name)
        if not isinstance(v, (int, float)) or isinstance(v, bool):
            continue
        ok = math.isfinite(v) and (v >= 0 if f.name in allow_zero else v > 0)
        if not ok:
            op = ">= 0" if f.name in allow_zero else "> 0"
            raise ModelInputError(f"{type(obj).__name__}.{f.name} must be a finite number {op}, got {v}",
                                  field=f.name)


@dataclass(frozen=True)
class MagicFormula:
    """Pacejka longitudinal force S = D sin(C atan(B κ - E (B κ - atan B κ))), D = mu N."""

    b: float
    c: float
    mu: float
    e: float = 0.0

    def __post_init__(self) -> None:
        _check_positive(self, allow_zero=("e",))


@dataclass(frozen=True)
class MotorcycleParameters:
    """Table C. Damping is split into compression and extension; tyre damping
    is radial. ``mass_frame_kg``/``inertia_frame_kg_m2`` include the rigid rider."""

    total_mass_kg: float = 186.0
    com_from_rear_axle_m: float = 0.637
    com_height_m: float = 0.633
    wheelbase_m: float = 1.35
    caster_rad: float = 0.4
    radius_front_m: float = 0.299
    radius_rear_m: float = 0.318
    swing_arm_length_m: float = 0.560
    frame_com_a_m: float = 0.09
    frame_com_b_m: float = 0.26
    mass_frame_kg: float = 156.0
    mass_front_wheel_kg: float = 14.0
    mass_rear_wheel_kg: float = 16.0
    inertia_frame_kg_m2: float = 23.0
    inertia_front_wheel_kg_m2: float = 0.54
    inertia_rear_wheel_kg_m2: float = 0.85
    inertia_swing_arm_kg_m2: float = 0.28
    stiffness_front_susp_n_per_m: float = 14000.0
    damping_front_extension_n_s_per_m: float = 1100.0
    damping_front_compression_n_s_per_m: float = 550.0
    stiffness_rear_susp_n_per_m: float = 70000.0
    damping_rear_extension_n_s_per_m: float = 6000.0
    damping_rear_compression_n_s_per_m: float = 3000.0
    stiffness_front_tyre_n_per_m: float = 100000.0
    damping_front_tyre_n_s_per_m: float = 70.0
    stiffness_rear_tyre_n_per_m: float = 130000.0
    damping_rear_tyre_n_s_per_m: float = 100.0
    tyre_front: MagicFormula = MagicFormula(b=11.7, c=1.606, mu=1.38)
    tyre_rear: MagicFormula = MagicFormula(b=11.9, c=1.606, mu=1.355)
    gravity_m_s2: float = 9.81

    def __post_init__(self) -> None:
        _check_positive(self, allow_zero=tuple(f.name for f in fields(self) if "damping" in f.name))
        parts = self.mass_frame_kg + self.mass_front_wheel_kg + self.mass_rear_wheel_kg
        if abs(parts - self.total_mass_kg) > 1e-6 * self.total_mass_kg:
            raise ModelInputError(
                f"MotorcycleParameters.total_mass_kg ({self.total_mass_kg}) must equal frame + wheels "
                f"({parts}); the swing arm's mass is shared between them (section 6.3.1.2)",
                field="total_mass_kg")

    def undamped(self) -> "MotorcycleParameters":
        """Every suspension and tyre damper set to zero (energy tests)."""
        return replace(self, **{f.name: 0.0 for f in fields(self) if "damping" in f.name})

    def scaled_damping(self, factor: float) -> "MotorcycleParameters":
        return replace(self, **{f.name: factor * getattr(self, f.name)
                                for f in fields(self) if "damping" in f.name})
