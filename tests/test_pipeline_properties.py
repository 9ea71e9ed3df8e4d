"""Properties of the rasterization pipeline that hold for every input.

Each test states its property as an equation; the oracles are exact integer arithmetic on
lattice inputs and the pipeline's own invariants, not a second implementation.
"""

from __future__ import annotations

import numpy as np
from hypothesis import assume, example, given, note
from hypothesis import strategies as st
from scenes import clip_scene, window_to_clip

from rtgp_lab.geometry.camera import perspective
from rtgp_lab.pipeline.assemble import STATUS, assemble
from rtgp_lab.pipeline.clip import clip
from rtgp_lab.pipeline.frame import FrameSettings, run_frame
from rtgp_lab.pipeline.rules import GL, Rules
from rtgp_lab.pipeline.vertex import shade_vertices
from rtgp_lab.scene.model import State

W, H = 48, 40
ADDITIVE = State(blend="additive", depth_test="false")
# One unorm8 step per fragment: additive blending then counts fragments per pixel.
UNIT = 1.0 / 255.0

# Half-pixel lattice coordinates (window units ×2) inside a margin around the viewport, so that
# polygons also cross the border; dyadic values keep clip = window exactly representable.
half_lattice = st.integers(-8, 2 * W + 8)
half_lattice_y = st.integers(-8, 2 * H + 8)


def _count_image(scene_tris: np.ndarray) -> np.ndarray:
    colors = np.zeros((len(scene_tris), 3, 4))
    colors[..., 0] = UNIT
    colors[..., 3] = UNIT
    frame = run_frame(clip_scene(scene_tris, colors, ADDITIVE), W, H, FrameSettings())
    return frame.color[..., 0].astype(np.int64)


def _ccw_hull(points: np.ndarray) -> np.ndarray:
    """Convex hull (counter-clockwise, y up) of integer points, collinear points dropped."""
    pts = sorted({(int(x), int(y)) for x, y in points})
    if len(pts) < 3:
        return np.zeros((0, 2), dtype=np.int64)

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list = []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    upper: list = []
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1], dtype=np.int64)


@given(
    st.lists(st.tuples(half_lattice, half_lattice_y), min_size=3, max_size=9),
    st.integers(0, 8),
)
@example(points=[(0, 0), (2 * W, 0), (2 * W, 2 * H), (0, 2 * H)], fan_from=0)
def test_fans_cover_every_inside_pixel_exactly_once(points, fan_from):
    """A convex polygon fanned into triangles: count(pixel) = [centre inside polygon] for
    every centre strictly inside or on an inner edge, and count <= 1 everywhere (tie rule)."""
    hull = _ccw_hull(np.array(points))
    assume(len(hull) >= 3)
    hull = np.roll(hull, -(fan_from % len(hull)), axis=0)
    fans = np.array([[hull[0], hull[k], hull[k + 1]] for k in range(1, len(hull) - 1)])
    tris = np.stack([window_to_clip(f / 2.0, W, H) for f in fans])
    counts = _count_image(tris)
    note(f"hull={hull.tolist()}")
    assert counts.max() <= 1, "a sample on a shared edge was covered twice"
    # Exact inside test at pixel centres, in half-pixel units: centre = 2i + 1.
    cx, cy = np.meshgrid(2 * np.arange(W) + 1, 2 * np.arange(H) + 1)
    inside = np.ones((H, W), dtype=bool)
    for k in range(len(hull)):
        a, b = hull[k], hull[(k + 1) % len(hull)]
        e = (b[0] - a[0]) * (cy - a[1]) - (b[1] - a[1]) * (cx - a[0])
        inside &= e > 0
    covered = counts[::-1] == 1  # counts is row 0 = top; flip to window y up
    assert np.array_equal(covered & inside, inside), "a centre strictly inside was missed"


@given(
    st.lists(
        st.tuples(
            st.lists(
                st.tuples(st.floats(-10, W + 10), st.floats(-10, H + 10)), min_size=3, max_size=3
            ),
            st.integers(0, 2000),
        ),
        min_size=2,
        max_size=6,
        unique_by=lambda t: t[1],
    ),
    st.randoms(use_true_random=False),
)
def test_opaque_depth_tested_draws_are_order_independent(draws, rnd):
    """With distinct depths, image(draws) = image(permutation(draws)) for depth test less."""
    tris = np.stack(
        [
            window_to_clip(np.array(corners), W, H, z=-0.9 + depth * 0.0009)
            for corners, depth in draws
        ]
    )
    order = list(range(len(tris)))
    rnd.shuffle(order)
    colors = np.repeat(np.random.default_rng(len(tris)).uniform(0.1, 1, (len(tris), 1, 4)), 3, 1)
    colors[..., 3] = 1.0
    a = run_frame(clip_scene(tris, colors, per_draw=True), W, H, FrameSettings())
    b = run_frame(clip_scene(tris[order], colors[order], per_draw=True), W, H, FrameSettings())
    assert np.array_equal(a.color, b.color)
    assert np.array_equal(a.depth, b.depth)


clip_coord = st.floats(-6, 6, allow_nan=False, allow_infinity=False, width=32)
clip_w = st.floats(-2, 8, allow_nan=False, allow_infinity=False, width=32)
clip_vertex = st.tuples(clip_coord, clip_coord, clip_coord, clip_w)


@given(
    st.lists(st.tuples(clip_vertex, clip_vertex, clip_vertex), min_size=1, max_size=8),
    st.sampled_from([1.0, 2.0]),
)
def test_clipped_polygons_lie_inside_the_clip_volume(triangles, guard):
    """Every vertex the clipper emits satisfies −g·w ≤ x, y ≤ g·w and −w ≤ z ≤ w (up to float32
    rounding of the intersection, |d| ≤ 4 ulp·scale), and a piece's barycentrics sum to 1."""
    tris = np.array(triangles, dtype=np.float64)
    scene = clip_scene(tris)
    vertices, draws = shade_vertices(scene)
    prims = assemble(scene, vertices, draws.vertex_base, guard, np.zeros(1, dtype=np.int8))
    pieces, _ = clip(prims, vertices, guard)
    pts = pieces.clip.reshape(-1, 4).astype(np.float64)
    x, y, z, w = pts.T
    scale = np.abs(pts).max(axis=1) + 1.0
    tol = 4 * np.finfo(np.float32).eps * scale * (1 + guard)
    for d in (x + guard * w, guard * w - x, y + guard * w, guard * w - y, z + w, w - z):
        assert (d >= -tol).all()
    assert np.allclose(pieces.bary.sum(axis=2), 1.0, atol=1e-5)
    rejected = prims.status == STATUS["rejected"]
    assert not np.isin(pieces.prim_id, prims.prim_id[rejected]).any()


def _edge_distance(tri_window: np.ndarray, px: np.ndarray, py: np.ndarray) -> np.ndarray:
    """Distance in pixels from each point to the nearest edge line of the triangle."""
    best = np.full(px.shape, np.inf)
    for k in range(3):
        a, b = tri_window[k], tri_window[(k + 1) % 3]
        d = b - a
        length = np.hypot(d[0], d[1])
        if length > 0:
            best = np.minimum(best, np.abs(d[0] * (py - a[1]) - d[1] * (px - a[0])) / length)
    return best


@given(
    st.lists(
        st.tuples(st.floats(-1.5 * W, 2.5 * W), st.floats(-1.5 * H, 2.5 * H)),
        min_size=3,
        max_size=3,
    ),
    st.floats(0.5, 8),
)
def test_clipping_in_x_and_y_changes_no_coverage_away_from_edges(corners, w):
    """coverage(clipped at ±w) = coverage(unclipped) for every pixel farther than 0.01 px from
    an edge: clipping moves only the snapped new vertices, by at most a sub-pixel."""
    xy = np.array(corners)
    tri = window_to_clip(xy, W, H, w=w)[None]
    clipped = run_frame(clip_scene(tri), W, H, FrameSettings(rules=Rules(guard_band=1.0)))
    whole = run_frame(clip_scene(tri), W, H, FrameSettings(rules=Rules(guard_band=1e6)))
    differ = np.argwhere((clipped.prim_id >= 0) != (whole.prim_id >= 0))
    note(f"differ at {differ.tolist()}")
    if len(differ):
        rows, cols = differ.T
        dist = _edge_distance(xy, cols + 0.5, (H - 1 - rows) + 0.5)
        assert (dist <= 0.01).all()


def test_triangles_with_w_at_or_below_zero_are_clipped_not_crashed():
    """A triangle with one vertex behind the eye (w < 0) is clipped at the near plane and drawn
    where it is visible; one entirely behind (w < 0 everywhere) is rejected; one with a corner
    at w = 0 (the eye point, on every plane) projects to a line and draws nothing."""
    clip_from_view = perspective(np.pi / 2, 1.0, 0.5, 10.0)
    view = np.array([[-1.0, -1.0, -2.0, 1.0], [1.0, -1.0, -2.0, 1.0], [0.0, 1.0, 1.0, 1.0]])
    clip_pos = (view @ clip_from_view.T).tolist()  # the last corner has w = -1 (behind)
    front, behind = clip_pos[:2], clip_pos[2:]
    all_behind = [[-0.5, -0.5, 0.5, -1.0], [0.5, -0.5, 0.5, -1.0], [0.0, 0.5, 0.5, -1.0]]
    zero_w = [[0.0, 0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 1.0], [0.0, 1.0, 0.0, 1.0]]
    frame = run_frame(
        clip_scene(np.array([front + behind, all_behind, zero_w])), W, H, FrameSettings()
    )
    c = frame.counters
    assert c["triangles_rejected"] == 1
    assert c["triangles_clipped"] == 1
    assert c["clip_vertices_created"] >= 2
    assert c["triangles_degenerate"] >= 1
    assert (frame.prim_id == 0).any()
    assert set(np.unique(frame.prim_id)) == {-1, 0}


def test_nonfinite_vertices_drop_only_their_triangles():
    """NaN or infinite clip coordinates drop the triangle (GL: NaN clip distance) and count it."""
    good = window_to_clip(np.array([[2, 2], [30, 2], [2, 30]]), W, H)
    bad_nan = good.copy()
    bad_nan[1, 0] = np.nan
    bad_inf = good.copy()
    bad_inf[2, 3] = np.inf
    frame = run_frame(clip_scene(np.stack([bad_nan, good, bad_inf])), W, H, FrameSettings())
    assert frame.counters["triangles_nonfinite"] == 2
    assert set(np.unique(frame.prim_id)) == {-1, 1}


def test_zero_area_triangles_are_dropped_and_counted():
    """Collinear corners, and a sliver whose float area > 0 but snapped area = 0, draw nothing."""
    collinear = window_to_clip(np.array([[1, 1], [20, 20], [40, 40]]), W, H)
    sliver = window_to_clip(np.array([[1.5, 1.5], [40.5, 1.5], [20.5, 1.5 + 1 / 1024]]), W, H)
    frame = run_frame(clip_scene(np.stack([collinear, sliver])), W, H, FrameSettings())
    assert frame.counters["triangles_degenerate"] == 2
    assert frame.counters["fragments"] == 0


def test_huge_coordinates_render_without_overflow():
    """Clip coordinates of 1e6 are clipped by the guard band, not wrapped in int64: the
    triangle covers the whole viewport. At 1e30 float32 clipping keeps only what llvmpipe
    keeps (tests/test_conformance.py compares it); nothing may crash or escape the viewport."""
    big = np.array([[[-1e6, -1e6, 0, 1], [1e6, -1e6, 0, 1], [0, 1e6, 0, 1]]])
    frame = run_frame(clip_scene(big), W, H, FrameSettings())
    assert frame.counters["fragments"] == W * H
    assert frame.prim_id.min() == 0
    huge = big * np.array([1e24, 1e24, 1, 1])
    frame = run_frame(clip_scene(huge), W, H, FrameSettings())
    assert frame.counters["fragments"] <= W * H
    assert frame.counters["triangles_clipped"] == 1


def test_empty_scene_is_the_clear_colour():
    """No draws: colour = unorm8(clear colour), depth = clear depth everywhere."""
    state = State(clear_color=(0.2, 0.4, 0.6, 1.0), clear_depth=0.75)
    frame = run_frame(clip_scene(np.zeros((0, 3, 4)), state=state), W, H, FrameSettings())
    assert (frame.color == np.array([51, 102, 153, 255], dtype=np.uint8)).all()
    assert np.allclose(frame.depth, 0.75, atol=1e-7)
    assert frame.counters["fragments"] == 0


def test_rules_variants_change_what_they_claim():
    """no-tie-rule double-covers a shared edge through pixel centres; the GL rule covers it once."""
    quad = np.array([[4.5, 4.5], [36.5, 4.5], [36.5, 36.5], [4.5, 36.5]])
    tris = np.stack([window_to_clip(quad[[0, 1, 2]], W, H), window_to_clip(quad[[0, 2, 3]], W, H)])
    colors = np.zeros((2, 3, 4))
    colors[..., 0] = UNIT
    once = run_frame(clip_scene(tris, colors, ADDITIVE), W, H, FrameSettings(rules=GL))
    twice = run_frame(
        clip_scene(tris, colors, ADDITIVE), W, H, FrameSettings(rules=Rules(tie_rule="none"))
    )
    assert once.color[..., 0].max() == 1
    assert twice.color[..., 0].max() == 2
