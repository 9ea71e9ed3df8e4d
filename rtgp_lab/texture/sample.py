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

from rtgp_lab.texture.ewa import Ellipses, ewa_filter
from rtgp_lab.texture.image import Texture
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
        """The record as named columns (SAMPLE_COLUMNS), ready for a trace table."""
        lod, a, b = self.lod, self.taps_a, self.taps_b
        cols: dict[str, np.ndarray] = {
            "u": self.uv[:, 0], "v": self.uv[:, 1],
            "dudx": self.derivs[:, 0], "dvdx": self.derivs[:, 1],
            "dudy": self.derivs[:, 2], "dvdy": self.derivs[:, 3],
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
        for k, c in enumerate("abcf"):
            cols[f"ewa_{c}"] = e.coefficients[:, k]
        cols["ewa_texels"], cols["ewa_sum_w"] = e.texels, e.sum_w
        return {k: np.ascontiguousarray(v) for k, v in cols.items()}


def uses_eight_bit(texture: Texture, sampler: Sampler) -> bool:
    """llvmpipe's 8-bit path: RGBA8, wraps REPEAT / CLAMP_TO_EDGE, no anisotropy."""
    simple = ("repeat", "clamp_to_edge")
    return (
        sampler.precision == "llvmpipe"
        and texture.format == "rgba8"
        and sampler.wrap_s in simple
        and sampler.wrap_t in simple
        and sampler.max_anisotropy <= 1.0
    )


def lerp8(a: np.ndarray, b: np.ndarray, w: np.ndarray) -> np.ndarray:
    """a + (((b − a)·w + 128) >> 8) on int64 unorm8 values, w ∈ [0, 256]."""
    return a + (((b - a) * w + 128) >> 8)


def _fetch(
    texture: Texture, k: int, i: np.ndarray, j: np.ndarray, s: Sampler, eight_bit: bool
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Texels at unwrapped (i, j) of level k: (values (n, 4), wrapped i, wrapped j)."""
    h, w = texture.levels[k].shape[:2]
    wi, wj = wrap(i, w, s.wrap_s), wrap(j, h, s.wrap_t)
    border = (wi < 0) | (wj < 0)
    level = texture.levels[k]
    texels = level[np.maximum(wj, 0), np.maximum(wi, 0)]
    if eight_bit:
        bc = np.rint(np.clip(s.border_color, 0, 1) * 255).astype(np.int64)
        values = np.where(border[:, None], bc, texels.astype(np.int64))
    else:
        scale = 255.0 if texture.format == "rgba8" else 1.0
        values = np.where(border[:, None], np.asarray(s.border_color), texels / scale)
    return values, np.where(border, -1, wi), np.where(border, -1, wj)


def filter_level(
    texture: Texture, k: int, uv: np.ndarray, linear: bool, s: Sampler, eight_bit: bool
) -> tuple[np.ndarray, LevelTaps]:
    """NEAREST or LINEAR on level k at uv (n, 2): values (n, 4) and the taps.

    Values are int64 unorm8 on the 8-bit path, float64 texel values otherwise.
    """
    h, w = texture.levels[k].shape[:2]
    if eight_bit:
        uv32 = np.asarray(uv, dtype=F32)
        u, v = uv32[:, 0] * F32(w), uv32[:, 1] * F32(h)
    else:
        u, v = uv[:, 0] * float(w), uv[:, 1] * float(h)
    n = len(uv)
    if not linear:
        i, j = np.floor(u).astype(np.int64), np.floor(v).astype(np.int64)
        values, wi, wj = _fetch(texture, k, i, j, s, eight_bit)
        return values, LevelTaps(wi, wj, wi.copy(), wj.copy(), np.zeros(n), np.zeros(n))
    half = F32(0.5) if eight_bit else 0.5
    us, vs = u - half, v - half
    fi, fj = np.floor(us), np.floor(vs)
    alpha, beta = us - fi, vs - fj
    i0, j0 = fi.astype(np.int64), fj.astype(np.int64)
    t00, wi0, wj0 = _fetch(texture, k, i0, j0, s, eight_bit)
    t10, wi1, _ = _fetch(texture, k, i0 + 1, j0, s, eight_bit)
    t01, _, wj1 = _fetch(texture, k, i0, j0 + 1, s, eight_bit)
    t11, _, _ = _fetch(texture, k, i0 + 1, j0 + 1, s, eight_bit)
    if eight_bit:
        wa = np.rint(alpha.astype(np.float64) * 256).astype(np.int64)
        wb = np.rint(beta.astype(np.float64) * 256).astype(np.int64)
        top = lerp8(t00, t10, wa[:, None])
        bottom = lerp8(t01, t11, wa[:, None])
        values = lerp8(top, bottom, wb[:, None])
        return values, LevelTaps(wi0, wj0, wi1, wj1, wa / 256.0, wb / 256.0)
    a, b = alpha.astype(np.float64)[:, None], beta.astype(np.float64)[:, None]
    values = (1 - a) * (1 - b) * t00 + a * (1 - b) * t10 + (1 - a) * b * t01 + a * b * t11
    return values, LevelTaps(wi0, wj0, wi1, wj1, a[:, 0], b[:, 0])


def level_filter_linear(s: Sampler, magnified: np.ndarray) -> np.ndarray:
    """Per fragment: is the within-level filter LINEAR (mag_filter or min_filter's first)?"""
    min_linear = s.min_filter.startswith("linear")
    return np.where(magnified, s.mag_filter == "linear", min_linear)


def _sample_levels(
    texture: Texture, s: Sampler, uv: np.ndarray, lod: Lod, eight_bit: bool
) -> tuple[np.ndarray, LevelTaps, LevelTaps]:
    """One probe at uv for every fragment: filtered level_a, level_b and their blend."""
    n = len(uv)
    linear = level_filter_linear(s, lod.magnified)
    dtype = np.int64 if eight_bit else np.float64
    out_a = np.zeros((n, 4), dtype=dtype)
    out_b = np.zeros((n, 4), dtype=dtype)
    taps = []
    for levels, out in ((lod.level_a, out_a), (lod.level_b, out_b)):
        t = LevelTaps.empty(n)
        for k in np.unique(levels):
            for lin in (False, True):
                sel = np.flatnonzero((levels == k) & (linear == lin))
                if len(sel) == 0:
                    continue
                values, tp = filter_level(texture, int(k), uv[sel], lin, s, eight_bit)
                out[sel] = values
                for name in ("i0", "j0", "i1", "j1", "alpha", "beta"):
                    getattr(t, name)[sel] = getattr(tp, name)
        taps.append(t)
    if eight_bit:
        w8 = np.floor(lod.weight * 256).astype(np.int64)
        rgba = lerp8(out_a, out_b, w8[:, None]).astype(np.float64) / 255.0
    else:
        f = lod.weight[:, None]
        rgba = ((1 - f) * out_a + f * out_b).astype(np.float64)
    return rgba, taps[0], taps[1]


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
    lod = compute_lod(derivs, texture.width, texture.height, texture.n_levels, sampler)
    eight_bit = uses_eight_bit(texture, sampler)
    none = Ellipses.empty(len(uv))
    if sampler.ewa:
        return _sample_ewa(texture, sampler, uv, derivs, lod)
    probes = lod.n_probes
    if probes.max(initial=1) <= 1:
        rgba, ta, tb = _sample_levels(texture, sampler, uv, lod, eight_bit)
        return Samples(rgba, uv, derivs, lod, ta, tb, eight_bit, none)
    # Anisotropic: N probes along the major axis, averaged; the taps recorded are those of
    # the probe nearest the centre.
    rgba = np.zeros((len(uv), 4))
    ta, tb = LevelTaps.empty(len(uv)), LevelTaps.empty(len(uv))
    for n in np.unique(probes):
        sel = np.flatnonzero(probes == n)
        sub = _subset(lod, sel)
        for k in range(int(n)):
            offset = probe_offsets(int(n))[k]
            c, pa, pb = _sample_levels(
                texture, sampler, uv[sel] + offset * lod.axis[sel], sub, eight_bit
            )
            rgba[sel] += c / n
            if k == int(n) // 2:
                for dst, src in ((ta, pa), (tb, pb)):
                    for name in ("i0", "j0", "i1", "j1", "alpha", "beta"):
                        getattr(dst, name)[sel] = getattr(src, name)
    return Samples(rgba, uv, derivs, lod, ta, tb, eight_bit, none)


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


def _subset(lod: Lod, sel: np.ndarray) -> Lod:
    return Lod(*(getattr(lod, f)[sel] for f in Lod.__dataclass_fields__))
