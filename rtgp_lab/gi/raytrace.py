"""Ray tracing as the hybrid pipeline's ray shaders describe it (notes: "Shaders in DXR"):
ray generation, closest-hit, any-hit and miss over a two-level acceleration structure.

    accel = TwoLevel.from_scene(scene)      one BLAS per mesh, a TLAS over the instances
    hits = accel.trace(origins, directions)                 closest hit, with the work done
    image, records = render(scene, width, height)           the four stages, traced

**Two levels.** A bottom-level structure (BLAS) is a ``spatial.BVH`` over one mesh's
triangles in its model space; the top level (TLAS) is a BVH over the instances' world boxes
(the boxes of the transformed triangles, grown by the spatial package's pad). An instance
is a BLAS and its world_from_model M. A ray r(t) = o + t·d enters the TLAS; for every
instance whose box it meets it is carried into model space,

    o_m = M⁻¹ o,   d_m = M⁻¹ d (the linear part),   r_m(t) = M⁻¹ r(t),

so t is the same parameter in both spaces and hits of different instances compare by t
directly. Triangle tests are the watertight ones of ``geometry.rays`` (through
``BVH.ray_cast``). Ties in t go to the lower instance, then the lower triangle.

**The stages** (plain functions, vectorised over a batch of rays):

    ray_generation(scene, W, H) -> (o, d)  (H·W, 3): one primary ray per pixel from the
        near plane through the pixel centre, rows from the top (the rasterizer's NDC of a
        pixel centre; perspective and orthographic cameras)
    closest_hit(scene, accel, hits, o, d) -> (rgba (k, 4), shadow table): Lambert at the
        hit: base·(k_a + Σ_lights Σ_samples a·max(0, n·l)·L·V) + base·hemisphere, with n the
        triangle's world normal turned to face the ray, l, a, L the light's
        (``shading.lights.incident``, ``radiance``) and V the any-hit verdict of a shadow
        ray from x + ε·n towards each light sample
    any_hit: a shadow ray's traversal stops at its first hit (``TwoLevel.trace`` with
        ``any_hit=True``: instances are tried in TLAS order and a ray that has hit one is
        not carried into the next; inside one BLAS the batch finds its nearest)
    miss(scene, k) -> rgba (k, 4): the scene's clear colour

**Records** (``render``'s second result, dicts of columns like the trace tables):
``rays`` one row per pixel ray (x, y, origin, direction, tlas_nodes, blas_nodes,
instance, triangle, prim (the rasterizer's global primitive id), t, bary), ``shadow`` one
row per shadow ray (ray, light, sample, origin, direction, t_max, occluded, instance,
triangle, tlas_nodes, blas_nodes).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from rtgp_lab.geometry.transforms import inverse, transform_points, transform_vectors
from rtgp_lab.scene.model import Mesh, Scene
from rtgp_lab.shading.lights import hemisphere_weight, incident, radiance, sample_points
from rtgp_lab.spatial.boxtree import scene_pad
from rtgp_lab.spatial.bvh import BVH, prim_boxes_in

#: Shadow rays start this far (× the scene's extent) along the normal, off their surface.
SHADOW_OFFSET = 1e-7


@dataclass(frozen=True, eq=False)
class Hits:
    """The closest (or, for any-hit, the first found) hit of n rays.

    Attributes:
        instance, triangle: (n,) int64, −1 on a miss; triangle is the row in its mesh.
        t: (n,) float64 ray parameter (inf on a miss); bary: (n, 3) (NaN on a miss).
        tlas_nodes, blas_nodes: (n,) int64 node boxes tested in the TLAS and in all BLASes.
    """

    instance: np.ndarray
    triangle: np.ndarray
    t: np.ndarray
    bary: np.ndarray
    tlas_nodes: np.ndarray
    blas_nodes: np.ndarray


@dataclass(frozen=True, eq=False)
class TwoLevel:
    """BLASes (model space), instances (blas index, world_from_model) and the TLAS."""

    blas: tuple[BVH, ...]
    blas_of: np.ndarray  # (I,) int64 the BLAS of each instance
    world_from_model: np.ndarray  # (I, 4, 4)
    model_from_world: np.ndarray  # (I, 4, 4)
    tlas: BVH

    @classmethod
    def build(
        cls, meshes: Sequence[ArrayLike], instances: Sequence[tuple[int, ArrayLike]]
    ) -> TwoLevel:
        """From model-space triangles (m_i, 3, 3) per mesh and (mesh, world_from_model)
        instances (several may share a mesh)."""
        blas = tuple(BVH.from_triangles(np.asarray(m, dtype=np.float64)) for m in meshes)
        which = np.array([int(b) for b, _ in instances], dtype=np.int64)
        if np.any((which < 0) | (which >= len(blas))):
            raise ValueError(f"TwoLevel.build: instance meshes must be in 0 … {len(blas) - 1}")
        wfm = np.array([np.asarray(m, dtype=np.float64) for _, m in instances]).reshape(-1, 4, 4)
        mfw = np.array([inverse(m) for m in wfm]).reshape(-1, 4, 4)
        boxes = [prim_boxes_in(wfm[i], blas[b]) for i, b in enumerate(which)]
        lo = np.array([b[0].min(axis=0) if len(b[0]) else np.zeros(3) for b in boxes])
        hi = np.array([b[1].max(axis=0) if len(b[1]) else np.zeros(3) for b in boxes])
        pad = scene_pad(lo.reshape(-1, 3), hi.reshape(-1, 3))
        tlas = BVH.build((lo - pad).reshape(-1, 3), (hi + pad).reshape(-1, 3))
        return cls(blas, which, wfm, mfw, tlas)

    @classmethod
    def from_scene(cls, scene: Scene) -> TwoLevel:
        """One BLAS and one instance per mesh of the scene, in draw order."""
        return cls.build([model_triangles(m) for m in scene.meshes],
                         [(i, m.world_from_model) for i, m in enumerate(scene.meshes)])  # fmt: skip

    def trace(
        self,
        origins: ArrayLike,
        directions: ArrayLike,
        t_min: float = 0.0,
        t_max: float = np.inf,
        any_hit: bool = False,
    ) -> Hits:
        """The closest hit of each world-space ray in [t_min, t_max] (module docstring);
        with ``any_hit`` the first hit found ends the ray's traversal."""
        o = np.ascontiguousarray(np.asarray(origins, dtype=np.float64).reshape(-1, 3))
        d = np.ascontiguousarray(np.asarray(directions, dtype=np.float64).reshape(-1, 3))
        n = len(o)
        inst = np.full(n, -1, dtype=np.int64)
        tri = np.full(n, -1, dtype=np.int64)
        t = np.full(n, np.inf)
        bary = np.full((n, 3), np.nan)
        blas_nodes = np.zeros(n, dtype=np.int64)
        top = self.tlas.ray_cast(o, d, t_min, t_max)
        for i in range(len(self.blas_of)):
            rays = top.pairs[top.pairs[:, 1] == i, 0]
            if any_hit:
                rays = rays[inst[rays] < 0]
            if len(rays) == 0:
                continue
            o_m = transform_points(self.model_from_world[i], o[rays])
            d_m = transform_vectors(self.model_from_world[i], d[rays])
            h = self.blas[self.blas_of[i]].ray_cast(o_m, d_m, t_min, t_max)
            blas_nodes[rays] += h.nodes_visited
            better = h.t < t[rays]
            r = rays[better]
            inst[r], tri[r], t[r], bary[r] = i, h.prim[better], h.t[better], h.barycentrics[better]
        return Hits(inst, tri, t, bary, top.nodes_visited.astype(np.int64), blas_nodes)


def model_triangles(mesh: Mesh) -> np.ndarray:
    """(m, 3, 3) model-space triangles of a scene mesh (homogeneous positions divided)."""
    p = np.asarray(mesh.positions, dtype=np.float64)
    if p.shape[1] == 4:
        p = p[:, :3] / p[:, 3:]
    return p[np.asarray(mesh.indices, dtype=np.int64)]


def ray_generation(scene: Scene, width: int, height: int) -> tuple[np.ndarray, np.ndarray]:
    """(H·W, 3) origins and directions of the primary rays, pixel (x, y) at row y·W + x.

    The pixel centre's NDC (x_d, y_d) = (2(x + ½)/W − 1, 1 − 2(y + ½)/H) (rows from the top,
    ``picking.pick_ray``'s) goes back to world space on the near plane (z_d = −1), the
    origin, and at z_d = 0, which the direction points to: the frustum's ray through the
    pixel centre for a perspective and an orthographic camera alike (a far plane at infinity
    sends z_d = 1 to w = 0, z_d = 0 stays finite).
    """
    cam = scene.camera
    world_from_clip = inverse(cam.clip_from_view @ cam.view_from_world)
    y, x = np.mgrid[0:height, 0:width]
    x_d = 2.0 * (x.reshape(-1) + 0.5) / width - 1.0
    y_d = 1.0 - 2.0 * (y.reshape(-1) + 0.5) / height
    ends = []
    for z_d in (-1.0, 0.0):
        ndc = np.stack([x_d, y_d, np.full_like(x_d, z_d), np.ones_like(x_d)], axis=1)
        p = ndc @ world_from_clip.T
        ends.append(p[:, :3] / p[:, 3:])
    return np.ascontiguousarray(ends[0]), np.ascontiguousarray(ends[1] - ends[0])


def miss(scene: Scene, count: int) -> np.ndarray:
    """(count, 4) the clear colour."""
    return np.tile(np.asarray(scene.state.clear_color, dtype=np.float64), (count, 1))


def _world_triangles(accel: TwoLevel, hits: Hits) -> np.ndarray:
    out = np.empty((len(hits.t), 3, 3))
    for i in np.unique(hits.instance):
        sel = hits.instance == i
        tris = accel.blas[accel.blas_of[i]].triangles
        assert tris is not None
        corners = tris[hits.triangle[sel]].reshape(-1, 3)
        out[sel] = transform_points(accel.world_from_model[i], corners).reshape(-1, 3, 3)
    return out


def _base_color(scene: Scene, hits: Hits) -> np.ndarray:
    """(k, 3) the material colour, or the vertex colours interpolated by the barycentrics."""
    out = np.empty((len(hits.t), 3))
    for i in np.unique(hits.instance):
        sel = hits.instance == i
        mesh = scene.meshes[i]
        if mesh.colors is None:
            out[sel] = np.asarray(mesh.material.color[:3], dtype=np.float64)
            continue
        corners = np.asarray(mesh.colors, dtype=np.float64)[mesh.indices[hits.triangle[sel]]]
        out[sel] = np.einsum("kc,kcj->kj", hits.bary[sel], corners[..., :3])
    return out


def closest_hit(
    scene: Scene, accel: TwoLevel, hits: Hits, origins: np.ndarray, directions: np.ndarray
) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """(k, 4) Lambert colours of k hit rays (all hit) and their shadow-ray table (module
    docstring); the table's ``ray`` is the row in this batch."""
    tri = _world_triangles(accel, hits)
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    n = np.where((np.sum(n * directions, axis=1) > 0)[:, None], -n, n)
    x = origins + hits.t[:, None] * directions
    extent = float(
        max(1.0, np.abs(accel.tlas.node_lo[0]).max(), np.abs(accel.tlas.node_hi[0]).max())
    )
    start = x + SHADOW_OFFSET * extent * n
    base = _base_color(scene, hits)
    ambient = np.array([scene.meshes[i].material.ambient for i in hits.instance])
    light_sum = ambient[:, None] * np.ones(3)
    cols: dict[str, list[np.ndarray]] = {k: [] for k in SHADOW_COLUMNS}
    rows = np.arange(len(x))
    for li, light in enumerate(scene.lights):
        if light.kind == "hemisphere":
            light_sum = light_sum + hemisphere_weight(light, n)
            continue
        targets = sample_points(light) if light.kind != "directional" else None
        for s, (l, a) in enumerate(incident(light, x)):
            if targets is None:
                sd, t_max = np.ascontiguousarray(l), np.inf
            else:
                sd, t_max = np.ascontiguousarray(targets[s] - start), 1.0
            facing = np.sum(n * l, axis=1) > 0
            sh = accel.trace(start[facing], sd[facing], 0.0, t_max, any_hit=True)
            occluded = np.zeros(len(x), dtype=bool)
            occluded[facing] = sh.instance >= 0
            lit = np.where(facing & ~occluded, a * np.maximum(np.sum(n * l, axis=1), 0.0), 0.0)
            light_sum = light_sum + lit[:, None] * radiance(light)
            f = rows[facing]
            row = {
                "ray": f,
                "light": np.full(len(f), li),
                "sample": np.full(len(f), s),
                "origin": start[facing],
                "direction": sd[facing],
                "t_max": np.full(len(f), t_max),
                "occluded": sh.instance >= 0,
                "instance": sh.instance,
                "triangle": sh.triangle,
                "tlas_nodes": sh.tlas_nodes,
                "blas_nodes": sh.blas_nodes,
            }
            for key, v in row.items():
                cols[key].append(np.asarray(v))
    rgba = np.concatenate([np.clip(base * light_sum, 0.0, 1.0), np.ones((len(x), 1))], axis=1)
    return rgba, {k: _concat(v, k) for k, v in cols.items()}


SHADOW_COLUMNS = ("ray", "light", "sample", "origin", "direction", "t_max", "occluded",
                  "instance", "triangle", "tlas_nodes", "blas_nodes")  # fmt: skip


def _concat(parts: list[np.ndarray], key: str) -> np.ndarray:
    if parts:
        return np.concatenate(parts)
    return np.zeros((0, 3)) if key in ("origin", "direction") else np.zeros(0, dtype=np.int64)


def render(
    scene: Scene, width: int, height: int
) -> tuple[np.ndarray, dict[str, dict[str, np.ndarray]]]:
    """Ray-trace ``scene``: (H, W, 4) float RGBA in [0, 1], row 0 at the top, and the
    records ``{"rays": ..., "shadow": ...}`` (module docstring). A size that is not a whole
    number of pixels from 1 to the rasterizer's MAX_SIZE is a ValueError (``RenderError``)."""
    from rtgp_lab.pipeline.frame import check_size

    width, height = check_size(width, height, "raytrace.render")
    accel = TwoLevel.from_scene(scene)
    o, d = ray_generation(scene, width, height)
    hits = accel.trace(o, d)
    hit = hits.instance >= 0
    rgba = miss(scene, len(o))
    sub = Hits(*(getattr(hits, f)[hit] for f in ("instance", "triangle", "t", "bary",
                                                  "tlas_nodes", "blas_nodes")))  # fmt: skip
    shaded, shadow = closest_hit(scene, accel, sub, o[hit], d[hit])
    rgba[hit] = shaded
    shadow["ray"] = np.flatnonzero(hit)[shadow["ray"]] if len(shadow["ray"]) else shadow["ray"]
    offsets = np.cumsum([0] + [len(m.indices) for m in scene.meshes])
    y, x = np.divmod(np.arange(len(o)), width)
    prim = np.where(hit, offsets[np.maximum(hits.instance, 0)] + hits.triangle, -1)
    rays = {"x": x, "y": y, "origin": o, "direction": d, "tlas_nodes": hits.tlas_nodes,
            "blas_nodes": hits.blas_nodes, "instance": hits.instance, "triangle": hits.triangle,
            "prim": prim, "t": hits.t, "bary": hits.bary}  # fmt: skip
    return rgba.reshape(height, width, 4), {"rays": rays, "shadow": shadow}
