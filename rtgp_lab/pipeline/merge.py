"""Merge (ROP): stencil test, depth test, stencil operations, depth write, blending.

docs/conformance.md R13–R15, GL §17.3. Fragments are processed one at a time in primitive order:

    stencil test -> depth test -> stencil op (fail / depth-fail / pass) -> depth write
    -> blend -> colour write (the channels glColorMask leaves open)

Two-sided stencil (glStencilFuncSeparate / glStencilOpSeparate): a back-facing fragment is
tested and updated with its draw's back-face state, row D + draw of the (2D, 12) state
table (``state_rows``); rows D.. repeat the front rows where a draw has one state. A
fragment with every channel masked changes no colour, primitive id or overdraw.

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

from rtgp_lab.scene.model import State, StencilState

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

#: Columns of the (2D, 12) int64 per-draw state table the merge kernel reads (rows 0..D−1
#: the front faces', D..2D−1 the back faces'); color_mask has bit k set when channel k
#: (r, g, b, a) is written.
DRAW_STATE_COLUMNS: tuple[str, ...] = (
    "depth_func", "depth_write", "blend", "stencil_enabled", "stencil_func", "stencil_ref",
    "stencil_mask", "stencil_fail", "stencil_depth_fail", "stencil_depth_pass",
    "stencil_write_mask", "color_mask",
)  # fmt: skip
(S_DEPTH_FUNC, S_DEPTH_WRITE, S_BLEND, S_ST_ENABLED, S_ST_FUNC, S_ST_REF, S_ST_MASK,
 S_ST_FAIL, S_ST_ZFAIL, S_ST_ZPASS, S_ST_WMASK, S_COLOR_MASK) = range(
    len(DRAW_STATE_COLUMNS))  # fmt: skip
#: color_mask of a draw that writes every channel.
ALL_CHANNELS = 0b1111

#: Indices into the counters array the merge kernel increments.
C_STENCIL_FAIL, C_DEPTH_PASS, C_DEPTH_FAIL, C_WRITTEN = 0, 1, 2, 3
N_MERGE_COUNTERS = 4


def draw_state_table(states: Sequence[State | None]) -> np.ndarray:
    """(2D, 12) int64 table of every draw's depth, blend, stencil and colour-mask state
    (DRAW_STATE_COLUMNS): the front faces' rows, then the back faces'. A draw whose state is
    None (one the drivers never read: culled, or nothing to rasterize) gets zero rows; a
    state shared by many draws is translated once."""
    rows: dict[int, tuple[list[int], list[int]]] = {}
    table = np.zeros((2, len(states), len(DRAW_STATE_COLUMNS)), dtype=np.int64)
    for d, st in enumerate(states):
        if st is None:
            continue
        if id(st) not in rows:
            rows[id(st)] = (_state_row(st, st.stencil), _state_row(st, st.stencil.back_face))
        table[0, d], table[1, d] = rows[id(st)]
    return table.reshape(-1, len(DRAW_STATE_COLUMNS))


def _state_row(st: State, sten: StencilState) -> list[int]:
    """One row of the state table: ``st`` with the stencil state ``sten`` of one face."""
    depth_func = DEPTH_DISABLED if st.depth_test == "false" else COMPARE[st.depth_test]
    color_mask = sum(1 << k for k, on in enumerate(st.color_mask) if on)
    return [
        depth_func, int(st.depth_write), BLEND[st.blend], int(st.stencil.enabled),
        COMPARE[sten.func], sten.ref, sten.mask, STENCIL_OPS[sten.fail],
        STENCIL_OPS[sten.depth_fail], STENCIL_OPS[sten.depth_pass], sten.write_mask,
        color_mask,
    ]  # fmt: skip


def state_rows(draw: np.ndarray, facing: np.ndarray, n_draws: int) -> np.ndarray:
    """(F,) int64 each fragment's row of the state table: its draw's, D + its draw's when
    it faces back (``facing`` −1, setup.py's window-space winding)."""
    return draw.astype(np.int64) + np.where(facing < 0, n_draws, 0)


def separate_state(state: State) -> bool:
    """Whether a draw needs what only the recording driver's merge does: a back-face stencil
    state of its own, or a colour mask (the streaming kernel merges every fragment with
    its draw's front row and writes every channel)."""
    return state.stencil.back is not None or state.color_mask != (True, True, True, True)


def merge_records(n: int) -> dict[str, np.ndarray]:
    """Zeroed per-fragment records of ``n`` fragments for merge_fragments to fill (module
    docstring; n = 0 when nothing is recorded)."""
    return {
        "depth_before": np.zeros(n, np.uint32),
        "depth_pass": np.zeros(n, np.bool_),
        "stencil_pass": np.zeros(n, np.bool_),
        "stencil_before": np.zeros(n, np.uint8),
        "stencil_after": np.zeros(n, np.uint8),
        "color_before": np.zeros((n, 4), np.uint8),
        "color_after": np.zeros((n, 4), np.uint8),
        "written": np.zeros(n, np.bool_),
    }


@njit(cache=True, error_model="numpy", inline="always")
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


@njit(cache=True, error_model="numpy", inline="always")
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


@njit(cache=True, error_model="numpy", inline="always")
def _compare(func, a, b):  # pragma: no cover - numba
    """GL's comparison ``func`` (COMPARE) of a against b. Its codes are the sets of the
    outcomes that pass, as bits: 1 less, 2 equal, 4 greater (lequal 3, notequal 5, gequal 6,
    always 7, never 0); without branches, so that a loop of them runs several at a time."""
    return (
        (((func & 1) != 0) & (a < b))
        | (((func & 2) != 0) & (a == b))
        | (((func & 4) != 0) & (a > b))
    )


@njit(cache=True, error_model="numpy", inline="always")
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


@njit(cache=True, error_model="numpy", inline="always")
def _mul8(a, b):  # pragma: no cover - numba
    """mul8(a, b) of two values 0..255, in 32-bit integers (t < 2^16; 32 bits let a loop
    of them run eight at a time)."""
    t = np.int32(a) * np.int32(b)
    return np.int32(np.int32(t + np.int32(np.int32(t) >> 8) + np.int32(0x80)) >> 8)


@njit(cache=True, error_model="numpy", inline="always")
def state_scalars(draw_state, draw):  # pragma: no cover - numba
    """Row ``draw`` of the state table as a tuple (kernels keep it in registers)."""
    r = draw_state[draw]
    return (r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8], r[9], r[10], r[11])


@njit(cache=True, error_model="numpy", inline="always")
def depth_stencil(ds, dq, d_before, s_before):  # pragma: no cover - numba
    """Stencil test → depth test → stencil op → depth write of one fragment (GL §17.3).

    Args:
        ds: the draw's state (``state_scalars``).
        dq: the fragment's fixed-point depth.
        d_before, s_before: the pixel's stored depth and stencil (int64).

    Returns:
        (stencil passed, depth passed, the stencil value after (masked, wrapped; stored
        only when the stencil test is enabled), whether the depth buffer takes dq).

    Equations take and return scalars; the drivers read and write the buffers. (An array
    handed to an inlined function costs a reference-count call per fragment, and a counter
    kept in an array a store per fragment: 20 ns each on this path.)
    """
    depth_func = ds[S_DEPTH_FUNC]
    st_enabled = ds[S_ST_ENABLED] != 0
    st_ref = ds[S_ST_REF]
    # Stencil test: func(ref & mask, stencil & mask).
    s_pass = True
    if st_enabled:
        s_pass = _compare(ds[S_ST_FUNC], st_ref & ds[S_ST_MASK], s_before & ds[S_ST_MASK])
    d_pass = False
    if not s_pass:
        op = ds[S_ST_FAIL]
    else:
        # Depth test on the fixed-point values.
        if depth_func == DEPTH_DISABLED:
            d_pass = True
        else:
            d_pass = _compare(depth_func, dq, d_before)
        op = ds[S_ST_ZPASS] if d_pass else ds[S_ST_ZFAIL]
    s_after = s_before
    if st_enabled:
        wmask = ds[S_ST_WMASK]
        s_after = ((s_before & ~wmask) | (_stencil_op(op, s_before, st_ref) & wmask)) & 0xFF
    write_depth = d_pass and ds[S_DEPTH_WRITE] != 0 and depth_func != DEPTH_DISABLED
    return s_pass, d_pass, s_after, write_depth


@njit(cache=True, error_model="numpy", inline="always")
def blend(s8, sf, d8, mode, float_blend):  # pragma: no cover - numba
    """The colour written for source s8 (unorm8 RGBA) over destination d8 (R15).

    ``sf`` is the source as float (the float-blend variant reads it); ``mode`` a BLEND
    code. Returns four uint8.
    """
    if mode == 0:
        return s8
    if not float_blend:
        a = np.int64(s8[3])
        if mode == 1:
            return (_lerp8(s8[0], d8[0], a), _lerp8(s8[1], d8[1], a), _lerp8(s8[2], d8[2], a),
                    _lerp8(s8[3], d8[3], a))  # fmt: skip
        return (_add8(s8[0], d8[0]), _add8(s8[1], d8[1]), _add8(s8[2], d8[2]), _add8(s8[3], d8[3]))
    af = min(max(sf[3], 0.0), 1.0)
    return (
        _float_blend(sf[0], d8[0], af, mode),
        _float_blend(sf[1], d8[1], af, mode),
        _float_blend(sf[2], d8[2], af, mode),
        _float_blend(sf[3], d8[3], af, mode),
    )


@njit(cache=True, error_model="numpy", inline="always")
def _lerp8(s, d, a):  # pragma: no cover - numba
    """min(255, mul8(S, A) + mul8(D, 255 − A)): SRC_ALPHA, ONE_MINUS_SRC_ALPHA in 8 bits."""
    v = np.int32(_mul8(s, a) + _mul8(d, 255 - a))
    return np.uint8(v if v < 255 else 255)


@njit(cache=True, error_model="numpy", inline="always")
def _add8(s, d):  # pragma: no cover - numba
    """min(255, S + D): ONE, ONE in 8 bits."""
    v = np.int64(s) + np.int64(d)
    return np.uint8(v if v < 255 else 255)


@njit(cache=True, error_model="numpy", inline="always")
def _float_blend(s, d8, af, mode):  # pragma: no cover - numba
    """The ``float-blend`` variant: blend in float, then round to unorm8."""
    s_c = min(max(s, 0.0), 1.0)
    d_c = d8 / 255.0
    vf = s_c * af + d_c * (1.0 - af) if mode == 1 else s_c + d_c
    return np.uint8(np.rint(min(max(vf, 0.0), 1.0) * 255.0))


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

    ``draw_state`` (2D, 12) holds each draw's state (DRAW_STATE_COLUMNS); ``draw`` (F,) is
    a fragment's row of it (``state_rows``: its draw, or D + its draw facing back).
    """
    n_stencil_fail = n_depth_pass = n_depth_fail = n_written = 0
    for f in range(pixel.shape[0]):
        pix = pixel[f]
        ds = state_scalars(draw_state, draw[f])
        if record:
            rec_depth_before[f] = depth[pix]
            rec_stencil_before[f] = stencil[pix]
            for c in range(4):
                rec_color_before[f, c] = color[pix, c]
        s_pass, d_pass, s_after, write_depth = depth_stencil(
            ds, depth_q[f], depth[pix], np.int64(stencil[pix])
        )
        if ds[S_ST_ENABLED] != 0:
            stencil[pix] = np.uint8(s_after)
        if write_depth:
            depth[pix] = depth_q[f]
        if not s_pass:
            n_stencil_fail += 1
        elif not d_pass:
            n_depth_fail += 1
        else:
            n_depth_pass += 1
            mask = ds[S_COLOR_MASK]
            if mask != 0:
                s8 = (src8[f, 0], src8[f, 1], src8[f, 2], src8[f, 3])
                sf = (src_f[f, 0], src_f[f, 1], src_f[f, 2], src_f[f, 3])
                d8 = (color[pix, 0], color[pix, 1], color[pix, 2], color[pix, 3])
                out = blend(s8, sf, d8, ds[S_BLEND], float_blend)
                for c in range(4):
                    if (mask >> c) & 1:
                        color[pix, c] = out[c]
                prim_image[pix] = prim[f]
                overdraw[pix] += 1
                n_written += 1
        if record:
            rec_depth_pass[f] = d_pass
            rec_stencil_pass[f] = s_pass
            rec_stencil_after[f] = s_after
            rec_written[f] = d_pass and ds[S_COLOR_MASK] != 0
            for c in range(4):
                rec_color_after[f, c] = color[pix, c]
    counters[C_STENCIL_FAIL] += n_stencil_fail
    counters[C_DEPTH_PASS] += n_depth_pass
    counters[C_DEPTH_FAIL] += n_depth_fail
    counters[C_WRITTEN] += n_written  # the fragments that pass with a channel open
