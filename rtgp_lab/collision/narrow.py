"""The narrow phase: contact points, normals and depths of the pairs the mid phase kept
(notes: "Narrow-phase", "BVH at mesh level").

Shapes (m kept pairs, c contact points, t triangle pairs tested):
    pairs: (m, 2) int64 bodies (a < b); pair_ids: (m,) int64 their index in the step's
        broad-phase list (the ``pair`` provenance column).
    contacts: pair, contact (index inside the pair), body_a, body_b, kind (c,);
        point, normal (c, 3) world space, normal unit from A to B; depth (c,) metres.
    triangle pairs: pair, tri_a, tri_b (t,) int64, hit (t,) bool.

Sphere and box pairs have exact closed forms (``analytic``). A pair with a mesh goes through
the bodies' collision meshes (a sphere or a box meeting a mesh uses its icosphere or its 12
triangles): each mesh has a BVH over its triangles built once in body space; the two trees
are descended together with B's boxes moved into A's space by a_from_b = (world_from_a)⁻¹
world_from_b (``rtgp_lab.spatial.BVH.overlap_bvh``, whose node and primitive-box tests count
as bounding-volume tests n_v); every candidate pair is tested with
``geometry.intersect.tri_tri_batch`` (n_p), and the hits give the contact (``meshcontact``).
"""

from __future__ import annotations

from collections.abc import MutableMapping, Sequence
from dataclasses import dataclass

import numpy as np

from rtgp_lab.collision.analytic import (
    Manifold,
    box_box_contact,
    sphere_box_contact,
    sphere_sphere_contact,
)
from rtgp_lab.collision.bodies import Body
from rtgp_lab.collision.meshcontact import mesh_contact
from rtgp_lab.geometry import quat_to_matrix
from rtgp_lab.geometry.intersect import tri_tri_batch
from rtgp_lab.spatial import BVH

SPHERE_SPHERE, SPHERE_BOX, BOX_BOX, MESH = 0, 1, 2, 3
#: Contact kind code -> the method that found it.
CONTACT_KINDS: dict[int, str] = {
    SPHERE_SPHERE: "sphere–sphere (exact)",
    SPHERE_BOX: "sphere–box (exact)",
    BOX_BOX: "box–box (SAT + clipping)",
    MESH: "mesh (BVH + tri_tri)",
}


@dataclass(frozen=True)
class NarrowPhaseResult:
    """Contacts and triangle pairs of one step (module docstring for the columns).

    Attributes:
        contacts: dict of (c,) / (c, 3) columns.
        triangle_pairs: dict of (t,) columns.
        primitive_tests: n_p, triangle–triangle tests plus one per analytic pair.
        bv_tests: BVH node and primitive-box tests of the mesh pairs (part of n_v).
    """

    contacts: dict[str, np.ndarray]
    triangle_pairs: dict[str, np.ndarray]
    primitive_tests: int
    bv_tests: int


def body_bvh(body: Body) -> BVH:
    """The BVH over a body's collision triangles, in body space."""
    return BVH.from_triangles(body.vertices[body.faces])


def _world_from_body(position: np.ndarray, orientation: np.ndarray) -> np.ndarray:
    m = np.eye(4)
    m[:3, :3] = quat_to_matrix(orientation)
    m[:3, 3] = position
    return m


def _analytic(
    body_a: Body, body_b: Body, xa: np.ndarray, qa: np.ndarray, xb: np.ndarray, qb: np.ndarray
) -> tuple[int, Manifold | None]:
    """Sphere/box pairs: (kind, manifold or None)."""
    if body_a.kind == "sphere" and body_b.kind == "sphere":
        return SPHERE_SPHERE, sphere_sphere_contact(xa, body_a.radius, xb, body_b.radius)
    if body_a.kind == "box" and body_b.kind == "box":
        ra, rb = quat_to_matrix(qa), quat_to_matrix(qb)
        return BOX_BOX, box_box_contact(xa, ra, body_a.half_extents, xb, rb, body_b.half_extents)
    if body_a.kind == "sphere":
        rb = quat_to_matrix(qb)
        return SPHERE_BOX, sphere_box_contact(xa, body_a.radius, xb, rb, body_b.half_extents)
    ra = quat_to_matrix(qa)
    m = sphere_box_contact(xb, body_b.radius, xa, ra, body_a.half_extents)
    # sphere_box_contact's normal points from the sphere (B) to the box (A): flip it.
    return SPHERE_BOX, None if m is None else Manifold(m.points, -m.normal, m.depths)


def narrow_phase(
    bodies: Sequence[Body],
    positions: np.ndarray,
    orientations: np.ndarray,
    pairs: np.ndarray,
    pair_ids: np.ndarray,
    bvhs: MutableMapping[int, BVH],
) -> NarrowPhaseResult:
    """Contacts of the kept pairs.

    Args:
        bodies: all bodies.
        positions: (n, 3) centres of mass; orientations: (n, 4) quaternions (w, x, y, z).
        pairs: (m, 2) int64 body pairs from the mid phase; pair_ids: (m,) their ids.
        bvhs: body index -> BVH cache; missing BVHs are built (once) and stored here.

    Returns:
        NarrowPhaseResult.
    """
    c_cols: dict[str, list[np.ndarray]] = {k: [] for k in
        ("pair", "contact", "body_a", "body_b", "kind", "point", "normal", "depth")}  # fmt: skip
    t_cols: dict[str, list[np.ndarray]] = {k: [] for k in ("pair", "tri_a", "tri_b", "hit")}
    prim_tests = 0
    bv_tests = 0
    for (a, b), pid in zip(np.asarray(pairs).reshape(-1, 2), np.asarray(pair_ids), strict=True):
        ba, bb = bodies[a], bodies[b]
        xa, qa, xb, qb = positions[a], orientations[a], positions[b], orientations[b]
        if ba.kind != "mesh" and bb.kind != "mesh":
            kind, manifold = _analytic(ba, bb, xa, qa, xb, qb)
            prim_tests += 1
        else:
            kind = MESH
            for body in (a, b):
                if body not in bvhs:
                    bvhs[body] = body_bvh(bodies[body])
            world_from_a, world_from_b = _world_from_body(xa, qa), _world_from_body(xb, qb)
            a_from_b = np.linalg.solve(world_from_a, world_from_b)
            hits = bvhs[a].overlap_bvh(bvhs[b], a_from_b)
            bv_tests += hits.node_tests + hits.prim_tests
            ia, ib = hits.pairs[:, 0], hits.pairs[:, 1]
            # Both triangle sets in world space (the contact is reported there).
            ta = ba.vertices[ba.faces[ia]] @ world_from_a[:3, :3].T + xa
            tb = bb.vertices[bb.faces[ib]] @ world_from_b[:3, :3].T + xb
            hit = np.asarray(tri_tri_batch(ta, tb), dtype=bool).reshape(-1)
            prim_tests += len(hit)
            t_cols["pair"].append(np.full(len(hit), pid, np.int64))
            t_cols["tri_a"].append(ia.astype(np.int64))
            t_cols["tri_b"].append(ib.astype(np.int64))
            t_cols["hit"].append(hit)
            manifold = None
            if hit.any():
                manifold = Manifold(*mesh_contact(ta[hit], tb[hit], xa, xb))
        if manifold is None:
            continue
        m = len(manifold.depths)
        c_cols["pair"].append(np.full(m, pid, np.int64))
        c_cols["contact"].append(np.arange(m, dtype=np.int64))
        c_cols["body_a"].append(np.full(m, a, np.int64))
        c_cols["body_b"].append(np.full(m, b, np.int64))
        c_cols["kind"].append(np.full(m, kind, np.int8))
        c_cols["point"].append(manifold.points.reshape(m, 3))
        c_cols["normal"].append(np.tile(manifold.normal, (m, 1)))
        c_cols["depth"].append(manifold.depths)
    contacts = {k: _concat(v, k) for k, v in c_cols.items()}
    triangles = {k: _concat(v, k) for k, v in t_cols.items()}
    return NarrowPhaseResult(contacts, triangles, prim_tests, bv_tests)


_DTYPES = {"kind": np.int8, "hit": np.bool_, "point": np.float64, "normal": np.float64,
           "depth": np.float64}  # fmt: skip


def _concat(parts: list[np.ndarray], name: str) -> np.ndarray:
    dtype = _DTYPES.get(name, np.int64)
    if not parts:
        return np.zeros((0, 3) if name in ("point", "normal") else 0, dtype=dtype)
    return np.concatenate(parts).astype(dtype, copy=False)
