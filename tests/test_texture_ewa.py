"""llvmpipe's anisotropic filter, the EWA (``texture/ewa.py``): against OpenGL, and its laws.

The OpenGL tests draw a full-viewport quad whose uv is a projective map of the pixel centre
(``reference/gl_texture.sample_gl``) on textures of random texels, so that any texel read or
weighted differently shows, and run our sampler on llvmpipe's own uvs with per-quad
derivatives. They never skip: without an llvmpipe context they fail and say why.

The properties hold for any footprint: the result is a normalized, non-negative weighting
of texels (Σ ŵ = 1, ŵ ≥ 0), it reproduces a constant texture, its weights are the Gaussian
exp(−2·Q/F) of the elliptical radius cut at Q = F, and it depends on the footprint only,
not on how the derivatives describe it. It does **not** reduce to bilinear or trilinear on
an isotropic footprint (llvmpipe's does not either: test_bit_exact_against_llvmpipe's
isotropic map is an EWA of ~10 texels).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import assume, example, given, note
from hypothesis import strategies as st
from strategies import footprints
from texturing import gl_quad, sample_uv_image

import rtgp_lab
from rtgp_lab.reference.gl import GLUnavailable
from rtgp_lab.reference.gl_texture import GLSamples, render_textured_gl
from rtgp_lab.texture import Sampler, Samples, Texture, sample
from rtgp_lab.texture import ewa as ewa_module
from rtgp_lab.texture.lod import fastlog2, footprint
from rtgp_lab.texture.sampler import WRAP_MODES, MagFilter, MinFilter, WrapMode

MAPS = {  # uv = (M·(x + ½, y + ½, 1)).xy / (...).z
    "isotropic": np.array([[0.021, 0.0, 0.0], [0.0, 0.021, 0.0], [0.0, 0.0, 1.0]]),
    "anisotropic": np.array([[0.09, 0.0, 0.1], [0.0, 0.006, 0.05], [0.0, 0.0, 1.0]]),
    "rotated": np.array([[0.06, -0.004, 0.1], [0.05, 0.005, 0.05], [0.0, 0.0, 1.0]]),
    "perspective": np.array([[0.02, 0.011, -0.3], [0.003, 0.05, 0.1], [0.0005, 0.009, 0.4]]),
    "magnified": np.array([[0.001, 0.0003, 0.1], [-0.0002, 0.0013, 0.05], [0.0, 0.0, 1.0]]),
    # Negative uvs, so the wrap modes fold: a rotated footprint around (−1.3, −0.7).
    "negative": np.array([[0.04, 0.01, -1.3], [-0.01, 0.02, -0.7], [0.0, 0.0, 1.0]]),
}
W = H = 32


def random_texture(width: int, height: int, fmt: str = "rgba8", seed: int = 5) -> Texture:
    """A full chain whose every level holds independent random texels."""
    rng = np.random.default_rng(seed)
    levels = []
    for k in range(max(width, height).bit_length()):
        shape = (max(1, height >> k), max(1, width >> k), 4)
        if fmt == "rgba8":
            levels.append(rng.integers(0, 256, shape, dtype=np.uint8))
        else:
            levels.append((rng.random(shape) * 2.0 - 0.5).astype(np.float32))
    return Texture.from_levels(levels)


def gl(tex: Texture, s: Sampler, m: np.ndarray, w: int = W, h: int = H) -> GLSamples:
    return gl_quad(tex, s, m, w, h)


def ours(tex: Texture, s: Sampler, ref: GLSamples) -> tuple[np.ndarray, Samples]:
    """Our sampler on llvmpipe's uvs (y-up images), derivatives per 2 × 2 quad."""
    samples = sample_uv_image(tex, s, ref.uv[::-1])
    return samples.rgba.reshape(*ref.uv.shape[:2], 4), samples


def assert_bit_exact(tex: Texture, s: Sampler, m: np.ndarray) -> Samples:
    """Our float32 result equals llvmpipe's sampled float value on every pixel."""
    ref = gl(tex, s, m)
    rgba, samples = ours(tex, s, ref)
    value = ref.value[::-1]
    mismatch = (rgba.astype(np.float32) != value).any(axis=-1)
    worst = np.abs(rgba - value).max()
    assert not mismatch.any(), f"{mismatch.sum()} of {mismatch.size} pixels differ, max {worst:.3g}"
    assert samples.ellipses.texels.min() >= 1  # the EWA ran everywhere, no fallback
    return samples


# --- against llvmpipe ----------------------------------------------------------------------


@pytest.mark.parametrize("name", list(MAPS))
@pytest.mark.parametrize("aniso", [2.0, 4.0, 8.0, 16.0])
def test_bit_exact_against_llvmpipe(aniso: float, name: str) -> None:
    """Trilinear + anisotropy on a 128² RGBA8 chain of random texels: every pixel's float
    value equals llvmpipe's (hence its RGBA8 colour too)."""
    tex = random_texture(128, 128, seed=9)
    s = Sampler(min_filter="linear_mipmap_linear", max_anisotropy=aniso)
    samples = assert_bit_exact(tex, s, MAPS[name])
    if name == "isotropic":  # an EWA of several texels even here, not a bilinear of 4
        assert samples.ellipses.texels.min() >= 8


FILTERS: list[tuple[MinFilter, MagFilter]] = [
    ("nearest", "linear"), ("linear", "linear"), ("nearest", "nearest"),
    ("nearest_mipmap_nearest", "linear"), ("linear_mipmap_nearest", "linear"),
    ("nearest_mipmap_linear", "nearest"),
]  # fmt: skip


@pytest.mark.parametrize(("min_filter", "mag_filter"), FILTERS)
def test_filters_do_not_change_it(min_filter: MinFilter, mag_filter: MagFilter) -> None:
    """Whatever the min / mag filters, llvmpipe runs the EWA (on level 0 when it computes
    no λ: no mipmaps and min = mag)."""
    tex = random_texture(64, 64, seed=3)
    s = Sampler(min_filter=min_filter, mag_filter=mag_filter, max_anisotropy=8.0)
    for m in (MAPS["perspective"], MAPS["magnified"]):
        samples = assert_bit_exact(tex, s, m)
    if min_filter == mag_filter == "linear":
        assert samples.lod.level_a.max() == 0


@pytest.mark.parametrize("size", [(64, 16), (37, 21), (5, 3)], ids=["64x16", "37x21", "5x3"])
@pytest.mark.parametrize("mode", WRAP_MODES)
def test_wrap_modes_and_sizes(mode: WrapMode, size: tuple[int, int]) -> None:
    """Every wrap mode on non-square and non-power-of-two chains: llvmpipe fetches texel i at
    i/w through its float wrap (the mirror modes read |i| for i < 0)."""
    tex = random_texture(*size, seed=6)
    s = Sampler(min_filter="linear_mipmap_linear", wrap_s=mode, wrap_t=mode,
                border_color=(0.2, 0.4, 0.6, 0.8), max_anisotropy=8.0)  # fmt: skip
    for name in ("negative", "rotated"):
        assert_bit_exact(tex, s, MAPS[name])


def test_float_texture_and_lod_controls() -> None:
    """A float32 chain (values outside [0, 1]), and λ bias / clamps on an RGBA8 one."""
    tex = random_texture(64, 64, fmt="float32", seed=4)
    assert_bit_exact(tex, Sampler(min_filter="linear_mipmap_linear", max_anisotropy=4.0),
                     MAPS["perspective"])  # fmt: skip
    s = Sampler(min_filter="linear_mipmap_linear", lod_bias=0.7, min_lod=0.3, max_lod=2.5,
                max_anisotropy=4.0)  # fmt: skip
    assert_bit_exact(random_texture(64, 64), s, MAPS["perspective"])


def test_level_from_the_minor_axis_without_cap() -> None:
    """The level is ⌊½·fastlog2(P_min²)⌋ even where P_max/P_min exceeds the anisotropy: on a
    ratio-15 footprint with A = 2, llvmpipe reads level 0 (1.0 < λ_min is never lifted to
    log2(P_max/A) = 2.5, the EXT rule)."""
    n = 128
    levels = [np.full((n >> k, n >> k, 4), float(k), np.float32) for k in range(8)]
    tex = Texture.from_levels(levels)
    s = Sampler(min_filter="linear_mipmap_linear", max_anisotropy=2.0)
    ref = gl(tex, s, MAPS["anisotropic"])
    _, samples = ours(tex, s, ref)
    px2, py2 = footprint(samples.derivs, n, n, True)
    expected = np.clip(np.trunc(0.5 * fastlog2(np.minimum(px2, py2))), 0, 7)
    assert np.array_equal(ref.value[::-1][..., 0].reshape(-1), expected)
    assert np.array_equal(samples.lod.level_a, expected)
    capped = 0.5 * np.log2(np.maximum(np.minimum(px2, py2), np.maximum(px2, py2) / 4.0))
    assert (np.trunc(capped) > expected).all()  # the EXT level would be coarser


def test_table_index_overflow_reads_full_weight(monkeypatch: pytest.MonkeyPatch) -> None:
    """A 2000:1 diagonal footprint: far corners of its box have 1023·Q/F > 2³¹, which x86
    converts to INT_MIN; that passes the ⌊q⌋ ≤ 1023 test and weighs LUT[0] = 1, so ~30× the
    ellipse's texels count. Bit-exact with the box cap lifted for this one quad."""
    monkeypatch.setattr(ewa_module, "MAX_BOX_TEXELS", 1 << 23)
    tex = random_texture(64, 64, seed=3)
    s = Sampler(min_filter="linear_mipmap_linear", max_anisotropy=16.0)
    m = np.array([[20.0, 0.0001, 0.1], [20.0, -0.0001, 0.2], [0.0, 0.0, 1.0]])
    ref = gl(tex, s, m, 2, 2)
    rgba, samples = ours(tex, s, ref)
    assert np.array_equal(rgba.astype(np.float32), ref.value[::-1])
    assert samples.ellipses.texels.min() > 200_000  # the ellipse itself holds ~8000


def test_textured_levels_scene_against_llvmpipe() -> None:
    """The ``textured_levels`` scene through render_textured_gl: on its EWA floor (8x) our
    texel and colour are within 1/255 of llvmpipe's on ≥ 99.9 % of pixels (the uvs are not
    bit-exact, R8, so a texel at the ellipse's edge may flip); the probe model is not."""
    scene = rtgp_lab.load_scene("textured_levels")
    w, h = 160, 120
    try:
        ref = render_textured_gl(scene, w, h)
    except GLUnavailable as exc:
        pytest.fail(f"the OpenGL reference is unavailable (EGL / llvmpipe): {exc}")
    frame = rtgp_lab.render(scene, w, h, trace="fragments")
    assert frame.trace is not None
    t, f, m = (frame.trace.table(n) for n in ("texture_samples", "fragments", "merge"))
    written = np.flatnonzero(m["written"])
    last = np.full(w * h, -1)
    np.maximum.at(last, f["row"][written] * w + f["x"][written], written)
    row_of = np.full(len(f["x"]), -1)
    row_of[t["frag_id"]] = np.arange(len(t["frag_id"]))
    pix = np.flatnonzero(last >= 0)
    rows = row_of[last[pix]]
    ewa = (rows >= 0) & (t["ewa_texels"][np.maximum(rows, 0)] > 0)
    pix, rows = pix[ewa], rows[ewa]
    assert len(pix) > 4000
    texel = np.stack([t[c][rows] for c in "rgba"], axis=1)
    value = ref.value.reshape(-1, 4)[pix]
    assert (np.abs(texel - value).max(axis=1) <= 1 / 255).mean() >= 0.999
    colour = np.abs(frame.color.reshape(-1, 4)[pix].astype(int) - ref.color.reshape(-1, 4)[pix])
    assert (colour.max(axis=1) <= 1).mean() >= 0.999
    # The EXT probe model on the same floor is far from llvmpipe's colours.
    other = rtgp_lab.render(with_probes(scene), w, h).color.reshape(-1, 4)[pix]
    far = np.abs(other.astype(int) - ref.color.reshape(-1, 4)[pix]).max(axis=1) > 2
    assert far.mean() > 0.1


def with_probes(scene: rtgp_lab.Scene) -> rtgp_lab.Scene:
    """``scene`` with every anisotropic sampler switched to the probe model."""
    meshes = []
    for mesh in scene.meshes:
        mt = mesh.material.texture
        if mt is not None and mt.sampler.ewa:
            sampler = dataclasses.replace(mt.sampler, aniso_filter="probes")
            texture = dataclasses.replace(mt, sampler=sampler)
            mesh = dataclasses.replace(
                mesh, material=dataclasses.replace(mesh.material, texture=texture)
            )
        meshes.append(mesh)
    return dataclasses.replace(scene, meshes=tuple(meshes))


# --- properties ----------------------------------------------------------------------------

#: uv on a 1/512 grid (exact in float32 with every product the filter forms here).
uvs = st.tuples(st.integers(-1024, 1024), st.integers(-1024, 1024)).map(
    lambda ij: np.array([ij[0] / 512.0, ij[1] / 512.0])
)
precisions = st.sampled_from(["llvmpipe", "float"])
N = 8  # the property textures: one 8 × 8 level, REPEAT


def one_level(texels: np.ndarray) -> Texture:
    return Texture.from_levels([np.ascontiguousarray(texels, dtype=np.float32)])


def ewa_sampler(precision: str) -> Sampler:
    # No mipmaps and min ≠ mag: llvmpipe computes λ, the single level is level 0.
    return Sampler(min_filter="nearest", mag_filter="linear", max_anisotropy=16.0,
                   precision=precision)  # type: ignore[arg-type]  # fmt: skip


def one(tex: Texture, s: Sampler, uv: np.ndarray, d: np.ndarray) -> Samples:
    return sample(tex, s, uv.reshape(1, 2), d.reshape(1, 4))


def weights(uv: np.ndarray, d: np.ndarray, s: Sampler) -> tuple[np.ndarray, Samples]:
    """(N, N) normalized weight ŵ of every texel, read off one-hot textures (the filter is
    linear in the texels): texel p = 4·k + c is 1 in channel c of texture k."""
    out = np.zeros(N * N)
    for k in range(N * N // 4):
        texels = np.zeros((N * N, 4), np.float32)
        for c in range(4):
            texels[4 * k + c, c] = 1.0
        r = one(one_level(texels.reshape(N, N, 4)), s, uv, d)
        out[4 * k : 4 * k + 4] = r.rgba[0]
    return out.reshape(N, N), r


def gaussian_weights(r: Samples) -> tuple[np.ndarray, float]:
    """Heckbert's rule from the derivatives (level 0 of the N × N texture): the ellipse
    A = v_x² + v_y² + 1, B = −2·(u_x·v_x + u_y·v_y), C = u_x² + u_y² + 1, F = AC − B²/4;
    w = exp(−2·Q/F) where ⌊1023·Q/F⌋ ≤ 1023, summed over the texel positions that wrap onto
    each texel, normalized; and the distance of the closest 1023·Q/F to the cut-off 1024."""
    ux, vx, uy, vy = r.derivs[0] * N
    a, b, c = vx * vx + vy * vy + 1, -2 * (ux * vx + uy * vy), ux * ux + uy * uy + 1
    f = a * c - b * b / 4
    np.testing.assert_allclose(r.ellipses.coefficients[0], [a, b, c, f], rtol=1e-5, atol=1e-6)
    x, y = r.uv[0, 0] * N - 0.5, r.uv[0, 1] * N - 0.5
    reach = 2.0 * np.sqrt(max(a, c) * f / (4 * a * c - b * b)) + 2.0  # the box, and more
    j, i = np.mgrid[int(y - reach) : int(y + reach) + 1, int(x - reach) : int(x + reach) + 1]
    u, v = i - x, j - y
    q = 1023.0 * (a * u * u + b * u * v + c * v * v) / f
    w = np.where(q < 1024.0, np.exp(-2.0 * q / 1023.0), 0.0)
    out = np.zeros((N, N))
    np.add.at(out, (np.mod(j, N), np.mod(i, N)), w)
    return out / out.sum(), float(np.abs(q - 1024.0).min())


@given(uvs, footprints(), precisions)
@example(np.array([0.5, 0.5]), np.array([0.02, 0.0, 0.0, 0.02]), "llvmpipe")
def test_weights_are_a_normalized_gaussian(uv: np.ndarray, d: np.ndarray, precision: str) -> None:
    """ŵ ≥ 0, Σ ŵ = 1, ŵ = 0 outside the box, and ŵ = exp(−2·Q/F) / Σ within the table's
    quantization (⌊1023·Q/F⌋ → relative 2/1023, six decimals)."""
    s = ewa_sampler(precision)
    w, r = weights(uv, d, s)
    expected, margin = gaussian_weights(r)
    assume(margin > 1e-3)  # no texel on the cut-off, where rounding decides
    note(f"texels {r.ellipses.texels[0]}, ellipse {r.ellipses.coefficients[0]}")
    assert w.min() >= 0.0
    assert w.sum() == pytest.approx(1.0, abs=1e-5)
    np.testing.assert_allclose(w, expected, rtol=5e-3, atol=1e-6)
    assert r.ellipses.texels[0] >= 1 and r.ellipses.sum_w[0] >= 0.36  # a texel within r² ≤ ½


@given(uvs, footprints(), precisions, st.floats(-2.0, 3.0, width=32))
def test_constant_texture_returns_the_constant(
    uv: np.ndarray, d: np.ndarray, precision: str, value: float
) -> None:
    """Σ w·c / Σ w = c (to float32 rounding), on every channel."""
    tex = one_level(np.full((N, N, 4), value, np.float32))
    r = one(tex, ewa_sampler(precision), uv, d)
    np.testing.assert_allclose(r.rgba[0], value, rtol=1e-5, atol=1e-6)


@given(uvs, footprints(), precisions, st.integers(0, 2**32 - 1))
def test_depends_on_the_footprint_only(
    uv: np.ndarray, d: np.ndarray, precision: str, seed: int
) -> None:
    """Negating ∂uv/∂x, or swapping ∂uv/∂x and ∂uv/∂y, describes the same footprint: the same
    ellipse and bit-identical results; moving uv by one texel reads the texture shifted by
    one texel (REPEAT): bit-identical too."""
    texels = np.random.default_rng(seed).random((N, N, 4)).astype(np.float32)
    tex, s = one_level(texels), ewa_sampler(precision)
    base = one(tex, s, uv, d).rgba
    flipped = np.array([-d[0], -d[1], d[2], d[3]])
    swapped = np.array([d[2], d[3], d[0], d[1]])
    assert np.array_equal(one(tex, s, uv, flipped).rgba, base)
    assert np.array_equal(one(tex, s, uv, swapped).rgba, base)
    shifted = one_level(np.roll(texels, 1, axis=1))  # texel i moves to i + 1
    assert np.array_equal(one(shifted, s, uv + np.array([1.0 / N, 0.0]), d).rgba, base)
