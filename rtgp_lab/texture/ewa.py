"""llvmpipe's anisotropic filter: an elliptical weighted average (EWA) on one mip level.

Mesa 22.3.6 llvmpipe (gallivm ``lp_build_sample_aniso``, after Heckbert's EWA filter, 1989)
does not take probes along the major axis: it weights every texel of one level that lies
inside the pixel's footprint ellipse by a Gaussian of the elliptical radius. Measured
against it with ``reference/gl_texture.sample_gl`` on textures of random texels (RGBA8 and
float32, 5 × 3 to 128², square and not), affine, rotated and projective maps, anisotropy
2, 4, 8 and 16, every min / mag filter and wrap mode: **bit-exact** in float32 (the sampled
float value equals llvmpipe's on every pixel; tests/test_texture_ewa.py). The rule, for a
sampler with max_anisotropy A > 1 and ``aniso_filter = "ewa"``:

    level     λ = ½·fastlog2(P_min²) (R9's P_x, P_y; P_min = min), then bias and clamps;
              d = clamp(⌊λ'⌋, 0, q), one level, no blend (λ' ≤ 0: d = 0; without mipmaps
              and with min_filter = mag_filter: d = 0). A only switches the filter on: Mesa
              means to raise P_min to P_max/A, but its test (P_min² > P_min²·A²) is never
              true, so the ellipse is never clamped and may cover P_max/P_min texels.
    filters   min_filter and mag_filter are not used: magnified or minified, it is EWA.
    ellipse   with (u_x, v_x) = (∂s/∂x·W, ∂t/∂x·H)·2^−d and (u_y, v_y) likewise for y
              (level-d texels per pixel; W, H the level-0 size), texel offsets (U, V):
                  Q(U, V) = A·U² + B·U·V + C·V²,   A = v_x² + v_y² + 1,
                  B = −2·(u_x·v_x + u_y·v_y),      C = u_x² + u_y² + 1,   F = A·C − B²/4
              Q ≤ F is the pixel's footprint ellipse widened by a unit circle (the "+1":
              Heckbert's reconstruction filter, so a magnified pixel still spans a texel).
    texels    centre x = s·W·2^−d − ½, y = t·H·2^−d − ½ (texel centres at integers);
              bounding box δ = 4AC − B², b_u = (2/δ)·√(δ·C·F), b_v = (2/δ)·√(A·δ·F);
              every texel i = ⌊x − b_u⌋ .. ⌈x + b_u⌉, j = ⌊y − b_v⌋ .. ⌈y + b_v⌉ with
              U = i − x, V = j − y.
    weight    q = Q(U, V)·1023/F, evaluated along each row incrementally (q += dq,
              dq += 2A, in float32); w = LUT[⌊q⌋] if ⌊q⌋ ≤ 1023 else 0, with
              LUT[n] = round(exp(−2·n/1023), 6 decimals) (float32, 1024 entries): a
              Gaussian exp(−2·r²) of the elliptical radius r² = Q/F, cut off at r² = 1.
              (q beyond the int32 range converts to INT_MIN, which passes the test and
              reads LUT[0] = 1, as x86's cvttps2dq does.)
    fetch     texel (i, j) is read with NEAREST at (i/w_d, j/h_d), its lower-left corner,
              through the wrap mode as llvmpipe evaluates it in float: REPEAT ⌊c·n⌋ mod n
              (power of two) or trunc(min(fract(c), 1 − 2⁻²⁴)·n); CLAMP_TO_EDGE clamp;
              CLAMP_TO_BORDER the border colour outside; MIRRORED_REPEAT
              min(trunc(|2·(c/2 − rint(c/2))|·n), n − 1); MIRROR_CLAMP_TO_EDGE
              min(trunc(|c·n|), n − 1). So the mirror modes read texel |i| for i < 0 (the
              GL rule on the texel's centre reads |i| − 1).
    result    Σ w·τ / Σ w in float32, RGBA8 texels as unorm8·float32(1/255); Σ w = 0
              (never seen: the unit circle always holds a texel) falls back to LINEAR on d.

Our implementation does exactly this in float32 with ``precision = "llvmpipe"`` and in
float64 with ``precision = "float"``. It refuses (falls back to LINEAR on d) footprints that
are not finite or whose box exceeds MAX_BOX_TEXELS texels, which llvmpipe would loop over.

Shapes: F fragments; uv (F, 2), derivs (F, 4) in uv units per pixel; level (F,) int64.
Outputs: rgba (F, 4) float64; coefficients (F, 4) A, B, C, F (before the LUT scaling);
box (F, 4) int64 i_lo, j_lo, i_hi, j_hi (unwrapped); texels (F,) int64 with w > 0; sum_w (F,).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from rtgp_lab.texture.image import Texture
from rtgp_lab.texture.sampler import WRAP_CODES, Sampler

F32 = np.float32
#: Entries of the weight table (Mesa's WEIGHT_LUT_SIZE).
LUT_SIZE = 1024
#: The Gaussian's exponent: w = exp(−ALPHA·r²).
ALPHA = 2.0
#: Footprints whose bounding box holds more texels than this take the LINEAR fallback.
MAX_BOX_TEXELS = 1 << 22


def weight_table() -> np.ndarray:
    """(1024,) float32 LUT[n] = exp(−2·r²), r² = n/1023, computed in float32 and kept to six
    decimals as Mesa's table is written (``lp_bld_sample.c``)."""
    r2 = (np.arange(LUT_SIZE).astype(F32) / F32(LUT_SIZE - 1)).astype(F32)
    w = np.exp((F32(-ALPHA) * r2).astype(np.float64)).astype(F32)
    return np.round(w.astype(np.float64), 6).astype(F32)


@dataclass(frozen=True)
class Ellipses:
    """What the EWA filter did for each fragment (module docstring).

    Attributes:
        coefficients: (F, 4) A, B, C, F of Q(U, V) = A·U² + B·U·V + C·V² ≤ F in level-d texels.
        box: (F, 4) int64 i_lo, j_lo, i_hi, j_hi: the texels visited (unwrapped, inclusive).
        texels: (F,) int64 texels with a non-zero weight (0: the LINEAR fallback was used).
        sum_w: (F,) Σ w, the normalization.
    """

    coefficients: np.ndarray
    box: np.ndarray
    texels: np.ndarray
    sum_w: np.ndarray

    @classmethod
    def empty(cls, n: int) -> Ellipses:
        return cls(np.zeros((n, 4)), np.zeros((n, 4), np.int64), np.zeros(n, np.int64),
                   np.zeros(n))  # fmt: skip


def ewa_filter(
    texture: Texture, s: Sampler, uv: np.ndarray, derivs: np.ndarray, level: np.ndarray
) -> tuple[np.ndarray, Ellipses]:
    """The EWA filter on level ``level[f]`` of every fragment (module docstring).

    Returns:
        (rgba (F, 4) float64, Ellipses). Rows with ``texels == 0`` are left for the caller's
        LINEAR fallback (their rgba is 0).
    """
    dt = np.dtype(F32 if s.precision == "llvmpipe" else np.float64)
    n = len(uv)
    offsets = np.zeros(texture.n_levels + 1, dtype=np.int64)
    sizes = np.array([lv.shape[1::-1] for lv in texture.levels], dtype=np.int64)  # (w, h)
    offsets[1:] = np.cumsum(sizes[:, 0] * sizes[:, 1])
    if texture.format == "rgba8":
        unorm = np.asarray(1.0 / 255.0, dtype=dt)  # unorm8 → float as llvmpipe converts
        texels = [lv.reshape(-1, 4).astype(dt) * unorm for lv in texture.levels]
        border = np.clip(np.asarray(s.border_color, dtype=dt), 0, 1)
    else:
        texels = [lv.reshape(-1, 4).astype(dt) for lv in texture.levels]
        border = np.asarray(s.border_color, dtype=dt)
    # Per level: 2^−k, the level-0 size W, H scaled by it (llvmpipe's texel space for the
    # ellipse), and the level's real size w_k, h_k (for the fetch).
    size0 = np.array([texture.width, texture.height], dtype=dt)
    scale = (0.5 ** np.arange(texture.n_levels)).astype(dt)
    level_f = np.stack([scale, size0[0] * scale, size0[1] * scale,
                        sizes[:, 0].astype(dt), sizes[:, 1].astype(dt)], axis=1)  # fmt: skip
    # Constants in the working precision: 0, ½, 1, 2, 4, the last LUT index, 1 − ulp.
    almost_one = 1.0 - 2.0**-24 if dt == F32 else 1.0 - 2.0**-53  # the largest value < 1
    consts = np.array([0.0, 0.5, 1.0, 2.0, 4.0, LUT_SIZE - 1, almost_one], dtype=dt)
    pot = np.array([_pot(texture.width), _pot(texture.height)], dtype=np.bool_)
    wraps = np.array([WRAP_CODES[s.wrap_s], WRAP_CODES[s.wrap_t]], dtype=np.int64)
    rgba = np.zeros((n, 4), dtype=dt)
    coef = np.zeros((n, 4), dtype=dt)
    box = np.zeros((n, 4), dtype=np.int64)
    count = np.zeros(n, dtype=np.int64)
    sum_w = np.zeros(n, dtype=dt)
    _ewa_kernel(
        np.concatenate(texels), offsets, sizes, np.ascontiguousarray(level, dtype=np.int64),
        np.ascontiguousarray(uv, dtype=dt), np.ascontiguousarray(derivs, dtype=dt),
        size0, level_f, consts, weight_table().astype(dt), pot, wraps, border, MAX_BOX_TEXELS,
        rgba, coef, box, count, sum_w,
    )  # fmt: skip
    ellipses = Ellipses(coef.astype(np.float64), box, count, sum_w.astype(np.float64))
    return rgba.astype(np.float64), ellipses


def _pot(n: int) -> bool:
    return n > 0 and n & (n - 1) == 0


@njit(cache=True)
def _edge_texel(i, n, nf, mode, pot, k):  # pragma: no cover - numba
    """llvmpipe's NEAREST texel at c = i/n (texel i's lower-left corner) with wrap ``mode``
    (WRAP_CODES order), or −1 for the border colour; float ops in k's precision."""
    half, almost_one = k[1], k[6]
    c = i / nf
    if mode == 0:  # repeat
        if pot:
            return int(np.floor(c * nf)) & (n - 1)
        return int(min(c - np.floor(c), almost_one) * nf)
    if mode == 1:  # mirrored_repeat: 2·(c/2 − rint(c/2)), then |·|
        m = c * half
        m = m - np.rint(m)
        return min(int(abs(m + m) * nf), n - 1)
    if mode == 2:  # clamp_to_edge
        return min(max(int(c * nf), 0), n - 1)
    if mode == 3:  # clamp_to_border
        x = int(np.floor(c * nf))
        return x if 0 <= x < n else -1
    return min(int(abs(c * nf)), n - 1)  # mirror_clamp_to_edge


@njit(cache=True)
def _ewa_kernel(  # pragma: no cover - numba
    texels, offsets, sizes, level, uv, derivs, size0, level_f, k, lut, pot, wraps, border,
    max_box, rgba, coef, box, count, sum_w,
):  # fmt: skip
    zero, half, one, two, four, q_max = k[0], k[1], k[2], k[3], k[4], k[5]
    n_lut = len(lut)
    for f in range(len(uv)):
        d = level[f]
        scale, width_d, height_d = level_f[d, 0], level_f[d, 1], level_f[d, 2]
        w, h = sizes[d, 0], sizes[d, 1]
        # The footprint in level-d texels per pixel and the ellipse through it.
        ux, vx = (derivs[f, 0] * size0[0]) * scale, (derivs[f, 1] * size0[1]) * scale
        uy, vy = (derivs[f, 2] * size0[0]) * scale, (derivs[f, 3] * size0[1]) * scale
        a = (vx * vx + vy * vy) + one
        b = (ux * vx + uy * vy) * (-two)
        c = (ux * ux + uy * uy) + one
        ff = a * c - (b * b) / four
        coef[f, 0], coef[f, 1], coef[f, 2], coef[f, 3] = a, b, c, ff
        # Bounding box of the ellipse around the sample's centre (texel centres at integers).
        delta = -(b * b) + (a * c) * four
        box_u = (two / delta) * np.sqrt(delta * c * ff)
        box_v = (two / delta) * np.sqrt(a * delta * ff)
        x = uv[f, 0] * width_d - half
        y = uv[f, 1] * height_d - half
        if not (np.isfinite(box_u) and np.isfinite(box_v) and np.isfinite(x + y)):
            continue  # count 0: the caller's LINEAR fallback
        i_lo, i_hi = np.floor(x - box_u), np.ceil(x + box_u)
        j_lo, j_hi = np.floor(y - box_v), np.ceil(y + box_v)
        if (i_hi - i_lo + one) * (j_hi - j_lo + one) > max_box:
            continue
        box[f, 0], box[f, 1], box[f, 2], box[f, 3] = int(i_lo), int(j_lo), int(i_hi), int(j_hi)
        # Scale Q so that the ellipse's edge Q = F reads the last table entry.
        to_lut = q_max / ff
        a, b, c = a * to_lut, b * to_lut, c * to_lut
        ddq = a * two
        u_rel = i_lo - x
        dq_row = (u_rel * two + one) * a  # Q(U + 1, V) − Q(U, V) = A·(2U + 1) + B·V
        q_row = (u_rel * u_rel) * a
        acc0 = acc1 = acc2 = acc3 = den = zero
        used = 0
        j = j_lo
        while j <= j_hi:
            v_rel = j - y
            dq = v_rel * b + dq_row
            q = (c * v_rel + b * u_rel) * v_rel + q_row
            tj = _edge_texel(j, h, level_f[d, 4], wraps[1], pot[1], k)
            i = i_lo
            while i <= i_hi:
                # Table index ⌊q⌋; past int32 it is INT_MIN (x86), which reads LUT[0].
                qi = int(q) if abs(q) < 2147483648.0 else -2147483648
                if qi < n_lut:
                    wt = lut[max(qi, 0)]
                    ti = _edge_texel(i, w, level_f[d, 3], wraps[0], pot[0], k)
                    if ti < 0 or tj < 0:
                        t0, t1, t2, t3 = border[0], border[1], border[2], border[3]
                    else:
                        p = offsets[d] + tj * w + ti
                        t0, t1, t2, t3 = texels[p, 0], texels[p, 1], texels[p, 2], texels[p, 3]
                    acc0 += t0 * wt
                    acc1 += t1 * wt
                    acc2 += t2 * wt
                    acc3 += t3 * wt
                    den += wt
                    used += 1
                q += dq
                dq += ddq
                i += one
            j += one
        count[f] = used
        sum_w[f] = den
        if den > 0:
            rgba[f, 0], rgba[f, 1] = acc0 / den, acc1 / den
            rgba[f, 2], rgba[f, 3] = acc2 / den, acc3 / den
