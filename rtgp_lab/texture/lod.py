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
from numba import njit

from rtgp_lab.texture.kernel import P_LLVM_LOD, fastlog2_one, lod_at, sampler_row, select_one
from rtgp_lab.texture.sampler import Sampler

F32 = np.float32


def fastlog2(x: np.ndarray) -> np.ndarray:
    """llvmpipe's lp_build_fast_log2 in float32: for x = m·2^e, m ∈ [1, 2): e + (m − 1).

    x ≤ 0 (and subnormal x) gives −inf: the footprint has no extent, λ magnifies.
    """
    x = np.asarray(x, dtype=F32)
    out = np.empty(x.shape, dtype=F32)
    _fastlog2_all(x.reshape(-1), out.reshape(-1))
    return out


@njit(cache=True, error_model="numpy")
def _fastlog2_all(x, out):  # pragma: no cover - numba
    for k in range(x.shape[0]):
        out[k] = fastlog2_one(x[k])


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
    """ρ, λ and level selection for every fragment (module docstring; the equations are
    ``texture/kernel.py``'s ``lod_one`` and ``select_one``).

    Args:
        derivs: (F, 4) du/dx, dv/dx, du/dy, dv/dy in uv units per pixel.
        width, height: level-0 size in texels.
        n_levels: number of levels of the texture (q = n_levels − 1).
        s: the sampler (lod mode, bias, clamps, filters, anisotropy).
    """
    d = np.asarray(derivs, dtype=np.float64)
    if d.ndim != 2 or d.shape[1] != 4:
        raise ValueError(f"derivatives must be (F, 4) du/dx, dv/dx, du/dy, dv/dy, got {d.shape}")
    n = len(d)
    values, ints, axis = np.empty((n, 4)), np.empty((n, 3), dtype=np.int64), np.empty((n, 2))
    _lod_all(np.ascontiguousarray(d), width, height, n_levels, sampler_row(s), values, ints, axis)
    lam = values[:, 2]
    return Lod(values[:, 0], values[:, 1], lam, lam <= 0.0, ints[:, 0], ints[:, 1],
               values[:, 3], ints[:, 2], axis)  # fmt: skip


@njit(cache=True, error_model="numpy")
def _lod_all(d, width, height, n_levels, p, values, ints, axis):  # pragma: no cover - numba
    llvm = p[P_LLVM_LOD] != 0.0
    for k in range(d.shape[0]):
        rho, lam_raw, lam, level_a, level_b, weight, probes, au, av = lod_at(
            d[k, 0], d[k, 1], d[k, 2], d[k, 3], width, height, n_levels, p, llvm
        )
        values[k, 0], values[k, 1], values[k, 2], values[k, 3] = rho, lam_raw, lam, weight
        ints[k, 0], ints[k, 1], ints[k, 2] = level_a, level_b, probes
        axis[k, 0], axis[k, 1] = au, av


def select_levels(
    lam: np.ndarray, s: Sampler, n_levels: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(level_a, level_b, weight) from λ' (R10; module docstring)."""
    lam = np.ascontiguousarray(lam, dtype=np.float64)
    a, b, w = np.empty(len(lam), np.int64), np.empty(len(lam), np.int64), np.empty(len(lam))
    _select_all(lam, n_levels, sampler_row(s), a, b, w)
    return a, b, w


@njit(cache=True, error_model="numpy")
def _select_all(lam, n_levels, p, a, b, w):  # pragma: no cover - numba
    for k in range(lam.shape[0]):
        a[k], b[k], w[k] = select_one(lam[k], n_levels, p)
