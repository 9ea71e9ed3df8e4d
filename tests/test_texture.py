"""Texture math: wrap modes, LOD, level selection, mip chains, projectors, tangent frames."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from rtgp_lab.texture import (
    WRAP_MODES,
    Sampler,
    Texture,
    fastlog2,
    generate_mipmaps,
    linear_to_srgb,
    mapping,
    projector,
    quad_derivatives,
    sample,
    select_levels,
    srgb_to_linear,
    wrap,
)
from rtgp_lab.texture.lod import compute_lod

# Texel coordinates within ±10⁶ cover every wrap branch many periods out; sizes up to 64.
coords = st.integers(-(10**6), 10**6)
sizes = st.integers(1, 64)


def wrap_brute(i: int, n: int, mode: str) -> int:
    """GL Table 8.20 evaluated step by step, independently of ``wrap``."""
    if mode == "repeat":
        return i - n * math.floor(i / n)
    if mode == "clamp_to_edge":
        return min(max(i, 0), n - 1)
    if mode == "clamp_to_border":
        return -1 if i < 0 or i >= n else i
    if mode == "mirror_clamp_to_edge":
        m = i if i >= 0 else -(1 + i)
        return min(m, n - 1)
    # mirrored_repeat: walk the period 2n: [0, n) forward, [n, 2n) backward
    r = i - 2 * n * math.floor(i / (2 * n))
    return r if r < n else 2 * n - 1 - r


@given(coords, sizes, st.sampled_from(WRAP_MODES))
@example(-1, 4, "mirrored_repeat")
@example(-1, 1, "mirror_clamp_to_edge")
def test_wrap_matches_table(i: int, n: int, mode: str) -> None:
    """wrap(i, n, mode) = GL Table 8.20 (R11)."""
    assert int(wrap(np.array([i]), n, mode)[0]) == wrap_brute(i, n, mode)


@given(coords, sizes)
def test_repeat_periodic_and_mirror_symmetric(i: int, n: int) -> None:
    """REPEAT(i + n) = REPEAT(i); MIRRORED_REPEAT(−1 − i) = MIRRORED_REPEAT(i), period 2n."""
    a = np.array([i])
    assert wrap(a + n, n, "repeat")[0] == wrap(a, n, "repeat")[0]
    assert wrap(-1 - a, n, "mirrored_repeat")[0] == wrap(a, n, "mirrored_repeat")[0]
    assert wrap(a + 2 * n, n, "mirrored_repeat")[0] == wrap(a, n, "mirrored_repeat")[0]


# ρ² from 2⁻⁴⁰ to 2⁴⁰ spans every footprint a 16k texture can have at any distance.
rho2 = st.floats(2.0**-40, 2.0**40, allow_nan=False, width=32)


@given(rho2)
@example(1.0)
@example(2.0)
@example(1.9999999)
@example(6660968960.0)
def test_fastlog2_formula_and_bound(x: float) -> None:
    """fastlog2(m·2^e) = e + m − 1 to float32 rounding, and ½·gap to log2 ∈ [−0.043, 0].

    The sum e + (m − 1) is rounded to float32 as in llvmpipe: 1e-6 relative to |e| + 1.
    """
    m, e = math.frexp(x)
    got = float(fastlog2(np.array([x], dtype=np.float32))[0])
    assert abs(got - ((e - 1) + (2 * m - 1))) <= 1e-6 * (1 + abs(e))
    gap = 0.5 * got - 0.5 * math.log2(x)
    assert -0.0431 <= gap <= 1e-7


@given(st.floats(-4, 12, allow_nan=False))
def test_llvmpipe_lambda_below_exact(lam: float) -> None:
    """Isotropic footprints: λ_llvmpipe ∈ [λ_exact − 0.043, λ_exact] (R9)."""
    d = np.array([[2.0**lam / 256, 0.0, 0.0, 2.0**lam / 256]])
    ex = compute_lod(d, 256, 256, 9, Sampler(lod="exact")).lam[0]
    lp = compute_lod(d, 256, 256, 9, Sampler(lod="llvmpipe")).lam[0]
    assert ex - 0.0431 - 1e-6 <= lp <= ex + 1e-6


def test_level_selection_rule() -> None:
    """R10: MIPMAP_NEAREST ⌈λ + ½⌉ − 1 (0 below ½), MIPMAP_LINEAR ⌊λ⌋ and frac, clamped."""
    lam = np.array([-1.0, 0.0, 0.3, 0.5, 0.51, 1.5, 1.51, 2.25, 7.9, 50.0])
    d, _, _ = select_levels(lam, Sampler(min_filter="nearest_mipmap_nearest"), 5)
    assert d.tolist() == [0, 0, 0, 0, 1, 1, 2, 2, 4, 4]
    a, b, w = select_levels(lam, Sampler(min_filter="linear_mipmap_linear"), 5)
    assert a.tolist() == [0, 0, 0, 0, 0, 1, 1, 2, 4, 4]
    assert b.tolist() == [0, 0, 1, 1, 1, 2, 2, 3, 4, 4]
    np.testing.assert_allclose(w, [0, 0, 0.3, 0.5, 0.51, 0.5, 0.51, 0.25, 0, 0])


def test_nearest_at_texel_centres_returns_texels() -> None:
    """NEAREST at uv = ((i + ½)/w, (j + ½)/h) returns τ_ij exactly."""
    rng = np.random.default_rng(0)
    img = rng.integers(0, 256, (6, 10, 4), dtype=np.uint8)
    tex = Texture.from_array(img, mipmaps=False)
    j, i = np.mgrid[0:6, 0:10]
    uv = np.stack([(i.ravel() + 0.5) / 10, (j.ravel() + 0.5) / 6], axis=1)
    s = sample(tex, Sampler(mag_filter="nearest", min_filter="nearest"), uv, np.zeros((60, 4)))
    np.testing.assert_array_equal(np.rint(s.rgba * 255).astype(np.uint8), img[j.ravel(), i.ravel()])
    assert (s.taps_a.i0 == i.ravel()).all() and (s.taps_a.j0 == j.ravel()).all()


@given(st.integers(1, 300), st.integers(1, 300))
@example(1, 512)
def test_mip_memory_below_four_thirds(a: int, b: int) -> None:
    """Square bases: Σ |level k| < 4/3·|level 0| (the notes' 33 %); any base: < 2."""
    square = Texture.from_array(np.zeros((a, a, 4), dtype=np.uint8))
    assert 1.0 <= square.memory()["ratio"] < 4.0 / 3.0
    assert square.levels[-1].shape[:2] == (1, 1)
    oblong = Texture.from_array(np.zeros((a, b, 4), dtype=np.uint8))
    assert oblong.memory()["ratio"] < 2.0


def test_mip_memory_square_approaches_four_thirds() -> None:
    tex = Texture.from_array(np.zeros((256, 256, 4), dtype=np.uint8))
    assert tex.memory()["ratio"] == pytest.approx(4 / 3, abs=1e-4)


@given(st.integers(0, 2**32 - 1), st.integers(1, 6), st.integers(1, 6))
def test_each_level_averages_the_one_above(seed: int, a: int, b: int) -> None:
    """Box filter: mean(level k+1) = mean(level k) (float), also for odd sizes."""
    rng = np.random.default_rng(seed)
    img = rng.random((2**a + 1, 2**b, 4)).astype(np.float32)
    levels = generate_mipmaps(img)
    for k in range(len(levels) - 1):
        assert levels[k + 1].mean() == pytest.approx(float(levels[k].mean()), abs=1e-5)


def test_gamma_correct_checker_keeps_linear_mean() -> None:
    """A black/white sRGB checker: the gamma-correct 1 × 1 level is linear ½ (sRGB 188)."""
    i, j = np.meshgrid(np.arange(16), np.arange(16))
    checker = np.where((i + j) % 2 == 0, 255, 0).astype(np.uint8)
    tex = Texture.from_array(checker, srgb=True)
    top = tex.levels[-1][0, 0, :3].astype(np.float64) / 255
    assert srgb_to_linear(top) == pytest.approx(0.5, abs=0.003)
    naive = Texture.from_array(checker)  # averages encoded values: 128, too dark
    assert srgb_to_linear(naive.levels[-1][0, 0, 0] / 255) < 0.23
    assert float(linear_to_srgb(srgb_to_linear(np.array(0.3)))) == pytest.approx(0.3)


def test_levels_are_validated() -> None:
    with pytest.raises(ValueError, match="must be 4x2"):
        Texture.from_levels([np.zeros((4, 8, 4), np.uint8), np.zeros((3, 4, 4), np.uint8)])
    with pytest.raises(ValueError, match="at most"):
        Texture.from_levels([np.zeros((1, 1, 4), np.uint8)] * 2)
    ok = Texture.from_levels([np.zeros((3, 5, 4), np.uint8), np.zeros((1, 2, 4), np.uint8),
                              np.zeros((1, 1, 4), np.uint8)])  # fmt: skip
    assert ok.n_levels == 3
    # llvmpipe's largest side; one texel more is refused, by name (a trace's texel
    # indices are int32).
    assert Texture.from_levels([np.zeros((1, 16384, 4), np.uint8)]).levels[0].shape[1] == 16384
    with pytest.raises(ValueError, match=r"Texture is 1x16385; a side may be at most 16384"):
        Texture.from_levels([np.zeros((16385, 1, 4), np.uint8)])


def test_quad_derivatives_affine_field_and_helpers() -> None:
    """uv = A·(x, y) + c: every quad's derivatives are A's columns; helper counts per quad."""
    a = np.array([[0.01, 0.003], [-0.002, 0.02]])

    def uv_at(piece: np.ndarray, px: np.ndarray, py: np.ndarray) -> np.ndarray:
        return np.stack([px, py], axis=1) @ a.T + 0.25

    x = np.array([0, 1, 0, 3, 4])
    y = np.array([0, 0, 1, 1, 7])
    d, helpers = quad_derivatives(x, y, np.zeros(5, dtype=int), uv_at)
    np.testing.assert_allclose(d, np.tile([0.01, -0.002, 0.003, 0.02], (5, 1)), atol=1e-15)
    assert helpers.tolist() == [1, 1, 1, 3, 3]
    fine, _ = quad_derivatives(x, y, np.zeros(5, dtype=int), uv_at, mode="fine")
    np.testing.assert_allclose(fine, d, atol=1e-15)


@settings(deadline=None)
@given(
    st.lists(
        st.tuples(st.integers(0, 3), st.integers(0, 9), st.integers(0, 7)),
        min_size=1,
        max_size=60,
        unique=True,
    ),
    st.randoms(use_true_random=False),
)
def test_quad_derivatives_in_raster_order_or_not_match_brute_force(cells, rnd) -> None:
    """Fragments in raster order (by piece, then row, then x: the one-pass grouping) or
    shuffled (the sorting one) get the derivatives of their own quad's members and the
    count of its members they lack, counted by brute force."""

    def uv_at(piece: np.ndarray, px: np.ndarray, py: np.ndarray) -> np.ndarray:
        return np.stack([px * py + piece, px * px - 0.5 * py], axis=1)

    ordered = sorted(cells)  # (piece, y, x)
    for frags in (ordered, rnd.sample(ordered, len(ordered))):
        piece, y, x = (np.array(c) for c in zip(*frags, strict=True))
        d, helpers = quad_derivatives(x, y, piece, uv_at)
        for k, (p, fy, fx) in enumerate(frags):
            ox, oy = fx & ~1, fy & ~1
            at = [uv_at(np.array([p]), np.array([ox + dx + 0.5]), np.array([oy + dy + 0.5]))[0]
                  for dx, dy in ((0, 0), (1, 0), (0, 1))]  # fmt: skip
            assert d[k].tolist() == [*(at[1] - at[0]), *(at[2] - at[0])]
            members = sum((p, oy + dy, ox + dx) in cells for dx in (0, 1) for dy in (0, 1))
            assert helpers[k] == 4 - members


def test_anisotropic_probe_count() -> None:
    """N = min(⌈P_max / P_min⌉, A) where minified, and exact λ = log2(P_max / N)."""
    d = np.array([[16 / 256, 0, 0, 2 / 256], [40 / 256, 0, 0, 1 / 256], [0.5 / 256, 0, 0, 0]])
    lod = compute_lod(
        d, 256, 256, 9, Sampler(max_anisotropy=16, lod="exact", aniso_filter="probes")
    )
    assert lod.n_probes.tolist() == [8, 16, 1]  # magnified footprints take one probe
    np.testing.assert_allclose(lod.lam[:2], [1.0, math.log2(40 / 16)])


# --- projectors and mapping techniques -------------------------------------------------------


def sphere_points(n: int = 400) -> np.ndarray:
    rng = np.random.default_rng(3)
    p = rng.normal(size=(n, 3))
    return p / np.linalg.norm(p, axis=1, keepdims=True)


@pytest.mark.parametrize("name", ["planar", "cylindrical", "spherical"])
def test_projectors_in_range(name: str) -> None:
    uv = getattr(projector, name)(sphere_points())
    assert (uv >= 0).all() and (uv <= 1).all()


def test_spherical_projection_is_continuous_away_from_seam() -> None:
    """Nearby points (1e-4 apart) get uvs within 1e-3 unless they straddle u = 0 ≡ 1."""
    p = sphere_points()
    p = p[np.abs(p[:, 1]) < 0.9]
    q = p + 1e-4 * np.array([0.3, -0.2, 0.1])
    du = np.abs(projector.spherical(p, np.zeros(3)) - projector.spherical(q, np.zeros(3)))
    du[:, 0] = np.minimum(du[:, 0], 1 - du[:, 0])
    assert du.max() < 1e-3


def test_cube_projection_faces() -> None:
    p = np.array([[1.0, 0.2, 0.1], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]])
    uv, face = projector.cube(p, np.zeros(3))
    assert face.tolist() == [0, 1, 2, 3, 4, 5]
    assert (uv >= 0).all() and (uv <= 1).all()
    atlas, _ = projector.cube(p, np.zeros(3), atlas=True)
    assert (atlas[:, 0] >= (face % 3) / 3).all()


@pytest.mark.parametrize("method", ["surface_normal", "object_normal", "centroid", "reflected"])
@pytest.mark.parametrize("surface", ["cylinder", "sphere"])
def test_intermediate_surface_mappings(surface: str, method: str) -> None:
    """All O-mappings give uvs in range; on a sphere they coincide for radial normals."""
    p = sphere_points()
    uv = projector.intermediate_uv(p, p, surface, method, centre=np.zeros(3))  # type: ignore[arg-type]
    assert np.isfinite(uv).all() and (uv >= -1e-9).all() and (uv <= 1 + 1e-9).all()
    if surface == "sphere" and method in ("object_normal", "centroid", "surface_normal"):
        np.testing.assert_allclose(uv, projector.spherical(p, np.zeros(3)), atol=1e-9)


def grid_mesh(n: int = 6) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """A wavy height field z = 0.2 sin x cos y with planar uvs (mirrored in u for x < 0)."""
    y, x = np.mgrid[0:n, 0:n] / (n - 1) * 2 - 1
    pos = np.stack([x.ravel(), y.ravel(), 0.2 * np.sin(3 * x.ravel()) * np.cos(2 * y.ravel())], 1)
    idx = []
    for j in range(n - 1):
        for i in range(n - 1):
            a = j * n + i
            idx += [[a, a + 1, a + n + 1], [a, a + n + 1, a + n]]
    indices = np.array(idx)
    from rtgp_lab.scene.meshes import vertex_normals

    normals = vertex_normals(pos, indices)
    uv = np.stack([(pos[:, 0] + 1) / 2, (pos[:, 1] + 1) / 2], axis=1)
    return pos, normals, uv, indices


def test_tangent_frames_orthonormal_and_handed() -> None:
    """T' ⊥ N, |T'| = 1, w = ±1; mirroring u flips the handedness."""
    pos, nrm, uv, idx = grid_mesh()
    t = mapping.tangent_frames(pos, nrm, uv, idx)
    m = mapping.tbn(nrm, t)
    eye = np.einsum("nji,njk->nik", m, m)
    np.testing.assert_allclose(eye, np.broadcast_to(np.eye(3), eye.shape), atol=1e-9)
    assert set(np.unique(t[:, 3])) == {1.0}
    mirrored = mapping.tangent_frames(pos, nrm, uv * [-1, 1], idx)
    assert set(np.unique(mirrored[:, 3])) == {-1.0}


def test_bump_normal_parallax_displacement() -> None:
    """Flat height leaves normals alone; a ramp tilts them; parallax and displacement."""
    pos, nrm, uv, idx = grid_mesh()
    t = mapping.tangent_frames(pos, nrm, uv, idx)
    flat = mapping.bump_normals(nrm, t, np.zeros(len(nrm)), np.zeros(len(nrm)))
    np.testing.assert_allclose(flat, nrm / np.linalg.norm(nrm, axis=1, keepdims=True))
    tilted = mapping.bump_normals(nrm, t, np.full(len(nrm), 0.5), np.zeros(len(nrm)))
    assert (np.einsum("ij,ij->i", tilted, t[:, :3]) < 0).all()
    # A normal map of "straight up" reproduces the normals.
    up = np.tile([0.5, 0.5, 1.0], (len(nrm), 1))
    np.testing.assert_allclose(mapping.normal_mapped(nrm, t, up), flat, atol=1e-12)
    # Bump heights → a tangent-space normal map whose slope follows the gradient.
    ramp = np.tile(np.arange(8.0), (8, 1)) / 8
    nm = mapping.bump_to_normal_map(ramp, 2.0)
    assert nm[4, 4, 0] < 0 and nm[4, 4, 2] > 0
    assert mapping.encode_normal_map(nm).dtype == np.uint8
    # Parallax: head-on view (V_ts = z) leaves uv; grazing view shifts along V_ts.xy.
    v = np.array([[0.0, 0.0, 1.0], [0.6, 0.0, 0.8]])
    out = mapping.parallax_uv(np.zeros((2, 2)), np.array([1.0, 1.0]), v, 0.1)
    np.testing.assert_allclose(out, np.array([[0.0, 0.0], [0.075, 0.0]]))
    # Displacement by a constant height h moves every vertex by scale·h along its normal.
    height = Texture.from_array(np.full((4, 4), 0.5, dtype=np.float32), mipmaps=False)
    moved = mapping.displace(pos, nrm, uv, height, 0.2)
    np.testing.assert_allclose(np.linalg.norm(moved - pos, axis=1), 0.1, atol=1e-7)
