"""Texture sampling against OpenGL (Mesa llvmpipe): wrap modes, filters, λ and levels.

Each test draws a full-viewport quad whose shader computes uv from gl_FragCoord and samples
with ``texture()`` (``reference/gl_texture.py``), then runs our sampler on the same uvs with
derivatives taken per 2 × 2 quad (``texture/quad.py``). These tests never skip: without an
llvmpipe context they fail and say why.
"""

from __future__ import annotations

import numpy as np
import pytest
from texturing import gl_quad, sample_uv_image

from rtgp_lab.reference.gl_texture import GLSamples, uv_at_pixels
from rtgp_lab.texture import WRAP_MODES, Sampler, Texture
from rtgp_lab.texture.sampler import MinFilter, WrapMode

W, H = 64, 48
# A perspective map from pixels to uv: a tilted plane seen at an angle (λ from ~0 to ~7).
PERSPECTIVE = np.array([[0.02, 0.011, -0.3], [0.003, 0.05, 0.1], [0.0005, 0.009, 0.4]])
# A rotated, anisotropic affine footprint (ratio ~ 3) and an isotropic one.
ROTATED = np.array([[0.030, -0.012, 0.2], [0.010, 0.009, -0.1], [0.0, 0.0, 1.0]])
ISOTROPIC = np.array([[0.021, 0.0, 0.0], [0.0, 0.021, 0.0], [0.0, 0.0, 1.0]])


def gl(texture: Texture, sampler: Sampler, m: np.ndarray, w: int = W, h: int = H) -> GLSamples:
    """sample_gl, turning a missing context into a test failure (never a skip)."""
    return gl_quad(texture, sampler, m, w, h)


def ours(texture: Texture, sampler: Sampler, uv_image: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Our sampler at every pixel of a y-up (H, W, 2) uv image, quad derivatives included.

    Returns:
        (rgba (H, W, 4) y-up, λ' (H, W) y-up).
    """
    h, w = uv_image.shape[:2]
    s = sample_uv_image(texture, sampler, uv_image)
    return s.rgba.reshape(h, w, 4), s.lod.lam.reshape(h, w)


def level_texture(n: int = 256) -> Texture:
    """float32 levels whose every texel holds its level number: the sample tells λ."""
    levels = []
    for k in range(n.bit_length()):
        size = max(1, n >> k)
        levels.append(np.full((size, size, 4), float(k), dtype=np.float32))
    return Texture.from_levels(levels)


def coloured_levels(n: int = 256) -> tuple[Texture, np.ndarray]:
    """RGBA8 levels of solid, distinct colours (the colour tells the level)."""
    rng = np.random.default_rng(7)
    count = n.bit_length()
    colours = rng.choice(256, size=(count, 4), replace=True).astype(np.uint8)
    colours[:, 0] = np.arange(count) * 23 + 5  # distinct red channels
    colours[:, 3] = 255
    levels = [np.broadcast_to(colours[k], (max(1, n >> k),) * 2 + (4,)).copy()
              for k in range(count)]  # fmt: skip
    return Texture.from_levels(levels), colours


def unorm8(rgba: np.ndarray) -> np.ndarray:
    return np.rint(np.clip(rgba, 0, 1) * 255).astype(np.int64)


# --- R11: wrap modes ------------------------------------------------------------------------


@pytest.mark.parametrize("size", [(8, 4), (5, 3)])
@pytest.mark.parametrize("mode", WRAP_MODES)
def test_wrap_modes_nearest_exact(mode: WrapMode, size: tuple[int, int]) -> None:
    """NEAREST magnification, uv in [−3, 1.6] × [−2, 1]: every texel equals GL's (R11)."""
    tw, th = size
    rng = np.random.default_rng(1)
    tex = Texture.from_array(rng.integers(0, 256, (th, tw, 4), dtype=np.uint8), mipmaps=False)
    s = Sampler(wrap_s=mode, wrap_t=mode, mag_filter="nearest", min_filter="nearest",
                border_color=(0.2, 0.4, 0.6, 0.8))  # fmt: skip
    m = np.array([[1 / 16, 0, -3.0], [0, 1 / 16, -2.0], [0, 0, 1]])  # exact in float32
    ref = gl(tex, s, m)
    y, x = np.mgrid[0:H, 0:W]
    uv = uv_at_pixels(m, x, y)
    np.testing.assert_array_equal(uv, ref.uv[::-1])
    rgba, _ = ours(tex, s, uv)
    assert (unorm8(rgba) == ref.color[::-1]).all()


# --- R12: LINEAR ----------------------------------------------------------------------------

LINEAR_MAP = np.array([[1 / 509.0, 0.001, -0.37], [0.0007, 1 / 487.0, -0.21], [0, 0, 1]])


@pytest.mark.parametrize("mode", ["repeat", "clamp_to_edge"])
def test_linear_eight_bit_exact(mode: WrapMode) -> None:
    """RGBA8 LINEAR magnification on the 8-bit path: bit-exact (R12, llvmpipe mode)."""
    rng = np.random.default_rng(2)
    tex = Texture.from_array(rng.integers(0, 256, (8, 8, 4), dtype=np.uint8), mipmaps=False)
    s = Sampler(wrap_s=mode, wrap_t=mode, mag_filter="linear", min_filter="linear")
    ref = gl(tex, s, LINEAR_MAP, 128, 128)
    rgba, _ = ours(tex, s, ref.uv[::-1])
    assert (unorm8(rgba) == ref.color[::-1]).all()
    # The float model is within one unorm8 step (R12 "1/255 otherwise").
    rgba_f, _ = ours(tex, Sampler(wrap_s=mode, wrap_t=mode, min_filter="linear",
                                  precision="float"), ref.uv[::-1])  # fmt: skip
    assert np.abs(unorm8(rgba_f) - ref.color[::-1]).max() <= 1


@pytest.mark.parametrize("mode", ["mirrored_repeat", "clamp_to_border", "mirror_clamp_to_edge"])
def test_linear_float_path_within_one_lsb(mode: WrapMode) -> None:
    """Other wrap modes take llvmpipe's float path: within 1/255, almost always exact."""
    rng = np.random.default_rng(3)
    tex = Texture.from_array(rng.integers(0, 256, (8, 8, 4), dtype=np.uint8), mipmaps=False)
    s = Sampler(wrap_s=mode, wrap_t=mode, mag_filter="linear", min_filter="linear",
                border_color=(0.2, 0.4, 0.6, 0.8))  # fmt: skip
    ref = gl(tex, s, LINEAR_MAP, 128, 128)
    rgba, _ = ours(tex, s, ref.uv[::-1])
    diff = np.abs(unorm8(rgba) - ref.color[::-1])
    assert diff.max() <= 1
    assert (diff > 0).mean() < 1e-3


# --- R9: λ ----------------------------------------------------------------------------------


@pytest.mark.parametrize("m", [PERSPECTIVE, ROTATED, ISOTROPIC], ids=["persp", "rot", "iso"])
def test_lod_llvmpipe_mode_matches_gl(m: np.ndarray) -> None:
    """λ = ½·fastlog2(ρ²) per quad equals llvmpipe's to 1e-6; exact log2 is 0..0.043 above."""
    tex = level_texture()
    s = Sampler(mag_filter="linear", min_filter="linear_mipmap_linear")
    ref = gl(tex, s, m)
    value = ref.value[::-1][..., 0].astype(np.float64)  # = clamp(λ, 0, 8) on level textures
    _, lam = ours(tex, s, ref.uv[::-1])
    inside = (value > 1e-3) & (value < 8 - 1e-3)
    assert inside.mean() > 0.5
    assert np.abs(lam - value)[inside].max() <= 1e-6
    _, lam_exact = ours(tex, Sampler(min_filter="linear_mipmap_linear", lod="exact"),
                        ref.uv[::-1])  # fmt: skip
    gap = (lam_exact - value)[inside]
    assert gap.min() >= -1e-6 and gap.max() <= 0.0431


def test_lod_bias_and_clamps_match_gl() -> None:
    """λ' = clamp(λ + bias, min_lod, max_lod) as llvmpipe applies them."""
    tex = level_texture()
    s = Sampler(min_filter="linear_mipmap_linear", lod_bias=0.7, min_lod=1.3, max_lod=5.45)
    ref = gl(tex, s, PERSPECTIVE)
    _, lam = ours(tex, s, ref.uv[::-1])
    assert np.abs(lam - ref.value[::-1][..., 0]).max() <= 1e-6


# --- R10: level selection --------------------------------------------------------------------


@pytest.mark.parametrize("m", [PERSPECTIVE, ROTATED], ids=["persp", "rot"])
@pytest.mark.parametrize("mf", ["nearest_mipmap_nearest", "linear_mipmap_nearest"])
def test_level_selection_matches_gl(m: np.ndarray, mf: MinFilter) -> None:
    """MIPMAP_NEAREST: the level (told by its colour) is GL's away from 0.05 of k + ½."""
    tex, colours = coloured_levels()
    s = Sampler(mag_filter="linear", min_filter=mf)
    ref = gl(tex, s, m)
    rgba, lam = ours(tex, s, ref.uv[::-1])
    gl_level = np.searchsorted(colours[:, 0], ref.color[::-1][..., 0])
    our_level = np.searchsorted(colours[:, 0], unorm8(rgba)[..., 0])
    frac = np.mod(lam, 1.0)
    away = (np.abs(frac - 0.5) > 0.05) & (lam > 0.05)
    assert away.mean() > 0.5
    assert (gl_level == our_level)[away].all()


def test_trilinear_eight_bit_exact() -> None:
    """LINEAR_MIPMAP_LINEAR on RGBA8 coloured levels: bit-exact (truncated 8-bit mip weight)."""
    tex, _ = coloured_levels()
    s = Sampler(mag_filter="linear", min_filter="linear_mipmap_linear")
    ref = gl(tex, s, PERSPECTIVE)
    rgba, _ = ours(tex, s, ref.uv[::-1])
    assert (unorm8(rgba) == ref.color[::-1]).all()


@pytest.mark.parametrize("aniso", [4.0, 16.0])
def test_anisotropic_level_matches_gl(aniso: float) -> None:
    """With anisotropy llvmpipe reads one level ⌊½·fastlog2(P_min²)⌋ (its EWA filter; no
    cap by A: test_texture_ewa.test_level_from_the_minor_axis_without_cap)."""
    tex = level_texture()
    s = Sampler(mag_filter="linear", min_filter="linear_mipmap_linear", max_anisotropy=aniso)
    ref = gl(tex, s, ROTATED)
    rgba, lam = ours(tex, s, ref.uv[::-1])
    away = np.abs(lam - np.rint(lam)) > 1e-3
    assert away.mean() > 0.5
    assert np.abs(rgba[..., 0] - ref.value[::-1][..., 0])[away].max() <= 1e-6


def test_grazing_checker_within_two_lsb() -> None:
    """A trilinear checker on a grazing plane, our own float32 uvs: ≥ 99 % within 2/255."""
    n = 64
    i, j = np.meshgrid(np.arange(n), np.arange(n))
    checker = np.where(((i // 4) + (j // 4)) % 2 == 0, 230, 25).astype(np.uint8)
    tex = Texture.from_array(checker)
    s = Sampler(mag_filter="linear", min_filter="linear_mipmap_linear")
    m = np.array([[0.05, 0.0, -1.6], [0.0, 0.02, 0.05], [0.0, 0.03, 0.05]])
    ref = gl(tex, s, m, 64, 64)
    y, x = np.mgrid[0:64, 0:64]
    rgba, _ = ours(tex, s, uv_at_pixels(m, x, y))
    diff = np.abs(unorm8(rgba) - ref.color[::-1]).max(axis=-1)
    assert (diff <= 2).mean() >= 0.99
