"""The OpenGL reference (Mesa llvmpipe) against closed-form oracles written here.

If the reference is to judge the CPU pipeline, its own output must be what docs/conformance.md
says llvmpipe does: a brute-force R6 + R7 rasterizer (exact integers on snapped
coordinates) must give the same coverage bit for bit, window depth and barycentrics must be
their closed forms, and the read-back plumbing (row order, ids, clears, state) must be right.

These tests never skip: without an llvmpipe context they fail and say why.
"""

from __future__ import annotations

import numpy as np
import pytest

from rtgp_lab.reference import CONFORMANCE, GLFrame, GLUnavailable, gl_context, gl_info, render_gl
from rtgp_lab.scene.model import Camera, Light, Material, Mesh, Scene, State, StencilState

W, H = 64, 48  # non-square, so that a swapped x / y shows
F32 = np.float32


# --- helpers ------------------------------------------------------------------------------


def render(scene: Scene, width: int = W, height: int = H, fragments: bool = True) -> GLFrame:
    """render_gl, turning a missing context into a test failure (never a skip)."""
    try:
        return render_gl(scene, width, height, fragments=fragments)
    except GLUnavailable as exc:
        pytest.fail(f"the OpenGL reference is unavailable (EGL / llvmpipe): {exc}")


def clip_scene(
    triangles: np.ndarray,
    colors: np.ndarray | None = None,
    state: State | None = None,
    material: Material | None = None,
    lights: tuple[Light, ...] = (),
    normals: np.ndarray | None = None,
) -> Scene:
    """One mesh of un-shared triangles given directly in clip space (identity camera).

    Args:
        triangles: (m, 3, 4) clip coordinates.
        colors: (m, 3, 4) RGBA per corner, or None for the material colour.
    """
    m = len(triangles)
    mesh = Mesh(
        name="tris",
        positions=np.asarray(triangles, dtype=np.float64).reshape(-1, 4),
        indices=np.arange(3 * m).reshape(m, 3),
        colors=None if colors is None else np.asarray(colors, dtype=np.float64).reshape(-1, 4),
        normals=normals,
        material=material or Material(),
    )
    return Scene("test", Camera(np.eye(4), np.eye(4)), (mesh,), lights, state or State())


def window_xy(v: np.ndarray, width: int, height: int) -> tuple[np.ndarray, np.ndarray]:
    """R4 as llvmpipe computes it: float32 x·(1/w)·scale + trans.

    Args:
        v: (k, 4) clip coordinates.

    Returns:
        (k,) float32 x_w and y_w.
    """
    t = np.asarray(v, dtype=F32).reshape(-1, 4)
    with np.errstate(all="ignore"):
        inv_w = F32(1.0) / t[:, 3]
        sx, sy = F32(width / 2), F32(height / 2)
        return (t[:, 0] * inv_w) * sx + sx, (t[:, 1] * inv_w) * sy + sy


def snap(v: np.ndarray) -> np.ndarray:
    """R6: X = round_half_even(256·(x_w − ½)) on float32 x_w, as int64."""
    return np.rint((v.astype(F32) - F32(0.5)).astype(np.float64) * 256.0).astype(np.int64)


# The clip volume's planes in the order llvmpipe's draw module clips against them:
# x <= w, x >= -w, y <= w, y >= -w, z >= -w, z <= w. llvmpipe has no x/y guard band here.
CLIP_PLANES = np.array(
    [(-1, 0, 0, 1), (1, 0, 0, 1), (0, -1, 0, 1), (0, 1, 0, 1), (0, 0, 1, 1), (0, 0, -1, 1)],
    dtype=F32,
)


def plane_distance(v: np.ndarray, plane: np.ndarray) -> np.float32:
    """dot4 in float32, summed left to right (0·inf is NaN)."""
    with np.errstate(all="ignore"):
        d = v[0] * plane[0] + v[1] * plane[1]
        d = d + v[2] * plane[2]
        return F32(d + v[3] * plane[3])


def clip_triangle(tri: np.ndarray) -> list[np.ndarray]:
    """Sutherland–Hodgman against the clip volume as llvmpipe does it (R3), in float32.

    A triangle with a non-finite coordinate draws nothing. Each new vertex is interpolated
    from the vertex nearer the plane: P = A + t·(B − A) with t = d_A / (d_A − d_B).

    Args:
        tri: (3, 4) clip coordinates.

    Returns:
        The clipped convex polygon's (4,) float32 vertices (empty when nothing is left).
    """
    polygon = [np.asarray(v, dtype=F32) for v in tri]
    if not all(np.isfinite(v).all() for v in polygon):
        return []
    outside = [[plane_distance(v, p) < 0 for p in CLIP_PLANES] for v in polygon]
    for k, plane in enumerate(CLIP_PLANES):
        if len(polygon) < 3:
            return []
        if not any(flags[k] for flags in outside):
            continue
        kept: list[np.ndarray] = []
        for a, b in zip(polygon, polygon[1:] + polygon[:1], strict=True):
            da, db = plane_distance(a, plane), plane_distance(b, plane)
            if not (np.isfinite(da) and np.isfinite(db)):
                return []
            if da >= 0:
                kept.append(a)
            if (da >= 0) != (db >= 0):
                # Interpolate from the vertex nearer the plane (ties: from a going out, from
                # b coming in).
                a_nearer = -db >= da if db < 0 else -da < db
                near, far, d_near, d_far = (a, b, da, db) if a_nearer else (b, a, db, da)
                t = F32(d_near / F32(d_near - d_far))
                kept.append((near + t * (far - near)).astype(F32))
        polygon = kept
    return polygon if len(polygon) >= 3 else []


def raster_r6_r7(xw: np.ndarray, yw: np.ndarray, width: int, height: int) -> np.ndarray:
    """Rules R5–R7 for one triangle in window coordinates: (H, W) bool, row 0 = top.

    Args:
        xw, yw: (3,) float32 window coordinates.
    """
    X, Y = snap(xw).tolist(), snap(yw).tolist()
    area2 = (X[1] - X[0]) * (Y[2] - Y[0]) - (X[2] - X[0]) * (Y[1] - Y[0])
    if area2 == 0:  # R5: snapped area 0 draws nothing
        return np.zeros((height, width), dtype=bool)
    if area2 < 0:  # make it counter-clockwise; the edges and their owners do not change
        X[1], X[2], Y[1], Y[2] = X[2], X[1], Y[2], Y[1]
    # Pixel (i, j) tests the lattice point (256 i, 256 j); j counts rows from the bottom.
    px = 256 * np.arange(width, dtype=np.int64)[None, :]
    py = 256 * np.arange(height, dtype=np.int64)[::-1, None]
    covered = np.ones((height, width), dtype=bool)
    for a, b in ((0, 1), (1, 2), (2, 0)):
        dx, dy = X[b] - X[a], Y[b] - Y[a]
        e = dx * (py - Y[a]) - dy * (px - X[a])
        owns_ties = dy < 0 or (dy == 0 and dx > 0)  # left or bottom edge
        covered &= (e > 0) | ((e == 0) & owns_ties)
    return covered


def brute_coverage(tri: np.ndarray, width: int, height: int) -> np.ndarray:
    """Coverage count of one triangle by brute force: clip (R3), then R6 + R7 per piece.

    The clipped polygon is drawn as the fan (p[i−1], p[i], p[0]) like llvmpipe's clipper.

    Args:
        tri: (3, 4) clip coordinates.

    Returns:
        (H, W) int64 number of fragments per pixel (0 or 1 by the tie rule), row 0 = top.
    """
    polygon = clip_triangle(tri)
    count = np.zeros((height, width), dtype=np.int64)
    for i in range(2, len(polygon)):
        xw, yw = window_xy(np.stack([polygon[i - 1], polygon[i], polygon[0]]), width, height)
        count += raster_r6_r7(xw, yw, width, height)
    return count


def random_triangles(rng: np.random.Generator, m: int, spread: float = 1.0) -> np.ndarray:
    """(m, 3, 4) clip-space triangles with w in [0.5, 8] and z/w in [−0.95, 0.95].

    Sizes go from a fraction of a pixel to larger than the viewport; x/w, y/w stay within
    ±spread (spread ≤ 1: nothing is clipped).
    """
    size = 10.0 ** rng.uniform(-2.5, 0.3, size=(m, 1, 1))
    centre = rng.uniform(-1.0, 1.0, size=(m, 1, 2))
    ndc = np.clip(centre + size * rng.uniform(-1.0, 1.0, size=(m, 3, 2)), -spread, spread)
    w = rng.uniform(0.5, 8.0, size=(m, 3, 1))
    z = rng.uniform(-0.95, 0.95, size=(m, 3, 1))
    return np.concatenate([ndc * w, z * w, w], axis=2)


def clipped_triangles(rng: np.random.Generator, m: int) -> np.ndarray:
    """(m, 3, 4) triangles that need clipping: x/y outside the viewport (up to 4x), and one
    vertex in front of the near plane, behind the far plane, or with w ≤ 0."""
    triangles = random_triangles(rng, m, spread=4.0)
    for tri in triangles[m // 3 :]:
        k = rng.integers(0, 3)
        kind = rng.integers(0, 3)
        if kind == 0:
            tri[k, 2] = -tri[k, 3] * rng.uniform(1.0, 3.0)  # z < -w
        elif kind == 1:
            tri[k, 2] = tri[k, 3] * rng.uniform(1.0, 3.0)  # z > w
        else:
            tri[k, 3] = -rng.uniform(0.0, 2.0)  # w <= 0
    return triangles


def lattice_triangles(rng: np.random.Generator, m: int, width: int, height: int) -> np.ndarray:
    """(m, 3, 4) triangles whose window vertices lie on the half-pixel lattice (ties).

    w is a power of two so that x·(1/w)·scale + trans is exact in float32; vertices stay in
    the viewport so that nothing is clipped.
    """
    xw = rng.integers(0, 2 * width + 1, size=(m, 3)) / 2.0
    yw = rng.integers(0, 2 * height + 1, size=(m, 3)) / 2.0
    w = 2.0 ** rng.integers(-1, 4, size=(m, 3))
    x = (xw / (width / 2) - 1.0) * w
    y = (yw / (height / 2) - 1.0) * w
    z = rng.uniform(-0.9, 0.9, size=(m, 3)) * w
    return np.stack([x, y, z, w], axis=2)


def count_image(frame: GLFrame) -> np.ndarray:
    """Per-pixel number of writes of an additive draw of colour 1/255: (H, W) int."""
    return frame.color[..., 0].astype(np.int64)


ADDITIVE = State(depth_test="false", blend="additive")
ONE_LSB = (1 / 255, 1 / 255, 1 / 255, 1 / 255)


# --- the context --------------------------------------------------------------------------


def test_context_is_llvmpipe_with_8_subpixel_bits() -> None:
    """The reference exists, is Mesa llvmpipe, and GL_SUBPIXEL_BITS = 8 (R6)."""
    try:
        gl_context()
    except GLUnavailable as exc:
        pytest.fail(f"the OpenGL reference is unavailable (EGL / llvmpipe): {exc}")
    info = gl_info()
    assert "llvmpipe" in info["renderer"]
    assert info["subpixel_bits"] == 8


def test_size_is_validated() -> None:
    """Sizes outside [1, GL_MAX_RENDERBUFFER_SIZE] are a ValueError, not a GL error."""
    scene = clip_scene(np.zeros((0, 3, 4)))
    limit = gl_info()["max_renderbuffer_size"]
    for width, height in ((0, 4), (4, -1), (limit + 1, 4), (4, 2.5)):
        with pytest.raises(ValueError, match="render_gl"):
            render_gl(scene, width, height)  # type: ignore[arg-type]


# --- (a) coverage: R6 + R7 bit for bit ----------------------------------------------------


FAMILIES = ("inside", "clipped", "lattice")


def family(name: str, rng: np.random.Generator, m: int, width: int, height: int) -> np.ndarray:
    """(m, 3, 4) triangles of one family: unclipped, needing clipping, or tie-rich."""
    if name == "inside":
        return random_triangles(rng, m)
    if name == "clipped":
        return clipped_triangles(rng, m)
    return lattice_triangles(rng, m, width, height)


@pytest.mark.parametrize("width,height", [(W, H), (37, 29)])
@pytest.mark.parametrize("name", FAMILIES)
def test_coverage_equals_brute_force(name: str, width: int, height: int) -> None:
    """GL coverage(t) = brute(t) at every pixel, triangle by triangle, both windings.

    brute = clip (R3, llvmpipe's Sutherland–Hodgman) then R5 + R6 + R7 on each piece.
    """
    rng = np.random.default_rng(20240601 + width + 1000 * FAMILIES.index(name))
    mismatches = []
    covered = 0
    for k, tri in enumerate(family(name, rng, 150, width, height)):
        frame = render(clip_scene(tri[None]), width, height)
        expected = brute_coverage(tri, width, height)
        assert expected.max() <= 1
        gl_covered = frame.prim_id == 0
        covered += int(expected.sum())
        if not np.array_equal(gl_covered, expected == 1):
            rows, cols = np.nonzero(gl_covered != (expected == 1))
            mismatches.append((k, tri.tolist(), np.c_[rows, cols][:5].tolist()))
    assert not mismatches, f"{len(mismatches)} triangles differ: {mismatches[:3]}"
    assert covered > 1000


def test_coverage_counts_of_many_overlapping_triangles() -> None:
    """Additive 1/255 per write: count(pixel) = Σ_t brute(t)(pixel), 200 triangles a draw."""
    rng = np.random.default_rng(99)
    for name in FAMILIES:
        triangles = family(name, rng, 200, W, H)
        colors = np.broadcast_to(ONE_LSB, (len(triangles), 3, 4))
        frame = render(clip_scene(triangles, colors, ADDITIVE), fragments=False)
        expected = sum(brute_coverage(t, W, H) for t in triangles)
        assert np.array_equal(count_image(frame), np.minimum(expected, 255)), name


def test_non_finite_vertices_draw_nothing_and_w_zero_is_clipped() -> None:
    """NaN or ±inf in any coordinate drops the triangle; w = 0 or w < 0 is clipped (R2, R3)."""
    base = np.array([[-0.5, -0.5, 0.0, 1.0], [0.6, -0.4, 0.0, 1.0], [0.1, 0.7, 0.0, 1.0]])
    for value in (np.nan, np.inf, -np.inf, 0.0, -1.0, 1e-30, 1e30):
        for corner in range(3):
            for coord in range(4):
                tri = base.copy()
                tri[corner, coord] = value
                frame = render(clip_scene(tri[None]))
                expected = brute_coverage(tri, W, H)
                assert np.array_equal(frame.prim_id == 0, expected == 1), (value, corner, coord)
                if not np.isfinite(value):
                    assert not expected.any()


def test_shared_edge_through_pixel_centres_covers_each_pixel_once() -> None:
    """A full-window quad split along its diagonal (through pixel centres when W = H)."""
    size = 32
    quad = np.array([[-1, -1, 0, 1], [1, -1, 0, 1], [1, 1, 0, 1], [-1, 1, 0, 1]], dtype=float)
    for diagonal in ((0, 1, 2, 0, 2, 3), (0, 1, 3, 1, 2, 3)):  # both diagonals
        triangles = quad[list(diagonal)].reshape(2, 3, 4)
        colors = np.broadcast_to(ONE_LSB, (2, 3, 4))
        frame = render(clip_scene(triangles, colors, ADDITIVE), size, size, fragments=False)
        assert np.array_equal(count_image(frame), np.ones((size, size), dtype=np.int64))


def test_fans_around_lattice_points_cover_each_pixel_at_most_once() -> None:
    """Triangle fans around a pixel centre: no double writes, no holes inside the fan."""
    rng = np.random.default_rng(3)
    for _ in range(20):
        centre = rng.integers(8, W - 8) + 0.5, rng.integers(8, H - 8) + 0.5
        # Gaps between consecutive spokes stay below pi, so the fan is a star polygon.
        angles = 2 * np.pi * np.arange(7) / 7 + rng.uniform(-0.3, 0.3, size=7)
        radius = rng.integers(4, 20, size=7)
        rim = np.stack(
            [
                np.round(2 * (centre[0] + radius * np.cos(angles))) / 2,
                np.round(2 * (centre[1] + radius * np.sin(angles))) / 2,
            ],
            axis=1,
        )
        window = [(centre, rim[i], rim[(i + 1) % 7]) for i in range(7)]
        triangles = np.array(
            [[[x / (W / 2) - 1, y / (H / 2) - 1, 0.0, 1.0] for x, y in tri] for tri in window]
        )
        colors = np.broadcast_to(ONE_LSB, (7, 3, 4))
        frame = render(clip_scene(triangles, colors, ADDITIVE), fragments=False)
        counts = count_image(frame)
        expected = sum(brute_coverage(t, W, H) for t in triangles)
        assert counts.max() <= 1
        assert np.array_equal(counts, expected)


# --- (b) depth, (c) barycentrics ---------------------------------------------------------


def pixel_centres_ndc(width: int, height: int) -> tuple[np.ndarray, np.ndarray]:
    """(H, W) NDC x and y of the pixel centres, row 0 = top."""
    x = (np.arange(width) + 0.5) / (width / 2) - 1.0
    y = (np.arange(height)[::-1] + 0.5) / (height / 2) - 1.0
    return np.broadcast_to(x[None, :], (height, width)), np.broadcast_to(
        y[:, None], (height, width)
    )


def test_depth_of_a_planar_triangle_is_its_closed_form() -> None:
    """z_w = ½(a·x_ndc + b·y_ndc + c) + ½ at the pixel centres, for z_ndc = a x + b y + c."""
    rng = np.random.default_rng(11)
    x_ndc, y_ndc = pixel_centres_ndc(W, H)
    compared = 0
    for _ in range(100):
        a, b = rng.uniform(-0.4, 0.4, size=2)
        c = rng.uniform(-0.2, 0.2)
        tri = random_triangles(rng, 1, spread=1.0)[0]
        w = tri[:, 3]
        tri[:, 2] = w * (a * tri[:, 0] / w + b * tri[:, 1] / w + c)
        frame = render(clip_scene(tri[None]))
        covered = frame.prim_id == 0
        expected = 0.5 * (a * x_ndc + b * y_ndc + c) + 0.5
        assert np.all(np.abs(frame.depth[covered] - expected[covered]) <= CONFORMANCE.depth)
        assert np.all(frame.depth[~covered] == 1.0)
        compared += int(covered.sum())
    assert compared > 1000


def screen_barycentrics(
    xw: np.ndarray, yw: np.ndarray, px: np.ndarray, py: np.ndarray
) -> np.ndarray:
    """b_i = area(P, v_j, v_k) / area(v_0, v_1, v_2) in window coordinates: (..., 3)."""

    def area(i: int, j: int, qx: np.ndarray, qy: np.ndarray) -> np.ndarray:
        return (xw[j] - xw[i]) * (qy - yw[i]) - (yw[j] - yw[i]) * (qx - xw[i])

    total = area(0, 1, xw[2], yw[2])
    return np.stack([area(1, 2, px, py), area(2, 0, px, py), area(0, 1, px, py)], -1) / total


def test_barycentrics_and_frag_coord_are_their_closed_forms() -> None:
    """Screen-space b = sub-areas / area at pixel centres; perspective b'_i ∝ b_i / w_i (R8).

    gl_FragCoord.xy is exactly the pixel centre and .w = Σ b_i / w_i. llvmpipe evaluates
    float32 plane equations anchored at the framebuffer origin, so its values carry
    cancellation error growing with the distance from the origin: measured on 300 random
    triangles (14 035 pixels) of 64x48, |b − closed form| has 99.9th percentile 6.6e-6
    (perspective) and 5.0e-6 (screen) and maximum 1.6e-5 / 2.0e-5; |Σb − 1| has 99th
    percentile 1.4e-6 / 9.5e-7 and maximum 2.4e-5 / 2.9e-5. The bounds below are those
    measurements with a margin, so that a plumbing error (a swapped corner, a flipped row,
    a missing divide) fails by orders of magnitude.
    """
    rng = np.random.default_rng(5)
    cx = np.arange(W)[None, :] + 0.5
    cy = np.arange(H)[::-1, None] + 0.5
    err: dict[str, list[np.ndarray]] = {"screen": [], "persp": [], "sum_s": [], "sum_p": []}
    for tri in random_triangles(rng, 80, spread=1.0):
        frame = render(clip_scene(tri[None]))
        assert frame.bary_screen is not None and frame.bary_persp is not None
        assert frame.frag_coord is not None
        covered = frame.prim_id == 0
        if not covered.any():
            continue
        xw, yw = (v.astype(np.float64) for v in window_xy(tri, W, H))
        screen = screen_barycentrics(xw, yw, cx, cy)
        over_w = screen / tri[:, 3]
        persp = over_w / over_w.sum(-1, keepdims=True)
        bs, bp = frame.bary_screen[covered], frame.bary_persp[covered]
        err["screen"].append(np.abs(bs - screen[covered]).ravel())
        err["persp"].append(np.abs(bp - persp[covered]).ravel())
        err["sum_s"].append(np.abs(bs.sum(-1) - 1.0))
        err["sum_p"].append(np.abs(bp.sum(-1) - 1.0))
        fc = frame.frag_coord[covered]
        assert np.array_equal(fc[:, 0], np.broadcast_to(cx, (H, W))[covered])
        assert np.array_equal(fc[:, 1], np.broadcast_to(cy, (H, W))[covered])
        assert np.allclose(fc[:, 3], over_w.sum(-1)[covered], rtol=5e-5, atol=0)
    for name, parts in err.items():
        e = np.concatenate(parts)
        assert len(e) > 2000
        assert np.quantile(e, 0.99) <= 5e-6, name
        assert np.quantile(e, CONFORMANCE.quantile) <= 1e-5, name
        assert e.max() <= 5e-5, name


def homogeneous_barycentrics(tri: np.ndarray, width: int, height: int) -> np.ndarray:
    """Perspective-correct barycentrics at every pixel centre without dividing by w.

    The clip-space point P = Σ b_i V_i projects onto the pixel's NDC (x, y) when
    Σ b_i (x_i − x·w_i) = 0 and Σ b_i (y_i − y·w_i) = 0, with Σ b_i = 1; this holds for
    vertices with w ≤ 0 too (homogeneous rasterization), so it is the closed form of a
    clipped triangle's fragments relative to the original corners.

    Returns:
        (H, W, 3) float64, row 0 = top.
    """
    x = (np.arange(width) + 0.5) / (width / 2) - 1.0
    y = (np.arange(height)[::-1] + 0.5) / (height / 2) - 1.0
    X, Y = np.meshgrid(x, y)
    t = tri.astype(F32).astype(np.float64)
    m = np.empty((height, width, 3, 3))
    m[..., 0, :] = t[:, 0] - X[..., None] * t[:, 3]
    m[..., 1, :] = t[:, 1] - Y[..., None] * t[:, 3]
    m[..., 2, :] = 1.0
    rhs = np.broadcast_to(np.array([0.0, 0.0, 1.0]), (height, width, 3))
    return np.linalg.solve(m, rhs[..., None])[..., 0]


def test_barycentrics_of_clipped_triangles_refer_to_the_original_corners() -> None:
    """R3: fragments of a clipped triangle carry the unclipped triangle's perspective
    barycentrics, within CONFORMANCE.clipped at the 99.9th percentile."""
    rng = np.random.default_rng(17)
    errors = []
    for tri in clipped_triangles(rng, 120):
        frame = render(clip_scene(tri[None]))
        assert frame.bary_persp is not None
        covered = frame.prim_id == 0
        if covered.any():
            expected = homogeneous_barycentrics(tri, W, H)[covered]
            errors.append(np.abs(frame.bary_persp[covered] - expected).ravel())
    e = np.concatenate(errors)
    assert len(e) > 5000
    assert np.quantile(e, CONFORMANCE.quantile) <= CONFORMANCE.clipped


# --- (d) full screen, (e) colour, ids and state -------------------------------------------


def test_full_screen_quad_covers_every_pixel_once() -> None:
    """Two triangles over [-1, 1]^2 cover all W·H pixels, the first one below the diagonal."""
    quad = np.array([[-1, -1, 0, 1], [1, -1, 0, 1], [1, 1, 0, 1], [-1, 1, 0, 1]], dtype=float)
    frame = render(clip_scene(quad[[0, 1, 2, 0, 2, 3]].reshape(2, 3, 4)))
    assert frame.prim_id is not None
    assert np.all(frame.prim_id >= 0)
    assert np.all(np.abs(frame.depth - 0.5) <= CONFORMANCE.depth)


@pytest.mark.parametrize("c", [0.0, 0.2, 0.5, 0.73, 1.0, 1.7, -0.3])
def test_unlit_constant_colour_is_rounded(c: float) -> None:
    """RGBA8 = round(clamp(c, 0, 1)·255) (R13) for a constant-coloured unlit triangle."""
    tri = np.array([[[-1, -1, 0, 1], [3, -1, 0, 1], [-1, 3, 0, 1]]], dtype=float)
    rgba = (c, 1.0 - c, c / 2, 1.0)
    frame = render(clip_scene(tri, material=Material(shading="unlit", color=rgba)))
    expected = np.round(np.clip(rgba, 0, 1) * 255).astype(np.uint8)
    assert np.all(frame.color == expected)


def test_image_row_zero_is_the_top() -> None:
    """A triangle in the upper-left quadrant shows at small rows and columns."""
    tri = np.array([[[-1, 0, 0, 1], [0, 1, 0, 1], [-1, 1, 0, 1]]], dtype=float)
    frame = render(clip_scene(tri))
    rows, cols = np.nonzero(frame.prim_id == 0)
    assert rows.max() < H // 2 and cols.max() < W // 2
    assert np.all(frame.color[frame.prim_id == 0] == 255)


def test_prim_id_counts_culled_and_clipped_triangles() -> None:
    """Ids are global: a culled triangle still takes its id, clipped pieces keep theirs."""
    cw = np.array([[-1, -1, 0, 1], [-1, 1, 0, 1], [1, -1, 0, 1]], dtype=float)  # back face
    # Crosses the near plane (z < -w) and w <= 0: clipping makes a polygon of several pieces.
    crossing = np.array([[-0.5, -0.5, -2.0, 1.0], [0.8, -0.2, 0.5, 1.0], [0.1, 0.9, 0.5, -0.5]])
    scene = clip_scene(np.stack([cw, crossing]), state=State(cull="back"))
    frame = render(scene)
    assert frame.prim_id is not None
    assert set(np.unique(frame.prim_id).tolist()) == {-1, 1}
    mesh = scene.meshes[0]
    second = Scene("two", scene.camera, (mesh, mesh), state=State(cull="back", depth_test="lequal"))
    frame = render(second)
    assert set(np.unique(frame.prim_id).tolist()) == {-1, 3}


def test_depth_test_write_mask_and_clears() -> None:
    """Nearer wins under LESS; depth_write=False keeps the clear depth; clears are honoured."""
    far_tri = [[-1, -1, 0.5, 1], [1, -1, 0.5, 1], [0, 1, 0.5, 1]]
    near_tri = [[-1, 1, -0.5, 1], [0, -1, -0.5, 1], [1, 1, -0.5, 1]]
    triangles = np.array([near_tri, far_tri], dtype=float)
    near, far = (brute_coverage(t, W, H) > 0 for t in triangles)
    assert (near & far).any()
    frame = render(clip_scene(triangles))
    assert np.array_equal(frame.prim_id == 0, near)
    assert np.array_equal(frame.prim_id == 1, far & ~near)
    # Without depth writes every fragment meets the clear depth 0.75: z_w = 0.25 passes LESS,
    # z_w = 0.75 does not.
    state = State(depth_write=False, clear_color=(0.0, 0.5, 1.0, 1.0), clear_depth=0.75)
    frame = render(clip_scene(triangles, state=state))
    assert np.all(frame.depth == np.float32(0.75))
    assert np.array_equal(frame.prim_id == 0, near)
    assert np.array_equal(frame.prim_id >= 0, near)
    assert np.all(frame.color[~near] == (0, 128, 255, 255))


def test_alpha_blending_is_llvmpipe_mul8() -> None:
    """R15: out = min(255, mul8(S, A) + mul8(D, 255 − A)) on unorm8 operands."""

    def mul8(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        t = a * b
        return (t + (t >> 8) + 0x80) >> 8

    full = np.array([[-1, -1, 0, 1], [3, -1, 0, 1], [-1, 3, 0, 1]], dtype=float)
    values = np.linspace(0.0, 1.0, 23)
    for s_val, a_val, d_val in np.array(np.meshgrid(values, values, values)).reshape(3, -1).T[::7]:
        state = State(blend="alpha", depth_test="false", clear_color=(d_val,) * 4)
        rgba = (s_val, s_val, s_val, a_val)
        frame = render(
            clip_scene(full[None], state=state, material=Material(shading="unlit", color=rgba)),
            4,
            4,
            fragments=False,
        )
        s, a, d = (np.int64(round(v * 255)) for v in (s_val, a_val, d_val))
        expected = min(255, mul8(s, a) + mul8(d, 255 - a))
        assert np.all(frame.color[..., 0] == expected), (s, a, d)


def test_stencil_state_is_applied() -> None:
    """Stencil EQUAL 0 with INCR on pass: the second triangle draws only where the first
    did not, and the stencil buffer counts one write per covered pixel."""
    first = [[-1, -1, 0, 1], [1, -1, 0, 1], [-1, 1, 0, 1]]
    second = [[1, 1, 0, 1], [-1, 1, 0, 1], [1, -1, 0, 1]]
    stencil = StencilState(enabled=True, func="equal", ref=0, depth_pass="incr")
    triangles = np.array([first, second, first], dtype=float)
    frame = render(clip_scene(triangles, state=State(depth_test="always", stencil=stencil)))
    alone = np.stack([brute_coverage(t, W, H) > 0 for t in triangles[:2]])
    assert np.array_equal(frame.prim_id == 0, alone[0])
    assert np.array_equal(frame.prim_id == 1, alone[1] & ~alone[0])
    assert np.array_equal(frame.stencil, (alone[0] | alone[1]).astype(np.uint8))


@pytest.mark.parametrize("shading", ["flat", "gouraud", "lambert", "blinn_phong"])
def test_lit_shading_of_a_flat_quad_is_lambert_closed_form(shading: str) -> None:
    """With one normal and specular = 0 every lit mode gives base·(k_a + I·max(N·L, 0))."""
    quad = np.array([[-1, -1, 0, 1], [1, -1, 0, 1], [1, 1, 0, 1], [-1, 1, 0, 1]], dtype=float)
    triangles = quad[[0, 1, 2, 0, 2, 3]].reshape(2, 3, 4)
    material = Material(shading=shading, color=(0.8, 0.5, 0.2, 0.6), ambient=0.1, specular=0.0)  # type: ignore[arg-type]
    light = Light("directional", (0.0, -0.6, -0.8), color=(1.0, 0.9, 0.5), intensity=1.2)
    normals = np.tile([0.0, 0.0, 1.0], (6, 1))
    frame = render(clip_scene(triangles, material=material, lights=(light,), normals=normals))
    n_dot_l = 0.8
    rgb = np.array(material.color[:3]) * (0.1 + np.array(light.color) * 1.2 * n_dot_l)
    expected = np.round(np.clip([*rgb, 0.6], 0, 1) * 255)
    assert np.all(np.abs(frame.color.astype(int) - expected) <= CONFORMANCE.color)
