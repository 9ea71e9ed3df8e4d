"""Multisampling: coverage and depth per sample, one shading per fragment, the resolve.

docs/conformance.md R16. A framebuffer of N samples per pixel holds N colours, depths and
stencil values per pixel. Sample k of pixel (i, j) sits at (i + sx_k, j + sy_k) (window
units, y up, from the pixel's lower-left corner); after the snap (R6) it is the lattice
point (S·i + dx_k, S·j + dy_k) with dx_k = round(S·(sx_k − ½)), S = 2^b. Then

    mask(P)  = Σ_k 2^k [e_0 + bias_0 ≥ 0 ∧ e_1 + bias_1 ≥ 0 ∧ e_2 + bias_2 ≥ 0 at sample k]
             with e(P + d) = e(P) + A·dx + B·dy         (R7, the tie rule per sample)
    fragment = a pixel with mask ≠ 0, shaded once at its centre (x + ½, y + ½)
    z_k      = Σ λ_m(sample k) z_m                      (depth at each sample, R8's plane)

and the merge (stencil, depth, blend: pipeline/merge.py) runs on every covered sample as
on a pixel of its own. The resolve, as llvmpipe's glBlitFramebuffer does it (measured):

    c = round_half_even(255 · ((Σ_k c8_k · (1/255)) · (1/N)))    in float32, k in order

Sample buffers are flat, sample k of window pixel p at index p·N + k.

``SAMPLE_POSITIONS`` holds llvmpipe's four (measured with glGetMultisamplefv and by
coverage, tests/test_multisample.py) and, for 2, 8 and 16, the standard Direct3D patterns
read in GL's y-up window as llvmpipe reads its 4 (llvmpipe has no 2, 8 or 16: a request for
2 samples gets 4).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numba import njit

from rtgp_lab.pipeline import merge as mg
from rtgp_lab.pipeline.interpolate import edge_planes, piece_scalars, screen_weights, window_depth
from rtgp_lab.pipeline.raster import covers
from rtgp_lab.pipeline.setup import SETUP_STATUS, Setup


def _d3d(offsets: tuple[tuple[int, int], ...]) -> tuple[tuple[float, float], ...]:
    """A Direct3D pattern given in 1/16 pixel from the centre, as positions in the pixel."""
    return tuple((0.5 + dx / 16, 0.5 + dy / 16) for dx, dy in offsets)


#: Sample positions (x, y) in the pixel, from its lower-left corner, y up.
SAMPLE_POSITIONS: dict[int, tuple[tuple[float, float], ...]] = {
    1: ((0.5, 0.5),),
    2: _d3d(((4, 4), (-4, -4))),
    4: ((0.375, 0.125), (0.875, 0.375), (0.125, 0.625), (0.625, 0.875)),  # llvmpipe's
    8: _d3d(((1, -3), (-1, 3), (5, 1), (-3, -5), (-5, 5), (-7, -1), (3, 7), (7, -7))),
    16: _d3d(((1, 1), (-1, -3), (-3, 2), (4, -1), (-5, -2), (2, 5), (5, 3), (3, -5),
              (-2, 6), (0, -7), (-4, -6), (-6, 4), (-8, 0), (7, -4), (6, 7), (-7, -8))),
}  # fmt: skip
#: The counts llvmpipe draws too (the others are not comparable with the reference).
GL_COMPARABLE = (1, 4)


class SamplesError(ValueError):
    """A sample count the pipeline does not have."""


def check_samples(samples: object, what: str = "render") -> int:
    """``samples`` as an int of SAMPLE_POSITIONS, or SamplesError naming it."""
    if isinstance(samples, bool) or not isinstance(samples, int | np.integer):
        raise SamplesError(f"{what}: samples must be an integer, got {samples!r}")
    if int(samples) not in SAMPLE_POSITIONS:
        raise SamplesError(
            f"{what}: samples must be one of {', '.join(map(str, SAMPLE_POSITIONS))}, got {samples}"
        )
    return int(samples)


def sample_offsets(samples: int, subpixel_bits: int) -> np.ndarray:
    """(N, 2) int64 lattice offsets of the samples from the pixel centre,
    round(2^b·(s − ½)) (exact for every pattern at 4 or more sub-pixel bits)."""
    pos = np.asarray(SAMPLE_POSITIONS[samples], dtype=np.float64)
    return np.rint((pos - 0.5) * (1 << subpixel_bits)).astype(np.int64)


@njit(cache=True, error_model="numpy")
def _traverse_samples(  # pragma: no cover - numba
    A, B, C, bias, bbox, s, offsets, start, stop, out_piece, out_x, out_y, out_mask
):
    """Fill ``out_*`` with the pixels of pieces ``start..stop`` that cover a sample, and
    their coverage masks; like raster.traverse, a piece is never split between calls."""
    n = 0
    cap = out_piece.shape[0]
    n_s = offsets.shape[0]
    for p in range(start, stop):
        x0, y0, x1, y1 = bbox[p, 0], bbox[p, 1], bbox[p, 2], bbox[p, 3]
        if x1 < x0 or y1 < y0:
            continue
        if (x1 - x0 + 1) * (y1 - y0 + 1) > cap - n:
            return n, p
        for y in range(y0, y1 + 1):
            for x in range(x0, x1 + 1):
                mask = 0
                for k in range(n_s):
                    px = s * x + offsets[k, 0]
                    py = s * y + offsets[k, 1]
                    e0 = A[p, 0] * px + B[p, 0] * py + C[p, 0] + bias[p, 0]
                    e1 = A[p, 1] * px + B[p, 1] * py + C[p, 1] + bias[p, 1]
                    e2 = A[p, 2] * px + B[p, 2] * py + C[p, 2] + bias[p, 2]
                    if covers(e0, e1, e2):
                        mask |= 1 << k
                if mask != 0:
                    out_piece[n] = p
                    out_x[n] = x
                    out_y[n] = y
                    out_mask[n] = mask
                    n += 1
    return n, stop


def sample_bbox(
    setup: Setup, offsets: np.ndarray, subpixel_bits: int, width: int, height: int
) -> np.ndarray:
    """(P, 4) inclusive pixel range x0, y0, x1, y1 of the pixels one of whose samples may be
    inside each piece, S·i + dx_k ∈ [min X, max X] for some k (likewise y), clamped to the
    frame; empty for the pieces the rasterizer does not take (culled, degenerate). A piece
    off screen at the pixel centres may still cover a sample."""
    s = 1 << subpixel_bits
    out = np.zeros((len(setup.piece_id), 4), dtype=np.int64)
    out[:, 2] = out[:, 3] = -1
    take = (setup.status == SETUP_STATUS["raster"]) | (setup.status == SETUP_STATUS["offscreen"])
    xs, ys = setup.X[take], setup.Y[take]
    dx, dy = offsets[:, 0], offsets[:, 1]
    out[take, 0] = np.maximum(-((dx.max() - xs.min(axis=1)) // s), 0)
    out[take, 1] = np.maximum(-((dy.max() - ys.min(axis=1)) // s), 0)
    out[take, 2] = np.minimum((xs.max(axis=1) - dx.min()) // s, width - 1)
    out[take, 3] = np.minimum((ys.max(axis=1) - dy.min()) // s, height - 1)
    return out


def rasterize_samples(
    setup: Setup,
    offsets: np.ndarray,
    subpixel_bits: int,
    width: int,
    height: int,
    pieces: tuple[int, int] | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Every pixel of the pieces ``start..stop`` with a covered sample: (piece, x, y, mask)
    arrays in primitive order, mask int64 (bit k: sample k covered)."""
    bbox = sample_bbox(setup, offsets, subpixel_bits, width, height)
    start, stop = pieces if pieces is not None else (0, len(setup.piece_id))
    area = np.maximum(bbox[:, 2] - bbox[:, 0] + 1, 0) * np.maximum(bbox[:, 3] - bbox[:, 1] + 1, 0)
    area = area[start:stop]
    largest = int(area.max()) if len(area) else 0
    cap = max(min(int(area.sum()), 1 << 24), largest, 1)
    chunks = []
    while start < stop:
        out = (np.empty(cap, np.int64), np.empty(cap, np.int32), np.empty(cap, np.int32),
               np.empty(cap, np.int64))  # fmt: skip
        n, start = _traverse_samples(setup.A, setup.B, setup.C, setup.bias, bbox,
                                     np.int64(1 << subpixel_bits), offsets, start, stop,
                                     *out)  # fmt: skip
        chunks.append(tuple(c[:n] for c in out))
    if not chunks:
        return (np.zeros(0, np.int64), np.zeros(0, np.int32), np.zeros(0, np.int32),
                np.zeros(0, np.int64))  # fmt: skip
    piece, x, y, mask = (np.concatenate(c) for c in zip(*chunks, strict=True))
    return piece, x, y, mask


@njit(cache=True, error_model="numpy")
def _sample_depths(  # pragma: no cover - numba
    piece, x, y, window, inv_w, bary, A, B, C, s, shift, z
):
    """z[f, k] = Σ λ_m z_m at sample k of fragment f (``shift`` (N, 2): the samples'
    offsets from the pixel centre in pixels, so that screen_weights' centre x + ½ lands on
    the sample)."""
    for f in range(piece.shape[0]):
        k = piece[f]
        plane, exact = edge_planes(window, k)
        edges, zs = piece_scalars(A, B, C, inv_w, bary, window, k)[:2]
        for j in range(shift.shape[0]):
            l0, l1, l2 = screen_weights(plane, exact, edges, s, x[f] + shift[j, 0],
                                        y[f] + shift[j, 1])  # fmt: skip
            z[f, j] = window_depth(l0, l1, l2, zs)


def sample_depths(
    setup: Setup, piece: np.ndarray, x: np.ndarray, y: np.ndarray, samples: int, bits: int
) -> np.ndarray:
    """(F, N) float32 window depth at every sample of every fragment (covered or not)."""
    shift = np.asarray(SAMPLE_POSITIONS[samples], dtype=np.float64) - 0.5
    z = np.empty((len(piece), samples), dtype=np.float32)
    _sample_depths(piece, x, y, setup.window, setup.inv_w, setup.bary, setup.A, setup.B,
                   setup.C, np.int64(1 << bits), shift, z)  # fmt: skip
    return z


@dataclass(frozen=True)
class SampleFragments:
    """The covered samples of fragments, fragment by fragment, samples in order."""

    frag: np.ndarray  # (M,) int64 the fragment
    sample: np.ndarray  # (M,) int64 its sample k
    index: np.ndarray  # (M,) int64 buffer index p·N + k


def centroid_shift(mask: np.ndarray, samples: int) -> np.ndarray:
    """(F, 2) where centroid interpolation evaluates each fragment, from its pixel centre:
    0 when every sample of ``mask`` is set (or none), else the lowest one's position − ½.
    llvmpipe takes the mask after its early depth and stencil tests (measured:
    docs/conformance.md R16; ``surviving_masks``)."""
    pos = np.asarray(SAMPLE_POSITIONS[samples], dtype=np.float64) - 0.5
    full = (mask == (1 << samples) - 1) | (mask == 0)
    lowest = np.zeros(len(mask), dtype=np.int64)
    for k in range(samples - 1, -1, -1):  # ends at the lowest bit set
        lowest = np.where((mask >> k) & 1 == 1, k, lowest)
    return np.where(full[:, None], 0.0, pos[lowest])


def covered_samples(mask: np.ndarray, pixel: np.ndarray, samples: int) -> SampleFragments:
    """Each fragment's covered samples (bit k of ``mask``), in fragment order."""
    bits = (mask[:, None] >> np.arange(samples, dtype=np.int64)[None, :]) & 1
    frag, sample = np.nonzero(bits)
    return SampleFragments(frag=frag.astype(np.int64), sample=sample.astype(np.int64),
                           index=pixel[frag] * samples + sample)  # fmt: skip


@njit(cache=True, error_model="numpy")
def _resolve(color, samples, out):  # pragma: no cover - numba
    inv255 = np.float32(1.0 / 255.0)
    inv_n = np.float32(1.0 / samples)
    for p in range(out.shape[0]):
        for c in range(4):
            acc = np.float32(0.0)
            for k in range(samples):
                acc += np.float32(color[p * samples + k, c]) * inv255
            out[p, c] = np.uint8(np.rint(acc * inv_n * np.float32(255.0)))


def resolve(color: np.ndarray, samples: int) -> np.ndarray:
    """(P, 4) uint8 pixels from (P·N, 4) uint8 samples: the module docstring's average."""
    out = np.empty((len(color) // samples, 4), dtype=np.uint8)
    _resolve(color, np.int64(samples), out)
    return out


def merge_samples(
    setup: Setup,
    frags: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray],
    src8: np.ndarray,
    color: np.ndarray,
    prim: np.ndarray,
    draw: np.ndarray,
    buffers: tuple[np.ndarray, ...],
    draw_state: np.ndarray,
    settings: tuple[int, int, int, int, bool, bool],
    counters: np.ndarray,
) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    """Merge every covered sample of the fragments (in order) into the sample buffers.

    Args:
        setup: the pieces.
        frags: (piece, x, y, mask) of every fragment (rasterize_samples).
        src8, color, prim, draw: each fragment's unorm8 and float colour, primitive, and
            row of the state table (merge.state_rows).
        buffers: (color, depth, stencil, prim_image, overdraw), flat per sample.
        draw_state: merge.DRAW_STATE_COLUMNS of every draw, front rows then back.
        settings: (samples, frame width, subpixel bits, depth bits, nearest depth rounding,
            float blend).
        counters: merge counters (merge.C_*), incremented per sample.

    Returns:
        (the fragments' ``merge`` rows: the record of their first covered sample, with
        depth_pass, stencil_pass and written true when any sample's was; the ``samples``
        table: every covered sample's record).
    """
    samples, width, bits, depth_bits, nearest, float_blend = settings
    piece, x, y, mask = frags
    z = sample_depths(setup, piece, x, y, samples, bits)
    cov = covered_samples(mask, y.astype(np.int64) * width + x, samples)
    z_s = z[cov.frag, cov.sample]
    dq = mg.quantize_depth(z_s, depth_bits, "nearest" if nearest else "truncate")
    m = len(cov.frag)
    rec = mg.merge_records(m)
    mg.merge_fragments(
        cov.index, dq, np.ascontiguousarray(src8[cov.frag]), np.ascontiguousarray(color[cov.frag]),
        prim[cov.frag], draw[cov.frag], buffers[0], buffers[1], buffers[2], buffers[3],
        buffers[4], draw_state, float_blend, True,
        rec["depth_before"], rec["depth_pass"], rec["stencil_pass"], rec["stencil_before"],
        rec["stencil_after"], rec["color_before"], rec["color_after"], rec["written"], counters,
    )  # fmt: skip
    table = {"frag_id": cov.frag, "sample": cov.sample, "mask": mask[cov.frag],
             "x": x[cov.frag], "y": y[cov.frag], "z": z_s, "depth": dq}  # fmt: skip
    for name in ("depth_before", "depth_pass", "stencil_pass", "stencil_before",
                 "stencil_after", "written"):  # fmt: skip
        table[name] = rec[name]
    for k, c in enumerate("rgba"):
        table[f"before_{c}"] = rec["color_before"][:, k]
        table[f"after_{c}"] = rec["color_after"][:, k]
    # Per fragment: its first covered sample, and "any sample" for the pass flags.
    n = len(piece)
    first = np.searchsorted(cov.frag, np.arange(n))
    frag_rec = {name: v[first] for name, v in rec.items()}
    frag_rec["depth"] = dq[first]
    for name in ("depth_pass", "stencil_pass", "written"):
        frag_rec[name] = np.bincount(cov.frag, weights=rec[name], minlength=n) > 0
    return frag_rec, table


def surviving_masks(
    setup: Setup,
    frags: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray],
    prim: np.ndarray,
    draw: np.ndarray,
    buffers: tuple[np.ndarray, ...],
    draw_state: np.ndarray,
    settings: tuple[int, int, int, int, bool, bool],
) -> np.ndarray:
    """(F,) int64 each fragment's covered samples that pass the stencil and depth tests:
    a merge of the fragments on copies of the buffers (the tests do not depend on colour,
    so they come out as the real merge's will)."""
    n = len(frags[0])
    scratch = tuple(b.copy() for b in buffers)
    _, table = merge_samples(setup, frags, np.zeros((n, 4), np.uint8), np.zeros((n, 4)), prim,
                             draw, scratch, draw_state, settings,
                             np.zeros(mg.N_MERGE_COUNTERS, np.int64))  # fmt: skip
    passed = table["depth_pass"] & table["stencil_pass"]
    bits = np.where(passed, np.int64(1) << table["sample"], 0)
    return np.bincount(table["frag_id"], weights=bits, minlength=n).astype(np.int64)


def resolved_images(
    buffers: tuple[np.ndarray, ...], samples: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Per-pixel buffers from per-sample ones (color, depth, stencil, prim_image,
    overdraw): the colour resolve, sample 0's depth and stencil (glBlitFramebuffer's
    NEAREST takes one sample), the newest primitive that shows in a sample (prim ids grow in
    draw order) and the writes of the most-written sample."""
    color, depth, stencil, prim_image, overdraw = buffers
    return (
        resolve(color, samples),
        np.ascontiguousarray(depth[::samples]),
        np.ascontiguousarray(stencil[::samples]),
        prim_image.reshape(-1, samples).max(axis=1),
        overdraw.reshape(-1, samples).max(axis=1),
    )


def sample_prim_ids(trace: Any, samples: int) -> np.ndarray:
    """(H, W, N) int64 primitive id of the last fragment written at every sample, −1 none,
    row 0 the top row, from a multisampled ``fragments`` trace (its samples table)."""
    s, f = trace.table("samples"), trace.table("fragments")
    out = np.full((trace.height, trace.width, samples), -1, dtype=np.int64)
    rows = np.flatnonzero(s["written"])  # in merge order: the last write of a sample stands
    prim = dict(zip(f["frag_id"].tolist(), f["prim_id"].tolist(), strict=True))
    ids = np.array([prim[i] for i in s["frag_id"][rows].tolist()], dtype=np.int64)
    flat = np.ravel_multi_index(
        (trace.height - 1 - s["y"][rows], s["x"][rows], s["sample"][rows]), out.shape
    )
    _, from_end = np.unique(flat[::-1], return_index=True)
    last = len(flat) - 1 - from_end
    out.reshape(-1)[flat[last]] = ids[last]
    return out
