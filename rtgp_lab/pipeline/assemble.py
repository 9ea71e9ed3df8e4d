"""Primitive assembly: triangles from indices, outcodes and trivial accept / reject.

Shapes (M triangles of all draws, in draw order = primitive order):
    prim_id: (M,) int64 global primitive id (the row index)
    vertex_ids: (M, 3) int64 global vertex ids of the corners
    outcode: (M, 3) uint8, bit k set when the corner is outside plane k of PLANES
    status: (M,) int8 STATUS codes

A triangle is rejected when all three corners are outside one plane (it cannot be visible),
accepted when no corner is outside the near or far plane and all are inside the guard band
in x and y, and clipped otherwise (notes: "Clipping"; CONFORMANCE R2). A triangle with a
non-finite clip coordinate is dropped (R3: a NaN clip distance drops the primitive).
The optional eye-space back-face test (notes: "Back face Culling") is decided here too.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rtgp_lab.pipeline.vertex import Vertices
from rtgp_lab.scene.model import Scene

#: The six planes of the clip volume; plane k is outcode bit k and the k-th plane clipped
#: against (llvmpipe's order).
PLANES: tuple[str, ...] = ("right", "left", "top", "bottom", "near", "far")

STATUS: dict[str, int] = {
    "accepted": 0,
    "clipped": 1,
    "rejected": 2,
    "nonfinite": 3,
    "culled_eye": 4,
}
STATUS_NAMES: dict[int, str] = {v: k for k, v in STATUS.items()}


@dataclass(frozen=True)
class Primitives:
    """Output of primitive assembly."""

    prim_id: np.ndarray
    draw_id: np.ndarray  # (M,) int32
    local_id: np.ndarray  # (M,) int64 triangle index inside its mesh
    vertex_ids: np.ndarray
    outcode: np.ndarray
    status: np.ndarray
    eye_facing: np.ndarray  # (M,) float64 dot(face normal, eye - p0) in eye space


def outcodes(clip: np.ndarray, guard_band: float = 1.0) -> np.ndarray:
    """(n, 4) clip positions -> (n,) uint8 outcodes against -gw <= x, y <= gw, -w <= z <= w."""
    x, y, z, w = (clip[:, k].astype(np.float64) for k in range(4))
    gw = guard_band * w
    bits = (
        (x > gw).astype(np.uint8)
        | ((x < -gw).astype(np.uint8) << 1)
        | ((y > gw).astype(np.uint8) << 2)
        | ((y < -gw).astype(np.uint8) << 3)
        | ((z < -w).astype(np.uint8) << 4)
        | ((z > w).astype(np.uint8) << 5)
    )
    return bits.astype(np.uint8)


def assemble(
    scene: Scene,
    vertices: Vertices,
    vertex_base: np.ndarray,
    guard_band: float,
    cull_eye: np.ndarray,
) -> Primitives:
    """Build the frame's triangles and classify them.

    Args:
        scene: the scene (its meshes give the indices, in draw order).
        vertices: the vertex stage's output.
        vertex_base: (D,) first global vertex id of each draw.
        guard_band: x/y clip planes at ±guard_band·w.
        cull_eye: (D,) int8 cull code per draw for the eye-space test (0 none, 1 back,
            2 front); window-space culling happens in setup.
    """
    chunks, draw_ids, local_ids = [], [], []
    for draw_id, mesh in enumerate(scene.meshes):
        idx = np.asarray(mesh.indices, dtype=np.int64).reshape(-1, 3)
        chunks.append(idx + vertex_base[draw_id])
        draw_ids.append(np.full(len(idx), draw_id, dtype=np.int32))
        local_ids.append(np.arange(len(idx), dtype=np.int64))
    vertex_ids = np.concatenate(chunks) if chunks else np.zeros((0, 3), dtype=np.int64)
    m = len(vertex_ids)
    clip = vertices.clip[vertex_ids.reshape(-1)].reshape(m, 3, 4)
    finite = np.isfinite(clip).all(axis=(1, 2))
    real = outcodes(clip.reshape(-1, 4)).reshape(m, 3)
    guarded = outcodes(clip.reshape(-1, 4), guard_band).reshape(m, 3)
    status = np.full(m, STATUS["accepted"], dtype=np.int8)
    status[(guarded != 0).any(axis=1)] = STATUS["clipped"]
    # Trivial reject: all corners outside the same plane of the real clip volume.
    status[(real[:, 0] & real[:, 1] & real[:, 2]) != 0] = STATUS["rejected"]
    status[~finite] = STATUS["nonfinite"]
    # Eye-space facing: (p1 - p0) x (p2 - p0) · (0 - p0), positive when front-facing (CCW).
    view = vertices.view[vertex_ids.reshape(-1)].reshape(m, 3, 4)[:, :, :3]
    with np.errstate(invalid="ignore", over="ignore"):
        face_n = np.cross(view[:, 1] - view[:, 0], view[:, 2] - view[:, 0])
        eye_facing = -np.einsum("ij,ij->i", face_n, view[:, 0])
    draw_of_prim = np.concatenate(draw_ids) if draw_ids else np.zeros(0, dtype=np.int32)
    mode = cull_eye[draw_of_prim] if len(cull_eye) else np.zeros(0, dtype=np.int8)
    culled = ((mode == 1) & (eye_facing <= 0)) | ((mode == 2) & (eye_facing > 0))
    status[culled & (status < STATUS["rejected"])] = STATUS["culled_eye"]
    return Primitives(
        prim_id=np.arange(m, dtype=np.int64),
        draw_id=draw_of_prim,
        local_id=np.concatenate(local_ids) if local_ids else np.zeros(0, dtype=np.int64),
        vertex_ids=vertex_ids,
        outcode=real,
        status=status,
        eye_facing=eye_facing,
    )
