"""Merge (ROP): stencil test, depth test, stencil operations, depth write, blending.

CONFORMANCE R13–R15, GL §17.3. Fragments are processed one at a time in primitive order:

    stencil test -> depth test -> stencil op (fail / depth-fail / pass) -> depth write
    -> blend -> colour write

Depth is compared as the buffer's fixed-point value d = round(clamp(z, 0, 1)·(2^b − 1)).
Colour is converted to unorm8 (round(clamp(c, 0, 1)·255)) before blending; the llvmpipe
blend lerps in 8 bits: out = min(255, mul8(S, A) + mul8(D, 255 − A)) with
mul8(a, b) = (t + (t >> 8) + 0x80) >> 8, t = a·b.

Buffers are flat, window y up: color (H·W, 4) uint8, depth (H·W,) uint32, stencil (H·W,)
uint8. Per-fragment records (when ``record``): depth_before, stencil_before, stencil_after
(F,), color_before, color_after (F, 4), depth_pass, stencil_pass, written (F,) bool.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numba import njit

from rtgp_lab.scene.model import State

#: GL comparison functions; DEPTH_DISABLED switches the depth test off.
COMPARE: dict[str, int] = {
    "never": 0,
    "less": 1,
    "equal": 2,
    "lequal": 3,
    "greater": 4,
    "notequal": 5,
    "gequal": 6,
    "always": 7,
}
DEPTH_DISABLED = 8
STENCIL_OPS: dict[str, int] = {
    "keep": 0,
    "zero": 1,
    "replace": 2,
    "incr": 3,
    "incr_wrap": 4,
    "decr": 5,
    "decr_wrap": 6,
    "invert": 7,
}
BLEND: dict[str, int] = {"none": 0, "alpha": 1, "additive": 2}

#: Columns of the (D, 11) int64 per-draw state table the merge kernel reads.
DRAW_STATE_COLUMNS: tuple[str, ...] = (
    "depth_func", "depth_write", "blend", "stencil_enabled", "stencil_func", "stencil_ref",
    "stencil_mask", "stencil_fail", "stencil_depth_fail", "stencil_depth_pass",
    "stencil_write_mask",
)  # fmt: skip
(S_DEPTH_FUNC, S_DEPTH_WRITE, S_BLEND, S_ST_ENABLED, S_ST_FUNC, S_ST_REF, S_ST_MASK,
 S_ST_FAIL, S_ST_ZFAIL, S_ST_ZPASS, S_ST_WMASK) = range(len(DRAW_STATE_COLUMNS))  # fmt: skip

#: Indices into the counters array the merge kernel increments.
C_STENCIL_FAIL, C_DEPTH_PASS, C_DEPTH_FAIL, C_WRITTEN = 0, 1, 2, 3
N_MERGE_COUNTERS = 4


def draw_state_table(states: Sequence[State]) -> np.ndarray:
    """(D, 11) int64 table of every draw's depth, blend and stencil state (DRAW_STATE_COLUMNS)."""
    rows = []
    for st in states:
        sten = st.stencil
        depth_func = DEPTH_DISABLED if st.depth_test == "false" else COMPARE[st.depth_test]
        rows.append([
            depth_func, int(st.depth_write), BLEND[st.blend], int(sten.enabled),
            COMPARE[sten.func], sten.ref, sten.mask, STENCIL_OPS[sten.fail],
            STENCIL_OPS[sten.depth_fail], STENCIL_OPS[sten.depth_pass], sten.write_mask,
        ])  # fmt: skip
    return np.asarray(rows, dtype=np.int64).reshape(-1, len(DRAW_STATE_COLUMNS))


@njit(cache=True, error_model="numpy")
def fixed_depth(z, scale, nearest):  # pragma: no cover - numba
    """d = round(clamp(z, 0, 1)·(2^b − 1)) (R13); NaN counts as 0; ``scale`` = 2^b − 1."""
    v = float(z)
    v = 0.0 if v != v else min(max(v, 0.0), 1.0)
    return np.uint32(np.rint(v * scale) if nearest else np.floor(v * scale))


@njit(cache=True, error_model="numpy")
def _quantize_depth(z, scale, nearest, out):  # pragma: no cover - numba
    for f in range(z.shape[0]):
        out[f] = fixed_depth(z[f], scale, nearest)


def quantize_depth(z: np.ndarray, bits: int, rounding: str) -> np.ndarray:
    """Window depth (float32) -> fixed-point depth round(clamp(z, 0, 1)·(2^b − 1)) (R13)."""
    out = np.empty(len(z), dtype=np.uint32)
    _quantize_depth(np.ascontiguousarray(z, dtype=np.float32), np.float64((1 << bits) - 1),
                    rounding == "nearest", out)  # fmt: skip
    return out


@njit(cache=True, error_model="numpy")
def unorm8(c):  # pragma: no cover - numba
    """round(clamp(c, 0, 1)·255) in float32 (R13); NaN counts as 0."""
    v = np.float32(c)
    v = np.float32(0.0) if v != v else min(max(v, np.float32(0.0)), np.float32(1.0))
    return np.uint8(np.rint(v * np.float32(255.0)))


@njit(cache=True, error_model="numpy")
def _to_unorm8(c, out):  # pragma: no cover - numba
    for f in range(c.shape[0]):
        for k in range(c.shape[1]):
            out[f, k] = unorm8(c[f, k])


def to_unorm8(c: np.ndarray) -> np.ndarray:
    """Float colour (k, 4) -> unorm8 = round(clamp(c, 0, 1)·255) (R13), in float32."""
    c2 = np.ascontiguousarray(np.atleast_2d(c))
    out = np.empty(c2.shape, dtype=np.uint8)
    _to_unorm8(c2, out)
    return out


@njit(cache=True, error_model="numpy")
def _compare(func, a, b):  # pragma: no cover - numba
    if func == 0:
        return False
    if func == 1:
        return a < b
    if func == 2:
        return a == b
    if func == 3:
        return a <= b
    if func == 4:
        return a > b
    if func == 5:
        return a != b
    if func == 6:
        return a >= b
    return True


@njit(cache=True, error_model="numpy")
def _stencil_op(op, s, ref):  # pragma: no cover - numba
    if op == 0:
        return s
    if op == 1:
        return 0
    if op == 2:
        return ref & 0xFF
    if op == 3:
        return min(s + 1, 255)
    if op == 4:
        return (s + 1) & 0xFF
    if op == 5:
        return max(s - 1, 0)
    if op == 6:
        return (s - 1) & 0xFF
    return (~s) & 0xFF


@njit(cache=True, error_model="numpy")
def _mul8(a, b):  # pragma: no cover - numba
    t = a * b
    return (t + (t >> 8) + 0x80) >> 8


@njit(cache=True, error_model="numpy")
def depth_stencil(pix, dq, ds, depth, stencil, counters):  # pragma: no cover - numba
    """Stencil test → depth test → stencil op → depth write of one fragment (GL §17.3).

    ``dq`` is the fragment's fixed-point depth, ``ds`` its draw's state row
    (DRAW_STATE_COLUMNS). Updates the stencil and depth buffers and the counters.

    Returns:
        (stencil passed, depth passed, the stencil value after, masked and wrapped).
    """
    depth_func = ds[S_DEPTH_FUNC]
    st_enabled = ds[S_ST_ENABLED] != 0
    st_ref, st_mask, st_wmask = ds[S_ST_REF], ds[S_ST_MASK], ds[S_ST_WMASK]
    s_before = np.int64(stencil[pix])
    # Stencil test: func(ref & mask, stencil & mask).
    s_pass = True
    if st_enabled:
        s_pass = _compare(ds[S_ST_FUNC], st_ref & st_mask, s_before & st_mask)
    d_pass = False
    if not s_pass:
        counters[C_STENCIL_FAIL] += 1
        s_new = _stencil_op(ds[S_ST_FAIL], s_before, st_ref)
    else:
        # Depth test on the fixed-point values.
        d_pass = depth_func == DEPTH_DISABLED or _compare(depth_func, dq, depth[pix])
        if d_pass:
            counters[C_DEPTH_PASS] += 1
            s_new = _stencil_op(ds[S_ST_ZPASS], s_before, st_ref)
        else:
            counters[C_DEPTH_FAIL] += 1
            s_new = _stencil_op(ds[S_ST_ZFAIL], s_before, st_ref)
    if st_enabled:
        s_new = (s_before & ~st_wmask) | (s_new & st_wmask)
        stencil[pix] = np.uint8(s_new & 0xFF)
        s_new = s_new & 0xFF
    else:
        s_new = s_before
    if d_pass and ds[S_DEPTH_WRITE] != 0 and depth_func != DEPTH_DISABLED:
        depth[pix] = dq
    return s_pass, d_pass, s_new


@njit(cache=True, error_model="numpy")
def blend_write(  # pragma: no cover - numba
    pix, s8, sf, blend, float_blend, prim, color, prim_image, overdraw, counters
):
    """Blend the source colour into pixel ``pix`` and write it (R15).

    ``s8`` (4,) is the source as unorm8, ``sf`` (4,) as float (the float-blend variant reads
    it); ``blend`` is a BLEND code.
    """
    if blend == 0:
        for c in range(4):
            color[pix, c] = s8[c]
    elif not float_blend:
        a = np.int64(s8[3])
        for c in range(4):
            s = np.int64(s8[c])
            d = np.int64(color[pix, c])
            v = _mul8(s, a) + _mul8(d, 255 - a) if blend == 1 else s + d
            color[pix, c] = np.uint8(min(v, 255))
    else:
        af = min(max(sf[3], 0.0), 1.0)
        for c in range(4):
            s_c = min(max(sf[c], 0.0), 1.0)
            d_c = color[pix, c] / 255.0
            vf = s_c * af + d_c * (1.0 - af) if blend == 1 else s_c + d_c
            color[pix, c] = np.uint8(np.rint(min(max(vf, 0.0), 1.0) * 255.0))
    prim_image[pix] = prim
    overdraw[pix] += 1
    counters[C_WRITTEN] += 1


@njit(cache=True, error_model="numpy")
def merge_fragments(  # pragma: no cover - numba
    pixel,
    depth_q,
    src8,
    src_f,
    prim,
    draw,
    color,
    depth,
    stencil,
    prim_image,
    overdraw,
    draw_state,
    float_blend,
    record,
    rec_depth_before,
    rec_depth_pass,
    rec_stencil_pass,
    rec_stencil_before,
    rec_stencil_after,
    rec_color_before,
    rec_color_after,
    rec_written,
    counters,
):
    """Merge every fragment into the buffers, in order (one readable loop, GL §17.3).

    ``draw_state`` (D, 11) holds each draw's state (DRAW_STATE_COLUMNS); ``draw`` (F,) says
    which draw a fragment belongs to.
    """
    for f in range(pixel.shape[0]):
        pix = pixel[f]
        ds = draw_state[draw[f]]
        if record:
            rec_depth_before[f] = depth[pix]
            rec_stencil_before[f] = stencil[pix]
            for c in range(4):
                rec_color_before[f, c] = color[pix, c]
        s_pass, d_pass, s_after = depth_stencil(pix, depth_q[f], ds, depth, stencil, counters)
        if d_pass:
            blend_write(pix, src8[f], src_f[f], ds[S_BLEND], float_blend, prim[f], color,
                        prim_image, overdraw, counters)  # fmt: skip
        if record:
            rec_depth_pass[f] = d_pass
            rec_stencil_pass[f] = s_pass
            rec_stencil_after[f] = s_after
            rec_written[f] = d_pass
            for c in range(4):
                rec_color_after[f, c] = color[pix, c]
