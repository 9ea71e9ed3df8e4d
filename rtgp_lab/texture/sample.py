"""Texture sampling: filters on one level, the blend between levels, anisotropic filters.

For a level of size (w_k, h_k) and a sample at uv = (s, t) (docs/conformance.md R12):

    u = w_k·s, v = h_k·t
    NEAREST   i = ⌊u⌋, j = ⌊v⌋, result τ_ij
    LINEAR    i0 = ⌊u − ½⌋, i1 = i0 + 1, α = frac(u − ½); likewise j0, j1, β;
              result (1−α)(1−β)τ00 + α(1−β)τ10 + (1−α)βτ01 + αβτ11

texel indices wrapped per axis (R11; −1 = border colour), and between levels (trilinear)
(1 − f)·c_a + f·c_b. With ``precision = "llvmpipe"`` an RGBA8 texture whose wrap modes are
both REPEAT or CLAMP_TO_EDGE and that has no anisotropy takes llvmpipe's 8-bit ("AoS") path,
measured bit-exact against it:

    u, v in float32;  w_α = round(256·α), w_β = round(256·β)       bilinear weights, 8 bits
    lerp8(a, b, w) = a + (((b − a)·w + 128) >> 8)                   on unorm8 values
    result = lerp8(lerp8(τ00, τ10, w_α), lerp8(τ01, τ11, w_α), w_β)
    mip blend lerp8(c_a, c_b, ⌊256·f⌋)                             (truncated weight)

Every other case (float textures, other wrap modes, ``precision = "float"``) is float64
throughout (llvmpipe uses float32 there: within 1/255 after RGBA8 rounding, ~1e-5 of pixels
differ by one). Anisotropic filtering (max_anisotropy > 1) is one of

    ewa     llvmpipe's filter (the default): a Gaussian-weighted average of the texels of
            one level inside the footprint's ellipse (``texture/ewa.py``, bit-exact)
    probes  N probes at uv + ((k + ½)/N − ½)·axis, k = 0 .. N − 1, along the major axis of
            the footprint, averaged (EXT_texture_filter_anisotropic's description)

Shapes: F fragments; uv (F, 2) and derivs (F, 4) in uv units per pixel (du/dx, dv/dx,
du/dy, dv/dy); results (F, 4) float64 RGBA, texel values (RGBA8 divided by 255).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from rtgp_lab.texture.ewa import Ellipses, ewa_filter
from rtgp_lab.texture.image import Texture
from rtgp_lab.texture.kernel import P_EIGHT_BIT, eight_bit, filter_one, sample_one, sampler_row
from rtgp_lab.texture.lod import Lod, compute_lod
from rtgp_lab.texture.sampler import Sampler, wrap

F32 = np.float32
#: The texture_samples columns this module fills, in order (see ``Samples.columns``).
SAMPLE_COLUMNS: tuple[str, ...] = (
    "u", "v", "dudx", "dvdx", "dudy", "dvdy", "rho", "lam_raw", "lam", "magnified",
    "level_a", "level_b", "weight", "n_probes",
    "i0_a", "j0_a", "i1_a", "j1_a", "alpha_a", "beta_a",
    "i0_b", "j0_b", "i1_b", "j1_b", "alpha_b", "beta_b",
    "r", "g", "b", "a",
    "ewa_a", "ewa_b", "ewa_c", "ewa_f", "ewa_texels", "ewa_sum_w",
)  # fmt: skip
#: Its integer columns, int32: a level is under 16, a probe count 16 at most and a texel
#: index under the largest texture side, MAX_SIDE (texture/image.py).
INT_COLUMNS: tuple[str, ...] = (
    "level_a", "level_b", "n_probes", "i0_a", "j0_a", "i1_a", "j1_a",
    "i0_b", "j0_b", "i1_b", "j1_b", "ewa_texels",
)  # fmt: skip


@dataclass(frozen=True)
class LevelTaps:
    """Where one level was read, per fragment (−1 rows where the level was not read).

    i0, j0, i1, j1 are wrapped texel indices (−1 also marks the border colour); alpha,
    beta the bilinear weights actually used (w/256 on the 8-bit path, 0 for NEAREST). With
    the EWA filter they are the corners of the ellipse's bounding box, wrapped, and α = β = 0.
    """

    i0: np.ndarray
    j0: np.ndarray
    i1: np.ndarray
    j1: np.ndarray
    alpha: np.ndarray
    beta: np.ndarray

    @classmethod
    def empty(cls, n: int) -> LevelTaps:
        neg = np.full(n, -1, dtype=np.int64)
        return cls(neg, neg.copy(), neg.copy(), neg.copy(), np.zeros(n), np.zeros(n))


@dataclass(frozen=True)
class Samples:
    """The result of ``sample`` and its whole derivation, one row per fragment."""

    rgba: np.ndarray  # (F, 4) float64
    uv: np.ndarray  # (F, 2)
    derivs: np.ndarray  # (F, 4)
    lod: Lod
    taps_a: LevelTaps
    taps_b: LevelTaps
    eight_bit: bool  # the llvmpipe 8-bit path was used
    ellipses: Ellipses  # the EWA filter's record (zeros where it did not run)

    def columns(self) -> dict[str, np.ndarray]:
        """The record as named columns (SAMPLE_COLUMNS): views of its arrays where they are
        contiguous (a trace table makes any other contiguous,
        ``pipeline/texturing.samples_table``). The (F, k) uvs and derivatives are transposed
        first: one pass over them, where taking k strided columns one at a time read every
        row k times (concatenating 8 such columns of 210,000 rows: 7 ms, against 1 ms)."""
        lod, a, b = self.lod, self.taps_a, self.taps_b
        uv, derivs = np.ascontiguousarray(self.uv.T), np.ascontiguousarray(self.derivs.T)
        cols: dict[str, np.ndarray] = {
            "u": uv[0], "v": uv[1], "dudx": derivs[0], "dvdx": derivs[1],
            "dudy": derivs[2], "dvdy": derivs[3],
            "rho": lod.rho, "lam_raw": lod.lam_raw, "lam": lod.lam,
            "magnified": lod.magnified, "level_a": lod.level_a, "level_b": lod.level_b,
            "weight": lod.weight, "n_probes": lod.n_probes,
        }  # fmt: skip
        for suffix, t in (("a", a), ("b", b)):
            for name in ("i0", "j0", "i1", "j1", "alpha", "beta"):
                cols[f"{name}_{suffix}"] = getattr(t, name)
        for k, c in enumerate("rgba"):
            cols[c] = self.rgba[:, k]
        e = self.ellipses
        coefficients = np.ascontiguousarray(e.coefficients.T)
        for k, c in enumerate("abcf"):
            cols[f"ewa_{c}"] = coefficients[k]
        cols["ewa_texels"], cols["ewa_sum_w"] = e.texels, e.sum_w
        for name in INT_COLUMNS:  # (levels, probes, texel indices, counts: int32 in a trace)
            cols[name] = cols[name].astype(np.int32, copy=False)
        return cols


def uses_eight_bit(texture: Texture, sampler: Sampler) -> bool:
    """llvmpipe's 8-bit path: RGBA8, wraps REPEAT / CLAMP_TO_EDGE, no anisotropy."""
    return eight_bit(texture, sampler)


def filter_level(
    texture: Texture, k: int, uv: np.ndarray, linear: bool, s: Sampler, eight_bit: bool
) -> tuple[np.ndarray, LevelTaps]:
    """NEAREST or LINEAR on level k at uv (n, 2): values (n, 4) and the taps
    (``texture/kernel.py``'s ``filter_one`` per row).

    Values are int64 unorm8 on the 8-bit path, float64 texel values otherwise.
    """
    texels, table = texture.packed
    p = sampler_row(s, texture)
    p[P_EIGHT_BIT] = eight_bit
    uv = np.ascontiguousarray(uv, dtype=np.float64).reshape(-1, 2)
    n = len(uv)
    values, taps, weights = np.empty((n, 4)), np.empty((n, 4), np.int64), np.empty((n, 2))
    _filter_all(texels, table[k], uv, bool(linear), p, values, taps, weights)
    out = values.astype(np.int64) if eight_bit else values
    return out, LevelTaps(taps[:, 0], taps[:, 1], taps[:, 2], taps[:, 3], weights[:, 0],
                          weights[:, 1])  # fmt: skip


@njit(cache=True, error_model="numpy")
def _filter_all(texels, level, uv, linear, p, values, taps, weights):  # pragma: no cover
    lv = (level[0], level[1], level[2])
    for k in range(uv.shape[0]):
        f = filter_one(texels, lv, uv[k, 0], uv[k, 1], linear, p)
        values[k, 0], values[k, 1], values[k, 2], values[k, 3] = f[0], f[1], f[2], f[3]
        taps[k, 0], taps[k, 1], taps[k, 2], taps[k, 3] = f[4], f[5], f[6], f[7]
        weights[k, 0], weights[k, 1] = f[8], f[9]


def level_filter_linear(s: Sampler, magnified: np.ndarray) -> np.ndarray:
    """Per fragment: is the within-level filter LINEAR (mag_filter or min_filter's first)?"""
    min_linear = s.min_filter.startswith("linear")
    return np.where(magnified, s.mag_filter == "linear", min_linear)


@njit(cache=True, parallel=True, error_model="numpy")
def _sample_all(texels, table, uv, derivs, p, rgba, lod_f, lod_i, axis, taps, weights):
    """``sample_one`` for every fragment k into column k of each output (one row per value,
    so that a trace takes each value's row as a contiguous column); taps (8, F) and weights
    (4, F) hold level_a's then level_b's. Fragments are independent: split between the
    threads."""  # pragma: no cover - numba
    for k in prange(uv.shape[0]):
        c, lod, ta, tb = sample_one(texels, table, 0, table.shape[0], uv[k, 0], uv[k, 1],
                                    derivs[k, 0], derivs[k, 1], derivs[k, 2], derivs[k, 3],
                                    p)  # fmt: skip
        rgba[0, k], rgba[1, k], rgba[2, k], rgba[3, k] = c
        lod_f[0, k], lod_f[1, k], lod_f[2, k], lod_f[3, k] = lod[0], lod[1], lod[2], lod[5]
        lod_i[0, k], lod_i[1, k], lod_i[2, k] = lod[3], lod[4], lod[6]
        axis[0, k], axis[1, k] = lod[7], lod[8]
        taps[0, k], taps[1, k], taps[2, k], taps[3, k] = ta[0], ta[1], ta[2], ta[3]
        taps[4, k], taps[5, k], taps[6, k], taps[7, k] = tb[0], tb[1], tb[2], tb[3]
        weights[0, k], weights[1, k], weights[2, k], weights[3, k] = ta[4], ta[5], tb[4], tb[5]


def sample(texture: Texture, sampler: Sampler, uv: np.ndarray, derivs: np.ndarray) -> Samples:
    """Sample ``texture`` at uv (F, 2) with derivatives (F, 4) (uv units per pixel).

    Returns:
        Samples: the RGBA results (F, 4) float64 and the whole derivation (λ, levels,
        trilinear weight, taps of both levels, probe count).
    """
    uv = np.asarray(uv, dtype=np.float64)
    derivs = np.asarray(derivs, dtype=np.float64)
    if uv.ndim != 2 or uv.shape[1] != 2:
        raise ValueError(f"sample: uv must be (F, 2), got {uv.shape}")
    if derivs.shape != (len(uv), 4):
        raise ValueError(f"sample: derivs must be ({len(uv)}, 4), got {derivs.shape}")
    if sampler.ewa:
        lod = compute_lod(derivs, texture.width, texture.height, texture.n_levels, sampler)
        return _sample_ewa(texture, sampler, uv, derivs, lod)
    # numba's threading layer, before the parallel kernel (imported here: the pipeline
    # package imports this module).
    from rtgp_lab.pipeline import threads  # noqa: F401

    n = len(uv)
    texels, table = texture.packed
    # One row per value (``_sample_all``): the record's columns are contiguous rows, and
    # rgba and the axis (F, k) views of them.
    rgba, lod_f, axis, weights = (
        np.empty((4, n)),
        np.empty((4, n)),
        np.empty((2, n)),
        np.empty((4, n)),
    )
    lod_i, taps = np.empty((3, n), np.int64), np.empty((8, n), np.int64)
    _sample_all(texels, table, np.ascontiguousarray(uv), np.ascontiguousarray(derivs),
                sampler_row(sampler, texture), rgba, lod_f, lod_i, axis, taps, weights)  # fmt: skip
    lam = lod_f[2]
    lod = Lod(lod_f[0], lod_f[1], lam, lam <= 0.0, lod_i[0], lod_i[1], lod_f[3], lod_i[2], axis.T)
    ta = LevelTaps(taps[0], taps[1], taps[2], taps[3], weights[0], weights[1])
    tb = LevelTaps(taps[4], taps[5], taps[6], taps[7], weights[2], weights[3])
    return Samples(rgba.T, uv, derivs, lod, ta, tb, uses_eight_bit(texture, sampler),
                   Ellipses.empty(n))  # fmt: skip


def _sample_ewa(
    texture: Texture, s: Sampler, uv: np.ndarray, derivs: np.ndarray, lod: Lod
) -> Samples:
    """llvmpipe's EWA filter on level_a (``texture/ewa.py``); its taps are the ellipse's
    bounding box. Footprints it refuses (not finite, huge) take LINEAR on the level."""
    rgba, ellipses = ewa_filter(texture, s, uv, derivs, lod.level_a)
    box = ellipses.box
    taps = LevelTaps.empty(len(uv))
    for k in np.unique(lod.level_a):
        sel = np.flatnonzero(lod.level_a == k)
        h, w = texture.levels[k].shape[:2]
        taps.i0[sel], taps.i1[sel] = wrap(box[sel, 0], w, s.wrap_s), wrap(box[sel, 2], w, s.wrap_s)
        taps.j0[sel], taps.j1[sel] = wrap(box[sel, 1], h, s.wrap_t), wrap(box[sel, 3], h, s.wrap_t)
        fallback = sel[ellipses.texels[sel] == 0]
        if len(fallback):
            values, tp = filter_level(texture, int(k), uv[fallback], True, s, False)
            rgba[fallback] = values
            for name in ("i0", "j0", "i1", "j1", "alpha", "beta"):
                getattr(taps, name)[fallback] = getattr(tp, name)
    tb = LevelTaps(*(getattr(taps, f).copy() for f in LevelTaps.__dataclass_fields__))
    return Samples(rgba, uv, derivs, lod, taps, tb, False, ellipses)


def probe_offsets(n: int) -> np.ndarray:
    """(n,) where the anisotropic probes sit along the major axis: (k + ½)/n − ½."""
    return (np.arange(n) + 0.5) / n - 0.5
