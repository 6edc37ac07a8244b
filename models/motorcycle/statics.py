"""Static equilibrium in the reference configuration.

The unknowns are the tyre loads N_r, N_f, the rear-suspension preload torque,
the fork preload force, the multipliers λ and (flexible rider) the rider's
static deflection u_r: one linear least-squares solve of

    Q_g + Q_rider + N_r e_z31 + N_f e_z34 - M0 ∂ψ/∂q - F0 ∂t/∂q - Φ_qᵀ λ = 0.

It is exactly solvable: 7 of the 10 motorcycle equations are independent and
the horizontal and wheel-spin ones hold trivially. The tyre loads are then the
ones the centre of mass position implies (moment balance about a contact point).
"""
from __future__ import annotations

import numpy as np

from ..errors import ModelInputError
from .coordinates import N_COORDS, Z31, Z34
from .forces import Preload, fork_coordinate, swing_angle


def static_preload(model) -> tuple[Preload, np.ndarray]:
    """(Preload, Q_static) for a model built with zero preloads."""
    n, q = model.n, model.q_ref
    p = model.params
    q0 = model.forces.generalized_q(q, np.zeros(n), (0.0, 0.0, 0.0, 0.0))
    rhs = model.gravity_n.copy()
    rhs[:N_COORDS] += q0
    cols = np.zeros((n, 4))
    cols[Z31, 0] = 1.0
    cols[Z34, 1] = 1.0
    cols[:N_COORDS, 2] = -swing_angle(q)[1]
    cols[:N_COORDS, 3] = -fork_coordinate(q, p.caster_rad)[1]
    _, J = model.constraints(q)
    A = np.hstack([cols, -J.T])
    if model.rider is not None:
        A = np.hstack([A, -model.rider.stiffness[:, N_COORDS:]])
    sol, *_ = np.linalg.lstsq(A, -rhs, rcond=None)
    residual = float(np.abs(A @ sol + rhs).max())
    if residual > 1e-6 * float(np.abs(rhs).max()):
        raise ModelInputError(f"no static equilibrium in the reference configuration "
                              f"(residual {residual:.3g} N)", field="params")
    q_static = q.copy()
    q_static[N_COORDS:] = sol[7:]
    return Preload(*map(float, sol[:4])), q_static
