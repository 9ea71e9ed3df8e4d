"""The pipeline lessons (01, 06, 07) run headless and print the right figures.

Each lesson is loaded by path (its file name starts with a digit), run once per module with
``run(tmp_path)``, and its returned figures are checked against expectations computed here
independently: brute-force pixel-centre coverage in float64, t from the plane distances,
lattice points on a segment, a ray cast for uv, the shoelace area. Lessons print a lot;
the tests only look at what ``run`` returns and at the files it writes.
"""

from __future__ import annotations

import math
import pathlib
from fractions import Fraction
from types import ModuleType

import numpy as np
import pytest

import rtgp_lab
from lessons import load_lesson
from rtgp_lab.geometry import frustum_planes, look_at, perspective
from rtgp_lab.geometry.overlaps import OUTSIDE, frustum_aabb
from rtgp_lab.scene.meshes import icosphere

#: Pixel centres closer than this (px) to an edge are "ambiguous" for the float64 brute force:
#: snapping to 1/256 px moves an edge by at most √2/512 ≈ 0.003 px.
EDGE_MARGIN = 0.003


def run_lesson(stem: str, out: pathlib.Path) -> tuple[ModuleType, dict[str, float]]:
    module = load_lesson(stem)
    figures = module.run(out)
    assert all(isinstance(v, float) for v in figures.values()), figures
    return module, figures


def coverage(win_xy: np.ndarray, width: int, height: int) -> tuple[np.ndarray, np.ndarray]:
    """Brute force over every pixel centre: (surely inside, ambiguous) masks, image rows.

    win_xy: (3, 2) float64 window corners (y up), either winding.
    """
    x, y = np.meshgrid(np.arange(width) + 0.5, np.arange(height) + 0.5)
    p = win_xy if _area2(win_xy) > 0 else win_xy[[0, 2, 1]]
    dist = []
    for a, b in ((p[0], p[1]), (p[1], p[2]), (p[2], p[0])):
        e = (b[0] - a[0]) * (y - a[1]) - (b[1] - a[1]) * (x - a[0])
        dist.append(e / math.hypot(b[0] - a[0], b[1] - a[1]))
    d = np.stack(dist)
    sure = (d > EDGE_MARGIN).all(axis=0)
    ambiguous = (d > -EDGE_MARGIN).all(axis=0) & ~sure
    return sure[::-1], ambiguous[::-1]


def _area2(p: np.ndarray) -> float:
    return float(
        (p[1, 0] - p[0, 0]) * (p[2, 1] - p[0, 1]) - (p[2, 0] - p[0, 0]) * (p[1, 1] - p[0, 1])
    )


def clip_coords(scene: rtgp_lab.Scene) -> list[np.ndarray]:
    """Each mesh's corners in clip space, float64: (m, 3, 4) per mesh."""
    cam = scene.camera.clip_from_view @ scene.camera.view_from_world
    out = []
    for mesh in scene.meshes:
        p = np.column_stack([mesh.positions[:, :3], np.ones(len(mesh.positions))])
        clip = p @ (cam @ mesh.world_from_model).T
        out.append(clip[mesh.indices])
    return out


def to_window(clip: np.ndarray, width: int, height: int) -> np.ndarray:
    ndc = clip[..., :3] / clip[..., 3:]
    return np.stack([(ndc[..., 0] + 1) * width / 2, (ndc[..., 1] + 1) * height / 2,
                     (ndc[..., 2] + 1) / 2], axis=-1)  # fmt: skip


def outside_one_plane(clip: np.ndarray) -> bool:
    """All corners outside the same plane of -w <= x, y, z <= w."""
    x, y, z, w = clip.T
    planes = (x < -w, x > w, y < -w, y > w, z < -w, z > w)
    return any(bool(p.all()) for p in planes)


def assert_figures(out: pathlib.Path, names: tuple[str, ...]) -> None:
    for name in names:
        path = out / name
        assert path.is_file() and path.stat().st_size > 1000, path
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", path


# --------------------------------------------------------------------------------------
# Lesson 01: the pipeline


@pytest.fixture(scope="module")
def lesson01(tmp_path_factory):
    out = tmp_path_factory.mktemp("lesson01")
    module, figures = run_lesson("01_pipeline", out)
    return module, figures, out


def test_lesson01_counters_equal_brute_force(lesson01):
    """vertices, rejects, culls, fragments, depth tests and coverage from the scene alone."""
    module, fig, _ = lesson01
    scene = rtgp_lab.load_scene(module.pipeline_scene())
    w, h = module.WIDTH, module.HEIGHT
    assert fig["vertices_shaded"] == sum(len(m.positions) for m in scene.meshes)
    assert fig["triangles"] == sum(len(m.indices) for m in scene.meshes)
    rejected = culled = 0
    masks = []
    for tris in clip_coords(scene):
        for tri in tris:
            if outside_one_plane(tri):
                rejected += 1
                continue
            assert (np.abs(tri[:, :3]) <= tri[:, 3:]).all()  # no clipping in this scene
            win = to_window(tri, w, h)[:, :2]
            if _area2(win) < 0:
                culled += 1
                continue
            sure, ambiguous = coverage(win, w, h)
            assert not ambiguous.any()  # so the brute force below is exact
            masks.append(sure)
    assert (fig["triangles_rejected"], fig["triangles_culled"]) == (rejected, culled) == (1, 1)
    assert fig["triangles_clipped"] == 0
    assert fig["triangles_rasterized"] == len(masks) == 2
    near, far = masks  # drawn in this order; near is nearer everywhere
    assert fig["fragments"] == near.sum() + far.sum()
    assert fig["pixels_covered"] == (near | far).sum()
    assert fig["depth_fail"] == (near & far).sum() > 0
    assert fig["depth_pass"] == fig["fragments"] - fig["depth_fail"]
    assert fig["overdraw"] == 1.0  # only passing fragments are written


def test_lesson01_vertex_journey(lesson01):
    """clip = P·V·M·p, NDC = clip.xyz / w, window = viewport(NDC), for the journey vertex."""
    module, fig, _ = lesson01
    d = module.pipeline_scene()
    cam = d["camera"]
    proj = perspective(math.radians(cam["fovy"]), cam["aspect"], cam["near"], cam["far"])
    view = look_at(cam["eye"], cam["target"], cam["up"])
    mesh = rtgp_lab.load_scene(d).meshes[0]
    p = np.append(mesh.positions[module.JOURNEY_VERTEX], 1.0)
    clip = proj @ view @ mesh.world_from_model @ p
    window = to_window(clip, module.WIDTH, module.HEIGHT)
    for k, c in enumerate("xyzw"):
        assert fig[f"journey_clip_{c}"] == pytest.approx(clip[k], abs=1e-5)
    for k, c in enumerate("xyz"):
        assert fig[f"journey_ndc_{c}"] == pytest.approx(clip[k] / clip[3], abs=1e-6)
        assert fig[f"journey_window_{c}"] == pytest.approx(window[k], abs=1e-4)


def test_lesson01_pixel_history_is_the_z_buffer(lesson01):
    """Two fragments; the first passes against the clear depth, the second fails against it.

    Both triangles face the camera squarely, so their window depth is that of their view
    depth d: z_w = ½·((f + n)/(f − n) − 2fn/((f − n)·d)) + ½.
    """
    module, fig, _ = lesson01
    cam = module.CAMERA
    n, f = cam["near"], cam["far"]

    def window_z(z_world: float) -> float:
        d = cam["eye"][2] - z_world
        return 0.5 * ((f + n) / (f - n) - 2 * f * n / ((f - n) * d)) + 0.5

    z_near = window_z(module.MESHES["near"]["translate"][2])
    z_far = window_z(module.MESHES["far"]["translate"][2])
    assert fig["history_fragments"] == 2
    assert (fig["history0_pass"], fig["history1_pass"]) == (1.0, 0.0)
    assert fig["history0_depth_before"] == 1.0
    assert fig["history0_depth"] == pytest.approx(z_near, abs=1e-6)
    assert fig["history1_depth"] == pytest.approx(z_far, abs=1e-6)
    assert fig["history1_depth_before"] == fig["history0_depth"]
    assert fig["history_depth_after"] == pytest.approx(fig["history0_depth"], abs=1e-7)  # float32


def test_lesson01_draw_order_and_swap(lesson01):
    """Depth test: order does not matter; without it, exactly the overlap changes."""
    _, fig, _ = lesson01
    assert fig["order_differ_depth"] == 0
    assert fig["order_differ_nodepth"] == fig["depth_fail"]  # the overlap, counted above
    assert (fig["swap_visible_before"], fig["swap_visible_after"]) == (0, 4)


def test_lesson01_forward_deferred_cost(lesson01):
    """Quads facing the camera are window rectangles: count their pixel centres directly."""
    module, fig, _ = lesson01
    scene = rtgp_lab.load_scene(module.stack_scene(1))
    w, h = module.WIDTH, module.HEIGHT
    masks = []
    for tris in clip_coords(scene):
        win = to_window(tris.reshape(-1, 4), w, h)
        x0, y0 = win[:, :2].min(axis=0)
        x1, y1 = win[:, :2].max(axis=0)
        cx = np.arange(w) + 0.5
        cy = np.arange(h) + 0.5
        for edge in (x0, x1):
            assert np.abs(cx - edge).min() > EDGE_MARGIN
        for edge in (y0, y1):
            assert np.abs(cy - edge).min() > EDGE_MARGIN
        masks.append(np.outer((cy > y0) & (cy < y1), (cx > x0) & (cx < x1)))
    fragments = sum(int(m.sum()) for m in masks)
    pixels = int(np.logical_or.reduce(masks).sum())
    assert fig["stack_fragments"] == fragments
    assert fig["stack_pixels"] == pixels < fragments
    assert fig["stack_front_to_back_depth_pass"] == pixels
    for n in module.LIGHT_COUNTS:
        assert fig[f"forward_cost_{n}"] == fragments * n
        assert fig[f"deferred_cost_{n}"] == pixels * n


def test_lesson01_figures(lesson01):
    _, _, out = lesson01
    assert_figures(out, ("scene.png", "order_depth_test.png", "order_no_depth_test.png",
                         "buffers.png", "forward_deferred.png"))  # fmt: skip


# --------------------------------------------------------------------------------------
# Lesson 06: clipping and culling


@pytest.fixture(scope="module")
def lesson06(tmp_path_factory):
    out = tmp_path_factory.mktemp("lesson06")
    module, figures = run_lesson("06_clipping", out)
    return module, figures, out


def _clip_of(module: ModuleType, points) -> np.ndarray:
    cam = module.CAMERA
    proj = perspective(math.radians(cam["fovy"]), cam["aspect"], cam["near"], cam["far"])
    p = np.column_stack([np.asarray(points, dtype=np.float64), np.ones(len(points))])
    return p @ proj.T  # the view is the identity


def test_lesson06_near_plane_t(lesson06):
    """The new vertices are where the edges from C cross z + w = 0, and the trace's t is that
    point's parameter from one end of its edge: t_out = d_out / (d_out − d_in) from C, or
    1 − t_out from the inside corner."""
    module, fig, _ = lesson06
    clip = _clip_of(module, module.NEAR_TRIANGLE)
    d = clip[:, 2] + clip[:, 3]
    assert d[2] < 0 < min(d[0], d[1])  # only C is outside the near plane
    assert (np.abs(clip[:, :2]) <= clip[:, 3:]).all()  # and inside every other plane
    assert fig["near_corner_distance_C"] == pytest.approx(d[2], abs=1e-6)
    expected = sorted(d[2] / (d[2] - d[k]) for k in (0, 1))
    assert sorted((fig["t1_out"], fig["t2_out"])) == pytest.approx(expected, abs=1e-6)
    for k in (1, 2):
        t, t_out = fig[f"t{k}"], fig[f"t{k}_out"]
        assert min(abs(t - t_out), abs(t - (1 - t_out))) < 1e-6
        assert abs(fig[f"P{k}_distance"]) < 1e-6
        assert fig[f"P{k}_error"] < 1e-6
    # One plane cuts a triangle into a quadrilateral: 2 new vertices, a fan of 4 − 2 pieces.
    assert fig["created_vertices"] == 2 and fig["pieces"] == 2


def test_lesson06_clipped_barycentrics_match_whole(lesson06):
    """Guard band 1 clips the wide triangle, guard band 2 does not: same pixels, same p."""
    _, fig, _ = lesson06
    assert fig["guard_pieces_whole"] == 1 and fig["guard_pieces_clipped"] > 1
    assert fig["guard_common_pixels"] > 1000
    assert fig["guard_only_whole"] == fig["guard_only_clipped"] == 0  # R2: coverage exact
    assert fig["guard_max_bary_diff"] < 5e-5  # R3


def test_lesson06_naive_divide_flips_the_vertex(lesson06):
    """A corner behind the eye (w < 0) divided by w lands on the opposite side of the screen."""
    module, fig, _ = lesson06
    c = _clip_of(module, module.BEHIND_TRIANGLE)[2]
    assert c[3] < 0 and fig["behind_w"] == pytest.approx(c[3], abs=1e-6)
    assert fig["naive_ndc_x"] == pytest.approx(c[0] / c[3], abs=1e-5)
    assert fig["naive_ndc_y"] == pytest.approx(c[1] / c[3], abs=1e-5)
    assert np.sign(fig["naive_ndc_x"]) == -np.sign(fig["behind_view_x"]) != 0
    assert np.sign(fig["naive_ndc_y"]) == -np.sign(fig["behind_view_y"]) != 0
    assert fig["behind_pixels_differ"] > 0


def test_lesson06_culling_window_equals_eye(lesson06):
    """Both tests cull exactly the faces with n · (eye − p0) <= 0 (closed mesh, perspective)."""
    module, fig, _ = lesson06
    positions, indices, *_ = icosphere(subdivisions=2, radius=module.SPHERE_RADIUS)
    tri = positions[indices] + module.SPHERE_CENTRE
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    back = np.einsum("ij,ij->i", n, module.SPHERE_EYE - tri[:, 0]) <= 0
    assert fig["cull_triangles"] == len(tri)
    assert fig["cull_window"] == fig["cull_eye"] == back.sum()
    assert fig["cull_fragments_window"] == fig["cull_fragments_eye"]
    assert fig["cull_naive"] == (n[:, 2] <= 0).sum() != back.sum()
    assert fig["cull_naive_dropped_front"] > 0


def test_lesson06_frustum_culling(lesson06):
    """Both culls drop exactly the boxes the extent test finds outside one plane (brute force
    over the field with geometry.frustum_aabb), the image is unchanged, the triangles saved
    are 12 per culled box, and the hierarchy tests fewer box/plane pairs."""
    module, fig, _ = lesson06
    scene = module.box_field()
    planes = frustum_planes(scene.camera.clip_from_view @ scene.camera.view_from_world)
    centres = np.array([m.world_from_model[:3, 3] for m in scene.meshes])
    outside = frustum_aabb(planes, centres - 0.5, centres + 0.5) == OUTSIDE
    assert fig["frustum_objects"] == module.FIELD**2
    assert fig["frustum_culled_flat"] == fig["frustum_culled_hierarchical"] == outside.sum()
    assert 0 < outside.sum() < len(outside)
    assert fig["frustum_same_culls"] == fig["frustum_same_image"] == 1
    assert fig["frustum_triangles_saved"] == 12 * outside.sum()
    assert fig["frustum_tests_hierarchical"] < fig["frustum_tests_flat"]


def test_lesson06_occlusion_culling(lesson06):
    """Behind the wall some boxes the frustum keeps are occluded, the image is unchanged,
    and the HZB of 160x120 has ⌈log2 160⌉ + 1 = 9 levels down to 1x1."""
    _, fig, _ = lesson06
    assert 0 < fig["occlusion_occluded"] < fig["occlusion_frustum_kept"]
    assert fig["occlusion_occluders"] >= 1 and fig["occlusion_same_image"] == 1
    assert fig["occlusion_hzb_levels"] == 9


def test_lesson06_portal_culling(lesson06):
    """On the rooms: the eye's room is the one holding the eye; the rooms reached are joined
    to it by doors (a breadth-first search over the portals) and fewer than all; every draw
    with a pixel in the unculled frame (its prim ids) is submitted and meets a reached
    room; the triangles saved beyond the frustum are those of the draws only the portals
    cull (counted from their meshes); every rectangle of the walk lies inside the one of
    the room it came from; the image is the unculled one."""
    from rtgp_lab.pipeline.cull import cull_objects
    from rtgp_lab.scene.builtin import rooms_scene

    module, fig, _ = lesson06
    scene = rooms_scene()
    eye = scene.camera.eye
    holds = [c for c, x in enumerate(scene.cells) if np.all(x.lo <= eye) and np.all(eye <= x.hi)]
    assert fig["portal_eye_cell"] == holds[0]
    joined, queue = {holds[0]}, [holds[0]]
    while queue:
        here = queue.pop()
        for p in scene.portals:
            if here in p.cells and not set(p.cells) <= joined:
                joined |= set(p.cells)
                queue += [c for c in p.cells if c != here]
    record = cull_objects(scene, "portals")
    assert record.portal_rows is not None and record.portal_culled is not None
    reached = {int(c) for c in record.portal_rows["cell"]}
    assert reached <= joined and fig["portal_cells_reached"] == len(reached) < len(scene.cells)
    # The draws with a pixel, from the unculled frame's primitive ids.
    plain = rtgp_lab.render(scene, module.WIDTH, module.HEIGHT)
    first = np.cumsum([0] + [len(m.indices) for m in scene.meshes])
    seen = np.unique(np.searchsorted(first, plain.prim_id[plain.prim_id >= 0], side="right") - 1)
    assert not record.culled[seen].any()
    for d in seen:
        m = scene.meshes[d]
        world = (np.c_[m.positions, np.ones(len(m.positions))] @ m.world_from_model.T)[:, :3]
        lo, hi = world.min(axis=0), world.max(axis=0)
        assert any(np.all(lo <= scene.cells[c].hi) and np.all(scene.cells[c].lo <= hi)
                   for c in reached), m.name  # fmt: skip
    only_portals = record.portal_culled & (record.outcome != OUTSIDE)
    saved = sum(len(scene.meshes[d].indices) for d in np.flatnonzero(only_portals))
    assert fig["portal_triangles_saved"] == saved > 0
    assert fig["portal_kept"] == (~record.culled).sum() < fig["portal_frustum_kept"]
    rows = record.portal_rows
    final = {int(c): k for k, c in enumerate(rows["cell"])}  # a cell's last (largest) row
    for k in np.flatnonzero(rows["from_cell"] >= 0):
        j = final[int(rows["from_cell"][k])]
        assert rows["x0"][j] <= rows["x0"][k] <= rows["x1"][k] <= rows["x1"][j]
        assert rows["y0"][j] <= rows["y0"][k] <= rows["y1"][k] <= rows["y1"][j]
    assert fig["portal_same_image"] == 1


def test_lesson06_figures(lesson06):
    _, _, out = lesson06
    assert_figures(out, ("near_clip.png", "guard_band_bary_diff.png", "clip_vs_naive_divide.png",
                         "culling.png", "frustum_culling.png"))  # fmt: skip


# --------------------------------------------------------------------------------------
# Lesson 07: rasterization and antialiasing


@pytest.fixture(scope="module")
def lesson07(tmp_path_factory):
    out = tmp_path_factory.mktemp("lesson07")
    module, figures = run_lesson("07_rasterization", out)
    return module, figures, out


def test_lesson07_edge_functions(lesson07):
    """Σ e_k is twice the snapped area at every point; e_k / Σ e are the barycentrics."""
    module, fig, _ = lesson07
    tri = np.array(module.EDGE_TRIANGLE)
    s = 1 << rtgp_lab.GL.subpixel_bits
    assert fig["edge_area2"] / s**2 == pytest.approx(_area2(tri), abs=0.05)
    for n, (i, j) in enumerate(module.EDGE_PIXELS):
        e = np.array([fig[f"edge{n}_e{k}"] for k in range(3)])
        assert e.sum() == fig["edge_area2"]
        # Float barycentrics of the pixel centre: sub-area opposite each corner / area.
        p = np.array([i + 0.5, j + 0.5])
        lam = [_area2(np.array([p, tri[(k + 1) % 3], tri[(k + 2) % 3]])) / _area2(tri)
               for k in range(3)]  # fmt: skip
        assert e / e.sum() == pytest.approx(lam, abs=1e-3)
        assert fig[f"edge{n}_covered"] == fig[f"edge{n}_fragment"] == float(min(lam) > 0)
    assert fig["edge0_covered"] == 1.0 and fig["edge1_covered"] == 0.0
    sure, ambiguous = coverage(tri, *module.EDGE_SIZE)
    assert not ambiguous.any() and fig["edge_fragments"] == sure.sum()
    assert fig["bbox_sliver_covered"] / fig["bbox_sliver_tested"] < 0.2


def test_lesson07_tie_rule_counts_the_diagonal(lesson07):
    """GL writes every pixel once; without the tie rule the diagonal's centres twice."""
    module, fig, _ = lesson07
    (x0, y0), _, (x1, y1), _ = (tuple(map(Fraction, map(str, v))) for v in module.TIE_QUAD)
    w, h = module.TIE_SIZE
    on_diagonal = sum(
        1
        for i in range(w)
        for j in range(h)
        if (Fraction(2 * i + 1, 2) - x0) * (y1 - y0) == (Fraction(2 * j + 1, 2) - y0) * (x1 - x0)
        and x0 <= Fraction(2 * i + 1, 2) <= x1
    )
    assert on_diagonal == 11
    assert fig["tie_gl_twice"] == 0 and fig["tie_gl_max"] == 1
    assert fig["tie_gl_once"] == (x1 - x0) * (y1 - y0)  # left/bottom owned, right/top not
    assert fig["tie_no_tie_rule_twice"] == on_diagonal == fig["tie_diagonal_centres"]
    assert fig["tie_no_tie_rule_max"] == 2


def test_lesson07_perspective_vs_affine(lesson07):
    """Perspective-correct uv equals the ray-cast uv; affine does not; GL is deterministic."""
    module, fig, _ = lesson07
    scene = rtgp_lab.load_scene(module.floor_scene())
    w, h = module.PERSP_SIZE
    # The ray through NDC (0, 0) goes from the eye (0, 1, 0) to the target (0, 0, -3).
    uv = module.exact_floor_uv(scene, np.array([w / 2 - 0.5]), np.array([h / 2 - 0.5]))[0]
    (za, zb) = module.FLOOR["z"]
    assert uv == pytest.approx([0.5, (-3.0 - za) / (zb - za)], abs=1e-9)
    assert fig["uv_error_gl"] < 1e-4
    assert fig["uv_error_affine"] > 0.05
    assert fig["checker_wrong_gl"] < 0.01 < fig["checker_wrong_affine"]
    assert fig["color_diff_affine"] > 0
    assert fig["color_diff_gl_gl"] == 0


def test_lesson07_subpixel_changes_only_edge_pixels(lesson07):
    """2-bit snapping moves vertices by <= 1/8 px per axis: changed centres lie near edges."""
    module, fig, _ = lesson07
    scene = module.flat_scene(module.fan_triangles(), module.FAN_SIZE)
    w, h = module.FAN_SIZE
    ids = [rtgp_lab.render(rtgp_lab.load_scene(scene), w, h, rules=r).prim_id
           for r in (rtgp_lab.GL, rtgp_lab.RULES["low-subpixel"])]  # fmt: skip
    rows, cols = np.nonzero(ids[0] != ids[1])
    assert fig["subpixel_differ"] == len(rows) > 0
    p = np.column_stack([cols + 0.5, h - rows - 0.5])
    dist = np.full(len(p), np.inf)
    for tri in module.fan_triangles():
        for a, b in ((tri[0], tri[1]), (tri[1], tri[2]), (tri[2], tri[0])):
            a, b = np.array(a), np.array(b)
            t = np.clip((p - a) @ (b - a) / ((b - a) @ (b - a)), 0, 1)
            dist = np.minimum(dist, np.linalg.norm(p - (a + t[:, None] * (b - a)), axis=1))
    assert dist.max() <= math.sqrt(2) / 8 + 1e-3


def test_lesson07_supersampling(lesson07):
    """1 sample: no intermediate pixels; k x k samples: intermediate edge pixels, k² work, and
    the covered area tends to the exact (shoelace) area of the fan."""
    module, fig, _ = lesson07
    exact = sum(abs(_area2(np.array(t))) / 2 for t in module.fan_triangles())
    assert fig["fsaa_1_intermediate"] == 0
    for k in module.SUPERSAMPLE:
        assert fig[f"fsaa_{k}_intermediate"] > 0
        assert fig[f"fsaa_{k}_fragments"] / fig["fsaa_1_fragments"] == pytest.approx(
            k * k, rel=0.02
        )
        assert fig[f"fsaa_{k}_area"] == pytest.approx(exact, rel=0.005)
    assert fig["fsaa_4_intermediate"] >= fig["fsaa_2_intermediate"]


def test_lesson07_msaa_samples_by_hand(lesson07):
    """The 4 R16 sample positions of the printed pixel, tested against the float triangle."""
    module, fig, _ = lesson07
    tri = np.array(module.fan_triangles()[0])
    i, j = fig["msaa_pixel_x"], fig["msaa_pixel_y"]
    positions = ((0.375, 0.125), (0.875, 0.375), (0.125, 0.625), (0.625, 0.875))
    inside = 0
    for sx, sy in positions:
        p = np.array([i + sx, j + sy])
        lam = [_area2(np.array([p, tri[(k + 1) % 3], tri[(k + 2) % 3]])) for k in range(3)]
        dist = [abs(lam[k]) / np.linalg.norm(tri[(k + 2) % 3] - tri[(k + 1) % 3]) for k in range(3)]
        assert min(dist) > EDGE_MARGIN  # farther from the edges than snapping moves them
        inside += all(np.sign(v) == np.sign(_area2(tri)) for v in lam)
    assert fig["msaa_pixel_covered_samples"] == inside
    assert bin(int(fig["msaa_pixel_mask"])).count("1") == inside  # the rendered mask
    assert 0 < fig["msaa_pixel_supersampled"] < 1


def test_lesson07_msaa_shades_once_per_pixel_and_filters_rank(lesson07):
    """MSAA 4x shades about one fragment per pixel (SSAA 2x2: four) and covers about four
    samples per covered pixel; against 4x4 supersampling MSAA beats the post filters,
    which beat nothing."""
    _, fig, _ = lesson07
    assert fig["fsaa_1_fragments"] <= fig["msaa_4_fragments"] < 1.3 * fig["fsaa_1_fragments"]
    assert fig["msaa_4_samples_covered"] == pytest.approx(4 * fig["fsaa_1_fragments"], rel=0.02)
    assert fig["error_msaa"] < fig["error_fxaa"] < fig["error_none"]
    assert fig["error_mlaa"] < fig["error_none"]


def test_lesson07_figures(lesson07):
    _, _, out = lesson07
    assert_figures(out, ("edge_functions.png", "tie_rule.png", "perspective_vs_affine.png",
                         "antialiasing.png"))  # fmt: skip


def test_lessons_main_without_figures(tmp_path, monkeypatch, capsys):
    """``main(["--no-figures"])`` prints and writes nothing."""
    monkeypatch.chdir(tmp_path)
    module = load_lesson("07_rasterization")
    assert module.main(["--no-figures"]) == 0
    assert "tie rule" in capsys.readouterr().out
    assert not any(tmp_path.iterdir())
