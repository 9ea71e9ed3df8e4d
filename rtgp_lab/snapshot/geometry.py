"""What the 3D snapshots draw, taken from a trace: meshes, the frustum, a triangle's clipping.

Shapes:
    world points (V, 3) float64, faces (T, 3) int64, vertex colours (V, 3) uint8
    frustum corners (8, 3) in the order of ``geometry.camera.NDC_CUBE_CORNERS``
    clip positions (k, 4) float64; NDC (k, 3)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rtgp_lab.geometry.camera import frustum_corners
from rtgp_lab.trace.trace import Trace

#: The frustum's 12 edges as corner index pairs (near face, far face, the four sides).
FRUSTUM_EDGES: tuple[tuple[int, int], ...] = (
    (0, 1), (1, 2), (2, 3), (3, 0),
    (4, 5), (5, 6), (6, 7), (7, 4),
    (0, 4), (1, 5), (2, 6), (3, 7),
)  # fmt: skip


@dataclass(frozen=True)
class SceneGeometry:
    """The frame's triangles in world space with their base colours, and the camera."""

    points: np.ndarray
    faces: np.ndarray
    colors: np.ndarray
    clip_from_world: np.ndarray
    view_from_world: np.ndarray
    eye: np.ndarray


def scene_geometry(trace: Trace) -> SceneGeometry:
    """World-space triangles of every draw, coloured by their vertex or material colour."""
    scene = trace.scene()
    v, p = trace.table("vertices"), trace.table("primitives")
    points = np.stack([v[f"world_{c}"] for c in "xyz"], axis=1).astype(np.float64)
    faces = np.stack([p[f"v{k}"] for k in range(3)], axis=1).astype(np.int64)
    colors = np.zeros((len(points), 3), dtype=np.uint8)
    for draw, mesh in enumerate(scene.meshes):
        rows = np.flatnonzero(v["draw_id"] == draw)
        local = v["local_id"][rows]
        if mesh.colors is not None:
            rgb = np.asarray(mesh.colors, dtype=np.float64)[local, :3]
        else:
            rgb = np.tile(np.asarray(mesh.material.color[:3], dtype=np.float64), (len(rows), 1))
        colors[rows] = np.round(np.clip(rgb, 0.0, 1.0) * 255).astype(np.uint8)
    cam = scene.camera
    clip_from_world = cam.clip_from_view @ cam.view_from_world
    return SceneGeometry(points, faces, colors, clip_from_world, cam.view_from_world, cam.eye)


def culled_geometry(trace: Trace) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(draw ids, world points (V, 3), faces (T, 3)) of the draws the culling stage kept
    from the vertex stage (its ``culling`` table; none for a frame without culling): their
    positions moved by world_from_model (homogeneous ones divided by w)."""
    empty = (np.zeros(0, np.int64), np.zeros((0, 3)), np.zeros((0, 3), np.int64))
    if "culling" not in trace.table_names:
        return empty
    t = trace.table("culling")
    culled = np.asarray(t["outcome"]) == 0
    for column in ("occluded", "portal_culled"):
        if column in t:
            culled |= np.asarray(t[column], dtype=bool)
    draws = np.flatnonzero(culled)
    if not len(draws):
        return empty
    scene = trace.scene()
    points, faces, base = [], [], 0
    for d in draws:
        m = scene.meshes[d]
        p = np.asarray(m.positions, dtype=np.float64)
        hom = p if p.shape[1] == 4 else np.c_[p, np.ones(len(p))]
        world = hom @ m.world_from_model.T
        points.append(world[:, :3] / world[:, 3:])
        faces.append(np.asarray(m.indices, dtype=np.int64) + base)
        base += len(p)
    return draws, np.concatenate(points), np.concatenate(faces)


def view_depths(geo: SceneGeometry) -> np.ndarray:
    """(V,) view-space depth −z of every vertex (positive in front of the eye)."""
    hom = np.c_[geo.points, np.ones(len(geo.points))] @ geo.view_from_world.T
    return -hom[:, 2]


def truncated_frustum(
    geo: SceneGeometry, margin: float = 1.3, quantile: float = 0.9
) -> tuple[np.ndarray, float, float]:
    """The frustum's corners with the far face pulled in to where most of the scene is.

    A far plane at 50 units dwarfs a scene a few units across, and so does one huge floor
    triangle, so the far face is drawn at view depth D = min(far, margin · the ``quantile``
    of the depths of the vertices in front of the eye); each side edge is cut where its
    (linear) view depth reaches D.

    Returns:
        (corners (8, 3), D, far): the drawn corners and both depths.
    """
    corners = frustum_corners(geo.clip_from_world)
    hom = np.c_[corners, np.ones(8)] @ geo.view_from_world.T
    depth = -hom[:, 2]
    near_d, far_d = float(depth[:4].mean()), float(depth[4:].mean())
    ahead = view_depths(geo)
    ahead = ahead[ahead > 0]
    shown = min(far_d, margin * float(np.quantile(ahead, quantile))) if len(ahead) else far_d
    shown = max(shown, near_d * 2)
    t = (shown - near_d) / max(far_d - near_d, 1e-12)
    out = corners.copy()
    out[4:] = corners[:4] + t * (corners[4:] - corners[:4])
    return out, shown, far_d


def default_prim(trace: Trace) -> int:
    """The triangle a snapshot highlights when none is chosen: the first clipped one, else 0."""
    status = trace.table("primitives")["status"]
    clipped = np.flatnonzero(status == 1)
    return int(clipped[0]) if len(clipped) else 0


@dataclass(frozen=True)
class Clipping:
    """One triangle before and after clipping, in clip space and NDC."""

    prim: int
    corners_clip: np.ndarray  # (3, 4) the original triangle
    pieces_ndc: np.ndarray  # (P, 3, 3) the pieces handed to setup
    new_ndc: np.ndarray  # (k, 3) the clip vertices the clipper made (in front of the eye)
    new_ids: np.ndarray  # (k,) their cv ids
    edges_ndc: list[np.ndarray]  # polylines of the original edges where w > 0
    made: int = 0  # every clip vertex the clipper made (its rows of the clipping table)


def clipping(trace: Trace, prim: int, samples: int = 256, limit: float = 3.0) -> Clipping:
    """The original triangle ``prim`` (edges sampled where w > 0) and its clipped pieces.

    An edge is a straight line in clip space; where w > 0 its image under the divide is a
    straight line in NDC too, running off to infinity as w → 0. The polyline keeps the samples
    with w > 0 and |NDC| ≤ ``limit``.
    """
    v, p = trace.table("vertices"), trace.table("primitives")
    cv, s = trace.table("clip_vertices"), trace.table("setup")
    ids = [int(p[f"v{k}"][prim]) for k in range(3)]
    corners = np.array([[float(v[f"clip_{c}"][i]) for c in "xyzw"] for i in ids])
    edges = []
    t = np.linspace(0.0, 1.0, samples)[:, None]
    for a, b in ((0, 1), (1, 2), (2, 0)):
        pts = corners[a] + t * (corners[b] - corners[a])
        w = pts[:, 3]
        ok = w > 1e-6
        ndc = pts[ok, :3] / w[ok, None]
        ndc = ndc[(np.abs(ndc) <= limit).all(axis=1)]
        if len(ndc) >= 2:
            edges.append(ndc)
    # Pieces: setup's window corners mapped back through the viewport (exactly their NDC).
    rows = np.flatnonzero(s["prim_id"] == prim)
    size = np.array([trace.width, trace.height, 1.0])
    win = np.stack(
        [np.stack([s[f"w{c}{k}"][rows] for c in "xyz"], axis=1) for k in range(3)], axis=1
    ).astype(np.float64)
    pieces = win / size * 2.0 - 1.0
    cv_clip = np.stack([cv[f"clip_{c}"] for c in "xyzw"], axis=1).astype(np.float64)
    made = (cv["prim_id"] == prim) & (cv["vertex_id"] < 0)
    new = np.flatnonzero(made & (cv["clip_w"] > 0))
    new_ndc = cv_clip[new, :3] / cv_clip[new, 3:4] if len(new) else np.zeros((0, 3))
    return Clipping(
        prim=prim,
        corners_clip=corners,
        pieces_ndc=pieces.reshape(-1, 3, 3),
        new_ndc=new_ndc,
        new_ids=new,
        edges_ndc=edges,
        made=int(made.sum()),
    )
