"""The streaming driver: pieces flow through traversal, interpolation, shading and merge
straight into the framebuffer, band by band, with no per-fragment arrays.

What an untraced or ``counters`` frame runs, and an unfiltered ``fragments`` trace's draws
(it fills the recording sink then: SINK_COLUMNS, and for an RGBA8-textured draw its
texture_samples rows, ``sample_arrays``). It calls the same scalar equations as the
recording driver (``frame._staged_fragments``): the edge tests with the tie rule
(setup.py), λ, z, the perspective weights (interpolate.py), the lighting (shade.py), the
depth quantization, unorm8 conversion, tests and blend (merge.py), in the same order and
without fastmath, so both produce the same bits.

    bins     = bin_pieces(setup, start, stop)      pieces per band of BAND_ROWS rows, in order
    for every band, in parallel:                   bands share no pixel
        for every piece of the band, in primitive order:
            for every covered pixel of its rows:   exact spans from the integer edges
                λ -> z -> depth and stencil test -> (passed) shade -> blend -> write

Each piece takes one of five loops (``_piece``, specialized by a compile-time ``path``):
a fragments trace's; a textured draw's or one with the stencil test; and without those, a
constant colour's, an unlit and a lit draw's. It is one function: each specialization
keeps only its own values in registers, where one loop for every case spilled them all to
the stack and reloaded them per fragment. A band calls the loop once per run of pieces
of one kind, not per piece: a call hands over every array of the frame.

The constant-colour and unlit loops merge a long exact span (SPAN_MIN pixels or more) a
step at a time instead of a pixel at a time: the depths and colours of all its pixels
(``_span_depths``, ``_span_shade``), then their depth tests, then their blends and writes
(``_merge_span``). Each step is a loop without branches over distinct pixels, which the
compiler runs eight pixels at a time (the colour buffer is read as one uint32 per pixel,
the 8-bit blend computed in 32-bit integers); the values are those of the pixel loop, and
so are the bits. On the 20 layers this made the frame 2.4x faster. A long span of a draw
textured on the 8-bit path (not lit, no stencil test), traced or not, does the same
(``_span_quads``, ``_span_texture``): its quads' λ and levels, then its pixels' depths
and colours in loops that keep the texel loads apart from the arithmetic before and after
them, which runs eight pixels at a time, and so do the wraps of a texture whose sides are
powers of two (the textured scene's kernel: 18.8 -> about 6 ms on one thread).

Bands run in parallel (numba ``prange``), dealt out to the threads like cards
(``band_order``); each pixel still sees its fragments in primitive order, so the output and
counters are the same with 1 or 2 threads. The functions a loop calls per span or per
fragment allocate nothing and are built without reference counting (``tk.NO_REFCOUNT``, as
texture/kernel.py's): counting their array arguments up and down at every call made the
two threads fight over the counters. Shading is per draw:
``unlit``, ``flat``, ``gouraud``, ``lambert`` and ``blinn_phong`` run inside the kernel, and
so does texturing of RGBA8 textures (texture/kernel.py: the quad's derivatives from the
piece's planes, λ, levels, filters); EWA-filtered and float textures go through the
recording driver's batches.

Shapes: pieces P as in setup.py; draws D; counters (bands, N_COUNTERS) int64.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from rtgp_lab.pipeline import merge as mg
from rtgp_lab.pipeline import threads as _threads  # noqa: F401  (the layer, before prange)
from rtgp_lab.pipeline.framebuffer import clear_rows, present_row
from rtgp_lab.pipeline.interpolate import (
    against_original,
    edge_planes,
    perspective_weights,
    piece_scalars,
    screen_weights,
    window_depth,
)
from rtgp_lab.pipeline.raster import covers, row_span
from rtgp_lab.pipeline.shade import SHADING_CODES, light_scalars, lit_rgb
from rtgp_lab.texture import kernel as tk
from rtgp_lab.texture.sample import SAMPLE_COLUMNS
from rtgp_lab.texture.sampler import WRAP_CODES

#: Rows of the framebuffer per band (the unit of parallel work).
BAND_ROWS = 8
#: Pieces at most this many pixels wide are traversed by testing every pixel of the bounding
#: box; wider ones by the exact span of each row (three integer divisions per row).
NARROW = 8
#: Exact spans of at least this many pixels of a constant or unlit colour are merged a span
#: at a time (``_merge_span``); shorter ones do not repay its two calls.
SPAN_MIN = 16
#: Indices into a band's counters row; N_COUNTERS of them.
K_FRAGMENTS = mg.N_MERGE_COUNTERS
K_TEXTURE_SAMPLES = mg.N_MERGE_COUNTERS + 1
N_COUNTERS = mg.N_MERGE_COUNTERS + 2
#: The recording sink a fragments trace hands the kernel: the first fragment index of
#: every piece (P,) int64, then per fragment (F rows) these columns and their dtypes. Each
#: fragment's row is its index in primitive order (the recording driver's order), so bands
#: fill it in parallel and it is the same bits. A streamed trace is unfiltered: its rows
#: are every fragment of its pieces in that order, so which piece and pixel a row is
#: (piece_id, x, y) is rasterization's to say when read (``schema.DERIVED``), not stored.
SINK_COLUMNS: tuple[tuple[str, str, int], ...] = (
    ("z", "float32", 1), ("color", "float64", 4), ("depth", "uint32", 1),
    ("depth_before", "uint32", 1), ("depth_pass", "bool", 1), ("stencil_pass", "bool", 1),
    ("stencil_before", "uint8", 1), ("stencil_after", "uint8", 1), ("src8", "uint8", 4),
    ("color_before", "uint8", 4), ("color_after", "uint8", 4), ("written", "bool", 1),
)  # fmt: skip


#: A streamed textured draw's texture_samples rows (texture/sample.py's SAMPLE_COLUMNS): its
#: float and integer columns each in one flat array, column c's rows at c·S .. c·S + S − 1
#: for S samples (``sample_arrays``), so that every column is a contiguous slice.
SAMPLE_FLOATS = ("u", "v", "dudx", "dvdx", "dudy", "dvdy", "rho", "lam_raw", "lam", "weight",
                 "alpha_a", "beta_a", "alpha_b", "beta_b", "r", "g", "b", "a")  # fmt: skip
SAMPLE_INTS = ("level_a", "level_b", "n_probes", "i0_a", "j0_a", "i1_a", "j1_a", "i0_b",
               "j0_b", "i1_b", "j1_b")  # fmt: skip


def sample_arrays(first_sample: np.ndarray, rows: int) -> tuple[np.ndarray, ...]:
    """The sink's texture_samples part for ``rows`` samples: (each piece's first sample row,
    (P,) int64, −1 for an untextured piece; the float64 columns, the int32 columns (flat,
    SAMPLE_FLOATS and SAMPLE_INTS); helpers (S,) int8). No frag_id or draw_id: a streamed
    trace is unfiltered, and its samples are its textured draws' fragments in order, which
    the trace derives (``schema.DERIVED``)."""
    return (first_sample, np.empty(len(SAMPLE_FLOATS) * rows),
            np.empty(len(SAMPLE_INTS) * rows, np.int32), np.empty(rows, np.int8))  # fmt: skip


def sample_columns(samples: tuple[np.ndarray, ...]) -> dict[str, np.ndarray]:
    """The texture_samples columns (helpers, SAMPLE_COLUMNS) of a filled ``sample_arrays``:
    views, and the columns the kernel does not write (``magnified`` is λ' ≤ 0, sample.py's
    rule; the EWA filter's record is empty)."""
    _, floats, ints, helpers = samples
    n = len(helpers)
    written = dict(zip(SAMPLE_FLOATS, floats.reshape(len(SAMPLE_FLOATS), n), strict=True))
    written.update(zip(SAMPLE_INTS, ints.reshape(len(SAMPLE_INTS), n), strict=True))
    written["magnified"] = written["lam"] <= 0.0
    # The others are the EWA filter's (Ellipses.empty): zeros, one read-only array for all
    # its float columns (six fresh ones were 10 MB to clear at 640x480).
    zeros = np.zeros(n)
    zeros.flags.writeable = False
    cols = {"helpers": helpers}
    for name in SAMPLE_COLUMNS:
        if name in written:
            cols[name] = written[name]
        else:
            cols[name] = np.zeros(n, np.int32) if name == "ewa_texels" else zeros
    return cols


def sink_arrays(rows: int) -> dict[str, np.ndarray]:
    """The sink's per-fragment columns for ``rows`` fragments (SINK_COLUMNS)."""
    return {name: np.empty((rows, width) if width > 1 else rows, dtype=dtype)
            for name, dtype, width in SINK_COLUMNS}  # fmt: skip


def sink_tuple(
    first_frag: np.ndarray,
    arrays: dict[str, np.ndarray],
    samples: tuple[np.ndarray, ...] | None = None,
):
    """The kernel's ``sink`` argument, its columns of several values flat (views: row q's
    value k at 4q + k), then the textured draws' samples (``sample_arrays``; none: the
    pieces record none); ``empty_sink()`` has no rows and records nothing."""
    if samples is None:  # (the first rows are read for textured pieces only)
        samples = sample_arrays(np.zeros(0, np.int64), 0)
    # (Flat: a tuple inside the tuple is not an argument numba's parallel region takes.)
    return (first_frag, *(arrays[name].reshape(-1) for name, _, _ in SINK_COLUMNS), *samples)


def empty_sink():
    return sink_tuple(np.zeros(0, np.int64), sink_arrays(0))


#: Columns of the (D, 5) float64 per-draw shading table: SHADING_CODES, ambient, specular,
#: shininess, and 1 where the draw's colour is one constant whose unorm8 value the
#: interpolation cannot change (``constant_colour``).
SHADE_MODE, SHADE_AMBIENT, SHADE_SPECULAR, SHADE_SHININESS, SHADE_CONSTANT = range(5)

_FLAT = SHADING_CODES["flat"]
_REPEAT, _CLAMP = WRAP_CODES["repeat"], WRAP_CODES["clamp_to_edge"]
_LAMBERT = SHADING_CODES["lambert"]
_BLINN = SHADING_CODES["blinn_phong"]


def constant_colour(colors: np.ndarray) -> np.ndarray | None:
    """The unorm8 colour every fragment of an unlit draw with these vertex colours gets, or None.

    With equal corner colours c, Σ p_i c differs from c by a few ulps (Σ p_i = 1 up to
    rounding; the kernel checks |λ| per fragment so that the p_i stay bounded), so it lies
    between c·(1 − δ) and c·(1 + δ) with δ = 1e-9, far above those ulps. The unorm8
    conversion (float32 rounding, clamp, ×255, rounding) never decreases as its input
    grows, so where both ends of that interval convert to the same unorm8 value, so does
    everything between them: c's unorm8 value is then every fragment's.

    Args:
        colors: (n, 4) float64 vertex colours of the draw.
    """
    if len(colors) == 0 or not _rows_equal(colors) or not np.isfinite(colors[0]).all():
        return None
    c = colors[0]
    lo8, hi8 = mg.to_unorm8(np.sort(np.stack([c * (1 - 1e-9), c * (1 + 1e-9)]), axis=0))
    return lo8 if (lo8 == hi8).all() else None  # (c lies between the ends: lo8 is its value)


@njit(cache=True, error_model="numpy")
def _rows_equal(a):  # pragma: no cover - numba
    """Every row of ``a`` (n, m) equals its first (a scan that stops at the first that
    does not: a draw's colours are seldom all equal)."""
    for i in range(1, a.shape[0]):
        for j in range(a.shape[1]):
            if a[i, j] != a[0, j]:
                return False
    return True


@njit(cache=True, parallel=True, error_model="numpy")
def bin_pieces(status, bbox, start, stop, n_bands, n_runs):  # pragma: no cover - numba
    """The rasterized pieces of ``start..stop`` that reach each band (of BAND_ROWS rows), in
    primitive order.

    The pieces are cut into n_runs consecutive runs, which the threads count band by band
    and then place: run r's pieces of band b go after those of the runs before it, so the
    entries are those of one pass in order. BAND_ROWS is a constant here, so a row's band
    is a shift, not a division. (A million pieces: 24 ms in one pass that divided, now
    12 ms on one thread and 8.5 on two.)

    Returns:
        (band_start (n_bands + 1,), entries): band b's pieces are
        entries[band_start[b]:band_start[b + 1]].
    """
    n = stop - start
    counts = np.zeros((n_runs, n_bands), dtype=np.int64)
    for r in prange(n_runs):
        for k in range(start + r * n // n_runs, start + (r + 1) * n // n_runs):
            if status[k] == 0:
                for b in range(bbox[k, 1] // BAND_ROWS, bbox[k, 3] // BAND_ROWS + 1):
                    counts[r, b] += 1
    band_start = np.empty(n_bands + 1, dtype=np.int64)
    fill = np.empty((n_runs, n_bands), dtype=np.int64)  # where run r's next entry of b goes
    total = 0
    for b in range(n_bands):
        band_start[b] = total
        for r in range(n_runs):
            fill[r, b] = total
            total += counts[r, b]
    band_start[n_bands] = total
    entries = np.empty(total, dtype=np.int64)
    for r in prange(n_runs):
        for k in range(start + r * n // n_runs, start + (r + 1) * n // n_runs):
            if status[k] == 0:
                for b in range(bbox[k, 1] // BAND_ROWS, bbox[k, 3] // BAND_ROWS + 1):
                    entries[fill[r, b]] = k
                    fill[r, b] += 1
    return band_start, entries


@njit(cache=True, error_model="numpy", inline="always")
def _corners(values, vertex_ids, prim, width):  # pragma: no cover - numba
    """The varying ``values`` (N, ≥ width) at the primitive's three corners, row-major."""
    c0, c1, c2 = vertex_ids[prim, 0], vertex_ids[prim, 1], vertex_ids[prim, 2]
    if width == 3:
        return (values[c0, 0], values[c0, 1], values[c0, 2], 0.0, values[c1, 0], values[c1, 1],
                values[c1, 2], 0.0, values[c2, 0], values[c2, 1], values[c2, 2], 0.0)  # fmt: skip
    return (values[c0, 0], values[c0, 1], values[c0, 2], values[c0, 3], values[c1, 0],
            values[c1, 1], values[c1, 2], values[c1, 3], values[c2, 0], values[c2, 1],
            values[c2, 2], values[c2, 3])  # fmt: skip


@njit(cache=True, error_model="numpy", inline="always")
def _mix(p0, p1, p2, corners, j):  # pragma: no cover - numba
    """f_j = Σ_i p_i f_ij of a varying's corner values (``_corners``), as interpolate.py."""
    return p0 * corners[j] + p1 * corners[4 + j] + p2 * corners[8 + j]


@njit(cache=True, error_model="numpy", inline="always")
def _weights(l0, l1, l2, iw, beta, perspective):  # pragma: no cover - numba
    """The fragment's perspective weights against the original triangle (interpolate.py)."""
    w0, w1, w2 = perspective_weights(l0, l1, l2, iw, perspective)
    return (against_original(w0, w1, w2, beta, 0), against_original(w0, w1, w2, beta, 1),
            against_original(w0, w1, w2, beta, 2))  # fmt: skip


@njit(cache=True, error_model="numpy", inline="always")
def _uv(p0, p1, p2, uvs):  # pragma: no cover - numba
    """The texture coordinates (u, v) at the weights p of the corners' uvs (u0, v0, u1, v1,
    u2, v2), as interpolate.py interpolates a varying."""
    return p0 * uvs[0] + p1 * uvs[2] + p2 * uvs[4], p0 * uvs[1] + p1 * uvs[3] + p2 * uvs[5]


@njit(cache=True, error_model="numpy", inline="always")
def _base_colour(mode, p0, p1, p2, colors):  # pragma: no cover - numba
    """The interpolated vertex colour (RGBA) at the weights p, or for ``flat`` shading the
    provoking (last) vertex's."""
    if mode == _FLAT:
        return colors[8], colors[9], colors[10], colors[11]
    return (_mix(p0, p1, p2, colors, 0), _mix(p0, p1, p2, colors, 1),
            _mix(p0, p1, p2, colors, 2), _mix(p0, p1, p2, colors, 3))  # fmt: skip


@njit(cache=True, error_model="numpy", inline="always")
def _textured(rgba, texel):  # pragma: no cover - numba
    """The colour times the texel, channel by channel (pipeline/texturing.py)."""
    return rgba[0] * texel[0], rgba[1] * texel[1], rgba[2] * texel[2], rgba[3] * texel[3]


@njit(cache=True, error_model="numpy", inline="always")
def _shade(  # pragma: no cover - numba
    mode, p0, p1, p2, colors, normals, positions, material, n_lights, lights, eye, lit, tex,
    texel,
):  # fmt: skip
    """The fragment shader of a draw at the fragment's perspective weights (p0, p1, p2)
    against the original triangle (``_weights``): RGBA, unclamped.

    ``colors``, ``normals``, ``positions`` are the primitive's corner values
    (``_corners``); ``material`` (ambient, specular, shininess). With ``tex`` the
    ``texel`` (RGBA) multiplies the colour before lighting (pipeline/texturing.py).
    Scalars and tuples only: an array handed to an inlined function costs a reference
    count per fragment.
    """
    r, g, b, a = _base_colour(mode, p0, p1, p2, colors)
    if tex:
        r, g, b, a = _textured((r, g, b, a), texel)
    if lit:
        r, g, b = lit_rgb(
            _mix(p0, p1, p2, normals, 0), _mix(p0, p1, p2, normals, 1),
            _mix(p0, p1, p2, normals, 2), _mix(p0, p1, p2, positions, 0),
            _mix(p0, p1, p2, positions, 1), _mix(p0, p1, p2, positions, 2), r, g, b, n_lights,
            lights, eye, material[0], material[1], material[2], mode == _BLINN,
        )  # fmt: skip
    return r, g, b, a


@njit(cache=True, error_model="numpy", inline="always")
def _sampler(row):  # pragma: no cover - numba
    """A draw's sampler row (texture/kernel.py) as a tuple of scalars."""
    return (row[0], row[1], row[2], row[3], row[4], row[5], row[6], row[7], row[8], row[9],
            row[10], row[11], row[12], row[13], row[14], row[15], row[16], row[17], row[18],
            row[19], row[20], row[21], row[22])  # fmt: skip


@njit(cache=True, error_model="numpy", inline="always")
def _shaded(  # pragma: no cover - numba
    p0, p1, p2, mode, colors, normals, positions, material, n_lights, lights, eye, tex, texel,
):  # fmt: skip
    """A fragment's shaded colour at its perspective weights p and its unorm8 value: what
    a trace records of every fragment, and ``_shaded_at`` computes."""
    sf = _shade(mode, p0, p1, p2, colors, normals, positions, material, n_lights, lights, eye,
                _is_lit(mode), tex, texel)  # fmt: skip
    return sf, (mg.unorm8(sf[0]), mg.unorm8(sf[1]), mg.unorm8(sf[2]), mg.unorm8(sf[3]))


@njit(cache=True, error_model="numpy", **tk.NO_REFCOUNT)
def _shaded_at(
    k, l0, l1, l2, geometry, varyings, per_draw, perspective
):  # pragma: no cover - numba
    """``_shaded`` for an untextured fragment of piece k at λ, its values read here: what
    a loop calls for a rare fragment without keeping the piece's values in registers."""
    A, B, C, _, _, window, inv_w, bary, piece_prim = geometry
    vertex_ids, draw_of_prim, color_v, normal_v, position_v = varyings[:5]
    draw_shade, light_table, eye_xyz = per_draw[1], per_draw[4], per_draw[5]
    prim = piece_prim[k]
    draw = draw_of_prim[prim]
    mode = int(draw_shade[draw, SHADE_MODE])
    material = (draw_shade[draw, SHADE_AMBIENT], draw_shade[draw, SHADE_SPECULAR],
                draw_shade[draw, SHADE_SHININESS])  # fmt: skip
    _, _, iw, beta = piece_scalars(A, B, C, inv_w, bary, window, k)
    colors = _corners(color_v, vertex_ids, prim, 4)
    lit = _is_lit(mode)
    normals = _corners(normal_v, vertex_ids, prim, 3) if lit else colors
    positions = _corners(position_v, vertex_ids, prim, 3) if lit else colors
    p0, p1, p2 = _weights(l0, l1, l2, iw, beta, perspective)
    return _shaded(p0, p1, p2, mode, colors, normals, positions, material, per_draw[3],
                   light_scalars(light_table), (eye_xyz[0], eye_xyz[1], eye_xyz[2]), False,
                   (1.0, 1.0, 1.0, 1.0))  # fmt: skip


@njit(cache=True, error_model="numpy", inline="always")
def _depth_at(plane, exact, edges, s, zs, x, y, depth_scale, nearest):  # pragma: no cover
    """Pixel (x, y)'s λ (interpolate.py), window z and fixed-point depth (merge.py): the
    first step of every loop over a piece's pixels."""
    l0, l1, l2 = screen_weights(plane, exact, edges, s, x, y)
    z = window_depth(l0, l1, l2, zs)
    return l0, l1, l2, z, mg.fixed_depth(z, depth_scale, nearest)


@njit(cache=True, error_model="numpy", **tk.NO_REFCOUNT)
def _cache_quad(quad_lod, qx, lod, qd):  # pragma: no cover - numba
    """Keep a quad's ``tk.lod_of`` and derivatives (``tk.quad_derivs_one``) in row qx of
    quad_lod (13 floats; the ints are exact). (Called, not inlined, as ``_cached_quad``:
    handed to an inlined function, quad_lod would be counted up and down at every quad,
    ``tk.probe_levels``.)"""
    quad_lod[qx, 0], quad_lod[qx, 1], quad_lod[qx, 2] = lod[0], lod[1], lod[2]
    quad_lod[qx, 3], quad_lod[qx, 4], quad_lod[qx, 5] = lod[3], lod[4], lod[5]
    quad_lod[qx, 6], quad_lod[qx, 7], quad_lod[qx, 8] = lod[6], lod[7], lod[8]
    quad_lod[qx, 9], quad_lod[qx, 10], quad_lod[qx, 11], quad_lod[qx, 12] = qd


@njit(cache=True, error_model="numpy", **tk.NO_REFCOUNT)
def _cached_quad(quad_lod, qx):  # pragma: no cover - numba
    """The ``tk.lod_of`` and derivatives that ``_cache_quad`` kept in row qx."""
    q = quad_lod
    return ((q[qx, 0], q[qx, 1], q[qx, 2], int(q[qx, 3]), int(q[qx, 4]), q[qx, 5],
             int(q[qx, 6]), q[qx, 7], q[qx, 8]),
            (q[qx, 9], q[qx, 10], q[qx, 11], q[qx, 12]))  # fmt: skip


@njit(cache=True, error_model="numpy", inline="always")
def _covered(edges, s, bias, x, y):  # pragma: no cover - numba
    """Whether pixel (x, y) is covered (``raster.covers`` of its three biased edge values:
    integers, exact)."""
    return covers(edges[0] * s * x + edges[1] * s * y + edges[2] + bias[0],
                  edges[3] * s * x + edges[4] * s * y + edges[5] + bias[1],
                  edges[6] * s * x + edges[7] * s * y + edges[8] + bias[2])  # fmt: skip


@njit(cache=True, error_model="numpy", inline="always")
def _helpers(edges, s, bias, box, x, y):  # pragma: no cover - numba
    """The helper pixels of pixel (x, y)'s quad: its members that are not fragments of the
    piece (outside the piece's box or not covered; quad.py)."""
    ox, oy = x & ~1, y & ~1
    n = 0
    for m in range(4):
        px, py = ox + (m & 1), oy + (m >> 1)
        inside = box[0] <= px <= box[2] and box[1] <= py <= box[3]
        n += not (inside and _covered(edges, s, bias, px, py))
    return n


@njit(cache=True, error_model="numpy", **tk.NO_REFCOUNT)
def _record_sample(  # pragma: no cover - numba
    floats, ints, helper_ids, q, helpers, u, v, qd, lod, rgba, ta, tb
):  # fmt: skip
    """``_sample_row`` as a call, for the pixel loop (``_store4_called``)."""
    _sample_row(floats, ints, helper_ids, q, helpers, u, v, qd, lod, rgba, ta, tb)


@njit(cache=True, error_model="numpy", inline="always")
def _sample_row(  # pragma: no cover - numba
    floats, ints, helper_ids, q, helpers, u, v, qd, lod, rgba, ta, tb
):  # fmt: skip
    """Row q of the sink's texture_samples (``sample_arrays``): the sample's helper count,
    uv, derivatives, level of detail (``tk.lod_of``'s first seven), taps of both levels
    and value."""
    n = np.uint64(helper_ids.shape[0])
    uq = np.uint64(q)
    helper_ids[uq] = helpers
    # Column by column, in the order of SAMPLE_FLOATS and SAMPLE_INTS. (Written out: a loop
    # over a tuple of the values read each one back from memory, and a textured span's
    # samples took 35 ns each to record instead of 15.)
    floats[_col(0, n, uq)], floats[_col(1, n, uq)] = u, v
    floats[_col(2, n, uq)], floats[_col(3, n, uq)] = qd[0], qd[1]
    floats[_col(4, n, uq)], floats[_col(5, n, uq)] = qd[2], qd[3]
    floats[_col(6, n, uq)], floats[_col(7, n, uq)] = lod[0], lod[1]
    floats[_col(8, n, uq)], floats[_col(9, n, uq)] = lod[2], lod[5]
    floats[_col(10, n, uq)], floats[_col(11, n, uq)] = ta[4], ta[5]
    floats[_col(12, n, uq)], floats[_col(13, n, uq)] = tb[4], tb[5]
    floats[_col(14, n, uq)], floats[_col(15, n, uq)] = rgba[0], rgba[1]
    floats[_col(16, n, uq)], floats[_col(17, n, uq)] = rgba[2], rgba[3]
    ints[_col(0, n, uq)], ints[_col(1, n, uq)], ints[_col(2, n, uq)] = lod[3], lod[4], lod[6]
    ints[_col(3, n, uq)], ints[_col(4, n, uq)] = ta[0], ta[1]
    ints[_col(5, n, uq)], ints[_col(6, n, uq)] = ta[2], ta[3]
    ints[_col(7, n, uq)], ints[_col(8, n, uq)] = tb[0], tb[1]
    ints[_col(9, n, uq)], ints[_col(10, n, uq)] = tb[2], tb[3]


@njit(cache=True, error_model="numpy", inline="always")
def _col(c, n, q):  # pragma: no cover - numba
    """Where row q of column c is in a flat sample array of n rows a column (unsigned)."""
    return np.uint64(c) * n + q


@njit(cache=True, error_model="numpy", **tk.NO_REFCOUNT)
def _span_depths(  # pragma: no cover - numba
    plane, exact, edges, s, zs, xs, y, n, depth_scale, nearest, dqs
):
    """The fixed-point depth of pixels xs..xs+n−1 of row y into dqs[:n] (λ -> z -> depth,
    as the pixel loop computes them); returns whether every pixel's |λ0| + |λ1| ≤ 4, the
    bound under which the constant-colour shortcut holds. A loop without branches: the
    compiler runs it several pixels at a time."""
    short = True
    for i in range(n):
        l0, l1, _, _, dqs[i] = _depth_at(plane, exact, edges, s, zs, xs + i, y, depth_scale,
                                         nearest)  # fmt: skip
        short &= abs(l0) + abs(l1) <= 4.0
    return short


@njit(cache=True, error_model="numpy", **tk.NO_REFCOUNT)
def _span_shade(  # pragma: no cover - numba
    plane, exact, edges, s, zs, iw, beta, perspective, mode, colors, xs, y, n, depth_scale,
    nearest, dqs, src32, rec_z, rec_color, rec_src32,
):  # fmt: skip
    """``_span_depths`` for an unlit draw's pixels, and each one's unorm8 colour into
    src32[:n] (``_pack``), shaded as the pixel loop shades it (``_weights``, ``_shade``,
    merge.unorm8); every pixel's, passed or not, so that the loop has no branch. (The
    sink's columns only type the loop it shares with ``_span_shade_recorded``.)"""
    _span_colours(plane, exact, edges, s, zs, iw, beta, perspective, mode, colors, xs, y, n,
                  depth_scale, nearest, dqs, src32, 0, rec_z, rec_color, rec_src32, False,
                  False, np.uint32(0), False)  # fmt: skip


@njit(cache=True, error_model="numpy", **tk.NO_REFCOUNT)
def _span_shade_recorded(  # pragma: no cover - numba
    plane, exact, edges, s, zs, iw, beta, perspective, mode, colors, xs, y, n, depth_scale,
    nearest, dqs, src32, o, rec_z, rec_color, rec_src32,
):  # fmt: skip
    """``_span_shade``, and the fragments' window z, float and unorm8 colours into rows
    o..o+n−1 of the recording sink (``rec_src32``: its src8 column as packed uint32); not
    the float colours where the sink has none (``_span_colours``)."""
    if rec_color.shape[0] != 0:  # (each branch its own loop: the test is not inside it)
        _span_colours(plane, exact, edges, s, zs, iw, beta, perspective, mode, colors, xs, y,
                      n, depth_scale, nearest, dqs, src32, o, rec_z, rec_color, rec_src32,
                      True, False, np.uint32(0), True)  # fmt: skip
    else:
        _span_colours(plane, exact, edges, s, zs, iw, beta, perspective, mode, colors, xs, y,
                      n, depth_scale, nearest, dqs, src32, o, rec_z, rec_color, rec_src32,
                      True, False, np.uint32(0), False)  # fmt: skip


@njit(cache=True, error_model="numpy", **tk.NO_REFCOUNT)
def _span_shade_recorded_constant(  # pragma: no cover - numba
    plane, exact, edges, s, zs, iw, beta, perspective, mode, colors, xs, y, n, depth_scale,
    nearest, dqs, src32, o, rec_z, rec_color, rec_src32, c8,
):  # fmt: skip
    """``_span_shade_recorded`` for a piece that the constant-colour shortcut holds for (a
    constant draw, an unclipped piece with equal 1/w): every unorm8 colour is c8 (packed)
    wherever |λ0| + |λ1| ≤ 4, so it is stored without the four conversions a pixel. Returns
    whether that bound held for every pixel; where not, ``_span_shade_recorded`` redoes
    the span (the float colours are computed where the trace stores them)."""
    if rec_color.shape[0] != 0:
        return _span_colours(plane, exact, edges, s, zs, iw, beta, perspective, mode, colors,
                             xs, y, n, depth_scale, nearest, dqs, src32, o, rec_z, rec_color,
                             rec_src32, True, True, c8, True)  # fmt: skip
    return _span_colours(plane, exact, edges, s, zs, iw, beta, perspective, mode, colors, xs,
                         y, n, depth_scale, nearest, dqs, src32, o, rec_z, rec_color,
                         rec_src32, True, True, c8, False)  # fmt: skip


@njit(cache=True, error_model="numpy", inline="always")
def _span_colours(  # pragma: no cover - numba
    plane, exact, edges, s, zs, iw, beta, perspective, mode, colors, xs, y, n, depth_scale,
    nearest, dqs, src32, o, rec_z, rec_color, rec_src32, keep, constant, c8, colour,
):  # fmt: skip
    """The loop of ``_span_shade``, recording as well when ``keep`` (and the float colours
    when ``colour``), and with ``constant`` the unorm8 colour c8 (packed) instead of each
    pixel's conversions (constants of its callers). Returns whether every pixel's
    |λ0| + |λ1| ≤ 4 (with ``constant``; else True). A trace whose sink has no colour rows
    derives its colours when read (``frame._colour_derivable``): its loop stores none,
    and a constant span's computes none. (The test as a value read inside the loop kept it
    from running several pixels at a time: the layers' trace was no faster without the
    stores.)"""
    short = True
    for i in range(n):
        l0, l1, l2, z, dqs[i] = _depth_at(plane, exact, edges, s, zs, xs + i, y, depth_scale,
                                          nearest)  # fmt: skip
        p0, p1, p2 = _weights(l0, l1, l2, iw, beta, perspective)
        sf = _base_colour(mode, p0, p1, p2, colors)  # (``_shade`` of an unlit draw)
        if constant:
            src32[i] = c8
            short &= abs(l0) + abs(l1) <= 4.0
        else:
            src32[i] = _pack((mg.unorm8(sf[0]), mg.unorm8(sf[1]), mg.unorm8(sf[2]),
                              mg.unorm8(sf[3])))  # fmt: skip
        if keep:
            q = np.uint64(o) + np.uint64(i)  # (unsigned: no wraparound to check)
            rec_z[q] = z
            rec_src32[q] = src32[i]
            if colour:  # (unrolled: a tuple indexed by a loop variable goes through memory)
                _store4(rec_color, q, sf)
    return short


#: Rows of a textured span's integer scratch (``_span_texture``), per pixel at column x:
#: the sizes of its quad's two levels, their filter (LINEAR 1), their first texels (as
#: uint32 indices), the mip weight (``tk.mip_weight8``); each level's unwrapped taps and
#: bilinear weights (``tk.tap_coords``, ``tk.weight8``); for a trace, each level's taps as
#: recorded (i0, j0, i1, j1); then, per quad at column x // 2, its levels, filter, mip
#: weight and probe count (``_span_quads``).
(T_WA, T_HA, T_WB, T_HB, T_LINEAR, T_OFFSET_A, T_OFFSET_B, T_MIP_WEIGHT, T_I0A, T_J0A,
 T_ALPHA_A, T_BETA_A, T_I0B, T_J0B, T_ALPHA_B, T_BETA_B) = range(16)  # fmt: skip
T_TAPS_A, T_TAPS_B = 16, 20  # (four rows each)
T_QUAD_A, T_QUAD_B, T_QUAD_LINEAR, T_QUAD_WEIGHT, T_QUAD_PROBES = range(24, 29)
N_TEX_ROWS = 29
#: Rows of its float scratch per pixel of the span: the perspective weights, (for a trace)
#: the texel, and uv; and per quad: the derivatives, ρ, λ_raw, λ' and the level weight.
(W_WEIGHTS, W_TEXEL, W_UV) = (0, 3, 7)
N_TEX_FLOAT_ROWS = 9
N_TEX_QUAD_ROWS = 8


@njit(cache=True, error_model="numpy", **tk.NO_REFCOUNT)
def _span_quads(  # pragma: no cover - numba
    qa, qb, y, win, iw, beta, uvs, perspective, table, first, n_levels, p, ti, tq
):  # fmt: skip
    """The level of detail of quads qa..qb (x // 2) of row pair y // 2 of a piece, as the
    pixel loop computes it (``tk.quad_derivs_one``, ``tk.lod_at`` with llvmpipe's λ), and
    their pixels' levels, filter and mip weight in ti's first rows (``T_WA``...), at
    column x. The quads in a loop without loads from computed addresses, which runs
    several at a time; then their levels' sizes and offsets from the table, a quad at a
    time (``_quad_levels``). The quad's derivatives, ρ, λ_raw, λ' and level weight go to
    tq's rows at column x // 2, for a trace's samples. (The row above reads what the row
    below computed: ``_piece``.)"""
    for j in range(qb - qa + 1):
        q = np.uint64(qa + j)  # (unsigned: no wraparound check)
        qd = tk.quad_derivs_one(win, iw, beta, uvs, 2 * (qa + j), y, perspective)
        lod = tk.lod_at(qd[0], qd[1], qd[2], qd[3], table[first, 1], table[first, 2],
                        n_levels, p, True)  # fmt: skip
        level_a, level_b, weight, magnified = tk.probe_levels(lod)
        ti[T_QUAD_A, q], ti[T_QUAD_B, q] = level_a, level_b
        ti[T_QUAD_LINEAR, q] = tk.linear_of(magnified, p)
        ti[T_QUAD_WEIGHT, q], ti[T_QUAD_PROBES, q] = tk.mip_weight8(weight), lod[6]
        tq[0, q], tq[1, q], tq[2, q], tq[3, q] = qd[0], qd[1], qd[2], qd[3]
        tq[4, q], tq[5, q], tq[6, q], tq[7, q] = lod[0], lod[1], lod[2], weight
    _quad_levels(qa, qb, table, first, ti)


@njit(cache=True, error_model="numpy", **tk.NO_REFCOUNT)
def _span_base_level(qa, qb, table, first, p, ti):  # pragma: no cover - numba
    """``_span_quads`` of an untraced frame's draw whose level of detail selects nothing:
    its sampler has no mipmaps and one filter for both sides of λ' = 0 (``lod_free``), so
    every quad takes level 0 with weight 0 and that filter, whatever its λ, which is not
    computed (llvmpipe's shortcut too). A trace records the λ: its spans take
    ``_span_quads``."""
    for j in range(qb - qa + 1):
        q = np.uint64(qa + j)
        ti[T_QUAD_A, q], ti[T_QUAD_B, q] = 0, 0
        ti[T_QUAD_LINEAR, q] = p[tk.P_MIN_LINEAR] != 0.0
        ti[T_QUAD_WEIGHT, q] = 0
    _quad_levels(qa, qb, table, first, ti)


@njit(cache=True, error_model="numpy", inline="always")
def lod_free(p):  # pragma: no cover - numba
    """Whether a sampler's level of detail selects nothing (``_span_base_level``)."""
    return p[tk.P_MIPMAP] == tk.MIP_NONE and p[tk.P_MIN_LINEAR] == p[tk.P_MAG_LINEAR]


@njit(cache=True, error_model="numpy", inline="always")
def _quad_levels(qa, qb, table, first, ti):  # pragma: no cover - numba
    """Quads qa..qb's pixels' level sizes, first texels, filter and mip weight in ti's
    first rows, from their quads' rows (``_span_quads``), a quad at a time."""
    for j in range(qb - qa + 1):
        q = np.uint64(qa + j)
        ka, kb = first + ti[T_QUAD_A, q], first + ti[T_QUAD_B, q]
        for x in range(2 * q, 2 * q + np.uint64(2)):
            ti[T_WA, x], ti[T_HA, x] = table[ka, 1], table[ka, 2]
            ti[T_WB, x], ti[T_HB, x] = table[kb, 1], table[kb, 2]
            ti[T_OFFSET_A, x], ti[T_OFFSET_B, x] = table[ka, 0] >> 2, table[kb, 0] >> 2
            ti[T_LINEAR, x] = ti[T_QUAD_LINEAR, q]
            ti[T_MIP_WEIGHT, x] = ti[T_QUAD_WEIGHT, q]


@njit(cache=True, error_model="numpy", **tk.NO_REFCOUNT)
def _span_texture(  # pragma: no cover - numba
    plane, exact, edges, s, zs, iw, beta, perspective, mode, colors, xs, y, n, depth_scale,
    nearest, dqs, src32, uvs, texels32, p, pow2, ti, tt, tw, rec_z, rec_color, rec_src32,
):  # fmt: skip
    """``_span_shade`` for the pixels of a span of a draw textured on the 8-bit path (not
    lit; ``_span_quads`` has put each pixel's levels in ti): each pixel's depth into dqs and
    its unorm8 colour into src32, shaded as the pixel loop shades it (``tk.levels_one`` of
    its quad's levels at its uv, times its colour; ``_span_textures``). (The sink's columns
    only type the loops it shares with ``_span_texture_recorded``.)"""
    _span_textures(plane, exact, edges, s, zs, iw, beta, perspective, mode, colors, xs, y, n,
                   depth_scale, nearest, dqs, src32, uvs, texels32, p, pow2, ti, tt, tw, False,
                   False, 0, rec_z, rec_color, rec_src32)  # fmt: skip


@njit(cache=True, error_model="numpy", **tk.NO_REFCOUNT)
def _span_texture_recorded(  # pragma: no cover - numba
    plane, exact, edges, s, zs, iw, beta, perspective, mode, colors, xs, y, n, depth_scale,
    nearest, dqs, src32, uvs, texels32, p, pow2, ti, tt, tw, o, rec_z, rec_color, rec_src32,
):  # fmt: skip
    """``_span_texture``, and the fragments' window z, float (where the sink has them: else
    derived when read) and unorm8 colours into rows o..o+n−1 of the recording sink; their
    weights, uvs, texels and recorded taps stay in tw and ti for ``_record_span_samples``."""
    if rec_color.shape[0] != 0:  # (each branch its own loops: the test is not inside them)
        _span_textures(plane, exact, edges, s, zs, iw, beta, perspective, mode, colors, xs, y,
                       n, depth_scale, nearest, dqs, src32, uvs, texels32, p, pow2, ti, tt, tw,
                       True, True, o, rec_z, rec_color, rec_src32)  # fmt: skip
    else:
        _span_textures(plane, exact, edges, s, zs, iw, beta, perspective, mode, colors, xs, y,
                       n, depth_scale, nearest, dqs, src32, uvs, texels32, p, pow2, ti, tt, tw,
                       True, False, o, rec_z, rec_color, rec_src32)  # fmt: skip


@njit(cache=True, error_model="numpy", inline="always")
def _tap_indices(ti, tt, xs, i, level, ws, wt, pow2, keep):  # pragma: no cover - numba
    """Pixel i's (x = xs + i) four texels of its level ``level`` (0: a, 1: b): the taps
    wrapped in modes ws, wt (``tk.wrap_taps_in``) of its unwrapped ones in ti, as indices
    into the uint32 texels in tt's rows 4·level..; for a trace (``keep``) the taps as
    recorded, in ti's rows."""
    x = np.uint64(xs + i)  # (unsigned: no wraparound check)
    w, h, at = ti[2 * level, x], ti[2 * level + 1, x], ti[T_OFFSET_A + level, x]
    a0, a1, b0, b1 = tk.wrap_taps_in(ti[T_I0A + 4 * level, x], ti[T_J0A + 4 * level, x], w,
                                     h, ti[T_LINEAR, x] != 0, ws, wt, pow2)  # fmt: skip
    r = 4 * level
    tt[r, i], tt[r + 1, i] = np.uint32(at + b0 * w + a0), np.uint32(at + b0 * w + a1)
    tt[r + 2, i], tt[r + 3, i] = np.uint32(at + b1 * w + a0), np.uint32(at + b1 * w + a1)
    if keep:
        r = T_TAPS_A + 4 * level
        ti[r, x], ti[r + 1, x], ti[r + 2, x], ti[r + 3, x] = tk._recorded_taps(a0, a1, b0, b1)


@njit(cache=True, error_model="numpy", inline="always")
def _pow2_indices(ti, tt, xs, n, ws, wt, keep, levels):  # pragma: no cover - numba
    """``_tap_indices`` of the span's n pixels, level by level (the first ``levels`` of
    the two), where every level's sides are powers of two: no division, so a loop runs
    several pixels at a time where its caller passes the wrap modes as constants (with the
    modes read from the sampler, it branched over them: 11 against 2.2 ns a pixel, timed
    alone)."""
    for level in range(levels):
        for i in range(n):
            _tap_indices(ti, tt, xs, i, level, ws, wt, True, keep)


@njit(cache=True, error_model="numpy", inline="always")
def _level_taps(ti, tw, xs, n, p, level):  # pragma: no cover - numba
    """The span's n pixels' taps before the wrap (``tk.tap_coords``) and bilinear weights
    (``tk.weight8``) on their level ``level`` (0: a, 1: b), from their uv in tw, into ti's
    rows of that level (``T_I0A`` + 4·level...) at column x = xs + i."""
    sizes, taps = 2 * level, T_I0A + 4 * level  # (T_WA, T_HA of level a; T_WB, T_HB of b)
    for i in range(n):
        x = np.uint64(xs + i)  # ti's column: the pixel's x (unsigned: no wraparound check)
        u, v = tw[W_UV, i], tw[W_UV + 1, i]
        i0, j0, alpha, b = tk.tap_coords(ti[sizes, x], ti[sizes + 1, x], u, v,
                                         ti[T_LINEAR, x] != 0, p)  # fmt: skip
        ti[taps, x], ti[taps + 1, x] = i0, j0
        ti[taps + 2, x], ti[taps + 3, x] = tk.weight8(alpha), tk.weight8(b)


@njit(cache=True, error_model="numpy", inline="always")
def _span_textures(  # pragma: no cover - numba
    plane, exact, edges, s, zs, iw, beta, perspective, mode, colors, xs, y, n, depth_scale,
    nearest, dqs, src32, uvs, texels32, p, pow2, ti, tt, tw, keep, colour, o, rec_z,
    rec_color, rec_src32,
):  # fmt: skip
    """The loops of ``_span_texture``, recording as well when ``keep`` (the float colours
    too when ``colour``: constants of its callers). The texel loads have a loop of their
    own, so that the loops without loads from computed addresses run several pixels at a
    time:

    1. λ, depth, the perspective weights and uv (into tw); then, a loop a level, the taps
       before the wrap and bilinear weights (into ti; ``_level_taps``). (In one loop they
       ran a pixel at a time: 25 against 7.5 ns a pixel, timed alone.)
    2. where every level's sides are powers of two (``pow2``: no division), per level the
       wrap and the four texels' indices (into ``tt``, 8 rows; ``_pow2_indices``);
    3. a pixel at a time, the eight texels' loads, as one uint32 each (into ``tt``; the
       wraps and indices here when not ``pow2``); level b's only where its mip weight is
       not 0 (the blend with weight 0 is level a's, exactly, whatever level b's texels);
    4. the filters (``tk.bilerp8``), the mip blend, the shading and the unorm8 colour.

    Level b is filtered only in a span where some pixel's mip weight is not 0: elsewhere
    (a magnified quad, a sampler without mipmaps) the blend is level a's filter exactly,
    so its taps, indices and filter are skipped (the textured scene's right half and
    crate). A trace records level b's taps and weights all the same: it computes them.

    The 8-bit path wraps REPEAT or CLAMP_TO_EDGE (``tk.eight_bit``): no border colour."""
    mixed = 0  # (an OR of the mip weights: a loop that runs several pixels at a time)
    for i in range(n):
        mixed |= ti[T_MIP_WEIGHT, np.uint64(xs + i)]
    two = keep or mixed != 0
    for i in range(n):
        l0, l1, l2, z, dqs[i] = _depth_at(plane, exact, edges, s, zs, xs + i, y, depth_scale,
                                          nearest)  # fmt: skip
        p0, p1, p2 = _weights(l0, l1, l2, iw, beta, perspective)
        tw[W_WEIGHTS, i], tw[W_WEIGHTS + 1, i], tw[W_WEIGHTS + 2, i] = p0, p1, p2
        tw[W_UV, i], tw[W_UV + 1, i] = _uv(p0, p1, p2, uvs)
        if keep:
            rec_z[np.uint64(o) + np.uint64(i)] = z
    levels = 2 if two else 1
    for level in range(levels):  # (a loop a level, which runs several pixels at a time)
        _level_taps(ti, tw, xs, n, p, level)
    ws, wt = int(p[tk.P_WRAP_S]), int(p[tk.P_WRAP_T])
    if pow2 and ws == _REPEAT and wt == _REPEAT:  # (the modes as constants: one's code)
        _pow2_indices(ti, tt, xs, n, _REPEAT, _REPEAT, keep, levels)
    elif pow2 and ws == _CLAMP and wt == _CLAMP:
        _pow2_indices(ti, tt, xs, n, _CLAMP, _CLAMP, keep, levels)
    elif pow2:
        _pow2_indices(ti, tt, xs, n, ws, wt, keep, levels)
    for i in range(n):
        if not pow2:  # (a pixel at a time all the same: in this loop)
            for level in range(levels):
                _tap_indices(ti, tt, xs, i, level, ws, wt, False, keep)
        for r in range(4):
            tt[r, i] = texels32[np.uint64(tt[r, i])]
        if ti[T_MIP_WEIGHT, np.uint64(xs + i)] != 0:
            for r in range(4, 8):
                tt[r, i] = texels32[np.uint64(tt[r, i])]
    if two:  # (a loop each: the test is not inside them)
        for i in range(n):
            x = np.uint64(xs + i)
            fa = tk.bilerp8(tk.spread8(tt[0, i]), tk.spread8(tt[1, i]), tk.spread8(tt[2, i]),
                            tk.spread8(tt[3, i]), ti[T_ALPHA_A, x], ti[T_BETA_A, x])  # fmt: skip
            fb = tk.bilerp8(tk.spread8(tt[4, i]), tk.spread8(tt[5, i]), tk.spread8(tt[6, i]),
                            tk.spread8(tt[7, i]), ti[T_ALPHA_B, x], ti[T_BETA_B, x])  # fmt: skip
            _texel_shaded(i, tk.lerp8(fa, fb, ti[T_MIP_WEIGHT, x]), mode, colors, src32, tw,
                          keep, colour, o, rec_color, rec_src32)  # fmt: skip
    else:  # (tk.lerp8 with weight 0 is level a's filter, bit for bit, whatever b's texels)
        for i in range(n):
            x = np.uint64(xs + i)
            fa = tk.bilerp8(tk.spread8(tt[0, i]), tk.spread8(tt[1, i]), tk.spread8(tt[2, i]),
                            tk.spread8(tt[3, i]), ti[T_ALPHA_A, x], ti[T_BETA_A, x])  # fmt: skip
            _texel_shaded(i, fa, mode, colors, src32, tw, keep, colour, o, rec_color,
                          rec_src32)  # fmt: skip


@njit(cache=True, error_model="numpy", inline="always")
def _texel_shaded(  # pragma: no cover - numba
    i, lanes, mode, colors, src32, tw, keep, colour, o, rec_color, rec_src32
):  # fmt: skip
    """Pixel i of ``_span_textures``' span from its filtered texel (``tk.lanes8``): the
    texel, the shaded colour and its unorm8 value into src32; recorded when ``keep``."""
    texel = tk.texel8(lanes, True)
    sf = _textured(_base_colour(mode, tw[W_WEIGHTS, i], tw[W_WEIGHTS + 1, i],
                                tw[W_WEIGHTS + 2, i], colors), texel)  # fmt: skip
    src32[i] = _pack((mg.unorm8(sf[0]), mg.unorm8(sf[1]), mg.unorm8(sf[2]),
                      mg.unorm8(sf[3])))  # fmt: skip
    if keep:
        q = np.uint64(o) + np.uint64(i)
        rec_src32[q] = src32[i]
        if colour:
            _store4(rec_color, q, sf)
        tw[W_TEXEL, i], tw[W_TEXEL + 1, i] = texel[0], texel[1]
        tw[W_TEXEL + 2, i], tw[W_TEXEL + 3, i] = texel[2], texel[3]


@njit(cache=True, error_model="numpy", **tk.NO_REFCOUNT)
def _record_span_samples(  # pragma: no cover - numba
    q0, n, xs, y, edges, s, bias, box, ti, tw, tq, floats, ints, helper_ids
):  # fmt: skip
    """Rows q0..q0+n−1 of the sink's texture_samples for the n fragments of a recorded
    textured span (``_span_texture_recorded``), as the pixel loop records them
    (``_sample_row``): uv, texel and taps from tw and ti, the quad's derivatives and level
    of detail from tq, its helper count once a quad (``_helpers``)."""
    helpers = 0
    for i in range(n):
        x = xs + i
        c, q = np.uint64(x), np.uint64(x >> 1)
        if i == 0 or x & 1 == 0:
            helpers = _helpers(edges, s, bias, box, x, y)
        lod = (tq[4, q], tq[5, q], tq[6, q], ti[T_QUAD_A, q], ti[T_QUAD_B, q], tq[7, q],
               ti[T_QUAD_PROBES, q])  # fmt: skip
        ta = (ti[T_TAPS_A, c], ti[T_TAPS_A + 1, c], ti[T_TAPS_A + 2, c], ti[T_TAPS_A + 3, c],
              ti[T_ALPHA_A, c] / 256.0, ti[T_BETA_A, c] / 256.0)  # fmt: skip
        tb = (ti[T_TAPS_B, c], ti[T_TAPS_B + 1, c], ti[T_TAPS_B + 2, c], ti[T_TAPS_B + 3, c],
              ti[T_ALPHA_B, c] / 256.0, ti[T_BETA_B, c] / 256.0)  # fmt: skip
        _sample_row(floats, ints, helper_ids, q0 + i, helpers, tw[W_UV, i], tw[W_UV + 1, i],
                    (tq[0, q], tq[1, q], tq[2, q], tq[3, q]), lod,
                    (tw[W_TEXEL, i], tw[W_TEXEL + 1, i], tw[W_TEXEL + 2, i],
                     tw[W_TEXEL + 3, i]), ta, tb)  # fmt: skip


@njit(cache=True, error_model="numpy", **tk.NO_REFCOUNT)
def _record_span(  # pragma: no cover - numba
    o, n, base, dqs, depth, stencil, color32, rec_depth, rec_depth_before, rec_stencil_before,
    rec_before32,
):  # fmt: skip
    """Rows o..o+n−1 of the recording sink for the pixels base..base+n−1 of a span, before
    their tests: their depths and what they find (colours as packed
    uint32, one store each: four byte stores a pixel kept this loop from running several
    pixels at a time, 14 against 3 ns a pixel)."""
    for i in range(n):
        j = base + np.uint64(i)
        q = np.uint64(o) + np.uint64(i)  # (unsigned: no wraparound to check)
        rec_depth[q] = dqs[i]
        rec_depth_before[q], rec_stencil_before[q] = depth[j], stencil[j]
        rec_before32[q] = color32[j, 0]


@njit(cache=True, error_model="numpy", **tk.NO_REFCOUNT)
def _record_span_after(  # pragma: no cover - numba
    o, n, base, passed, stencil, color32, rec_depth_pass, rec_stencil_pass, rec_written,
    rec_stencil_after, rec_after32,
):  # fmt: skip
    """Rows o..o+n−1 of the sink after ``_merge_span``: the depth verdicts (the stencil
    test is off: it passes, and the stencil stays) and the colours after."""
    for i in range(n):
        j = base + np.uint64(i)
        q = np.uint64(o) + np.uint64(i)
        rec_depth_pass[q] = rec_written[q] = passed[i]
        rec_stencil_pass[q] = True
        rec_stencil_after[q] = stencil[j]
        rec_after32[q] = color32[j, 0]


@njit(cache=True, error_model="numpy", inline="always")
def _store4(flat, q, v):  # pragma: no cover - numba
    """Row q (unsigned) of a flat sink column of four values (``sink_tuple``) = v. (In a
    2D column numba finds row q through the row length, read at run time, so the compiler
    could not tell one row's stores from the next's and ran the span loops a pixel at a
    time: the layers' fragments trace took 128 ms a frame, 64 ms flat.)"""
    q4 = np.uint64(4) * q
    flat[q4], flat[q4 + np.uint64(1)], flat[q4 + np.uint64(2)], flat[q4 + np.uint64(3)] = v


@njit(cache=True, error_model="numpy", **tk.NO_REFCOUNT)
def _store4_called(flat, q, v):  # pragma: no cover - numba
    """``_store4`` as a call, for the pixel loop: handed to an inlined function there, the
    sink's column would be counted up and down at every fragment, on a counter that the
    threads share (``tk.probe_levels``). The span loops inline ``_store4``; they keep no
    counts."""
    _store4(flat, q, v)


@njit(cache=True, error_model="numpy", inline="always")
def _pack(c8):  # pragma: no cover - numba
    """Four unorm8 channels (RGBA) as the little-endian uint32 of their bytes."""
    return (np.uint32(c8[0]) | (np.uint32(c8[1]) << 8) | (np.uint32(c8[2]) << 16)
            | (np.uint32(c8[3]) << 24))  # fmt: skip


@njit(cache=True, error_model="numpy", inline="always")
def _unpack(v):  # pragma: no cover - numba
    return (np.uint8(v & 0xFF), np.uint8((v >> 8) & 0xFF), np.uint8((v >> 16) & 0xFF),
            np.uint8(v >> 24))  # fmt: skip


@njit(cache=True, error_model="numpy", **tk.NO_REFCOUNT)
def _merge_span(  # pragma: no cover - numba
    base, n, dqs, src32, prim, depth_func, depth_write, blend, color32, depth, prim_image,
    overdraw, reached, passed,
):  # fmt: skip
    """Merge a run of n covered pixels (flat indices base..base+n−1) of a piece without
    the stencil test, their fixed-point depths in dqs and unorm8 colours in src32
    (``_pack``): the pixel loop's depth test, depth write and blend (merge.py), each step
    for every pixel at once (the pixels are distinct, so their order does not matter) in
    loops the compiler runs several pixels at a time. ``color32`` is the colour buffer's
    pixels as uint32 (``_pack``); ``passed`` (≥ n,) bool scratch for the depth verdicts.
    Returns how many passed.

    When every pixel passes (or none) no write depends on a verdict: a write kept or
    undone per pixel becomes a masked store, several times slower here."""
    n_pass = 0
    depth_on = depth_func != mg.DEPTH_DISABLED
    for i in range(n):
        j = base + np.uint64(i)  # (unsigned: no negative-index wraparound to check)
        d_pass = (not depth_on) | mg._compare(depth_func, dqs[i], depth[j])
        passed[i] = d_pass
        n_pass += d_pass
        reached[j] = 1
    if n_pass == 0:
        return 0
    every = n_pass == n
    if depth_write:
        for i in range(n):
            if every or passed[i]:
                depth[base + np.uint64(i)] = dqs[i]
    if blend == 0:
        _blend_run(base, n, src32, prim, passed, every, color32, prim_image, overdraw, 0)
    elif blend == 1:
        _blend_run(base, n, src32, prim, passed, every, color32, prim_image, overdraw, 1)
    else:
        _blend_run(base, n, src32, prim, passed, every, color32, prim_image, overdraw, 2)
    return n_pass


@njit(cache=True, error_model="numpy", inline="always")
def _blend_run(  # pragma: no cover - numba
    base, n, src32, prim, passed, every, color32, prim_image, overdraw, blend
):  # fmt: skip
    """``_merge_span``'s blend and writes for one blend mode (a constant of its caller),
    of every pixel or, unless ``every``, of those that passed."""
    if every:  # (colour apart: a loop of 32-bit values only runs eight at a time)
        for i in range(n):
            j = base + np.uint64(i)
            color32[j, 0] = _blend_packed(src32[i], color32[j, 0], blend)
        for i in range(n):
            j = base + np.uint64(i)
            prim_image[j] = prim
            overdraw[j] += 1
    else:
        for i in range(n):
            if passed[i]:
                j = base + np.uint64(i)
                color32[j, 0] = _blend_packed(src32[i], color32[j, 0], blend)
                prim_image[j] = prim
                overdraw[j] += 1


@njit(cache=True, error_model="numpy", inline="always")
def _blend_packed(src, dst, blend):  # pragma: no cover - numba
    """merge.blend of packed unorm8 colours (``_pack``)."""
    return _pack(mg.blend(_unpack(src), (0.0, 0.0, 0.0, 0.0), _unpack(dst), blend, False))


@njit(cache=True, error_model="numpy")
def _pieces_constant(
    entries, e0, e1, y_lo, y_hi, geometry, varyings, per_draw, buffers, params, sink
):  # pragma: no cover - numba
    return _piece(entries, e0, e1, y_lo, y_hi, geometry, varyings, per_draw, buffers, params,
                  sink, _CONSTANT)  # fmt: skip


@njit(cache=True, error_model="numpy")
def _pieces_unlit(
    entries, e0, e1, y_lo, y_hi, geometry, varyings, per_draw, buffers, params, sink
):  # pragma: no cover - numba
    return _piece(entries, e0, e1, y_lo, y_hi, geometry, varyings, per_draw, buffers, params,
                  sink, _UNLIT)  # fmt: skip


@njit(cache=True, error_model="numpy")
def _pieces_lit(
    entries, e0, e1, y_lo, y_hi, geometry, varyings, per_draw, buffers, params, sink
):  # pragma: no cover - numba
    return _piece(entries, e0, e1, y_lo, y_hi, geometry, varyings, per_draw, buffers, params,
                  sink, _LIT)  # fmt: skip


@njit(cache=True, error_model="numpy")
def _pieces_generic(
    entries, e0, e1, y_lo, y_hi, geometry, varyings, per_draw, buffers, params, sink
):  # pragma: no cover - numba
    return _piece(entries, e0, e1, y_lo, y_hi, geometry, varyings, per_draw, buffers, params,
                  sink, _GENERIC)  # fmt: skip


@njit(cache=True, error_model="numpy")
def _pieces_recorded(
    entries, e0, e1, y_lo, y_hi, geometry, varyings, per_draw, buffers, params, sink
):  # pragma: no cover - numba
    return _piece(entries, e0, e1, y_lo, y_hi, geometry, varyings, per_draw, buffers, params,
                  sink, _RECORDED)  # fmt: skip


#: The pixel loops of ``_piece``, one per kind of piece (compile-time constants, so each
#: keeps only its own values in registers): a fragments trace's; a textured draw's or one
#: with the stencil test; and without either, a constant colour's, an unlit and a lit
#: draw's.
_RECORDED, _GENERIC, _CONSTANT, _UNLIT, _LIT = range(5)


@njit(cache=True, error_model="numpy", inline="always")
def _pow2_levels(table, first, n):  # pragma: no cover - numba
    """Whether the sides of every level first..first+n−1 of the level table are powers of
    two (``_span_textures`` wraps their taps without dividing)."""
    for k in range(first, first + n):
        if table[k, 1] & (table[k, 1] - 1) != 0 or table[k, 2] & (table[k, 2] - 1) != 0:
            return False
    return True


@njit(cache=True, error_model="numpy", inline="always")
def _any_textured(entries, e0, e1, piece_prim, draw_of_prim, draw_levels):  # pragma: no cover
    """Whether a piece of entries[e0:e1] belongs to a textured draw."""
    for e in range(e0, e1):
        if draw_levels[draw_of_prim[piece_prim[entries[e]]], 1] > 0:
            return True
    return False


@njit(cache=True, error_model="numpy", inline="always")
def _is_lit(mode):  # pragma: no cover - numba
    return mode == _LAMBERT or mode == _BLINN


@njit(cache=True, error_model="numpy", inline="always")
def _constant_holds(draw_shade, draw, inv_w, bary, k):  # pragma: no cover - numba
    """Whether piece k of ``draw`` takes the constant-colour shortcut: a constant draw, and
    Σ p_i = Σ λ_i (equal 1/w, an unclipped piece)."""
    unclipped = bary[k, 0, 0] == 1.0 and bary[k, 1, 1] == 1.0 and bary[k, 2, 2] == 1.0
    return (draw_shade[draw, SHADE_CONSTANT] != 0.0
            and inv_w[k, 0] == inv_w[k, 1] == inv_w[k, 2] and unclipped)  # fmt: skip


@njit(cache=True, error_model="numpy", inline="always")
def _path(record, k, geometry, varyings, per_draw):  # pragma: no cover - numba
    """Which pixel loop piece k takes (``_RECORDED``...)."""
    inv_w, bary, piece_prim = geometry[6], geometry[7], geometry[8]
    draw = varyings[1][piece_prim[k]]
    draw_state, draw_shade, draw_levels = per_draw[0], per_draw[1], per_draw[8]
    if record:
        return _RECORDED
    if draw_levels[draw, 1] > 0 or draw_state[draw, mg.S_ST_ENABLED] != 0:
        return _GENERIC
    if _constant_holds(draw_shade, draw, inv_w, bary, k):
        return _CONSTANT
    return _LIT if _is_lit(int(draw_shade[draw, SHADE_MODE])) else _UNLIT


@njit(cache=True, error_model="numpy")
def _band(  # pragma: no cover - numba
    b, band_start, entries, height, geometry, varyings, per_draw, buffers, params, ends,
    sink, counters,
):  # fmt: skip
    """Every fragment of band b, piece by piece in primitive order (``_piece``), counted
    into counters[b]; with ``ends`` on (``Framebuffer.band_ends``), its rows cleared
    first and presented last."""
    record = sink[0].shape[0] > 0
    y_lo = b * BAND_ROWS
    y_hi = min(y_lo + BAND_ROWS, height) - 1
    on, clear32, clear_depth, clear_stencil, out_color, out_depth, shown, scale = ends
    color, depth, stencil, prim_image, overdraw, reached = buffers
    width = params[5]
    if on:
        clear_rows(y_lo * width, (y_hi + 1) * width, color.view(np.uint32), depth, stencil,
                   prim_image, overdraw, clear32, clear_depth, clear_stencil)  # fmt: skip
    n_stencil_fail = n_depth_fail = n_written = n_textured = 0
    e0, stop = band_start[b], band_start[b + 1]
    path = _path(record, entries[e0], geometry, varyings, per_draw) if e0 < stop else 0
    while e0 < stop:  # runs of pieces that take the same loop
        e1 = e0 + 1
        next_path = path
        while e1 < stop:
            next_path = _path(record, entries[e1], geometry, varyings, per_draw)
            if next_path != path:
                break
            e1 += 1
        args = (entries, e0, e1, y_lo, y_hi, geometry, varyings, per_draw, buffers, params,
                sink)  # fmt: skip
        if path == _CONSTANT:
            c = _pieces_constant(*args)
        elif path == _UNLIT:
            c = _pieces_unlit(*args)
        elif path == _LIT:
            c = _pieces_lit(*args)
        elif path == _GENERIC:
            c = _pieces_generic(*args)
        else:
            c = _pieces_recorded(*args)
        n_stencil_fail += c[0]
        n_depth_fail += c[1]
        n_written += c[2]
        n_textured += c[3]
        e0, path = e1, next_path
    counters[b, mg.C_STENCIL_FAIL] = n_stencil_fail
    counters[b, mg.C_DEPTH_FAIL] = n_depth_fail
    counters[b, mg.C_DEPTH_PASS] = n_written
    counters[b, mg.C_WRITTEN] = n_written
    counters[b, K_FRAGMENTS] = n_stencil_fail + n_depth_fail + n_written
    counters[b, K_TEXTURE_SAMPLES] = n_textured
    if on:
        for y in range(y_lo, y_hi + 1):
            present_row(height - 1 - y, color.view(np.uint32), depth, overdraw, reached, scale,
                        out_color, out_depth, shown)  # fmt: skip


@njit(cache=True, error_model="numpy", inline="always")
def _piece(  # pragma: no cover - numba
    entries, e0, e1, y_lo, y_hi, geometry, varyings, per_draw, buffers, params, sink, path,
):  # fmt: skip
    """Every fragment in rows y_lo..y_hi of the pieces entries[e0:e1], piece by piece, row
    by row: for each, λ -> z -> depth and stencil test -> (passed) shade -> blend -> write.
    Returns their counts (stencil failed, depth failed, written, textured).

    ``path`` is a compile-time constant of each caller (``_pieces_constant``...), so each
    loop keeps only what its pieces read; a caller takes a run of pieces of its kind (one
    call per run: a call hands over every array of the frame). Arrays are unpacked here
    and what a piece's fragments read is loaded into scalars once: an array taken out of
    a tuple or handed to a function inside the per-fragment code costs a reference-count
    call each time, and a value read from an array is read again after every framebuffer
    write (the compiler cannot rule out that they overlap).
    """
    A, B, C, bias, bbox, window, inv_w, bary, piece_prim = geometry
    vertex_ids, draw_of_prim, color_v, normal_v, position_v, uv_v = varyings
    draw_state, draw_shade, draw_const8, n_lights, light_table, eye_xyz = per_draw[:6]
    texels, level_table, draw_levels, draw_sampler = per_draw[6:]
    eye = (eye_xyz[0], eye_xyz[1], eye_xyz[2])
    lights = light_scalars(light_table)  # (loads the other loops drop)
    color, depth, stencil, prim_image, overdraw, reached = buffers
    s, perspective, depth_scale, nearest, float_blend, width = params
    # The recording sink (``SINK_COLUMNS``): every fragment's row at its fragment index,
    # the piece's first index plus those of its rows below this band.
    record = path == _RECORDED
    first_frag = sink[0]
    rec_z, rec_color, rec_depth = sink[1:4]
    rec_depth_before, rec_depth_pass, rec_stencil_pass, rec_stencil_before = sink[4:8]
    rec_stencil_after, rec_written = sink[8], sink[12]
    # The unorm8 colours (src8, color_before, color_after), flat bytes, a uint32 a row.
    rec_src32, rec_before32, rec_after32 = (sink[9].view(np.uint32), sink[10].view(np.uint32),
                                            sink[11].view(np.uint32))  # fmt: skip
    # Its texture_samples rows (``sample_arrays``): a textured piece's first row, then the
    # columns.
    first_sample, s_floats, s_ints, s_helpers = sink[13:17]
    n_stencil_fail = n_depth_fail = n_written = n_textured = 0
    # Long exact spans of a constant, unlit or recorded colour go through the span loops
    # (``_merge_span``), into these.
    colour_spans = path == _CONSTANT or ((path == _UNLIT or record) and not float_blend)
    # So do a textured draw's (``_span_texture``), with its scratch rows: allocated where
    # the run has one.
    textured = (path == _GENERIC or record) and _any_textured(
        entries, e0, e1, piece_prim, draw_of_prim, draw_levels
    )
    tex_spans = textured and not float_blend
    spans = colour_spans or tex_spans
    span_dqs = np.empty(width if spans else 0, dtype=np.uint32)
    span_src = np.empty(width if spans else 0, dtype=np.uint32)
    span_passed = np.empty(width if spans else 0, dtype=np.bool_)
    tex_i = np.empty((N_TEX_ROWS, width + 1 if tex_spans else 0), dtype=np.int64)
    # The piece, row pair and quads lo..hi whose levels tex_i holds.
    tex_quads = (-1, -1, 0, -1)
    tex_t = np.empty((8, width if tex_spans else 0), dtype=np.uint32)
    tex_w = np.empty((N_TEX_FLOAT_ROWS, width + 1 if tex_spans else 0))
    tex_q = np.empty((N_TEX_QUAD_ROWS, width // 2 + 1 if tex_spans else 0))
    texels32 = texels.view(np.uint32)  # (RGBA8 levels: 4-byte texels at 4-byte offsets)
    # A textured piece's quads have one level of detail for both their rows: the lower row
    # keeps it (quad x // 2, with the piece and the row pair that it belongs to) for the
    # upper one. (Bands have an even number of rows: a quad is in one band.)
    n_quads = width // 2 + 1 if textured else 0
    quad_lod = np.empty((n_quads, 13))
    quad_piece, quad_row = np.full(n_quads, -1, np.int64), np.full(n_quads, -1, np.int64)
    color32 = color.view(np.uint32)
    for e in range(e0, e1):
        k = entries[e]
        prim = piece_prim[k]
        draw = draw_of_prim[prim]
        # Without the stencil test in the other loops, so that its code folds away.
        st = mg.state_scalars(draw_state, draw)
        plain = path == _CONSTANT or path == _UNLIT or path == _LIT
        ds = (
            st[0],
            st[1],
            st[2],
            np.int64(0) if plain else st[3],
            st[4],
            st[5],
            st[6],
            st[7],
            st[8],
            st[9],
            st[10],
            st[11],
        )  # (S_ST_ENABLED = 3)
        stencil_on = ds[mg.S_ST_ENABLED] != 0
        blend = ds[mg.S_BLEND]
        write_depth_on = ds[mg.S_DEPTH_WRITE] != 0 and ds[mg.S_DEPTH_FUNC] != mg.DEPTH_DISABLED
        mode = int(draw_shade[draw, SHADE_MODE])
        material = (draw_shade[draw, SHADE_AMBIENT], draw_shade[draw, SHADE_SPECULAR],
                    draw_shade[draw, SHADE_SHININESS])  # fmt: skip
        plane, exact = edge_planes(window, k)
        edges, zs, iw, beta = piece_scalars(A, B, C, inv_w, bary, window, k)
        colors = _corners(color_v, vertex_ids, prim, 4)
        lit = path == _LIT or ((path == _RECORDED or path == _GENERIC) and _is_lit(mode))
        normals = _corners(normal_v, vertex_ids, prim, 3) if lit else colors
        positions = _corners(position_v, vertex_ids, prim, 3) if lit else colors
        # A textured draw: its levels, sampler, corner uvs and window corners (quad.py).
        first_level, n_levels = draw_levels[draw, 0], draw_levels[draw, 1]
        tex = (path == _GENERIC or record) and n_levels > 0
        # The span loops: a constant or unlit colour without the stencil test or a texture.
        span_piece = colour_spans and not (record and (lit or stencil_on or tex))
        sampler = _sampler(draw_sampler[draw])
        # And a texture on the 8-bit path with llvmpipe's λ and one probe, not lit, without
        # the stencil test.
        span_tex = (tex_spans and tex and not stencil_on and not lit
                    and sampler[tk.P_EIGHT_BIT] != 0.0 and sampler[tk.P_LLVM_LOD] != 0.0
                    and sampler[tk.P_PROBES] == 0.0 and sampler[tk.P_EWA] == 0.0)  # fmt: skip
        pow2 = span_tex and _pow2_levels(level_table, first_level, n_levels)
        # Its quads' λ, unless an untraced frame's draw selects nothing with it.
        lod_needed = record or not lod_free(sampler)
        c0, c1, c2 = vertex_ids[prim, 0], vertex_ids[prim, 1], vertex_ids[prim, 2]
        uvs = ((uv_v[c0, 0], uv_v[c0, 1], uv_v[c1, 0], uv_v[c1, 1], uv_v[c2, 0], uv_v[c2, 1])
               if tex else (0.0, 0.0, 0.0, 0.0, 0.0, 0.0))  # fmt: skip
        win = (np.float64(window[k, 0, 0]), np.float64(window[k, 0, 1]),
               np.float64(window[k, 1, 0]), np.float64(window[k, 1, 1]),
               np.float64(window[k, 2, 0]), np.float64(window[k, 2, 1]))  # fmt: skip
        # The constant-colour shortcut (``_constant_holds``): the constant loop's pieces,
        # and a trace's pieces that would take it untraced.
        constant = path == _CONSTANT
        record_constant = record and _constant_holds(draw_shade, draw, inv_w, bary, k)
        c8 = (draw_const8[draw, 0], draw_const8[draw, 1], draw_const8[draw, 2],
              draw_const8[draw, 3])  # fmt: skip
        x0, x1 = bbox[k, 0], bbox[k, 2]
        a0, a1, a2 = edges[0] * s, edges[3] * s, edges[6] * s
        o = 0
        if record:  # the fragment index of the piece's first pixel in this band
            o = first_frag[k]
            for y in range(bbox[k, 1], max(bbox[k, 1], y_lo)):
                xs, xe = row_span(edges[0] * s * x0 + edges[1] * s * y + edges[2] + bias[k, 0],
                                  edges[3] * s * x0 + edges[4] * s * y + edges[5] + bias[k, 1],
                                  edges[6] * s * x0 + edges[7] * s * y + edges[8] + bias[k, 2],
                                  a0, a1, a2, x0, x1)  # fmt: skip
                o += max(0, xe - xs + 1)
        for y in range(max(bbox[k, 1], y_lo), min(bbox[k, 3], y_hi) + 1):
            # Biased edge values at the row's first pixel (the tie rule is in the bias).
            r0 = edges[0] * s * x0 + edges[1] * s * y + edges[2] + bias[k, 0]
            r1 = edges[3] * s * x0 + edges[4] * s * y + edges[5] + bias[k, 1]
            r2 = edges[6] * s * x0 + edges[7] * s * y + edges[8] + bias[k, 2]
            # Narrow boxes are tested pixel by pixel; wide ones get their exact span, every
            # pixel of which is covered.
            test_each = x1 - x0 < NARROW
            if test_each:
                xs, xe = x0, x1
            else:
                xs, xe = row_span(r0, r1, r2, a0, a1, a2, x0, x1)
            tex_row = span_tex and not test_each and xe - xs + 1 >= SPAN_MIN
            if tex_row or (span_piece and not test_each and xe - xs + 1 >= SPAN_MIN):
                # An exact span of a textured draw (its quads' levels, then every pixel's
                # depth and colour), a constant or an unlit colour: all its pixels at once
                # (for a constant colour, unless a λ is out of the shortcut's bound: then
                # pixel by pixel, below); recorded, a trace's rows of them likewise.
                n = xe - xs + 1
                base = np.uint64(y * width + xs)
                ready = True
                if tex_row:  # (the row above computes only the quads the row below did not)
                    qa, qb = xs >> 1, xe >> 1
                    if tex_quads[0] != k or tex_quads[1] != y >> 1:
                        tex_quads = (k, y >> 1, qb + 1, qb)
                    for lo, hi in ((qa, min(qb, tex_quads[2] - 1)),
                                   (max(qa, tex_quads[3] + 1), qb)):  # fmt: skip
                        if lo > hi:
                            continue
                        if lod_needed:
                            _span_quads(lo, hi, y, win, iw, beta, uvs, perspective,
                                        level_table, first_level, n_levels, sampler, tex_i,
                                        tex_q)  # fmt: skip
                        else:
                            _span_base_level(lo, hi, level_table, first_level, sampler,
                                             tex_i)  # fmt: skip
                    tex_quads = (k, y >> 1, qa, qb)  # (now all of this row's quads)
                    if record:
                        _span_texture_recorded(plane, exact, edges, s, zs, iw, beta,
                                               perspective, mode, colors, xs, y, n,
                                               depth_scale, nearest, span_dqs, span_src, uvs,
                                               texels32, sampler, pow2, tex_i, tex_t, tex_w,
                                               o, rec_z, rec_color, rec_src32)  # fmt: skip
                        _record_span_samples(first_sample[k] + o - first_frag[k], n, xs, y,
                                             edges, s, (bias[k, 0], bias[k, 1], bias[k, 2]),
                                             (x0, bbox[k, 1], x1, bbox[k, 3]), tex_i, tex_w,
                                             tex_q, s_floats, s_ints, s_helpers)  # fmt: skip
                    else:
                        _span_texture(plane, exact, edges, s, zs, iw, beta, perspective, mode,
                                      colors, xs, y, n, depth_scale, nearest, span_dqs,
                                      span_src, uvs, texels32, sampler, pow2, tex_i, tex_t,
                                      tex_w, rec_z, rec_color, rec_src32)  # fmt: skip
                    n_textured += n
                elif constant:
                    ready = _span_depths(plane, exact, edges, s, zs, xs, y, n, depth_scale,
                                         nearest, span_dqs)  # fmt: skip
                    span_src[:n] = _pack(c8)
                elif record:
                    if not (record_constant and _span_shade_recorded_constant(
                            plane, exact, edges, s, zs, iw, beta, perspective, mode, colors,
                            xs, y, n, depth_scale, nearest, span_dqs, span_src, o, rec_z,
                            rec_color, rec_src32, _pack(c8))):  # fmt: skip
                        _span_shade_recorded(plane, exact, edges, s, zs, iw, beta,
                                             perspective, mode, colors, xs, y, n,
                                             depth_scale, nearest, span_dqs, span_src, o,
                                             rec_z, rec_color, rec_src32)  # fmt: skip
                else:
                    _span_shade(plane, exact, edges, s, zs, iw, beta, perspective, mode,
                                colors, xs, y, n, depth_scale, nearest, span_dqs, span_src,
                                rec_z, rec_color, rec_src32)  # fmt: skip
                if record:
                    _record_span(o, n, base, span_dqs, depth, stencil, color32, rec_depth,
                                 rec_depth_before, rec_stencil_before, rec_before32)  # fmt: skip
                if ready:
                    n_pass = _merge_span(
                        base, n, span_dqs, span_src, prim, ds[mg.S_DEPTH_FUNC],
                        write_depth_on, blend, color32, depth, prim_image, overdraw,
                        reached, span_passed,
                    )  # fmt: skip
                    n_written += n_pass
                    n_depth_fail += n - n_pass
                    if record:
                        _record_span_after(o, n, base, span_passed, stencil, color32,
                                           rec_depth_pass, rec_stencil_pass, rec_written,
                                           rec_stencil_after, rec_after32)  # fmt: skip
                        o += n
                    continue
            # Pixel by pixel: coverage (narrow boxes), λ -> z -> depth, tests, shading and
            # merge. (λ and the depth were computed for a chunk of pixels at once before:
            # stored in five arrays, that loop ran a pixel at a time all the same, and for
            # the pixels a narrow box does not cover too.)
            quad_x = -2  # the quad whose ``lod`` and ``qd`` these are (textured draws)
            lod = (0.0, 0.0, 0.0, 0, 0, 0.0, 1, 0.0, 0.0)
            qd = (0.0, 0.0, 0.0, 0.0)
            for x in range(xs, xe + 1):
                d = x - x0
                if test_each and (r0 + a0 * d < 0 or r1 + a1 * d < 0 or r2 + a2 * d < 0):
                    continue
                l0, l1, l2, z, dq = _depth_at(plane, exact, edges, s, zs, x, y, depth_scale,
                                              nearest)  # fmt: skip
                if tex and x & ~1 != quad_x:  # a textured quad's λ and derivatives
                    quad_x = x & ~1
                    qx, qy = x >> 1, y >> 1
                    if quad_piece[qx] == k and quad_row[qx] == qy:
                        lod, qd = _cached_quad(quad_lod, qx)  # (the row below's)
                    else:
                        qd = tk.quad_derivs_one(win, iw, beta, uvs, x, y, perspective)
                        lod = tk.lod_of(qd[0], qd[1], qd[2], qd[3], level_table, first_level,
                                        n_levels, sampler)  # fmt: skip
                        quad_piece[qx], quad_row[qx] = k, qy
                        _cache_quad(quad_lod, qx, lod, qd)
                pix = np.uint64(y * width + x)  # (unsigned: no wraparound to check)
                n_textured += tex
                reached[pix] = 1
                shortcut = constant and abs(l0) + abs(l1) <= 4.0
                sf = (0.0, 0.0, 0.0, 0.0)
                s8 = c8
                if record:  # a trace stores every fragment's colour, tested or not
                    p0, p1, p2 = _weights(l0, l1, l2, iw, beta, perspective)
                    texel = (1.0, 1.0, 1.0, 1.0)
                    if tex:  # and a textured one's sample, as the untraced loop takes it
                        u, v = _uv(p0, p1, p2, uvs)
                        texel, ta, tb = tk.sample_at(texels, level_table, first_level, u, v,
                                                     lod, sampler)  # fmt: skip
                        _record_sample(s_floats, s_ints, s_helpers,
                                       first_sample[k] + o - first_frag[k],
                                       _helpers(edges, s, (bias[k, 0], bias[k, 1], bias[k, 2]),
                                                (x0, bbox[k, 1], x1, bbox[k, 3]), x, y),
                                       u, v, qd, lod, texel, ta, tb)  # fmt: skip
                    sf, s8 = _shaded(p0, p1, p2, mode, colors, normals, positions, material,
                                     n_lights, lights, eye, tex, texel)  # fmt: skip
                    uo = np.uint64(o)
                    # Row o of the sink: what the fragment is and finds before its
                    # tests (stored here: an array handed to a function costs two
                    # reference counts a call, 100 ns a fragment for the sink's ten).
                    rec_z[uo], rec_depth[uo] = z, dq
                    rec_depth_before[uo], rec_stencil_before[uo] = depth[pix], stencil[pix]
                    if rec_color.shape[0] != 0:  # (else derived when read)
                        _store4_called(rec_color, uo, sf)
                    rec_src32[uo], rec_before32[uo] = _pack(s8), color32[pix, 0]
                s_pass, d_pass, s_after, write_depth = mg.depth_stencil(
                    ds, dq, depth[pix], np.int64(stencil[pix])
                )
                if stencil_on:
                    stencil[pix] = np.uint8(s_after)
                if write_depth:
                    depth[pix] = dq
                if not d_pass:
                    if s_pass:
                        n_depth_fail += 1
                    else:
                        n_stencil_fail += 1
                else:
                    d8 = _unpack(color32[pix, 0])  # (one load, one store a pixel)
                    # The source: the constant colour and a trace's shaded one as set
                    # above, or shaded here. (One blend for all: numba inlines a body
                    # at every call, and compiles it again each time.)
                    if constant and not shortcut:  # (|λ| too large: rare, not inlined)
                        sf, s8 = _shaded_at(k, l0, l1, l2, geometry, varyings, per_draw,
                                            perspective)  # fmt: skip
                    elif not constant and not record:
                        p0, p1, p2 = _weights(l0, l1, l2, iw, beta, perspective)
                        texel = (1.0, 1.0, 1.0, 1.0)
                        if tex:  # the texel at the fragment's uv, λ from its quad
                            u, v = _uv(p0, p1, p2, uvs)
                            if lod[6] > 1:  # probes: their average
                                texel = tk.sample_at(texels, level_table, first_level,
                                                     u, v, lod, sampler)[0]  # fmt: skip
                            else:  # one probe (sample_at's, one call less)
                                la, lb, wt, mag = tk.probe_levels(lod)
                                t = tk.levels_one(texels, level_table, first_level, u, v,
                                                  la, lb, wt, mag, sampler)  # fmt: skip
                                texel = (t[0], t[1], t[2], t[3])
                        sf = _shade(mode, p0, p1, p2, colors, normals, positions,
                                    material, n_lights, lights, eye, lit, tex,
                                    texel)  # fmt: skip
                        s8 = (mg.unorm8(sf[0]), mg.unorm8(sf[1]), mg.unorm8(sf[2]),
                              mg.unorm8(sf[3]))  # fmt: skip
                    color32[pix, 0] = _pack(mg.blend(s8, sf, d8, blend, float_blend))
                    prim_image[pix] = prim
                    overdraw[pix] += 1
                    n_written += 1
                if record:  # row o: the verdicts and the colour after
                    uo = np.uint64(o)
                    rec_depth_pass[uo], rec_stencil_pass[uo] = d_pass, s_pass
                    rec_written[uo], rec_stencil_after[uo] = d_pass, s_after
                    rec_after32[uo] = color32[pix, 0]
                    o += 1

    return n_stencil_fail, n_depth_fail, n_written, n_textured


@njit(cache=True, parallel=True, error_model="numpy")
def stream_bands(  # pragma: no cover - numba
    order, band_start, entries, height, geometry, varyings, per_draw, buffers, params, ends,
    sink, counters,
):  # fmt: skip
    """Run every band (in parallel, in ``order``); band b counts into counters[b].

    Args:
        order: every band once, as ``band_order`` deals them out to the threads.
        band_start, entries: ``bin_pieces``' output.
        height: rows of the framebuffer (bands are BAND_ROWS rows, as ``bin_pieces``').
        geometry: the setup arrays (A, B, C, bias, bbox, window, inv_w, bary, prim_id).
        varyings: (vertex_ids, draw_of_prim, colour, normal, position, uv) of the frame.
        per_draw: (merge state, shading table, constant colours, number of lights, light
            table, eye, and the textures: texels, level table, each draw's levels, samplers).
        buffers: the framebuffer (colour, depth, stencil, prim_image, overdraw) and the
            per-pixel ``reached`` flags, flat, window y up.
        params: (2^subpixel_bits, perspective, 2^depth_bits − 1, round to nearest,
            float blend, width).
        ends: ``Framebuffer.band_ends``: whether each band clears its rows before it draws
            and presents them after (the frame's one pass over its framebuffer), the clear
            values, the presented images and their row counts, the depth scale.
        sink: the recording sink, SINK_COLUMNS (``empty_sink()`` when nothing records).
        counters: (bands, N_COUNTERS) int64.
    """
    for i in prange(order.shape[0]):
        _band(order[i], band_start, entries, height, geometry, varyings, per_draw, buffers,
              params, ends, sink, counters)  # fmt: skip


def band_order(n_bands: int, n_threads: int) -> np.ndarray:
    """The bands in the order ``stream_bands`` runs them. ``prange`` gives each of the
    n_threads threads one contiguous share of the order, so the order deals the bands out
    like cards: thread t gets bands t, t + n_threads, t + 2·n_threads, ... A scene's work
    is seldom even down the screen: in screen order, the textured floor and the default
    scene put 85% of their fragments in the lower half, and the thread with the upper half
    waited. The result does not depend on the order: bands share no pixel."""
    return np.concatenate([np.arange(t, n_bands, dtype=np.int64)[::n_threads]
                           for t in range(max(n_threads, 1))])  # fmt: skip
