"""The fast FRF kernel: exact Gaussian elimination on a tree, no fill-in.

For base excitation with unit displacement Y at the prescribed nodes it solves

    (K_rr + jω C_rr - ω² M_rr) X_r = -(K_rs + jω C_rs - ω² M_rs) 1      (Eq. 4.37)

for every frequency and every system of a batch at once. Because the free
nodes form a tree, eliminating leaves first touches one diagonal entry per
node: O(n) complex operations per (system, frequency) instead of the O(n³) of
a dense solve. Frequency and batch are array axes; only the n tree nodes are
visited in Python.
"""
from __future__ import annotations

import numpy as np

from .system import TreeSystem


def nodal_response(system: TreeSystem, omega_rad_s: np.ndarray) -> np.ndarray:
    """Complex nodal displacement per unit base displacement.

    Returns an array of shape (n_nodes, batch, n_freq); prescribed nodes are 1.
    """
    topo = system.topology
    elim = topo.elimination
    w = np.asarray(omega_rad_s, float)[None, :]
    w2 = w * w
    k, c, m = system.node_sums()
    # Diagonal and off-diagonal entries of the dynamic stiffness, (batch, F) each.
    diag = {int(i): k[:, i, None] + 1j * w * c[:, i, None] - w2 * m[:, i, None]
            for i in topo.free}
    ke, ce, me = system.stiffness_n_per_m, system.damping_n_s_per_m, system.mass_ab_kg

    def off(e: int) -> np.ndarray:
        return -(ke[:, e, None] + 1j * w * ce[:, e, None]) - w2 * me[:, e, None]

    shape = (system.batch_size, w.shape[1])
    rhs = {int(i): np.zeros(shape, complex) for i in topo.free}
    for e, f, _s in elim.ground_edges:
        rhs[f] -= off(e)            # prescribed displacement is 1
    offs = {}
    for node, parent, e in elim.order:
        if parent < 0:
            continue
        a = off(e)
        offs[node] = a
        factor = a / diag[node]
        diag[parent] -= factor * a
        rhs[parent] -= factor * rhs[node]
    x = np.ones((topo.n_nodes, *shape), complex)
    for node, parent, _e in reversed(elim.order):
        if parent < 0:
            x[node] = rhs[node] / diag[node]
        else:
            x[node] = (rhs[node] - offs[node] * x[parent]) / diag[node]
    return x
