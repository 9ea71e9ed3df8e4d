"""Contacts between the boxes of a physics world, as rows of the same sequential-impulse
solver as the joints (notes: "Collision Response"; Catto 2005).

Shapes: every contact point k of a step has bodies a < b, a world point p, the unit normal n
from a to b and a depth d ≥ 0 (``collision.analytic.box_box_contact``: the separating-axis
test and face clipping). Its three rows over (v_a, ω_a, v_b, ω_b), r = p − x:

    normal    J_n = [−n, −r_a × n, n, r_b × n]     J_n u: the separating speed
    friction  J_t for t_1, t_2 ⊥ n                  the slip along t

A contact pushes and never pulls: the accumulated normal impulse λ_n ≥ 0, and the target
separating speed is β max(d − SLOP, 0)/h (Baumgarte with slop: the penetration left beyond
SLOP is removed a fraction β per step). Friction keeps each accumulated tangent impulse in
[−μ λ_n, μ λ_n] (a box-shaped friction cone, μ = FRICTION). Warm starting carries a point's
(λ_n, λ_t1, λ_t2) to the next step when the new point lies within MATCH of the old one in
body a's frame.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from rtgp_lab.collision.analytic import box_box_contact
from rtgp_lab.physics.joints import linear_row, perpendiculars

#: Penetration the solver leaves alone (metres): it keeps resting contacts from jittering.
SLOP = 0.005
#: Coulomb friction coefficient of every contact.
FRICTION = 0.6
#: Points of one manifold closer than this across the contact plane (metres) are one point.
DUPLICATE = 1e-3
#: A contact point this close (metres, in body a's frame) to last step's is the same point.
MATCH = 0.02


@dataclass(frozen=True, eq=False)
class Contact:
    """One contact point and its rows (module docstring)."""

    a: int
    b: int
    point: np.ndarray
    normal: np.ndarray
    depth: float
    jac: np.ndarray  # (3, 12): normal, t_1, t_2
    local: np.ndarray  # the point in body a's frame (for warm starting)


def find_contacts(shape: Sequence[str], size: np.ndarray, static: np.ndarray, x: np.ndarray,
                  rot: np.ndarray) -> list[Contact]:  # fmt: skip
    """Every contact point between two boxes that are not both static, in pair order."""
    out: list[Contact] = []
    boxes = [i for i, s in enumerate(shape) if s == "box"]
    radius = np.linalg.norm(size, axis=1)
    for ia, a in enumerate(boxes):
        for b in boxes[ia + 1 :]:
            if static[a] and static[b]:
                continue
            if float(np.linalg.norm(x[b] - x[a])) > radius[a] + radius[b]:
                continue
            m = box_box_contact(x[a], rot[a], size[a], x[b], rot[b], size[b])
            if m is None:
                continue
            n = m.normal / np.linalg.norm(m.normal)
            t1, t2 = perpendiculars(n)
            kept: list[np.ndarray] = []
            for p, d in zip(m.points, m.depths, strict=True):
                # Clipping coincident faces repeats corners: one row per distinct point.
                if any(_along_face(p - k, n) < DUPLICATE for k in kept):
                    continue
                kept.append(p)
                r_a, r_b = p - x[a], p - x[b]
                jac = np.array([linear_row(t, r_a, r_b) for t in (n, t1, t2)])
                out.append(Contact(a, b, p, n, float(d), jac, rot[a].T @ r_a))
    return out


def _along_face(d: np.ndarray, n: np.ndarray) -> float:
    """|d| across the contact plane (its part along n removed)."""
    return float(np.linalg.norm(d - (d @ n) * n))


#: (a, b) -> [(a contact's point in body a's frame, its (λ_n, λ_t1, λ_t2))]
Cache = dict[tuple[int, int], list[tuple[np.ndarray, np.ndarray]]]


def warm_impulses(contacts: list[Contact], previous: Cache) -> list[np.ndarray]:
    """Each contact's starting (λ_n, λ_t1, λ_t2): last step's at the matching point, else 0.
    (The tangent directions are rebuilt every step from n, so for a normal that did not
    turn they are the same directions.)"""
    out = []
    for c in contacts:
        lam = np.zeros(3)
        best = MATCH
        for local, old in previous.get((c.a, c.b), []):
            dist = float(np.linalg.norm(local - c.local))
            if dist < best:
                best, lam = dist, old.copy()
        out.append(lam)
    return out
