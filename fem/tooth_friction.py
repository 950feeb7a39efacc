"""Friction direction on the tooth-pair flank (fem/tooth_contact.py): each node's own sliding sign, and
its mortar average, so the friction of a band crossing the pitch point turns over continuously.

Coulomb friction in gross sliding acts against the relative sliding v1 - v2 of the two flanks. On a
flank node the two flank points there have involute roll parameters u1 = rho1/rb1 and u2 = rho2/rb2
(the exact involutes, fem/tooth_contact.py), and with omega2 = omega1 rb1/rb2 (v_i = omega_i rho_i,
the speed of the contact over flank i at that point) the sliding is

    (v1 - v2) / (omega1 rb1) = u1 - u2,

which changes sign at the pitch point. Near it u1 - u2 is linear in the tangent coordinate t with slope
1/rho1 + 1/rho2 (external mesh), so when the contact band straddles the pitch point the sign changes
INSIDE the band: the friction traction is mu p sign(u1 - u2) node by node, and its resultant passes
through zero as the band crosses (with one sign for the whole pair, as before issue 21, it switched
from -mu P' to +mu P' between two neighbouring roll angles).

On the mortar (piecewise linear pressure on the flank vertices, fem/tooth_contact.py ``_mortar``) the
friction factor of vertex a is the sign field projected with the vertex's hat function,

    s_a = integral N_a sign(u1 - u2) ds / integral N_a ds,

with u1 - u2 linear along each flank edge between its vertex values. Away from the pitch point s_a =
+-1 (the pair's gross sliding as before); across it s_a moves continuously from -1 to +1 as the zero
of u1 - u2 sweeps through the vertex's two edges, so the friction resultant, p_max, the load sharing and
the root stress are continuous in the roll angle instead of stepping by one node's share.
"""
from __future__ import annotations

import numpy as np

#: |u1 - u2| at or below which a flank point is on the pitch point (no sliding direction)
PITCH_TOL = 1e-12


def sliding_signs(u1: np.ndarray, u2: np.ndarray) -> np.ndarray:
    """sign(v1 - v2) at flank points with roll parameters u1 (pinion), u2 (gear); 0 on the pitch point."""
    v = np.asarray(u1, dtype=float) - np.asarray(u2, dtype=float)
    return np.where(np.abs(v) > PITCH_TOL, np.sign(v), 0.0)


def _hat_sign_integrals(va: np.ndarray, vb: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For edges with v linear from va (x = 0) to vb (x = 1): integral_0^1 (1 - x) sign(v) dx and
    integral_0^1 x sign(v) dx (the hat functions of the edge's two vertices)."""
    sa, sb = sliding_signs(va, np.zeros_like(va)), sliding_signs(vb, np.zeros_like(vb))
    change = (sa * sb < 0)
    x0 = np.where(change, va / np.where(change, va - vb, 1.0), 1.0)      # root of the linear v
    x0 = np.clip(x0, 0.0, 1.0)
    # no sign change: the sign of the edge (of whichever end is not on the pitch point)
    s_edge = np.where(sa != 0, sa, sb)
    left_a, right_a = x0 - 0.5 * x0 ** 2, 0.5 * (1 - x0) ** 2          # integral (1 - x) on [0, x0], [x0, 1]
    left_b, right_b = 0.5 * x0 ** 2, 0.5 - 0.5 * x0 ** 2                 # integral x on [0, x0], [x0, 1]
    ia = np.where(change, sa * left_a + sb * right_a, 0.5 * s_edge)
    ib = np.where(change, sa * left_b + sb * right_b, 0.5 * s_edge)
    return ia, ib


def mortar_signs(points: np.ndarray, slip: np.ndarray, vertices: np.ndarray, chains: list) -> np.ndarray:
    """Friction factor s_a in [-1, 1] of each mortar vertex (see the module docstring).

    ``points`` (2, n): flank node positions; ``slip`` (n,): u1 - u2 at the nodes; ``vertices``: the node
    indices that are vertices (the mortar's columns, in order); ``chains``: per pair the node indices of
    its chain of quadratic edges (vertex, mid-side, vertex, ...)."""
    col = {int(v): j for j, v in enumerate(vertices)}
    num = np.zeros(len(vertices))
    den = np.zeros(len(vertices))
    for nodes in chains:
        a, b = np.asarray(nodes[0:-1:2]), np.asarray(nodes[2::2])
        h = np.hypot(*(points[:, b] - points[:, a]))
        ia, ib = _hat_sign_integrals(slip[a], slip[b])
        ja, jb = [col[int(i)] for i in a], [col[int(i)] for i in b]
        np.add.at(num, ja, h * ia)
        np.add.at(num, jb, h * ib)
        np.add.at(den, ja, 0.5 * h)
        np.add.at(den, jb, 0.5 * h)
    return num / np.where(den > 0, den, 1.0)
