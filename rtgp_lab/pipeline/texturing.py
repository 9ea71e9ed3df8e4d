"""Texturing of a draw's fragments: uvs, quad derivatives, sampling, modulation.

For the fragments of one draw whose material has a texture (docs/conformance.md R9–R12):

    uv      = Σ_i p_i uv_i                  perspective-correct, like every smooth varying
    ∂uv     = per 2 × 2 quad, helpers included, from the piece's plane equations
              (``texture/quad.py``: llvmpipe's right − left and upper − lower of the quad's
              lower-left pixel)
    texel   = sample(texture, sampler, uv, ∂uv)          (``texture/sample.py``)
    colour  = colour · texel                             RGBA, component-wise

The colour it modulates is the draw's interpolated colour before lighting, so for
``lambert`` and ``blinn_phong`` the texel is the albedo, for ``unlit``, ``gouraud`` and
``flat`` it multiplies the interpolated (lit) colour (GL's MODULATE).

Shapes: F fragments of the draw (a contiguous run of the frame's fragments).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol

import numpy as np

from rtgp_lab.pipeline.interpolate import Fragments, interpolate_varying
from rtgp_lab.pipeline.setup import Setup
from rtgp_lab.scene.model import MaterialTexture
from rtgp_lab.texture.quad import perspective_uv, quad_derivatives
from rtgp_lab.texture.sample import Samples, sample


def texture_run(
    mt: MaterialTexture,
    uv_vertices: np.ndarray,
    vertex_ids: np.ndarray,
    st: Setup,
    frags: Fragments,
    run: slice,
    perspective: bool,
    shift: np.ndarray | None = None,
) -> tuple[Samples, np.ndarray]:
    """Sample the texture for the fragments ``frags[run]`` of one draw.

    Args:
        mt: the draw's material texture.
        uv_vertices: (N, 2) uv of every vertex of the frame.
        vertex_ids: (M, 3) corner vertex ids of every primitive.
        st: the setup batch (window corners, 1/w, corner barycentrics of every piece).
        frags: the frame's fragments.
        run: the draw's slice of them.
        perspective: perspective-correct uvs (False: the affine rule, like the fragments).
        shift: (F, 2) added to the uvs (parallax mapping, pipeline/surface.py), the
            derivatives left those of the uvs (GL's textureGrad with dFdx, dFdy of uv).

    Returns:
        (the Samples record, helpers (F,): helper pixels in each fragment's quad).
    """
    uv, derivs, helpers = quad_uv(uv_vertices, vertex_ids, st, frags, run, perspective)
    if shift is not None:
        uv = uv + shift
    return sample(mt.texture, mt.sampler, uv, derivs), helpers


def quad_uv(
    uv_vertices: np.ndarray,
    vertex_ids: np.ndarray,
    st: Setup,
    frags: Fragments,
    run: slice,
    perspective: bool,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The uvs (F, 2) of ``frags[run]``, their quad derivatives (F, 4) and helpers (F,)
    (the arguments are ``texture_run``'s)."""
    prim = frags.prim_id[run]
    uv = interpolate_varying(uv_vertices, vertex_ids, prim, frags.p[run])
    corner_uv = np.asarray(uv_vertices, dtype=np.float64)[vertex_ids[st.prim_id]]
    uv_at = perspective_uv(st.window, st.inv_w, st.bary, corner_uv, perspective)
    derivs, helpers = quad_derivatives(frags.x[run], frags.y[run], frags.piece[run], uv_at)
    return uv, derivs, helpers


class _Sampled(Protocol):
    def columns(self) -> dict[str, np.ndarray]: ...


class _FragmentRows(Protocol):
    """What ``samples_table`` reads of the fragments (``Fragments``, or a deferred frame's
    G-buffer rows)."""

    @property
    def frag_id(self) -> np.ndarray: ...
    @property
    def prim_id(self) -> np.ndarray: ...
    @property
    def x(self) -> np.ndarray: ...
    @property
    def y(self) -> np.ndarray: ...


def samples_table(
    records: Sequence[tuple[slice | np.ndarray, int, _Sampled, np.ndarray]],
    frags: _FragmentRows,
    height: int,
    roi: tuple[int, int, int, int] | None,
    prim_filter: tuple[int, ...] | None,
) -> dict[str, np.ndarray]:
    """A per-sample table (``texture_samples``, ``procedural_samples``): one row per
    fragment of the recorded draws, frag_id, draw_id and helpers first, then the record's
    ``columns()``; ROI / prims applied.

    Args:
        records: (run of the draw's fragments, draw id, the samples, helpers) per draw.
    """
    if not records:
        return {}
    cols: dict[str, list[np.ndarray]] = {"frag_id": [], "draw_id": [], "helpers": []}
    rows: list[np.ndarray] = []  # the rows of ``frags`` (its ids start where its run does)
    for run, draw_id, samples, helpers in records:
        ids = frags.frag_id[run]
        rows.append(np.arange(len(frags.frag_id))[run])
        cols["frag_id"].append(ids)
        cols["draw_id"].append(np.full(len(ids), draw_id, dtype=np.int32))
        cols["helpers"].append(helpers.astype(np.int8))
        for name, values in samples.columns().items():
            cols.setdefault(name, []).append(values)
    # Each column copied once at most: a record's strided views (``columns()``) become
    # contiguous here, by the concatenation or, of a single record, by the last line.
    table = {k: np.concatenate(v) if len(v) > 1 else v[0] for k, v in cols.items()}
    if prim_filter is None and roi is None:
        return {k: np.ascontiguousarray(v) for k, v in table.items()}
    f = np.concatenate(rows)
    keep = np.ones(len(f), dtype=bool)
    if prim_filter is not None:
        keep &= np.isin(frags.prim_id[f], np.asarray(prim_filter, dtype=np.int64))
    if roi is not None:
        x0, y0, x1, y1 = roi
        row = height - 1 - frags.y[f]
        keep &= (frags.x[f] >= x0) & (frags.x[f] < x1) & (row >= y0) & (row < y1)
    return {k: np.ascontiguousarray(v[keep]) for k, v in table.items()}
