"""Pattern functions with GLSL's semantics, and their antialiased (filtered) versions.

    mod(x, y)              x − y·⌊x/y⌋        (GLSL: the sign of y, unlike C's fmod)
    fract(x)               x − ⌊x⌋
    step(edge, x)          0 if x < edge else 1
    pulse(a, b, x)         step(a, x) − step(b, x): 1 on [a, b)
    clamp(x, lo, hi)       min(max(x, lo), hi)
    smoothstep(e0, e1, x)  t²(3 − 2t), t = clamp((x − e0)/(e1 − e0), 0, 1); GLSL leaves
                           e0 ≥ e1 undefined, here it is a ValueError
    mix(a, b, t)           a·(1 − t) + b·t

Antialiasing needs the pattern's footprint on screen: the derivatives of its argument
along the window axes, dFdx and dFdy (``derivatives``, differences inside 2 × 2 quads as GL
computes them), and fwidth = |dFdx| + |dFdy|.

    aastep(a, v, dvdx, dvdy)     smoothstep(a − w, a + w, v), w = 0.7·‖(dFdx v, dFdy v)‖
                                 (the notes' aastep; w = 0 falls back to step)
    stripe(x, duty)              1 where fract(x) < duty: a square wave of period 1
    filtered_stripe(x, w, duty)  its box filter over [x − w/2, x + w/2], exactly:
                                 (S(x + w/2) − S(x − w/2)) / w, S(x) = ⌊x⌋·duty + min(fract x, duty)
    checker(u, v)                1 on cells (i, j) with i + j even, 0 on the others
    filtered_checker(u, v, wu, wv)  its box filter over a wu × wv box: with q(x) = ±1 the
                                 square wave of period 2 and Q(x) = 1 − |1 − mod(x, 2)| its
                                 integral (a triangle wave), ½ + ½·q̄(u)·q̄(v),
                                 q̄(x) = (Q(x + w/2) − Q(x − w/2)) / w

A box of width w = fwidth is the pixel's footprint in pattern space; w = 0 gives the
unfiltered pattern. Shapes: everything elementwise, broadcasting like numpy.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Literal

import numpy as np

from rtgp_lab.texture.quad import quad_derivatives

ArrayLike = np.ndarray | float


def mod(x: ArrayLike, y: ArrayLike) -> np.ndarray:
    """GLSL mod: x − y·⌊x/y⌋."""
    x, y = np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
    return x - y * np.floor(x / y)


def fract(x: ArrayLike) -> np.ndarray:
    """GLSL fract: x − ⌊x⌋, in [0, 1)."""
    x = np.asarray(x, dtype=np.float64)
    return x - np.floor(x)


def step(edge: ArrayLike, x: ArrayLike) -> np.ndarray:
    """GLSL step: 0.0 where x < edge, else 1.0."""
    return np.where(np.asarray(x) < np.asarray(edge), 0.0, 1.0)


def pulse(a: ArrayLike, b: ArrayLike, x: ArrayLike) -> np.ndarray:
    """step(a, x) − step(b, x): 1 on [a, b), 0 elsewhere (for a ≤ b)."""
    return step(a, x) - step(b, x)


def clamp(x: ArrayLike, lo: ArrayLike, hi: ArrayLike) -> np.ndarray:
    """GLSL clamp: min(max(x, lo), hi)."""
    return np.minimum(np.maximum(np.asarray(x, dtype=np.float64), lo), hi)


def mix(a: ArrayLike, b: ArrayLike, t: ArrayLike) -> np.ndarray:
    """GLSL mix: a·(1 − t) + b·t."""
    t = np.asarray(t, dtype=np.float64)
    return np.asarray(a) * (1.0 - t) + np.asarray(b) * t


def smoothstep(e0: ArrayLike, e1: ArrayLike, x: ArrayLike) -> np.ndarray:
    """GLSL smoothstep: t²(3 − 2t), t = clamp((x − e0)/(e1 − e0), 0, 1); needs e0 < e1."""
    e0, e1 = np.asarray(e0, dtype=np.float64), np.asarray(e1, dtype=np.float64)
    if np.any(e0 >= e1):
        raise ValueError("smoothstep needs e0 < e1 (GLSL leaves e0 >= e1 undefined)")
    t = clamp((np.asarray(x, dtype=np.float64) - e0) / (e1 - e0), 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def fwidth(dvdx: ArrayLike, dvdy: ArrayLike) -> np.ndarray:
    """GLSL fwidth: |dFdx v| + |dFdy v|."""
    return np.abs(np.asarray(dvdx, dtype=np.float64)) + np.abs(dvdy)


def aastep(threshold: ArrayLike, value: ArrayLike, dvdx: ArrayLike, dvdy: ArrayLike) -> np.ndarray:
    """The notes' aastep: smoothstep over ±0.7·‖(dFdx v, dFdy v)‖ around the threshold."""
    value = np.asarray(value, dtype=np.float64)
    w = 0.7 * np.hypot(dvdx, dvdy)
    w = np.broadcast_to(w, np.broadcast(value, w).shape)
    safe = np.where(w > 0, w, 1.0)
    t = clamp((value - threshold + safe) / (2.0 * safe), 0.0, 1.0)
    return np.where(w > 0, t * t * (3.0 - 2.0 * t), step(threshold, value))


def stripe(x: ArrayLike, duty: float = 0.5) -> np.ndarray:
    """1 where fract(x) < duty, else 0."""
    return np.where(fract(x) < duty, 1.0, 0.0)


def _stripe_integral(x: np.ndarray, duty: float) -> np.ndarray:
    return np.floor(x) * duty + np.minimum(fract(x), duty)


def filtered_stripe(x: ArrayLike, w: ArrayLike, duty: float = 0.5) -> np.ndarray:
    """The stripe box-filtered over a width ``w`` (w = 0: the stripe itself)."""
    if not 0.0 <= duty <= 1.0:
        raise ValueError(f"duty must be in [0, 1], got {duty!r}")
    x, w = np.broadcast_arrays(np.asarray(x, dtype=np.float64), np.asarray(w, dtype=np.float64))
    safe = np.where(w > 0, w, 1.0)
    box = (_stripe_integral(x + 0.5 * safe, duty) - _stripe_integral(x - 0.5 * safe, duty)) / safe
    return np.where(w > 0, box, stripe(x, duty))


def checker(u: ArrayLike, v: ArrayLike) -> np.ndarray:
    """1 on unit cells (i, j) with i + j even, 0 on the others."""
    return np.where((np.floor(u) + np.floor(v)) % 2 == 0, 1.0, 0.0)


def filtered_square(x: np.ndarray, w: np.ndarray) -> np.ndarray:
    """The square wave q(x) = +1 on [0, 1), −1 on [1, 2) (period 2) box-filtered over a
    width w (w = 0: q itself); the checker is ½ + ½ Π_k q(x_k)."""
    safe = np.where(w > 0, w, 1.0)

    def tri(t: np.ndarray) -> np.ndarray:
        return 1.0 - np.abs(1.0 - mod(t, 2.0))

    box = (tri(x + 0.5 * safe) - tri(x - 0.5 * safe)) / safe
    return np.where(w > 0, box, np.where(mod(x, 2.0) < 1.0, 1.0, -1.0))


def filtered_checker(u: ArrayLike, v: ArrayLike, wu: ArrayLike, wv: ArrayLike) -> np.ndarray:
    """The checker box-filtered over a wu × wv box around (u, v) (module docstring)."""
    u, v, wu, wv = np.broadcast_arrays(*(np.asarray(a, dtype=np.float64) for a in (u, v, wu, wv)))
    return 0.5 + 0.5 * filtered_square(u, wu) * filtered_square(v, wv)


def derivatives(
    x: np.ndarray,
    y: np.ndarray,
    f: Callable[[np.ndarray, np.ndarray], np.ndarray],
    piece: np.ndarray | None = None,
    mode: Literal["fine", "coarse"] = "fine",
) -> tuple[np.ndarray, np.ndarray]:
    """dFdx and dFdy of an expression ``f`` of the pixel centre, per 2 × 2 quad as GL does.

    The quads and helper pixels are ``texture/quad.py``'s. ``fine`` (the default) takes the
    difference along the fragment's own row (dFdx) and column (dFdy): what llvmpipe's
    dFdx and dFdy compute, and its dFdxCoarse too (docs/conformance.md R18).
    ``coarse`` gives one pair per quad, the lower-left pixel's right and upper neighbours:
    what llvmpipe's texture unit uses for λ (docs/conformance.md R9).

    Args:
        x, y: (F,) window pixel coordinates (y up) of the fragments.
        f: f(px, py) -> (n,) the expression at pixel centres px, py (n,) floats; it is also
            evaluated at the helper pixels of partly covered quads.
        piece: (F,) the primitive of each fragment (None: one primitive).
        mode: ``fine`` or ``coarse``.

    Returns:
        (dFdx (F,), dFdy (F,)).
    """
    if mode not in ("fine", "coarse"):
        raise ValueError(f"mode must be fine or coarse, got {mode!r}")
    x = np.asarray(x, dtype=np.int64)
    piece = np.zeros_like(x) if piece is None else np.asarray(piece, dtype=np.int64)

    def as_pair(_piece: np.ndarray, px: np.ndarray, py: np.ndarray) -> np.ndarray:
        v = np.asarray(f(px, py), dtype=np.float64)
        return np.stack([v, np.zeros_like(v)], axis=1)

    d, _ = quad_derivatives(x, y, piece, as_pair, "fine" if mode == "fine" else "llvmpipe")
    return d[:, 0], d[:, 2]
