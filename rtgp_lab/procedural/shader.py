"""The procedural fragment shader: a pattern's mask from its coordinate and derivatives.

Both renderers run this per fragment: the CPU pipeline (``pipeline/procedural.py``, float64)
and the GL reference's GLSL twin (``reference/gl.py``, float32). With q = scale · coordinate
((F, 2) for uv, (F, 3) for object or world space) and dq/dx, dq/dy its quad derivatives:

    fw_k     = |∂q_k/∂x| + |∂q_k/∂y|            (fwidth, per axis)
    width    = max_k fw_k                        (the filter width, pattern units per pixel)
    w_i      = clamp(2 − 4·width·2^i, 0, 1) if filtered else 1
               (octave i, of period 2^−i, fades out between 4 and 2 pixels per period)
    n_i      = w_i · ½^i · perlin(2^i q)         (improved Perlin, ``perlin.py``)

    checker  ½ + ½ Π_k s̄_k,  s̄_k = filtered_square(q_k, fw_k) (or the square wave ±1)
    stripes  filtered_stripe(q_0, fw_0) (or stripe(q_0)), duty ½
    noise    clamp(½ + ½ Σ_i n_i, 0, 1)                                   (fBm)
    marble   ½ + ½ sin(q_0 + 3 Σ_i |n_i|)                               (turbulence)
    wood     fract(‖q_{1..}‖ + 0.6 Σ_i n_i)²                 (rings around the q_0 axis)
    cells    clamp(F1(q), 0, 1), Worley with a 3 × 3 (× 3) window

Returns the mask, the octave terms (n_i or |n_i|, MAX_OCTAVES rows, 0 beyond ``octaves``) and
the filter width, which the trace stores.
"""

from __future__ import annotations

import numpy as np

from rtgp_lab.procedural.patterns import clamp, filtered_square, filtered_stripe, fract, stripe
from rtgp_lab.procedural.perlin import perlin
from rtgp_lab.procedural.worley import worley
from rtgp_lab.scene.model import MAX_OCTAVES, PROCEDURAL_PATTERNS

PATTERNS = PROCEDURAL_PATTERNS


def octave_weights(width: np.ndarray, octaves: int, filtered: bool) -> np.ndarray:
    """(MAX_OCTAVES, F) w_i (module docstring); 0 for i ≥ octaves."""
    i = np.arange(MAX_OCTAVES)[:, None]
    w = (
        np.clip(2.0 - 4.0 * width[None, :] * 2.0**i, 0.0, 1.0)
        if filtered
        else np.ones((MAX_OCTAVES, len(width)))
    )
    return np.where(i < octaves, w, 0.0)


def shade_pattern(
    pattern: str,
    q: np.ndarray,
    dqdx: np.ndarray,
    dqdy: np.ndarray,
    octaves: int = 4,
    filtered: bool = True,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(mask (F,), octave terms (MAX_OCTAVES, F), width (F,)) of ``pattern`` at q (F, d)."""
    if pattern not in PATTERNS:
        raise ValueError(f"pattern must be one of {', '.join(PATTERNS)}, got {pattern!r}")
    fw = np.abs(dqdx) + np.abs(dqdy)
    width = fw.max(axis=1)
    terms = np.zeros((MAX_OCTAVES, len(q)))
    if pattern == "checker":
        if filtered:
            prod = np.prod([filtered_square(q[:, k], fw[:, k]) for k in range(q.shape[1])], 0)
        else:
            prod = np.prod([np.where(fract(0.5 * q[:, k]) < 0.5, 1.0, -1.0)
                            for k in range(q.shape[1])], 0)  # fmt: skip
        return 0.5 + 0.5 * prod, terms, width
    if pattern == "stripes":
        mask = filtered_stripe(q[:, 0], fw[:, 0]) if filtered else stripe(q[:, 0])
        return mask, terms, width
    if pattern == "cells":
        return clamp(worley(q, 3).f1, 0.0, 1.0), terms, width
    weights = octave_weights(width, octaves, filtered)
    for i in range(octaves):
        keep = weights[i] > 0
        if keep.any():
            n = np.zeros(len(q))
            n[keep] = perlin(q[keep] * 2.0**i)
            terms[i] = weights[i] * 0.5**i * n
    if pattern == "noise":
        return clamp(0.5 + 0.5 * terms.sum(axis=0), 0.0, 1.0), terms, width
    if pattern == "marble":
        terms = np.abs(terms)
        return 0.5 + 0.5 * np.sin(q[:, 0] + 3.0 * terms.sum(axis=0)), terms, width
    r = np.linalg.norm(q[:, 1:], axis=1) + 0.6 * terms.sum(axis=0)
    return fract(r) ** 2, terms, width
