"""Coupling the bent-arm FE rider to the frame (the flexible rider of section 6.3).

Chosen geometry (the thesis gives none; docs/motorcycle.md): the seat point,
where FE node 10 sits, is at ``seat_m`` in the reference configuration; every
other rider point follows from the rider's own rest geometry (models/rider.py):
footrests under the knees at the feet nodes 15/16, handlebar grips at the hand
centres, shoulder anchor at node 3.

Rider DOFs are absolute displacements u (models/rider.py). The prescribed ones
are linear in the natural coordinates because frame points are:
seat/footrest z = a_z·q, grip x, z = a_x·q, a_z·q, anchor x = a_x·q and anchor
θ = sin(θ33 - θ0) (coordinates.pitch_row). Hence u = T_f (q_f - q_ref) + T_r q_r
with constant T, and the rider adds constant Tᵀ M T, Tᵀ K T, Tᵀ C T and gravity
Tᵀ f_g to the motorcycle. The FE body nodes move horizontally with the frame
point they sit at (their lumped masses add Σ w a_xᵀ a_x to M): the FE torso has
no horizontal DOF of its own.

The rider's mass, centre of mass and pitch inertia are taken out of Table C's
"frame and rider" values, so the whole machine keeps Table C's mass properties
(the horizontal centre uses the rider's static load centre, rider_load_centre_x).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ModelInputError
from ..rider import FREE_IDX, N_DOF, PRESCRIBED, RiderSystem, dof
from .coordinates import N_COORDS, frame_point_rows, pitch_row
from .geometry import ReferenceGeometry

#: Seat point (FE node 10) in the reference configuration, m from the rear
#: axle / above the road.
DEFAULT_SEAT_M = (0.56, 0.68)


@dataclass(frozen=True)
class FrameProperties:
    """Mass, inertia about its centre, and (a, b) of what the frame body carries."""

    mass_kg: float
    inertia_kg_m2: float
    com_local_m: np.ndarray


@dataclass(frozen=True)
class RiderCoupling:
    """Constant contributions of the rider on the coordinates (q_f, q_r), n = 10 + 23."""

    mass: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray
    gravity_n: np.ndarray
    transform: np.ndarray            # T (32, n): u = T (q - q_ref)
    frame: FrameProperties
    points_global_m: np.ndarray      # (32, 2) rest positions of the rider DOF points


def rider_points_global(rider: RiderSystem, seat_m) -> np.ndarray:
    return rider.position_m + np.asarray(seat_m, float)[None, :]


def coupling(rider: RiderSystem, geom: ReferenceGeometry, frame_mass_kg: float,
             frame_inertia_kg_m2: float, frame_com_m: np.ndarray, seat_m=DEFAULT_SEAT_M,
             gravity_m_s2: float = 9.81) -> RiderCoupling:
    """Rider batch item 0 mounted on the frame."""
    K, C, M = rider.stiffness[0], rider.damping[0], rider.mass[0]
    pts = rider_points_global(rider, seat_m)
    n = N_COORDS + len(FREE_IDX)
    T = np.zeros((N_DOF, n))
    for name in PRESCRIBED:
        i = dof(name)
        ax, az = frame_point_rows(geom.to_local(pts[i]))
        T[i, :N_COORDS] = (pitch_row(geom.theta0_rad) if name == "anchor.th"
                           else ax if name.endswith(".x") else az)
    T[FREE_IDX, N_COORDS + np.arange(len(FREE_IDX))] = 1.0
    Mc = T.T @ M @ T
    w = rider.horizontal_mass_kg[0]
    for j, wj in enumerate(w):
        ax, _ = frame_point_rows(geom.to_local(pts[j]), n)
        Mc += wj * np.outer(ax, ax)
    return RiderCoupling(Mc, T.T @ K @ T, T.T @ C @ T, T.T @ rider.gravity_n(gravity_m_s2)[0], T,
                         _frame_without_rider(rider, pts, geom, frame_mass_kg, frame_inertia_kg_m2,
                                              frame_com_m), pts)


def rider_mass_properties(rider: RiderSystem, pts: np.ndarray, about_m) -> tuple[float, np.ndarray, float]:
    """Mass, centre of mass and pitch inertia about ``about_m`` of the rider at rest.

    Point masses: the FE body's lumped node masses and the arm segments (plus
    their own inertias).
    """
    M = rider.mass[0]
    masses = list(rider.horizontal_mass_kg[0])
    where = [pts[i] for i in range(len(masses))]
    extra = 0.0
    for side in ("R", "L"):
        for seg in ("H", "LA", "UA"):
            masses.append(M[dof(f"{side}.{seg}.z"), dof(f"{side}.{seg}.z")])
            where.append(pts[dof(f"{side}.{seg}.z")])
            extra += M[dof(f"{side}.{seg}.th"), dof(f"{side}.{seg}.th")]
    m = np.array(masses); r = np.array(where)
    com = (m[:, None] * r).sum(axis=0) / m.sum()
    inertia = float((m * ((r - np.asarray(about_m)) ** 2).sum(axis=1)).sum() + extra)
    return float(m.sum()), com, inertia


def rider_load_centre_x(rider: RiderSystem, pts: np.ndarray, gravity_m_s2: float = 9.81) -> float:
    """x of the line of action of the rider's weight on the frame at rest.

    The FE rider carries weight only along z, so a knee mass loads seat and
    footrest through vertical springs, not by lever statics: its load centre
    differs from its geometric centre of mass by a few mm. The supports' static
    forces (z at seat, footrests, grips; x at grips and anchor; the anchor moment)
    give it exactly; it is what keeps Table C's static tyre loads.
    """
    K, fg = rider.stiffness[0], rider.gravity_n(gravity_m_s2)[0]
    f, pr = FREE_IDX, np.array([dof(n) for n in PRESCRIBED])
    u = np.linalg.solve(K[np.ix_(f, f)], fg[f])
    load = fg[pr] - K[np.ix_(pr, f)] @ u          # force of the rider on each support DOF
    moment = weight = 0.0
    for name, i, F in zip(PRESCRIBED, pr, load):
        if name == "anchor.th":
            moment += F
        elif name.endswith(".x"):
            moment -= pts[i, 1] * F
        else:
            moment += pts[i, 0] * F
            weight += F
    return moment / weight


def _frame_without_rider(rider, pts, geom, m33, i33, g33) -> FrameProperties:
    m_r, com_r, i_r = rider_mass_properties(rider, pts, g33)
    com_r = np.array([rider_load_centre_x(rider, pts), com_r[1]])
    m_f = m33 - m_r
    if m_f <= 0:
        raise ModelInputError(f"rider mass {m_r:.1f} kg must be below the frame-and-rider mass "
                              f"{m33} kg of Table C", field="subject")
    com_f = (m33 * g33 - m_r * com_r) / m_f
    i_f = i33 - i_r - m_f * float(((com_f - g33) ** 2).sum())
    if i_f <= 0:
        raise ModelInputError(
            f"the rider's pitch inertia about the frame-and-rider centre ({i_r:.2f} kg m²) leaves no "
            f"positive inertia for the frame (Table C: {i33} kg m²); move the seat closer to it",
            field="seat_m")
    return FrameProperties(m_f, i_f, geom.to_local(com_f))
