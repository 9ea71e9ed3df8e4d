"""Primitive assembly: triangles from indices, outcodes and trivial accept / reject.

Shapes (M triangles of all draws, in draw order = primitive order):
    prim_id: (M,) int64 global primitive id (the row index)
    vertex_ids: (M, 3) int64 global vertex ids of the corners
    outcode: (M, 3) uint8, bit k set when the corner is outside plane k of PLANES
    status: (M,) int8 STATUS codes

A triangle is rejected when all three corners are outside one plane (it cannot be visible),
accepted when no corner is outside the near or far plane and all are inside the guard band
in x and y, and clipped otherwise (notes: "Clipping"; docs/conformance.md R2). A triangle with a
non-finite clip coordinate is dropped (R3: a NaN clip distance drops the primitive).
The optional eye-space back-face test (notes: "Back face Culling") is decided here too.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from rtgp_lab.pipeline.threads import for_size  # (the layer, before prange)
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
STATUS_ACCEPTED, STATUS_CLIPPED, STATUS_REJECTED, STATUS_NONFINITE, STATUS_CULLED_EYE = range(5)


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


@njit(cache=True, error_model="numpy")
def outcode(x, y, z, w, g):  # pragma: no cover - numba
    """Bit k set when the corner is outside plane k of PLANES; x and y against ±g·w."""
    x, y, z, w = np.float64(x), np.float64(y), np.float64(z), np.float64(w)
    gw = g * w
    code = 0
    if x > gw:
        code |= 1
    if x < -gw:
        code |= 2
    if y > gw:
        code |= 4
    if y < -gw:
        code |= 8
    if z < -w:
        code |= 16
    if z > w:
        code |= 32
    return np.uint8(code)


@njit(cache=True, parallel=True, error_model="numpy")
def _vertex_codes(clip, g, codes):  # pragma: no cover - numba
    """Each vertex's outcodes against the real clip volume and the guard band, and whether
    its clip coordinates are finite: codes[v] = (real, guarded, finite). A vertex is a
    corner of several triangles (about six in a grid), so ``_classify`` looks its codes
    up instead of recomputing them at every corner: the small_triangles scene's million
    triangles took 6 ms instead of 21 to classify."""
    for v in prange(clip.shape[0]):
        c = clip[v]
        finite = np.isfinite(c[0]) and np.isfinite(c[1]) and np.isfinite(c[2])
        finite = finite and np.isfinite(c[3])
        codes[v, 0] = outcode(c[0], c[1], c[2], c[3], 1.0)
        codes[v, 1] = outcode(c[0], c[1], c[2], c[3], g)
        codes[v, 2] = finite


@njit(cache=True, parallel=True, error_model="numpy")
def _classify(  # pragma: no cover - numba
    codes, view, vertex_ids, draw_of_prim, cull_eye, outcodes, status, eye_facing
):
    """Outcodes (from the corners' ``_vertex_codes``), trivial accept / reject and the
    eye-space facing of every triangle (independent: split between the threads)."""
    for t in prange(vertex_ids.shape[0]):
        finite = True
        real_and = np.uint8(0xFF)
        guarded_or = np.uint8(0)
        for k in range(3):
            c = codes[vertex_ids[t, k]]
            finite = finite and c[2] != 0
            outcodes[t, k] = c[0]
            real_and &= c[0]
            guarded_or |= c[1]
        st = STATUS_ACCEPTED if guarded_or == 0 else STATUS_CLIPPED
        if real_and != 0:  # all corners outside the same plane of the real clip volume
            st = STATUS_REJECTED
        if not finite:
            st = STATUS_NONFINITE
        # Eye-space facing: (p1 − p0) × (p2 − p0) · (0 − p0), positive when front-facing.
        p0, p1, p2 = view[vertex_ids[t, 0]], view[vertex_ids[t, 1]], view[vertex_ids[t, 2]]
        ax, ay, az = p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]
        bx, by, bz = p2[0] - p0[0], p2[1] - p0[1], p2[2] - p0[2]
        nx, ny, nz = ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx
        facing = -(nx * p0[0] + ny * p0[1] + nz * p0[2])
        eye_facing[t] = facing
        mode = cull_eye[draw_of_prim[t]]
        culled = (mode == 1 and facing <= 0) or (mode == 2 and facing > 0)
        if culled and st < STATUS_REJECTED:
            st = STATUS_CULLED_EYE
        status[t] = st


def assemble(
    scene: Scene,
    vertices: Vertices,
    vertex_base: np.ndarray,
    guard_band: float,
    cull_eye: np.ndarray,
    submitted: np.ndarray | None = None,
) -> Primitives:
    """Build the frame's triangles and classify them.

    Args:
        scene: the scene (its meshes give the indices, in draw order).
        vertices: the vertex stage's output.
        vertex_base: (D,) first global vertex id of each draw.
        guard_band: x/y clip planes at ±guard_band·w.
        cull_eye: (D,) int8 cull code per draw for the eye-space test (0 none, 1 back,
            2 front); window-space culling happens in setup.
        submitted: the ids of the draws submitted, in draw order (None = all; the others
            are culled, pipeline/cull.py, and have no triangles).
    """
    submitted = np.arange(len(scene.meshes)) if submitted is None else submitted
    indices = [np.asarray(scene.meshes[d].indices, dtype=np.int64).reshape(-1, 3)
               for d in submitted.tolist()]  # fmt: skip
    bounds = np.cumsum([0] + [len(idx) for idx in indices])
    m = int(bounds[-1])
    # Each draw's rows written in place (one pass over a million triangles, not two).
    vertex_ids = np.empty((m, 3), dtype=np.int64)
    draw_of_prim = np.empty(m, dtype=np.int32)
    local_id = np.empty(m, dtype=np.int64)
    for draw_id, idx, a, b in zip(submitted.tolist(), indices, bounds[:-1].tolist(),
                                  bounds[1:].tolist(), strict=True):  # fmt: skip
        np.add(idx, vertex_base[draw_id], out=vertex_ids[a:b])
        draw_of_prim[a:b] = draw_id
        local_id[a:b] = np.arange(b - a)
    outcodes = np.empty((m, 3), dtype=np.uint8)
    status = np.empty(m, dtype=np.int8)
    eye_facing = np.empty(m, dtype=np.float64)
    codes = np.empty((len(vertices.clip), 3), dtype=np.uint8)
    with np.errstate(all="ignore"):
        with for_size(len(codes)):
            _vertex_codes(vertices.clip, np.float64(guard_band), codes)
        with for_size(m):
            _classify(codes, np.ascontiguousarray(vertices.view), vertex_ids, draw_of_prim,
                      np.ascontiguousarray(cull_eye, dtype=np.int8).reshape(-1), outcodes,
                      status, eye_facing)  # fmt: skip
    return Primitives(
        prim_id=np.arange(m, dtype=np.int64),
        draw_id=draw_of_prim,
        local_id=local_id,
        vertex_ids=vertex_ids,
        outcode=outcodes,
        status=status,
        eye_facing=eye_facing,
    )


def outside_scissor(
    prims: Primitives, clip: np.ndarray, width: int, height: int,
    scissor: tuple[int, int, int, int],
) -> np.ndarray:  # fmt: skip
    """The status with every accepted triangle that cannot reach the window rectangle
    ``scissor`` (x0, y0, x1, y1, inclusive pixels, y up) marked rejected: a replay of a few
    pixels then clips and sets up only the triangles near them. Only accepted triangles
    (one piece each, so the pieces' ids can be given back: ``piece_ids_before_scissor``);
    the few that need clipping are kept.

    Conservative: a triangle is tested by its window bounding box from the float64 divide
    (its corners all have w > 0), against the rectangle grown by two pixels (snapping moves
    corners by under 1/256 pixel and a covered pixel's centre lies inside the triangle).
    """
    out = prims.status.copy()
    x0, y0, x1, y1 = scissor
    _outside_rect(out, prims.vertex_ids, np.ascontiguousarray(clip), float(width),
                  float(height), float(x0), float(y0), float(x1), float(y1))  # fmt: skip
    return out


@njit(cache=True, error_model="numpy")
def _outside_rect(status, vertex_ids, clip, width, height, x0, y0, x1, y1):  # pragma: no cover
    for m in range(status.shape[0]):
        if status[m] != STATUS_ACCEPTED:
            continue
        lo_x = lo_y = np.inf
        hi_x = hi_y = -np.inf
        testable = True
        for c in range(3):
            v = vertex_ids[m, c]  # (the clip coordinates in float64)
            w = np.float64(clip[v, 3])
            if not (w > 0.0 and np.isfinite(w)):
                testable = False
                break
            x = (np.float64(clip[v, 0]) / w + 1.0) * 0.5 * width
            y = (np.float64(clip[v, 1]) / w + 1.0) * 0.5 * height
            if not (np.isfinite(x) and np.isfinite(y)):
                testable = False
                break
            lo_x, hi_x = min(lo_x, x), max(hi_x, x)
            lo_y, hi_y = min(lo_y, y), max(hi_y, y)
        if testable and (hi_x < x0 - 2.0 or lo_x > x1 + 3.0 or hi_y < y0 - 2.0
                         or lo_y > y1 + 3.0):  # fmt: skip
            status[m] = STATUS_REJECTED


def piece_ids_before_scissor(
    status: np.ndarray, scissored: np.ndarray, piece_prim: np.ndarray
) -> np.ndarray:
    """The ids the pieces (of primitives ``piece_prim``) have in the frame without
    ``outside_scissor``: each accepted triangle it rejected held one piece before them."""
    dropped = (scissored == STATUS_REJECTED) & (status == STATUS_ACCEPTED)
    before = np.cumsum(dropped) - dropped  # dropped triangles before each primitive
    return np.arange(len(piece_prim), dtype=np.int64) + before[piece_prim]
