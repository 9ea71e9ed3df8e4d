"""Level of detail: footprint, ρ, λ and the mip levels it selects (docs/conformance.md R9, R10).

Derivatives come in **uv units per pixel**, one row per fragment: (du/dx, dv/dx, du/dy,
dv/dy), as GLSL's dFdx(uv), dFdy(uv); they are scaled to level-0 texels here
(u = width·s, v = height·t, GL §8.14.1):

    P_x = √((w·∂s/∂x)² + (h·∂t/∂x)²)    P_y = √((w·∂s/∂y)² + (h·∂t/∂y)²)    ρ = max(P_x, P_y)

    exact     λ = log2 ρ                         (float64)
    llvmpipe  λ = ½·fastlog2(ρ²),  fastlog2(m·2^e) = e + (m − 1), m ∈ [1, 2)   (float32,
              as llvmpipe computes ρ² from float32 differences; exact at powers of two,
              up to 0.086/2 = 0.043 below log2 ρ in between)

then λ' = clamp(λ + lod_bias, min_lod, max_lod); in llvmpipe mode the bias is first put on
Mesa's grid, ⌊256·clamp(bias, −16, 16)⌋ / 256 (measured). Anisotropic filtering
(max_anisotropy A > 1), P_max = max(P_x, P_y), P_min = min(P_x, P_y):

    probes (EXT_texture_filter_anisotropic)  N = min(⌈P_max / P_min⌉, A) probes along the
        major axis, λ = log2(P_max / N) (exact) or ½·fastlog2(max(P_min², P_max² / A²))
        (llvmpipe mode: the clamp Mesa's code intends); where λ' ≤ 0 one probe is taken
    ewa (llvmpipe's filter, ``texture/ewa.py``)  λ = ½·fastlog2(P_min²) (exact: log2 P_min),
        measured: no ratio cap (Mesa's clamp test never fires), one filter, N = 1

Level selection (R10), q the last level: λ' ≤ 0 magnifies (mag_filter on level 0); else
    NEAREST, LINEAR                  level 0
    *_MIPMAP_NEAREST                 d = 0 if λ' ≤ ½ else ⌈λ' + ½⌉ − 1, clamped to q
    *_MIPMAP_LINEAR                  d1 = ⌊λ'⌋, d2 = d1 + 1 (both clamped to q),
                                     weight frac(λ') (0 when clamped)
    probes, llvmpipe mode            one level ⌊λ'⌋ (truncated), no blend between levels
    ewa (any filter)                 one level clamp(⌊λ'⌋, 0, q) (λ' ≤ 0: 0), no blend;
                                     level 0 when min_filter = mag_filter without mipmaps
                                     (llvmpipe computes no λ then), measured

Shapes: F fragments; derivs (F, 4); every output (F,).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rtgp_lab.texture.sampler import Sampler

F32 = np.float32


def fastlog2(x: np.ndarray) -> np.ndarray:
    """llvmpipe's lp_build_fast_log2 in float32: for x = m·2^e, m ∈ [1, 2): e + (m − 1).

    x ≤ 0 (and subnormal x) gives −inf: the footprint has no extent, λ magnifies.
    """
    x = np.asarray(x, dtype=F32)
    mant, expo = np.frexp(x)  # x = mant·2^expo, mant ∈ [0.5, 1)
    out = (expo - 1).astype(F32) + ((mant * F32(2)).astype(F32) - F32(1))
    return np.where(x >= np.finfo(F32).tiny, out, F32(-np.inf)).astype(F32)


@dataclass(frozen=True)
class Lod:
    """λ and the levels of every fragment.

    Attributes:
        rho: ρ (level-0 texels per pixel; P_max with anisotropy).
        lam_raw: λ before bias and clamps (log2 ρ; log2(P_max/N) with probes, log2 P_min
            with EWA).
        lam: λ' after bias and clamps.
        magnified: λ' ≤ 0.
        level_a, level_b: the level(s) read (level_b = level_a without a blend).
        weight: the blend weight of level_b (trilinear), 0 without a blend.
        n_probes: anisotropic probes N (1 without anisotropy).
        axis: (F, 2) the major axis in uv units (the derivative column with the larger P).
    """

    rho: np.ndarray
    lam_raw: np.ndarray
    lam: np.ndarray
    magnified: np.ndarray
    level_a: np.ndarray
    level_b: np.ndarray
    weight: np.ndarray
    n_probes: np.ndarray
    axis: np.ndarray


def footprint(
    derivs: np.ndarray, width: int, height: int, llvmpipe: bool
) -> tuple[np.ndarray, np.ndarray]:
    """P_x² and P_y² in level-0 texels² (float32 like llvmpipe, or float64)."""
    d: np.ndarray = np.asarray(derivs, dtype=F32 if llvmpipe else np.float64)
    if d.ndim != 2 or d.shape[1] != 4:
        raise ValueError(f"derivatives must be (F, 4) du/dx, dv/dx, du/dy, dv/dy, got {d.shape}")
    size = np.array([width, height, width, height], dtype=d.dtype)
    sq: np.ndarray = np.square(d * size)
    return sq[:, 0] + sq[:, 1], sq[:, 2] + sq[:, 3]


def compute_lod(derivs: np.ndarray, width: int, height: int, n_levels: int, s: Sampler) -> Lod:
    """ρ, λ and level selection for every fragment (module docstring).

    Args:
        derivs: (F, 4) du/dx, dv/dx, du/dy, dv/dy in uv units per pixel.
        width, height: level-0 size in texels.
        n_levels: number of levels of the texture (q = n_levels − 1).
        s: the sampler (lod mode, bias, clamps, filters, anisotropy).
    """
    llvm = s.lod == "llvmpipe"
    px2, py2 = footprint(derivs, width, height, llvm)
    d = np.asarray(derivs, dtype=np.float64)
    x_major = px2 >= py2
    axis = np.where(x_major[:, None], d[:, 0:2], d[:, 2:4])
    pmax2 = np.maximum(px2, py2)
    pmin2 = np.minimum(px2, py2)
    n_probes = np.ones(len(d), dtype=np.int64)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        if s.ewa:  # llvmpipe's EWA: λ from the minor axis, no cap (module docstring)
            lam_raw = (
                (fastlog2(pmin2) * F32(0.5)).astype(np.float64) if llvm else 0.5 * np.log2(pmin2)
            )
        elif s.probes:
            a = s.max_anisotropy
            ratio = np.sqrt(pmax2.astype(np.float64) / pmin2.astype(np.float64))
            ratio = np.where(np.isfinite(ratio), ratio, a)
            n_probes = np.clip(np.ceil(ratio - 1e-12), 1, np.floor(a)).astype(np.int64)
            if llvm:
                a2 = F32(a * a)
                clamped = np.where(pmax2 > pmin2 * a2, pmax2 / a2, pmin2).astype(F32)
                lam_raw = (fastlog2(clamped) * F32(0.5)).astype(np.float64)
            else:
                lam_raw = np.log2(np.sqrt(pmax2) / n_probes)
        elif llvm:
            lam_raw = (fastlog2(pmax2) * F32(0.5)).astype(np.float64)
        else:
            lam_raw = 0.5 * np.log2(pmax2)
    lam_raw = np.where(np.isnan(lam_raw), -np.inf, lam_raw)
    rho = np.sqrt(pmax2.astype(np.float64))
    if llvm:  # Mesa keeps the bias on a 1/256 grid in [−16, 16]; float32 add and clamps
        bias = np.floor(np.clip(s.lod_bias, -16.0, 16.0) * 256.0) / 256.0
        with np.errstate(invalid="ignore"):
            lam32 = lam_raw.astype(F32) + F32(bias)
        lam = np.clip(lam32, F32(s.min_lod), F32(s.max_lod)).astype(np.float64)
    else:
        lam = np.clip(lam_raw + s.lod_bias, s.min_lod, s.max_lod)
    # Probes only where the texture is minified: a magnified footprint is under a texel.
    n_probes = np.where(lam > 0.0, n_probes, 1)
    level_a, level_b, weight = select_levels(lam, s, n_levels)
    return Lod(rho, lam_raw, lam, lam <= 0.0, level_a, level_b, weight, n_probes, axis)


def select_levels(
    lam: np.ndarray, s: Sampler, n_levels: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(level_a, level_b, weight) from λ' (R10; module docstring)."""
    lam = np.asarray(lam, dtype=np.float64)
    q = n_levels - 1
    zeros = np.zeros(len(lam), dtype=np.int64)
    minified = lam > 0.0
    safe = np.where(minified & np.isfinite(lam), lam, 0.0)
    # One truncated level: EWA (unless llvmpipe computes no λ: no mipmaps, min = mag) and
    # the probes in llvmpipe mode on a mipmapped texture.
    ewa_levels = s.ewa and (s.mipmapped or s.min_filter != s.mag_filter)
    if ewa_levels or (s.probes and s.lod == "llvmpipe" and s.mipmapped):
        level = np.clip(np.trunc(safe), 0, q).astype(np.int64)
        level = np.where(minified, level, 0)
        if np.isposinf(lam).any():
            level = np.where(np.isposinf(lam), q, level)
        return level, level.copy(), np.zeros(len(lam))
    if not s.mipmapped:
        return zeros, zeros.copy(), np.zeros(len(lam))
    big = np.isposinf(lam)
    if s.min_filter.endswith("mipmap_nearest"):
        d = np.where(safe <= 0.5, 0, np.ceil(safe + 0.5) - 1)
        d = np.where(big, q, np.clip(d, 0, q)).astype(np.int64)
        d = np.where(minified, d, 0)
        return d, d.copy(), np.zeros(len(lam))
    d1 = np.floor(safe)
    frac = safe - d1
    d1 = np.where(big, q, d1)
    clamped = d1 >= q
    d1 = np.clip(d1, 0, q).astype(np.int64)
    d2 = np.minimum(d1 + 1, q)
    weight = np.where(clamped | ~minified, 0.0, frac)
    d1 = np.where(minified, d1, 0)
    d2 = np.where(minified & ~clamped, d2, d1)
    return d1, d2, weight
