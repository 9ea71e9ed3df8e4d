"""Narrow phase: contacts for known overlapping configurations, none for separated ones.

Oracles are independent of the contact code: ``geometry.intersect``'s boolean tests
(obb_obb, sphere_aabb in the box frame, sphere_sphere) and the defining property of the
penetration depth d along n: translating B by (d + ε) n separates the shapes, by (d − ε) n
does not (d is the minimum translation distance for spheres and boxes).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import trimesh
from hypothesis import example, given, note
from hypothesis import strategies as st

from rtgp_lab.collision import (
    CONTACT_KINDS,
    box_body,
    box_box_contact,
    mesh_body,
    narrow_phase,
    sphere_body,
    sphere_box_contact,
    sphere_sphere_contact,
)
from rtgp_lab.collision.meshcontact import intersection_segments
from rtgp_lab.geometry import quat_from_axis_angle, quat_to_matrix
from rtgp_lab.geometry.intersect import obb_obb, sphere_aabb, sphere_sphere
from tests.strategies import unit_quaternions, vectors3

# Boxes with half edges 0.1 to 2 m, centres within 3 m: every relative placement from deep
# overlap to clear separation occurs. EPS is far above the ~1e-15 m round-off of these
# coordinates and far below their sizes.
halves = st.tuples(*(st.floats(0.1, 2.0),) * 3).map(np.array)
EPS = 1e-7


def _overlap_boxes(xa, ra, ha, xb, rb, hb) -> bool:
    return bool(obb_obb(xa, ra, ha, xb, rb, hb))


@given(vectors3(3.0), unit_quaternions(), halves, vectors3(3.0), unit_quaternions(), halves)
@example(np.zeros(3), np.array([1.0, 0, 0, 0]), np.ones(3), np.array([0, 1.9, 0]),
         np.array([1.0, 0, 0, 0]), np.ones(3))  # fmt: skip
def test_box_box_contact_agrees_with_obb_test_and_depth_is_exact(xa, qa, ha, xb, qb, hb) -> None:
    """contact ≠ None ⇔ obb_obb; B moved by (d + ε) n is apart, by (d − ε) n still overlaps."""
    ra, rb = quat_to_matrix(qa), quat_to_matrix(qb)
    m = box_box_contact(xa, ra, ha, xb, rb, hb)
    overlap = _overlap_boxes(xa, ra, ha, xb, rb, hb)
    if m is None:
        # obb_obb pads |R_ij| by 1e-12 and may call a ~1e-12 m gap an overlap: shrunk by a
        # part in 1e9 the boxes must be apart for it too.
        assert not _overlap_boxes(xa, ra, ha * (1 - 1e-9), xb, rb, hb * (1 - 1e-9))
        return
    assert overlap
    d, n = float(m.depths.max()), m.normal
    note(f"depth {d}, normal {n}, {len(m.depths)} points")
    assert math.isclose(float(np.linalg.norm(n)), 1.0, rel_tol=1e-12)
    assert np.all(m.depths >= 0) and d >= 0
    assert not _overlap_boxes(xa, ra, ha, xb + (d + EPS) * n, rb, hb)
    if d > EPS:
        assert _overlap_boxes(xa, ra, ha, xb + (d - EPS) * n, rb, hb)


def test_box_stacked_on_box_has_four_points() -> None:
    """A 1 m cube sunk 0.1 m into a slab: 4 corner points, n = +y, depth 0.1 each."""
    eye = np.eye(3)
    m = box_box_contact(np.zeros(3), eye, np.array([5, 0.5, 5]), np.array([0.3, 0.9, 0]), eye,
                        np.full(3, 0.5))  # fmt: skip
    assert m is not None
    np.testing.assert_allclose(m.normal, [0, 1, 0])
    np.testing.assert_allclose(m.depths, 0.1)
    np.testing.assert_allclose(np.sort(m.points[:, 0]), [-0.2, -0.2, 0.8, 0.8])
    np.testing.assert_allclose(m.points[:, 1], 0.45)  # midway between the two faces


def test_edge_edge_separation_and_contact() -> None:
    """Two cubes turned 45° about x and about z meet edge to edge: only the edge-cross axis
    separates them when apart; in contact the normal is ±y and the depth exact."""
    ra = quat_to_matrix(quat_from_axis_angle([1, 0, 0], math.pi / 4))
    rb = quat_to_matrix(quat_from_axis_angle([0, 0, 1], math.pi / 4))
    h = np.full(3, 0.5)
    reach = 0.5 * math.sqrt(2.0)
    apart = np.array([0.0, 2 * reach + 0.05, 0.0])
    assert box_box_contact(np.zeros(3), ra, h, apart, rb, h) is None
    assert not _overlap_boxes(np.zeros(3), ra, h, apart, rb, h)
    m = box_box_contact(np.zeros(3), ra, h, np.array([0.0, 2 * reach - 0.05, 0.0]), rb, h)
    assert m is not None and len(m.depths) == 1
    np.testing.assert_allclose(m.normal, [0, 1, 0], atol=1e-12)
    assert math.isclose(float(m.depths[0]), 0.05, rel_tol=1e-9)
    # Midway between A's top edge (y = reach) and B's bottom edge (y = reach − 0.05).
    np.testing.assert_allclose(m.points[0], [0, reach - 0.025, 0], atol=1e-9)


@given(vectors3(3.0), st.floats(0.05, 2.0), vectors3(3.0), unit_quaternions(), halves)
def test_sphere_box_contact_agrees_with_sphere_aabb_and_depth_is_exact(c, r, xb, qb, hb) -> None:
    """contact ≠ None ⇔ the sphere meets the box (Arvo's test in the box frame); the sphere
    moved by (d + ε)(−n) no longer does, by (d − ε)(−n) still does."""
    rb = quat_to_matrix(qb)

    def meets(centre: np.ndarray) -> bool:
        return bool(sphere_aabb(rb.T @ (centre - xb), r, -hb, hb))

    m = sphere_box_contact(c, r, xb, rb, hb)
    assert (m is not None) == meets(c)
    if m is None:
        return
    d, n = float(m.depths[0]), m.normal  # n from the sphere to the box
    assert math.isclose(float(np.linalg.norm(n)), 1.0, rel_tol=1e-12)
    assert not meets(c - (d + EPS) * n)
    if d > EPS:
        assert meets(c - (d - EPS) * n)


@given(vectors3(3.0), st.floats(0.05, 2.0), vectors3(3.0), st.floats(0.05, 2.0))
def test_sphere_sphere_contact(xa, ra, xb, rb) -> None:
    """contact ≠ None ⇔ |x_b − x_a| ≤ r_a + r_b; depth = r_a + r_b − |x_b − x_a|."""
    m = sphere_sphere_contact(xa, ra, xb, rb)
    assert (m is not None) == bool(sphere_sphere(xa, ra, xb, rb))
    if m is not None:
        assert math.isclose(m.depths[0], ra + rb - np.linalg.norm(xb - xa), abs_tol=1e-12)
        assert not sphere_sphere(xa, ra, xb + (m.depths[0] + EPS) * m.normal, rb)


def test_touching_spheres_and_boxes_have_zero_depth() -> None:
    m = sphere_sphere_contact(np.zeros(3), 1.0, np.array([2.0, 0, 0]), 1.0)
    assert m is not None and m.depths[0] == 0.0
    eye = np.eye(3)
    m = box_box_contact(np.zeros(3), eye, np.ones(3), np.array([2.0, 0, 0]), eye, np.ones(3))
    assert m is not None and np.all(m.depths == 0.0)
    m = sphere_box_contact(np.array([0, 1.5, 0]), 0.5, np.zeros(3), eye, np.ones(3))
    assert m is not None and m.depths[0] == 0.0


def test_sphere_centre_inside_box_leaves_by_the_nearest_face() -> None:
    m = sphere_box_contact(np.array([0.0, 0.8, 0.1]), 0.3, np.zeros(3), np.eye(3), np.ones(3))
    assert m is not None
    np.testing.assert_allclose(m.normal, [0, -1, 0])  # sphere → box: down
    assert math.isclose(m.depths[0], 0.3 + 0.2)


# --- meshes through the BVH ------------------------------------------------------------------


def _cube_mesh(position, orientation=None, size=1.0, mass=1.0):
    tm = trimesh.creation.box(extents=[size] * 3)
    return mesh_body(tm.vertices, tm.faces, mass, position, orientation=orientation)


def _narrow(bodies):
    pos = np.array([b.position for b in bodies])
    quat = np.array([b.orientation for b in bodies])
    pairs = np.array([[0, 1]])
    return narrow_phase(bodies, pos, quat, pairs, np.array([7]), {})


def test_mesh_cubes_face_to_face_match_the_exact_box_contact() -> None:
    """Two cube meshes overlapping by 0.1 along y: contacts with n = +y and depth 0.1, as
    the exact box–box contact says (the depth formula is exact for a face pressed into
    triangles that cross it)."""
    bodies = [_cube_mesh([0, 0, 0]), _cube_mesh([0.2, 0.9, 0.1])]
    r = _narrow(bodies)
    c = r.contacts
    assert len(c["pair"]) > 0 and np.all(c["pair"] == 7)
    assert np.all(c["kind"] == 3) and CONTACT_KINDS[3].startswith("mesh")
    np.testing.assert_allclose(c["normal"], np.tile([0, 1, 0], (len(c["pair"]), 1)), atol=1e-9)
    np.testing.assert_allclose(c["depth"].max(), 0.1, atol=1e-9)
    exact = box_box_contact(np.zeros(3), np.eye(3), np.full(3, 0.5), np.array([0.2, 0.9, 0.1]),
                            np.eye(3), np.full(3, 0.5))  # fmt: skip
    assert exact is not None and math.isclose(exact.depths.max(), 0.1)
    t = r.triangle_pairs
    assert len(t["pair"]) == r.primitive_tests and t["hit"].any() and not t["hit"].all()
    assert r.bv_tests > 0
    # Every contact point lies in the overlap slab 0.4 ≤ y ≤ 0.5.
    assert np.all((c["point"][:, 1] >= 0.4 - 1e-9) & (c["point"][:, 1] <= 0.5 + 1e-9))


@pytest.mark.parametrize(
    ("offset", "turn"), [([0, 1.01, 0], 0.0), ([1.2, 0.5, 0.0], 0.0), ([1.22, 0.3, 0.2], 45.0)]
)
def test_separated_meshes_have_no_contacts(offset, turn) -> None:
    """Apart by 1 cm or more (the last: a cube turned 45° about y, its edge 1.5 cm away)."""
    q = quat_from_axis_angle([0, 1, 0], math.radians(turn))
    bodies = [_cube_mesh([0, 0, 0]), _cube_mesh(offset, orientation=q)]
    r = _narrow(bodies)
    assert len(r.contacts["pair"]) == 0
    assert not r.triangle_pairs["hit"].any()


def test_rotated_mesh_corner_into_mesh_slab() -> None:
    """A cube mesh balanced on a corner, sunk 0.05 into a slab mesh: n = +y, depth 0.05."""
    slab = trimesh.creation.box(extents=[4, 1, 4])
    q = quat_from_axis_angle(np.cross([1, 1, 1], [0, 1, 0]), math.acos(1 / math.sqrt(3)))
    corner = 0.5 * math.sqrt(3)  # centre-to-corner distance of the unit cube
    bodies = [
        mesh_body(slab.vertices, slab.faces, math.inf, [0, -0.5, 0]),
        _cube_mesh([0, corner - 0.05, 0], orientation=q),
    ]
    c = _narrow(bodies).contacts
    assert len(c["pair"]) > 0
    normal = c["normal"][0]
    np.testing.assert_allclose(normal, [0, 1, 0], atol=1e-6)
    np.testing.assert_allclose(c["depth"].max(), 0.05, atol=1e-6)


def test_sphere_against_mesh_uses_its_icosphere() -> None:
    """A sphere body meeting a mesh goes through its inscribed icosphere (kind 3)."""
    slab = trimesh.creation.box(extents=[4, 1, 4])
    bodies = [
        mesh_body(slab.vertices, slab.faces, math.inf, [0, -0.5, 0]),
        sphere_body(0.5, 1.0, [0, 0.45, 0]),
    ]
    c = _narrow(bodies).contacts
    assert len(c["pair"]) > 0 and np.all(c["kind"] == 3)
    np.testing.assert_allclose(c["normal"][0], [0, 1, 0], atol=1e-6)
    # The depth is that of the deepest corner of the icosphere triangles that cross the
    # slab's top (y = 0): less than the sphere's 0.05, by less than one triangle's size.
    tri_y = bodies[1].vertices[bodies[1].faces][:, :, 1] + 0.45
    crossing = (tri_y.min(axis=1) <= 0) & (tri_y.max(axis=1) >= 0)
    np.testing.assert_allclose(c["depth"].max(), -tri_y[crossing].min(), atol=1e-12)
    assert 0.02 < c["depth"].max() <= 0.05
    far = [bodies[0], sphere_body(0.5, 1.0, [0, 0.6, 0])]
    assert len(_narrow(far).contacts["pair"]) == 0


def test_analytic_pairs_count_one_primitive_test_each() -> None:
    bodies = [box_body([1, 1, 1], 1.0, [0, 0, 0]), sphere_body(0.5, 1.0, [0, 1.4, 0])]
    r = _narrow(bodies)
    assert r.primitive_tests == 1 and r.bv_tests == 0
    assert r.contacts["kind"].tolist() == [1]
    np.testing.assert_allclose(r.contacts["normal"][0], [0, 1, 0])  # box (A) → sphere (B)
    np.testing.assert_allclose(r.contacts["depth"], [0.1])


def test_intersection_segment_of_two_crossing_triangles() -> None:
    """T_a in z = 0 and T_b in x = 0 crossing: the segment is their common part on the y axis."""
    ta = np.array([[[-1.0, -1, 0], [1, -1, 0], [0, 1, 0]]])
    tb = np.array([[[0.0, -0.5, -1], [0, 0.5, -1], [0, 0.0, 1]]])
    seg, coplanar = intersection_segments(ta, tb, 1e-10, 1e-9)
    assert not coplanar[0]
    ys = sorted(seg[0, :, 1])
    np.testing.assert_allclose(ys, [-0.25, 0.25])
    np.testing.assert_allclose(seg[0, :, [0, 2]], 0.0, atol=1e-15)
