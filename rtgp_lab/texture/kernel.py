"""The texture equations of one sample, as scalar functions: the implementation.

Every texture lookup of the lab runs through these functions: the vectorized API of
``lod.py``, ``sample.py`` and ``quad.py`` loops over them (one fragment per iteration) for
the recording driver, the texture view and the studies, and the streaming driver
(pipeline/stream.py) calls them per fragment inside its kernel. One implementation, so
traced and untraced frames give the same bits. The equations are those of the module
docstrings of lod.py (ρ, λ, levels), sampler.py (wrap), sample.py (filters, llvmpipe's 8-bit
path) and quad.py (uv at a pixel centre).

A sampler is handed to the kernels as one float64 row (``sampler_row``, columns P_*), a
texture as its levels packed into one flat array with a (levels, 3) table of (offset, width,
height) (``Texture.packed``). Scalars in, scalars out: numba inlines them, and a kernel that
loads a draw's sampler row into a tuple once pays nothing per fragment for it. The small
equations are inlined into their callers; ``levels_one``, ``lod_of`` and ``sample_at`` are
compiled once and called: numba inlines before it infers types, and the sampler's fetches
inlined into the streaming kernel made its compilation minutes long. On the 8-bit path the
four channels are filtered at once, as the 16-bit lanes of one integer (``lerp8``).

The compiled ones allocate nothing and are built without numba's reference counting
(``NO_REFCOUNT``). With it, every call counted its array arguments up on entry and down on
exit: atomic adds on one shared counter per array, which the two threads of the streaming
kernel fought over a fragment at a time. A probe cost 88 ns on one thread and 64 ns a
probe on two; without the counts, 70 and 36.
"""

from __future__ import annotations

import functools
import math
from typing import Any

import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.extending import intrinsic

from rtgp_lab.texture.image import Texture
from rtgp_lab.texture.sampler import BORDER, WRAP_CODES, Sampler

#: The option that builds a function without numba's reference counting (``_nrt``, not in
#: numba's typed signature): for the compiled ones here and the streaming kernel's span
#: functions, which allocate nothing (module docstring).
NO_REFCOUNT: dict[str, Any] = {"_nrt": False}

F32 = np.float32
_TINY32 = F32(np.finfo(np.float32).tiny)

_REPEAT = WRAP_CODES["repeat"]
_MIRRORED_REPEAT = WRAP_CODES["mirrored_repeat"]
_CLAMP_TO_EDGE = WRAP_CODES["clamp_to_edge"]
_CLAMP_TO_BORDER = WRAP_CODES["clamp_to_border"]

#: Columns of a sampler row (``sampler_row``).
(P_WRAP_S, P_WRAP_T, P_MAG_LINEAR, P_MIN_LINEAR, P_MIPMAP, P_LLVM_LOD, P_EWA, P_PROBES,
 P_ANISO, P_BIAS, P_MIN_LOD, P_MAX_LOD, P_ONE_LEVEL, P_EIGHT_BIT, P_BORDER) = range(15)  # fmt: skip
#: Row length: P_BORDER .. P_BORDER + 3 hold the border colour (float), the next four its
#: unorm8 value (the 8-bit path), then the float scale of the texels (255 for rgba8).
P_BORDER8 = P_BORDER + 4
P_SCALE = P_BORDER8 + 4
N_PARAMS = P_SCALE + 1
#: P_MIPMAP codes: the minification filter reads one level, the nearest level, or two.
MIP_NONE, MIP_NEAREST, MIP_LINEAR = 0, 1, 2


def eight_bit(texture: Texture, sampler: Sampler) -> bool:
    """llvmpipe's 8-bit path: RGBA8, wraps REPEAT / CLAMP_TO_EDGE, no anisotropy."""
    return _eight_bit(texture.format, sampler)


def _eight_bit(texture_format: str, sampler: Sampler) -> bool:
    """``eight_bit`` of a texture of that format."""
    simple = ("repeat", "clamp_to_edge")
    return (
        sampler.precision == "llvmpipe"
        and texture_format == "rgba8"
        and sampler.wrap_s in simple
        and sampler.wrap_t in simple
        and sampler.max_anisotropy <= 1.0
    )


def sampler_row(sampler: Sampler, texture: Texture | None = None) -> np.ndarray:
    """The (N_PARAMS,) float64 row the kernels read for ``sampler`` on ``texture`` (None:
    λ and levels only; the texel path is then float, RGBA8 scale): a copy of the one made
    for that sampler and texture format (a frame's draw tables ask for each textured draw's
    row every frame: 10-30 µs each, made afresh)."""
    texture_format = None if texture is None else texture.format
    try:
        return _sampler_row(sampler, texture_format).copy()
    except TypeError:  # (a field that cannot be hashed, a list of a border colour)
        return _sampler_row.__wrapped__(sampler, texture_format).copy()


@functools.lru_cache(maxsize=1024)
def _sampler_row(s: Sampler, texture_format: str | None) -> np.ndarray:
    """``sampler_row`` for a texture of that format (None: no texture)."""
    row = np.zeros(N_PARAMS)
    row[P_WRAP_S], row[P_WRAP_T] = WRAP_CODES[s.wrap_s], WRAP_CODES[s.wrap_t]
    row[P_MAG_LINEAR] = s.mag_filter == "linear"
    row[P_MIN_LINEAR] = s.min_filter.startswith("linear")
    row[P_MIPMAP] = (
        MIP_NONE if not s.mipmapped else
        MIP_NEAREST if s.min_filter.endswith("mipmap_nearest") else MIP_LINEAR
    )  # fmt: skip
    row[P_LLVM_LOD] = s.lod == "llvmpipe"
    row[P_EWA], row[P_PROBES], row[P_ANISO] = s.ewa, s.probes, s.max_anisotropy
    # Mesa keeps the bias on a 1/256 grid in [−16, 16] (lod.py); exact mode adds it as is.
    llvm_bias = math.floor(min(max(s.lod_bias, -16.0), 16.0) * 256.0) / 256.0
    row[P_BIAS] = llvm_bias if s.lod == "llvmpipe" else s.lod_bias
    row[P_MIN_LOD], row[P_MAX_LOD] = s.min_lod, s.max_lod
    # One truncated level: EWA (unless llvmpipe computes no λ: no mipmaps, min = mag) and
    # the probes in llvmpipe mode on a mipmapped texture.
    ewa_levels = s.ewa and (s.mipmapped or s.min_filter != s.mag_filter)
    row[P_ONE_LEVEL] = ewa_levels or (s.probes and s.lod == "llvmpipe" and s.mipmapped)
    row[P_EIGHT_BIT] = texture_format is not None and _eight_bit(texture_format, s)
    row[P_BORDER : P_BORDER + 4] = s.border_color
    row[P_BORDER8 : P_BORDER8 + 4] = np.rint(np.clip(s.border_color, 0, 1) * 255)
    row[P_SCALE] = 255.0 if texture_format in (None, "rgba8") else 1.0
    row.setflags(write=False)  # (the callers get copies)
    return row


@njit(cache=True, error_model="numpy", inline="always")
def wrap_one(i, n, mode, pow2=False):  # pragma: no cover - numba
    """A texel coordinate i wrapped into a level of size n (sampler.py), BORDER outside.
    ``pow2``: the caller knows n to be a power of two, so no mode divides (and a loop of
    wraps runs several at a time: a division can fault, so the compiler cannot run it for
    lanes whose branch is not taken)."""
    if mode == _REPEAT:  # i mod n (floored); for a power of two, the low bits of i
        return i & (n - 1) if pow2 or n & (n - 1) == 0 else i % n
    if mode == _MIRRORED_REPEAT:
        a = (i & (2 * n - 1) if pow2 else i % (2 * n)) - n
        return (n - 1) - (a if a >= 0 else -(1 + a))
    if mode == _CLAMP_TO_EDGE:
        return min(max(i, 0), n - 1)
    if mode == _CLAMP_TO_BORDER:
        c = min(max(i, -1), n)
        return BORDER if c < 0 or c >= n else c
    m = i if i >= 0 else -(1 + i)  # mirror_clamp_to_edge
    return min(max(m, 0), n - 1)


@intrinsic
def _f32_bits(typingctx, x):  # pragma: no cover - numba typing
    """The bits of a float32 as a uint32 (an LLVM bitcast: no memory, no call)."""
    if x != types.float32:
        return None

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.IntType(32))

    return types.uint32(types.float32), codegen


#: 2^−23, the weight of a float32 mantissa's lowest bit.
_ULP1 = F32(2.0**-23)


@njit(cache=True, error_model="numpy", inline="always")
def fastlog2_one(x):  # pragma: no cover - numba
    """llvmpipe's fast log2 of a float32 x = m·2^e, m ∈ [1, 2): e + (m − 1), in float32;
    −inf where x is not a normal positive number (no footprint: λ magnifies), +inf at +inf.

    e and m − 1 are read off x's bits (exponent field − 127; mantissa field · 2^−23, exact
    in float32): no call (``math.frexp`` was one), so a loop of it runs several at a time.
    Equal to e + (m − 1) from frexp for every one of the 2^32 float32 values."""
    if not x >= _TINY32:
        return F32(-np.inf)
    if x == np.inf:
        return F32(np.inf)
    # (numba passes the typing context: mypy sees one argument missing)
    bits: Any = _f32_bits(F32(x))  # type: ignore[call-arg]
    return F32(np.int64(bits >> np.uint32(23)) - 127) + F32(bits & np.uint32(0x7FFFFF)) * _ULP1


@njit(cache=True, error_model="numpy", inline="always")
def lod_one(d0, d1, d2, d3, width, height, p, llvm):  # pragma: no cover - numba
    """ρ, λ and the probe count of one fragment from its derivatives (lod.py's docstring).

    Args:
        d0, d1, d2, d3: du/dx, dv/dx, du/dy, dv/dy in uv units per pixel.
        width, height: level-0 size in texels.
        p: the sampler row (``sampler_row``) as a tuple.
        llvm: p[P_LLVM_LOD] != 0, llvmpipe's float32 λ (an argument, so that a caller for
            which it is a constant compiles one branch: without the exact path's log2
            calls, a loop of it runs several fragments at a time).

    Returns:
        (ρ, λ_raw, λ', probes, axis_u, axis_v): axis is the derivative column with the
        larger footprint (uv units).
    """
    if llvm:  # float32, as llvmpipe computes ρ² from float32 differences
        w32, h32 = F32(width), F32(height)
        sx, tx, sy, ty = F32(d0) * w32, F32(d1) * h32, F32(d2) * w32, F32(d3) * h32
        px2, py2 = np.float64(sx * sx + tx * tx), np.float64(sy * sy + ty * ty)
    else:
        sx, tx, sy, ty = d0 * width, d1 * height, d2 * width, d3 * height
        px2, py2 = sx * sx + tx * tx, sy * sy + ty * ty
    if px2 >= py2:
        axis_u, axis_v = d0, d1
    else:
        axis_u, axis_v = d2, d3
    if np.isnan(px2) or np.isnan(py2):  # numpy's maximum and minimum propagate NaN
        pmax2 = pmin2 = np.nan
    else:
        pmax2, pmin2 = max(px2, py2), min(px2, py2)
    probes = 1
    if p[P_EWA] != 0.0:  # llvmpipe's EWA: λ from the minor axis, no cap
        lam_raw = (np.float64(fastlog2_one(F32(pmin2)) * F32(0.5)) if llvm
                   else 0.5 * np.log2(pmin2))  # fmt: skip
    elif p[P_PROBES] != 0.0:
        a = p[P_ANISO]
        ratio = np.sqrt(pmax2 / pmin2) if pmin2 != 0.0 else np.inf
        if not np.isfinite(ratio):
            ratio = a
        probes = int(min(max(np.ceil(ratio - 1e-12), 1.0), np.floor(a)))
        if llvm:
            a2 = F32(a * a)
            m = F32(pmax2) / a2 if F32(pmax2) > F32(pmin2) * a2 else F32(pmin2)
            lam_raw = np.float64(fastlog2_one(F32(m)) * F32(0.5))
        else:
            lam_raw = np.log2(np.sqrt(pmax2) / probes)
    elif llvm:
        lam_raw = np.float64(fastlog2_one(F32(pmax2)) * F32(0.5))
    else:
        lam_raw = 0.5 * np.log2(pmax2) if pmax2 > 0.0 else -np.inf
    if np.isnan(lam_raw):
        lam_raw = -np.inf
    rho = np.sqrt(pmax2)
    if llvm:  # float32 add and clamps
        lam = np.float64(min(max(F32(lam_raw) + F32(p[P_BIAS]), F32(p[P_MIN_LOD])),
                             F32(p[P_MAX_LOD])))  # fmt: skip
    else:
        lam = min(max(lam_raw + p[P_BIAS], p[P_MIN_LOD]), p[P_MAX_LOD])
    if not lam > 0.0:  # probes only where the texture is minified
        probes = 1
    return rho, lam_raw, lam, probes, axis_u, axis_v


@njit(cache=True, error_model="numpy", inline="always")
def select_one(lam, n_levels, p):  # pragma: no cover - numba
    """(level_a, level_b, weight) from λ' (lod.py's docstring, R10)."""
    q = n_levels - 1
    minified = lam > 0.0
    if not minified:
        return 0, 0, 0.0
    big = np.isposinf(lam)
    safe = lam if np.isfinite(lam) else 0.0
    if p[P_ONE_LEVEL] != 0.0:
        level = q if big else int(min(max(np.trunc(safe), 0.0), q))
        return level, level, 0.0
    mip = p[P_MIPMAP]
    if mip == MIP_NONE:
        return 0, 0, 0.0
    if mip == MIP_NEAREST:
        d = 0.0 if safe <= 0.5 else np.ceil(safe + 0.5) - 1.0
        level = q if big else int(min(max(d, 0.0), q))
        return level, level, 0.0
    d1 = np.floor(safe)
    frac = safe - d1
    if big:
        d1 = np.float64(q)
    clamped = d1 >= q
    a = int(min(max(d1, 0.0), q))
    if clamped:
        return a, a, 0.0
    return a, min(a + 1, q), frac


#: The 8-bit path filters the four channels of RGBA8 texels at once, as four 16-bit lanes
#: of one uint64 (channel c in bits 16c .. 16c + 15; ``lanes8``).
_LANE_MASK = np.uint64(0x00FF00FF00FF00FF)
_LANE_HALF = np.uint64(0x0080008000800080)  # 128 in every lane
#: k / 255 for every unorm8 value k: the same divisions, made once (four divisions a probe
#: were a fifth of the 8-bit path's time).
_UNORM8_FLOAT = np.arange(256) / 255.0


@njit(cache=True, error_model="numpy", inline="always")
def lanes8(r, g, b, a):  # pragma: no cover - numba
    """Four unorm8 channel values (ints or integral floats) as the lanes of one uint64."""
    return (np.uint64(r) | (np.uint64(g) << np.uint64(16)) | (np.uint64(b) << np.uint64(32))
            | (np.uint64(a) << np.uint64(48)))  # fmt: skip


@njit(cache=True, error_model="numpy", inline="always")
def lane8(x, c):  # pragma: no cover - numba
    """Channel c of lanes x, unsigned (as an index it needs no wraparound check)."""
    return (x >> np.uint64(16 * c)) & np.uint64(0xFF)


@njit(cache=True, error_model="numpy", inline="always")
def unit8(x, c):  # pragma: no cover - numba
    """Channel c of lanes x as a texel value in [0, 1]: its unorm8 value / 255."""
    return _UNORM8_FLOAT[lane8(x, c)]


@njit(cache=True, error_model="numpy", inline="always")
def texel8(x, divide=False):  # pragma: no cover - numba
    """Lanes x as the texel (R, G, B, A) in [0, 1]: each unorm8 value / 255, looked up
    (``unit8``) or, with ``divide`` (a loop over many pixels, which divides several at a
    time but looks up one at a time), divided: the same correctly rounded quotients."""
    if divide:
        return (np.float64(lane8(x, 0)) / 255.0, np.float64(lane8(x, 1)) / 255.0,
                np.float64(lane8(x, 2)) / 255.0, np.float64(lane8(x, 3)) / 255.0)  # fmt: skip
    return unit8(x, 0), unit8(x, 1), unit8(x, 2), unit8(x, 3)


@njit(cache=True, error_model="numpy", inline="always")
def lerp8(a, b, w):  # pragma: no cover - numba
    """a + (((b − a)·w + 128) >> 8) on unorm8 values, w ∈ [0, 256] (sample.py), lane by
    lane of ``lanes8`` values a and b.

    Written as (a·(256 − w) + b·w + 128) >> 8, the same integer: a is an integer, so
    a + ⌊X / 256⌋ = ⌊(256·a + X) / 256⌋ with X = (b − a)·w + 128. Every term is then
    non-negative and a lane's sum is at most 255·256 + 128 < 2^16, so no lane carries into
    the next and one multiply-add serves the four channels.
    """
    s = a * np.uint64(256 - w) + b * np.uint64(w) + _LANE_HALF
    return (s >> np.uint64(8)) & _LANE_MASK


@njit(cache=True, error_model="numpy", inline="always")
def weight8(f):  # pragma: no cover - numba
    """A bilinear weight α or β in [0, 1) as the 8-bit path's integer w = round(256·f)."""
    return int(np.rint(f * 256.0))


@njit(cache=True, error_model="numpy", inline="always")
def mip_weight8(f):  # pragma: no cover - numba
    """The level weight f of a mip blend as the 8-bit path's w = ⌊256·f⌋ (truncated)."""
    return int(np.floor(f * 256.0))


@njit(cache=True, error_model="numpy", inline="always")
def bilerp8(t00, t10, t01, t11, wa, wb):  # pragma: no cover - numba
    """The bilinear blend of four ``lanes8`` texels with the weights w_α, w_β (sample.py:
    lerp8(lerp8(τ00, τ10, w_α), lerp8(τ01, τ11, w_α), w_β))."""
    return lerp8(lerp8(t00, t10, wa), lerp8(t01, t11, wa), wb)


@njit(cache=True, error_model="numpy", inline="always")
def spread8(t):  # pragma: no cover - numba
    """An RGBA8 texel read as one little-endian uint32 (R in the low byte) as ``lanes8``."""
    t = np.uint64(t)
    m = np.uint64(0xFF)
    return lanes8(t & m, (t >> np.uint64(8)) & m, (t >> np.uint64(16)) & m, t >> np.uint64(24))


@njit(cache=True, error_model="numpy", inline="always")
def linear_of(magnified, p):  # pragma: no cover - numba
    """Whether a sample filters LINEAR: the magnification filter's where λ' ≤ 0, else the
    minification filter's."""
    return (p[P_MAG_LINEAR] if magnified else p[P_MIN_LINEAR]) != 0.0


@njit(cache=True, error_model="numpy", inline="always")
def _texel(texels, level, wi, wj, p):  # pragma: no cover - numba
    """Texel (wi, wj) of a level (offset, width) as float values (RGBA); the border colour
    where either index is BORDER."""
    if wi < 0 or wj < 0:
        return (p[P_BORDER], p[P_BORDER + 1], p[P_BORDER + 2], p[P_BORDER + 3])
    at = np.uint64(level[0] + (wj * level[1] + wi) * 4)  # (unsigned: no wraparound check)
    s = p[P_SCALE]
    one = np.uint64(1)
    return (texels[at] / s, texels[at + one] / s, texels[at + 2 * one] / s,
            texels[at + 3 * one] / s)  # fmt: skip


@njit(cache=True, error_model="numpy", inline="always")
def _texel8(texels, level, wi, wj, p):  # pragma: no cover - numba
    """Texel (wi, wj) of an RGBA8 level as ``lanes8`` of its unorm8 values; the border
    colour's where either index is BORDER."""
    if wi < 0 or wj < 0:
        return lanes8(p[P_BORDER8], p[P_BORDER8 + 1], p[P_BORDER8 + 2], p[P_BORDER8 + 3])
    at = np.uint64(level[0] + (wj * level[1] + wi) * 4)  # (unsigned: no wraparound check)
    one = np.uint64(1)
    return lanes8(texels[at], texels[at + one], texels[at + 2 * one], texels[at + 3 * one])


@njit(cache=True, error_model="numpy", inline="always")
def tap_coords(w, h, u, v, linear, p):  # pragma: no cover - numba
    """The taps of NEAREST or LINEAR at (u, v) on a level of w x h texels, before the wrap
    (sample.py's docstring): (i0, j0, α, β), in float32 on the 8-bit path; NEAREST's is
    the texel that holds (u, v), with α = β = 0. (No wrap and no branch on the data: the
    streaming kernel computes it for a span of pixels at once.)"""
    if p[P_EIGHT_BIT] != 0.0:
        uu = np.float64(F32(F32(u) * F32(w)))
        vv = np.float64(F32(F32(v) * F32(h)))
    else:
        uu, vv = u * w, v * h
    if not linear:
        return int(np.floor(uu)), int(np.floor(vv)), 0.0, 0.0
    if p[P_EIGHT_BIT] != 0.0:
        us, vs = F32(F32(uu) - F32(0.5)), F32(F32(vv) - F32(0.5))
        fi32, fj32 = np.floor(us), np.floor(vs)
        return int(fi32), int(fj32), np.float64(F32(us - fi32)), np.float64(F32(vs - fj32))
    us64, vs64 = uu - 0.5, vv - 0.5
    fi, fj = np.floor(us64), np.floor(vs64)
    return int(fi), int(fj), us64 - fi, vs64 - fj


@njit(cache=True, error_model="numpy", inline="always")
def wrap_taps(i0, j0, w, h, linear, p, pow2=False):  # pragma: no cover - numba
    """``tap_coords``' taps wrapped (``wrap_one``; ``pow2``: w and h are powers of two):
    (i0, i1, j0, j1), i1 = i0 and j1 = j0 for NEAREST."""
    return wrap_taps_in(i0, j0, w, h, linear, int(p[P_WRAP_S]), int(p[P_WRAP_T]), pow2)


@njit(cache=True, error_model="numpy", inline="always")
def wrap_taps_in(i0, j0, w, h, linear, ws, wt, pow2=False):  # pragma: no cover - numba
    """``wrap_taps`` in the wrap modes ws and wt (WRAP_CODES): a caller that passes them as
    constants compiles one mode's arithmetic, without the branches over the others (a
    loop of it then runs several pixels at a time)."""
    a0, b0 = wrap_one(i0, w, ws, pow2), wrap_one(j0, h, wt, pow2)
    if not linear:
        return a0, a0, b0, b0
    return a0, wrap_one(i0 + 1, w, ws, pow2), b0, wrap_one(j0 + 1, h, wt, pow2)


@njit(cache=True, error_model="numpy", inline="always")
def _taps(level, u, v, linear, p):  # pragma: no cover - numba
    """The wrapped taps of NEAREST or LINEAR at (u, v) (sample.py's docstring): (i0, i1,
    j0, j1, α, β), in float32 on the 8-bit path; NEAREST has i1 = i0, j1 = j0, α = β = 0."""
    w, h = level[1], level[2]
    i0, j0, alpha, beta = tap_coords(w, h, u, v, linear, p)
    a0, a1, b0, b1 = wrap_taps(i0, j0, w, h, linear, p)
    return a0, a1, b0, b1, alpha, beta


@njit(cache=True, error_model="numpy", inline="always")
def _recorded_taps(a0, a1, b0, b1):  # pragma: no cover - numba
    """The taps as recorded, (i0, j0, i1, j1): −1 for both indices of a fetch that read the
    border colour."""
    corner = a0 < 0 or b0 < 0
    return (BORDER if corner else a0, BORDER if corner else b0,
            BORDER if a1 < 0 or b0 < 0 else a1, BORDER if a0 < 0 or b1 < 0 else b1)  # fmt: skip


@njit(cache=True, error_model="numpy", inline="always")
def filter8(texels, level, u, v, linear, p):  # pragma: no cover - numba
    """``filter_one`` on the 8-bit path: the filtered unorm8 values as ``lanes8``, then the
    recorded taps and the weights w/256 (0 for NEAREST)."""
    a0, a1, b0, b1, alpha, beta = _taps(level, u, v, linear, p)
    if not linear:
        if a0 < 0 or b0 < 0:
            a0 = b0 = BORDER
        return _texel8(texels, level, a0, b0, p), a0, b0, a0, b0, 0.0, 0.0
    t00 = _texel8(texels, level, a0, b0, p)
    t10 = _texel8(texels, level, a1, b0, p)
    t01 = _texel8(texels, level, a0, b1, p)
    t11 = _texel8(texels, level, a1, b1, p)
    wa, wb = weight8(alpha), weight8(beta)
    x = bilerp8(t00, t10, t01, t11, wa, wb)
    i0, j0, i1, j1 = _recorded_taps(a0, a1, b0, b1)
    return x, i0, j0, i1, j1, wa / 256.0, wb / 256.0


@njit(cache=True, error_model="numpy", inline="always")
def filter_one(texels, level, u, v, linear, p):  # pragma: no cover - numba
    """NEAREST or LINEAR on one level at (u, v) in uv units (sample.py's docstring).

    Args:
        texels: the packed levels (``Texture.packed``).
        level: (offset, width, height) of the level.
        u, v: float64 texture coordinates.
        linear: LINEAR (True) or NEAREST.
        p: the sampler row as a tuple.

    Returns:
        (r, g, b, a, i0, j0, i1, j1, α, β): unorm8 values on the 8-bit path (as floats,
        ``filter8``), texel values otherwise; the wrapped taps and the weights used (w/256
        on the 8-bit path, 0 for NEAREST).
    """
    if p[P_EIGHT_BIT] != 0.0:
        f = filter8(texels, level, u, v, linear, p)
        x = f[0]
        return (np.float64(lane8(x, 0)), np.float64(lane8(x, 1)), np.float64(lane8(x, 2)),
                np.float64(lane8(x, 3)), f[1], f[2], f[3], f[4], f[5], f[6])  # fmt: skip
    return filter_float(texels, level, u, v, linear, p)


@njit(cache=True, error_model="numpy", inline="always")
def filter_float(texels, level, u, v, linear, p):  # pragma: no cover - numba
    """``filter_one`` off the 8-bit path: the filtered texel values (float), the recorded
    taps and the weights (0 for NEAREST)."""
    a0, a1, b0, b1, a, b = _taps(level, u, v, linear, p)
    if not linear:
        if a0 < 0 or b0 < 0:
            a0 = b0 = BORDER
        t = _texel(texels, level, a0, b0, p)
        return t[0], t[1], t[2], t[3], a0, b0, a0, b0, 0.0, 0.0
    t00 = _texel(texels, level, a0, b0, p)
    t10 = _texel(texels, level, a1, b0, p)
    t01 = _texel(texels, level, a0, b1, p)
    t11 = _texel(texels, level, a1, b1, p)
    i0, j0, i1, j1 = _recorded_taps(a0, a1, b0, b1)
    r = (1 - a) * (1 - b) * t00[0] + a * (1 - b) * t10[0] + (1 - a) * b * t01[0] + a * b * t11[0]
    g = (1 - a) * (1 - b) * t00[1] + a * (1 - b) * t10[1] + (1 - a) * b * t01[1] + a * b * t11[1]
    bl = (1 - a) * (1 - b) * t00[2] + a * (1 - b) * t10[2] + (1 - a) * b * t01[2] + a * b * t11[2]
    al = (1 - a) * (1 - b) * t00[3] + a * (1 - b) * t10[3] + (1 - a) * b * t01[3] + a * b * t11[3]
    return r, g, bl, al, i0, j0, i1, j1, a, b


@njit(cache=True, error_model="numpy", **NO_REFCOUNT)
def levels_one(
    texels, table, first, u, v, level_a, level_b, weight, magnified, p
):  # pragma: no cover
    """One probe at (u, v): level_a and level_b filtered and blended (sample.py's docstring);
    the texture's level k is row first + k of ``table``.

    Returns:
        (r, g, b, a as texel values in [0, 1], taps of level_a (6), taps of level_b (6)).
    """
    linear = linear_of(magnified, p)
    ka, kb = first + level_a, first + level_b
    la = (table[ka, 0], table[ka, 1], table[ka, 2])
    lb = (table[kb, 0], table[kb, 1], table[kb, 2])
    # Each filter appears at two calls; numba inlines a body at every call and types the
    # grown function again, so the float path calls ``filter_float``, not ``filter_one``
    # (which holds ``filter8`` too): that took 85 s to compile, this 34 s. (A loop over
    # the two levels, one call each, compiles in 14 s but runs 15% slower: the two
    # filters no longer overlap.)
    if p[P_EIGHT_BIT] != 0.0:
        fa = filter8(texels, la, u, v, linear, p)
        # The blend with itself is itself (lerp8 with weight 0).
        fb = fa if level_b == level_a else filter8(texels, lb, u, v, linear, p)
        x = lerp8(fa[0], fb[0], mip_weight8(weight))
        t = texel8(x)
        return t[0], t[1], t[2], t[3], fa[1:], fb[1:]
    ga = filter_float(texels, la, u, v, linear, p)
    gb = ga if level_b == level_a else filter_float(texels, lb, u, v, linear, p)
    f = weight
    return ((1 - f) * ga[0] + f * gb[0], (1 - f) * ga[1] + f * gb[1],
            (1 - f) * ga[2] + f * gb[2], (1 - f) * ga[3] + f * gb[3], ga[4:], gb[4:])  # fmt: skip


@njit(cache=True, error_model="numpy", **NO_REFCOUNT)
def lod_of(d0, d1, d2, d3, table, first, n_levels, p):  # pragma: no cover - numba
    """A sample's level of detail from its uv derivatives (du/dx, dv/dx, du/dy, dv/dy):
    (ρ, λ_raw, λ', level_a, level_b, weight, probes, axis_u, axis_v) (``lod_one``,
    ``select_one``). The same for the four pixels of a quad, whose derivatives are."""
    return lod_at(d0, d1, d2, d3, table[first, 1], table[first, 2], n_levels, p,
                  p[P_LLVM_LOD] != 0.0)  # fmt: skip


@njit(cache=True, error_model="numpy", inline="always")
def lod_at(d0, d1, d2, d3, width, height, n_levels, p, llvm):  # pragma: no cover - numba
    """``lod_of`` of a texture whose level 0 is width x height texels (scalars only, and
    ``llvm`` as ``lod_one``'s: the streaming kernel computes it for a row of quads at
    once)."""
    rho, lam_raw, lam, probes, axis_u, axis_v = lod_one(d0, d1, d2, d3, width, height, p, llvm)
    level_a, level_b, weight = select_one(lam, n_levels, p)
    return rho, lam_raw, lam, level_a, level_b, weight, probes, axis_u, axis_v


@njit(cache=True, error_model="numpy", inline="always")
def probe_levels(lod):  # pragma: no cover - numba
    """The (level_a, level_b, weight, magnified) of a ``lod_of`` with which ``levels_one``
    filters one probe: what ``sample_at`` averages, and a sample without probes is.

    Scalars only, and the callers hand the arrays to ``levels_one`` themselves: an array
    handed to an inlined function is a new reference in its caller, counted up and down at
    every call. Those counts were four atomic operations a fragment, on two counters that
    the streaming kernel's threads share: the textured scene's bands took 24.0-25.0 ms
    with them and 22.0-24.7 without on one thread, 25.0 and 22.8-23.2 ms of CPU on two.
    """
    return lod[3], lod[4], lod[5], not lod[2] > 0.0


@njit(cache=True, error_model="numpy", **NO_REFCOUNT)
def sample_at(texels, table, first, u, v, lod, p):  # pragma: no cover - numba
    """The sample at (u, v) for its ``lod_of``: (rgba (4), taps_a (6), taps_b (6)); with
    probes (anisotropic) the average of the probes at uv + ((k + ½)/N − ½)·axis along the
    major axis, and the taps of the probe nearest the centre."""
    probes, axis_u, axis_v = lod[6:]
    r = g = b = a = 0.0
    ta = tb = (-1, -1, -1, -1, 0.0, 0.0)
    level_a, level_b, weight, magnified = probe_levels(lod)
    for k in range(max(probes, 1)):
        uk, vk = u, v
        if probes > 1:
            offset = (k + 0.5) / probes - 0.5
            uk, vk = u + offset * axis_u, v + offset * axis_v
        c = levels_one(texels, table, first, uk, vk, level_a, level_b, weight, magnified, p)
        if probes <= 1:
            return (c[0], c[1], c[2], c[3]), c[4], c[5]
        r, g, b, a = r + c[0] / probes, g + c[1] / probes, b + c[2] / probes, a + c[3] / probes
        if k == probes // 2:
            ta, tb = c[4], c[5]
    return (r, g, b, a), ta, tb


@njit(cache=True, error_model="numpy", **NO_REFCOUNT)
def sample_one(texels, table, first, n_levels, u, v, d0, d1, d2, d3, p):  # pragma: no cover
    """One isotropic or probe-filtered sample (not EWA): λ, levels, filters, blend
    (``lod_of``, then ``sample_at``).

    Args:
        texels, table: packed levels (``Texture.packed``; several textures may share them).
        first, n_levels: the texture's levels are rows first .. first + n_levels − 1.
        u, v, d0 .. d3: the uv and its derivatives (du/dx, dv/dx, du/dy, dv/dy).
        p: the sampler row as a tuple (or the row).

    Returns:
        (rgba (4), lod (ρ, λ_raw, λ', level_a, level_b, weight, probes, axis_u, axis_v),
        taps_a (6), taps_b (6)); with probes the taps are those of the probe nearest the
        centre.
    """
    lod = lod_of(d0, d1, d2, d3, table, first, n_levels, p)
    rgba, ta, tb = sample_at(texels, table, first, u, v, lod, p)
    return rgba, lod, ta, tb


@njit(cache=True, error_model="numpy", inline="always")
def uv_at_one(win, iw, beta, cuv, px, py, perspective):  # pragma: no cover - numba
    """uv at the pixel centre (px, py) of a piece, extrapolated outside it (quad.py).

    Args:
        win: the piece's window corners (x0, y0, x1, y1, x2, y2) as float64.
        iw: (1/w_0, 1/w_1, 1/w_2).
        beta: the corners' barycentrics against the original triangle, row-major (9).
        cuv: uv at the original triangle's corners (u0, v0, u1, v1, u2, v2).
        perspective: perspective-correct (False: the affine rule).
    """
    x0, y0, x1, y1, x2, y2 = win
    e0 = (x2 - x1) * (py - y1) - (y2 - y1) * (px - x1)
    e1 = (x0 - x2) * (py - y2) - (y0 - y2) * (px - x2)
    e2 = (x1 - x0) * (py - y0) - (y1 - y0) * (px - x0)
    total = e0 + e1 + e2
    if total != 0.0:
        l0, l1, l2 = e0 / total, e1 / total, e2 / total
    else:
        l0 = l1 = l2 = 1.0 / 3.0
    if perspective:
        q0, q1, q2 = l0 * iw[0], l1 * iw[1], l2 * iw[2]
        s = q0 + q1 + q2
        l0, l1, l2 = q0 / s, q1 / s, q2 / s
    p0 = l0 * beta[0] + l1 * beta[3] + l2 * beta[6]
    p1 = l0 * beta[1] + l1 * beta[4] + l2 * beta[7]
    p2 = l0 * beta[2] + l1 * beta[5] + l2 * beta[8]
    return (p0 * cuv[0] + p1 * cuv[2] + p2 * cuv[4], p0 * cuv[1] + p1 * cuv[3] + p2 * cuv[5])


@njit(cache=True, error_model="numpy", inline="always")
def quad_derivs_one(win, iw, beta, cuv, x, y, perspective):  # pragma: no cover - numba
    """llvmpipe's coarse derivatives of the quad holding pixel (x, y) (quad.py): with o its
    lower-left pixel, ∂uv/∂x = uv(o + (1, 0)) − uv(o), ∂uv/∂y = uv(o + (0, 1)) − uv(o)."""
    ox, oy = x & ~1, y & ~1
    u00, v00 = uv_at_one(win, iw, beta, cuv, ox + 0.5, oy + 0.5, perspective)
    u10, v10 = uv_at_one(win, iw, beta, cuv, (ox + 1) + 0.5, oy + 0.5, perspective)
    u01, v01 = uv_at_one(win, iw, beta, cuv, ox + 0.5, (oy + 1) + 0.5, perspective)
    return u10 - u00, v10 - v00, u01 - u00, v01 - v00
