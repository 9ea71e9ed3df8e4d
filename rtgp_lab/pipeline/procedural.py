"""Procedural materials in the shading stage: the pattern's coordinate, its quad
derivatives and the mask, for the fragments of one draw (the recording driver, like
``texturing.py``).

    coordinate  uv (2-D), the model position (object) or the world position (3-D), a
                perspective-correct varying: c = Σ_i p_i c_i
    q           scale · c
    ∂q          inside 2 × 2 quads, helpers included, from the piece's plane equations
                (``texture/quad.py``): fine differences, along the fragment's own row and
                column, which is what llvmpipe's dFdx and dFdy compute (docs/conformance.md
                R18; its texture LOD takes one pair per quad instead, R9)
    mask        ``procedural/shader.py``;  colour = colour · mix(color_a, color_b, mask)

Shapes: F fragments of the draw (a contiguous run of the frame's fragments); d = 2 or 3.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rtgp_lab.pipeline.interpolate import Fragments, interpolate_varying
from rtgp_lab.pipeline.setup import Setup
from rtgp_lab.pipeline.vertex import Vertices
from rtgp_lab.procedural.shader import shade_pattern
from rtgp_lab.scene.model import MAX_OCTAVES, MaterialProcedural
from rtgp_lab.texture.quad import perspective_uv, quad_derivatives


@dataclass(frozen=True)
class ProceduralSamples:
    """What the shader computed per fragment (the ``procedural_samples`` trace table)."""

    q: np.ndarray  # (F, d) pattern coordinate
    dqdx: np.ndarray  # (F, d)
    dqdy: np.ndarray  # (F, d)
    width: np.ndarray  # (F,) filter width
    mask: np.ndarray  # (F,)
    terms: np.ndarray  # (MAX_OCTAVES, F) octave terms
    rgba: np.ndarray  # (F, 4) mix(color_a, color_b, mask)

    def columns(self) -> dict[str, np.ndarray]:
        cols: dict[str, np.ndarray] = {}
        n = len(self.mask)
        for name, a in (("q", self.q), ("dqdx", self.dqdx), ("dqdy", self.dqdy)):
            for k, c in enumerate("xyz"):
                cols[f"{name}_{c}"] = a[:, k] if k < a.shape[1] else np.zeros(n)
        cols["width"] = self.width
        cols["mask"] = self.mask
        for i in range(MAX_OCTAVES):
            cols[f"octave_{i}"] = self.terms[i]
        for k, c in enumerate("rgba"):
            cols[c] = self.rgba[:, k]
        return cols


def coordinate_vertices(mp: MaterialProcedural, vertices: Vertices) -> np.ndarray:
    """(N, d) the pattern's coordinate at every vertex of the frame."""
    if mp.space == "uv":
        return np.asarray(vertices.uv, dtype=np.float64)
    if mp.space == "object":
        return vertices.model[:, :3] / vertices.model[:, 3:4]
    return np.asarray(vertices.position, dtype=np.float64)


def procedural_run(
    mp: MaterialProcedural,
    vertices: Vertices,
    vertex_ids: np.ndarray,
    st: Setup,
    frags: Fragments,
    run: slice,
    perspective: bool,
) -> tuple[ProceduralSamples, np.ndarray]:
    """Shade the pattern for the fragments ``frags[run]`` of one draw.

    Returns:
        (the ProceduralSamples, helpers (F,): helper pixels in each fragment's quad).
    """
    values = coordinate_vertices(mp, vertices)
    d = values.shape[1]
    prim = frags.prim_id[run]
    q = mp.scale * interpolate_varying(values, vertex_ids, prim, frags.p[run])
    # texture/quad.py interpolates two components at a time: (x, y), then (z, 0) in 3-D.
    pairs = [values[:, :2]] + ([np.column_stack([values[:, 2], np.zeros(len(values))])]
                               if d == 3 else [])  # fmt: skip
    dx, dy, helpers = [], [], np.zeros(0, dtype=np.int64)
    for pair in pairs:
        at = perspective_uv(st.window, st.inv_w, st.bary, pair[vertex_ids[st.prim_id]],
                            perspective)  # fmt: skip
        derivs, helpers = quad_derivatives(frags.x[run], frags.y[run], frags.piece[run], at,
                                           "fine")  # fmt: skip
        dx.append(derivs[:, :2])
        dy.append(derivs[:, 2:])
    dqdx = mp.scale * np.concatenate(dx, axis=1)[:, :d]
    dqdy = mp.scale * np.concatenate(dy, axis=1)[:, :d]
    mask, terms, width = shade_pattern(mp.pattern, q, dqdx, dqdy, mp.octaves, mp.filtered)
    a, b = (np.asarray(c, dtype=np.float64) for c in (mp.color_a, mp.color_b))
    rgba = a[None, :] * (1.0 - mask[:, None]) + b[None, :] * mask[:, None]
    return ProceduralSamples(q, dqdx, dqdy, width, mask, terms, rgba), helpers
