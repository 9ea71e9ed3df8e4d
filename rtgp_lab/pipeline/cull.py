"""View-frustum culling of whole objects, before the vertex stage (notes: "Culling",
hierarchical view-frustum culling).

Every draw's world-space AABB (the model box moved by world_from_model with Arvo's rule,
as ``spatial.transform_boxes`` does for one matrix; here for all draws at once) is tested
against the six frustum planes (``camera.frustum_planes``, inward unit normals) by the
extent test of ``geometry.frustum_aabb``:
with the box's centre c, half size h and a plane (n, d),

    s = n·c + d,  e = h·|n|:    OUTSIDE when s + e < −δ,  inside the plane when s − e ≥ 0,

and the box is OUTSIDE the frustum when it is outside one plane, INSIDE when inside all six,
INTERSECT otherwise. δ makes the test conservative against the vertex stage, which computes
clip coordinates in float32 (``pipeline/vertex.py``): δ = MARGIN · (|n|·|c| + |d| + e), a
hundred times float32's relative rounding of the terms.

    none           every draw is submitted
    flat           every box against the planes, stopping at the first it is outside
    hierarchical   a BVH over the boxes (``spatial.BVH``), top down with plane masking:
                   a node inside a plane passes its children a mask without that plane, a
                   node outside one culls its whole subtree, a node with an empty mask
                   accepts its subtree untested
    occlusion      hierarchical, then the draws it keeps are tested against the
                   hierarchical depth buffer of a depth prepass of the nearest-looking ones
                   (``pipeline/occlusion.py``)
    portals        hierarchical, then the draws it keeps are tested against the screen
                   rectangles of the cells reached through the portals from the eye's cell
                   (``pipeline/portals.py``; the scene's cells and portals)

A culled draw is not submitted (``submitted_draws``): the frame's stages loop over the
submitted draws alone, each keeping its id, so the frame's draw state and the trace's draw
ids are those of the scene, and a culled draw costs its tests and no vertex, triangle or
per-draw work. The image is the image without culling, bit for bit, since a box outside a
plane holds no vertex inside it, so every triangle of the draw would have been trivially
rejected. Per draw, ``CullRecord`` says which test decided (the draw's own box or a BVH
node), its outcome and the plane that culled it.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from functools import lru_cache

import numpy as np
from numba import njit

from rtgp_lab.geometry.camera import frustum_planes
from rtgp_lab.geometry.overlaps import INTERSECT, OUTSIDE
from rtgp_lab.pipeline.occlusion import choose_occluders, occluded_boxes, occlusion_blocker
from rtgp_lab.pipeline.portals import portal_culled, walk_portals
from rtgp_lab.scene.model import Mesh, Scene
from rtgp_lab.spatial.bvh import BVH

CULL_MODES: tuple[str, ...] = ("none", "flat", "hierarchical", "occlusion", "portals")
#: Relative margin of the outside test (module docstring): float32's ε is 6e-8.
MARGIN = 1e-5


@njit(cache=True)
def _box_planes(lo, hi, planes, mask, out_plane):  # pragma: no cover - numba
    """Test a box against the planes whose bits are set in ``mask``, stopping at the first
    it is outside. Returns (outcome, tests, mask of planes the box is not fully inside);
    out_plane[0] = the plane it is outside, else −1."""
    tests = 0
    remaining = 0
    out_plane[0] = -1
    for k in range(planes.shape[0]):
        if not (mask >> k) & 1:
            continue
        tests += 1
        s = planes[k, 3]
        e = 0.0
        scale = abs(planes[k, 3])
        for a in range(3):
            c = 0.5 * (lo[a] + hi[a])
            h = 0.5 * (hi[a] - lo[a])
            s += planes[k, a] * c
            e += h * abs(planes[k, a])
            scale += abs(planes[k, a] * c)
        if s + e < -1e-5 * (scale + e):
            out_plane[0] = k
            return 0, tests, remaining
        if s - e < 0.0:
            remaining |= 1 << k
    return (2 if remaining == 0 else 1), tests, remaining


@njit(cache=True)
def _flat(lo, hi, testable, planes, outcome, plane, tests):  # pragma: no cover - numba
    one = np.empty(1, np.int64)
    for i in range(lo.shape[0]):
        if not testable[i]:
            outcome[i] = 1
            plane[i] = -1
            continue
        o, t, _ = _box_planes(lo[i], hi[i], planes, 63, one)
        outcome[i] = o
        plane[i] = one[0]
        tests[i] = t


@njit(cache=True)
def _hierarchical(
    node_lo,
    node_hi,
    child_first,
    child_count,
    item_start,
    item_count,
    items,
    lo,
    hi,
    planes,
    outcome,
    plane,
    node_of,
    tests,
):  # pragma: no cover - numba
    """Top-down with plane masks; returns (nodes visited, node plane tests)."""
    one = np.empty(1, np.int64)
    stack = np.empty((2 * node_lo.shape[0] + 2, 2), np.int64)
    stack[0, 0], stack[0, 1] = 0, 63
    top = 1
    visited = 0
    node_tests = 0
    while top > 0:
        top -= 1
        node, mask = stack[top, 0], stack[top, 1]
        visited += 1
        o, t, remaining = _box_planes(node_lo[node], node_hi[node], planes, mask, one)
        if child_count[node] == 0 and item_count[node] == 1:  # the node is the draw's box
            i = items[item_start[node]]
            outcome[i] = o
            plane[i] = one[0]
            tests[i] = t
            continue
        node_tests += t
        if o == 0 or remaining == 0:  # the whole subtree is decided here
            for j in range(_first_item(node, child_first, child_count, item_start),
                           _last_item(node, child_first, child_count, item_start,
                                      item_count)):  # fmt: skip
                i = items[j]
                outcome[i] = 0 if o == 0 else 2
                plane[i] = one[0] if o == 0 else -1
                node_of[i] = node
            continue
        if child_count[node] == 0:  # a leaf of several: each box with the remaining planes
            for j in range(item_start[node], item_start[node] + item_count[node]):
                i = items[j]
                oi, ti, _ = _box_planes(lo[i], hi[i], planes, remaining, one)
                outcome[i] = oi
                plane[i] = one[0]
                tests[i] = ti
            continue
        for c in range(child_first[node] + child_count[node] - 1, child_first[node] - 1, -1):
            stack[top, 0], stack[top, 1] = c, remaining
            top += 1
    return visited, node_tests


@njit(cache=True)
def _first_item(node, child_first, child_count, item_start):  # pragma: no cover - numba
    """The first slot of ``items`` under ``node`` (a subtree's items are contiguous)."""
    while child_count[node] > 0:
        node = child_first[node]
    return item_start[node]


@njit(cache=True)
def _last_item(node, child_first, child_count, item_start, item_count):  # pragma: no cover
    while child_count[node] > 0:
        node = child_first[node] + child_count[node] - 1
    return item_start[node] + item_count[node]


@dataclass(frozen=True)
class CullRecord:
    """Per draw (arrays of length D) what the culling stage decided and why.

    Attributes:
        outcome: int8 ``Containment`` code of the test that decided: 0 OUTSIDE (culled),
            1 INTERSECT, 2 INSIDE (both drawn); INTERSECT for a draw not tested.
        plane: int8 the frustum plane (``FRUSTUM_PLANE_NAMES``) it is outside, −1 none.
        node: int64 the BVH node that decided for its whole subtree (outside a plane, or
            inside all), −1 when the draw's own box decided.
        plane_tests: int64 box/plane tests spent on the draw's own box.
        testable: bool, False for a draw with no finite vertex or homogeneous positions
            with w ≤ 0 (never culled).
        triangles, vertices: int64 the draw's size (the work a cull saves).
        nodes_visited, node_tests: BVH nodes visited and their plane tests (hierarchical).
        occluder: bool, drawn in the occlusion prepass; occluded: bool, hidden behind the
            prepass's depth; hzb_depth: float64 the HZB depth it was compared with (NaN
            where not tested); blocker: why occlusion (or portal) culling was not done, or "".
        portal_culled: bool, culled by the portals; cell: int64 the cell that decided (−1
            none); portal_rows: the ``portals`` table of the walk (pipeline/portals.py).
    """

    mode: str
    outcome: np.ndarray
    plane: np.ndarray
    node: np.ndarray
    plane_tests: np.ndarray
    testable: np.ndarray
    triangles: np.ndarray
    vertices: np.ndarray
    nodes_visited: int = 0
    node_tests: int = 0
    occluder: np.ndarray | None = None
    occluded: np.ndarray | None = None
    hzb_depth: np.ndarray | None = None
    blocker: str = ""
    portal_culled: np.ndarray | None = None
    cell: np.ndarray | None = None
    portal_rows: dict[str, np.ndarray] | None = None

    @property
    def culled(self) -> np.ndarray:
        out = self.outcome == OUTSIDE
        for more in (self.occluded, self.portal_culled):
            out = out if more is None else out | more
        return out

    def counters(self) -> dict[str, float]:
        """The frame counters of the stage: objects submitted and culled, the triangles and
        vertices not submitted, and the tests it cost."""
        c = self.culled
        return (
            {
                "objects": len(c),
                "objects_culled": int(c.sum()),
                "triangles_not_submitted": int(self.triangles[c].sum()),
                "vertices_not_submitted": int(self.vertices[c].sum()),
                "cull_plane_tests": int(self.plane_tests.sum()) + self.node_tests,
                "cull_nodes_visited": self.nodes_visited,
            }
            | self._occlusion_counters()
            | self._portal_counters()
        )

    def _portal_counters(self) -> dict[str, float]:
        if self.portal_culled is None or self.portal_rows is None:
            return {}
        return {
            "objects_portal_culled": int(self.portal_culled.sum()),
            "cells_reached": len(set(self.portal_rows["cell"].tolist())),
        }

    def _occlusion_counters(self) -> dict[str, float]:
        if self.occluded is None or self.occluder is None:
            return {}
        return {
            "occluders": int(self.occluder.sum()),
            "objects_occluded": int(self.occluded.sum()),
            "occlusion_prepass_triangles": int(self.triangles[self.occluder].sum()),
        }

    def table(self) -> dict[str, np.ndarray]:
        """The trace's ``culling`` table, a row per draw."""
        return {
            "draw_id": np.arange(len(self.outcome), dtype=np.int32),
            "outcome": self.outcome,
            "plane": self.plane,
            "node": self.node,
            "plane_tests": self.plane_tests,
            "testable": self.testable,
            "triangles": self.triangles,
            "occluder": _or(self.occluder, np.zeros(len(self.outcome), bool)),
            "occluded": _or(self.occluded, np.zeros(len(self.outcome), bool)),
            "hzb_depth": _or(self.hzb_depth, np.full(len(self.outcome), np.nan)),
            "portal_culled": _or(self.portal_culled, np.zeros(len(self.outcome), bool)),
            "cell": _or(self.cell, np.full(len(self.outcome), -1, np.int64)),
        }

    def tables(self) -> dict[str, dict[str, np.ndarray]]:
        """The trace's tables of the stage: ``culling`` and, with portals, ``portals``."""
        more = {} if self.portal_rows is None else {"portals": self.portal_rows}
        return {"culling": self.table()} | more


def _or(value: np.ndarray | None, default: np.ndarray) -> np.ndarray:
    return default if value is None else value


def _model_box(positions: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """The model-space AABB of a draw's finite vertices (homogeneous ones divided by w, all
    w > 0 required), or None when it has none to bound."""
    p = np.asarray(positions, dtype=np.float64)
    if p.shape[1] == 4:
        if not np.all(p[:, 3] > 0):
            return None
        p = p[:, :3] / p[:, 3:]
    lo, hi = p.min(axis=0, initial=np.inf), p.max(axis=0, initial=-np.inf)
    if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
        p = p[np.all(np.isfinite(p), axis=1)]
        if len(p) == 0:
            return None
        lo, hi = p.min(axis=0), p.max(axis=0)
    return lo, hi


def world_boxes(meshes: tuple[Mesh, ...]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(lo (D, 3), hi (D, 3), testable (D,)): every draw's world AABB, its model box moved by
    world_from_model with Arvo's rule (centre M c + t, half size |M| h)."""
    # Instances share their positions array: bound each array once.
    shared: dict[int, int] = {}  # id(positions) -> its row of the model boxes
    first: list[int] = []  # a draw of each row
    box_of = np.empty(len(meshes), dtype=np.int64)
    for d, mesh in enumerate(meshes):
        box_of[d] = shared.setdefault(id(mesh.positions), len(first))
        if box_of[d] == len(first):
            first.append(d)
    box_lo, box_hi = np.zeros((len(first), 3)), np.zeros((len(first), 3))
    bounded = np.zeros(len(first), dtype=bool)
    for row, d in enumerate(first):
        box = _model_box(meshes[d].positions)
        if box is not None:
            box_lo[row], box_hi[row] = box
            bounded[row] = True
    lo, hi, testable = box_lo[box_of], box_hi[box_of], bounded[box_of]
    m = np.array([mesh.world_from_model for mesh in meshes], dtype=np.float64).reshape(-1, 4, 4)
    c, h = (lo + hi) / 2, (hi - lo) / 2
    c2 = np.einsum("dij,dj->di", m[:, :3, :3], c) + m[:, :3, 3]
    h2 = np.einsum("dij,dj->di", np.abs(m[:, :3, :3]), h)
    lo, hi = c2 - h2, c2 + h2
    testable &= np.all(np.isfinite(lo), axis=1) & np.all(np.isfinite(hi), axis=1)
    return lo, hi, testable


@lru_cache(maxsize=4)
def _bvh_of(boxes: bytes) -> BVH:
    """The BVH over the boxes (lo and hi rows, packed), built once per set of boxes: a
    static scene's hierarchy is built once, not every frame."""
    b = np.frombuffer(boxes, dtype=np.float64).reshape(2, -1, 3)
    return BVH.build(b[0], b[1], leaf_size=1)


@dataclass(frozen=True)
class Boxes:
    """What the tests read: every draw's world box, whether it can be tested, its size,
    the frustum planes (None: a camera without six finite planes, nothing is culled) and,
    for the hierarchical mode, the BVH over the testable boxes."""

    lo: np.ndarray
    hi: np.ndarray
    testable: np.ndarray
    triangles: np.ndarray
    vertices: np.ndarray
    planes: np.ndarray | None
    bvh: BVH | None = None


def scene_boxes(scene: Scene, mode: str = "flat") -> Boxes:
    """The per-frame input of the tests: ``world_boxes``, the camera's planes and, for
    ``mode`` hierarchical, the BVH of the boxes (built once per set of boxes)."""
    lo, hi, testable = world_boxes(scene.meshes)
    which = np.flatnonzero(testable)
    bvh = None
    if mode == "hierarchical" and len(which):
        bvh = _bvh_of(np.stack([lo[which], hi[which]]).tobytes())
    try:
        planes = frustum_planes(scene.camera.clip_from_view @ scene.camera.view_from_world)
    except ValueError:  # an infinite far plane or a singular camera: nothing is culled
        planes = None
    return Boxes(
        lo, hi, testable,
        np.array([len(m.indices) for m in scene.meshes], dtype=np.int64),
        np.array([len(m.positions) for m in scene.meshes], dtype=np.int64),
        planes, bvh,
    )  # fmt: skip


def test_boxes(boxes: Boxes, mode: str) -> CullRecord:
    """The tests of ``mode`` on prepared boxes (module docstring); hierarchical needs
    boxes prepared for it (``scene_boxes(scene, "hierarchical")``)."""
    if mode not in CULL_MODES:
        raise ValueError(f"cull: mode must be one of {', '.join(CULL_MODES)}, got {mode!r}")
    n = len(boxes.lo)
    outcome = np.full(n, INTERSECT, dtype=np.int8)
    plane = np.full(n, -1, dtype=np.int64)
    node = np.full(n, -1, dtype=np.int64)
    tests = np.zeros(n, dtype=np.int64)
    lo, hi, testable, planes = boxes.lo, boxes.hi, boxes.testable, boxes.planes
    visited = node_tests = 0
    if planes is None:
        mode = "none"
    elif mode == "flat":
        _flat(lo, hi, testable, planes, outcome, plane, tests)
    elif mode == "hierarchical" and testable.any():
        bvh = boxes.bvh
        if bvh is None:
            raise ValueError("cull: hierarchical tests need scene_boxes(scene, 'hierarchical')")
        which = np.flatnonzero(testable)
        k = len(which)
        o, t = np.zeros(k, np.int8), np.zeros(k, np.int64)
        p, nd = np.full(k, -1, np.int64), np.full(k, -1, np.int64)
        visited, node_tests = _hierarchical(
            bvh.node_lo, bvh.node_hi, bvh.child_first, bvh.child_count, bvh.item_start,
            bvh.item_count, bvh.items, lo[which], hi[which], planes, o, p, nd, t,
        )  # fmt: skip
        outcome[which], plane[which], node[which], tests[which] = o, p, nd, t
    return CullRecord(mode, outcome, plane.astype(np.int8), node, tests, testable,
                      boxes.triangles, boxes.vertices, int(visited), int(node_tests))  # fmt: skip


def cull_objects(
    scene: Scene, mode: str, depth_of: Callable[[Scene], np.ndarray] | None = None
) -> CullRecord:
    """Decide per draw whether it is submitted (see the module docstring for the modes);
    ``depth_of`` renders a scene's depth image (row 0 at the top) for the occlusion
    prepass."""
    if mode not in CULL_MODES:
        raise ValueError(f"cull: mode must be one of {', '.join(CULL_MODES)}, got {mode!r}")
    frustum = "hierarchical" if mode in ("occlusion", "portals") else mode
    boxes = scene_boxes(scene, frustum)
    record = test_boxes(boxes, frustum)
    if mode == "portals":
        return _portals(scene, boxes, record)
    if mode != "occlusion":
        return record
    if depth_of is None:
        raise ValueError("cull: occlusion culling needs depth_of, the prepass renderer")
    n = len(scene.meshes)
    blocker = occlusion_blocker(scene) or ("" if boxes.planes is not None else "no frustum")
    visible = ~record.culled & boxes.testable
    occluder = np.zeros(n, dtype=bool)
    occluded = np.zeros(n, dtype=bool)
    against = np.full(n, np.nan)
    if not blocker and visible.any():
        occluder = choose_occluders(boxes.lo, boxes.hi, visible, scene.camera.eye)
        # The prepass draws the occluders alone, in draw order (only its depth is read).
        drawn = tuple(scene.meshes[d] for d in np.flatnonzero(occluder))
        depth = depth_of(replace(scene, meshes=drawn))
        clip_from_world = scene.camera.clip_from_view @ scene.camera.view_from_world
        occluded, against = occluded_boxes(boxes.lo, boxes.hi, visible & ~occluder, depth,
                                           clip_from_world)  # fmt: skip
    return replace(record, mode="occlusion", occluder=occluder, occluded=occluded,
                   hzb_depth=against, blocker=blocker)  # fmt: skip


def _portals(scene: Scene, boxes: Boxes, record: CullRecord) -> CullRecord:
    """The frustum's record, then the portals' tests on the draws it keeps."""
    clip_from_world = scene.camera.clip_from_view @ scene.camera.view_from_world
    walk = walk_portals(scene.cells, scene.portals, clip_from_world, scene.camera.eye)
    blocker = "" if walk.eye_cell >= 0 else "the eye is in no cell"
    if not scene.cells:
        blocker = "the scene has no cells"
    kept = ~record.culled & boxes.testable
    culled, cell = portal_culled(boxes.lo, boxes.hi, kept, scene.cells, walk, clip_from_world)
    return replace(record, mode="portals", portal_culled=culled, cell=cell,
                   portal_rows=walk.rows, blocker=blocker)  # fmt: skip


def submitted_draws(n_draws: int, record: CullRecord | None) -> np.ndarray:
    """(K,) int64 the ids of the draws submitted to the vertex stage, in draw order: every
    draw without a record, the ones it did not cull with one. The stages after culling loop
    over these alone, so a culled draw costs its tests and nothing more."""
    if record is None:
        return np.arange(n_draws, dtype=np.int64)
    return np.flatnonzero(~record.culled).astype(np.int64)
