"""Perlin's gradient noise: the classic (1985) and the improved (2002) versions, 2-D and 3-D.

At every lattice point c (integers) sits a pseudo-random gradient g(c) and the noise there is
0; inside a cell the noise blends the four (2-D) or eight (3-D) corner ramps g(c)·(p − c)
with the fade curve s of each coordinate's fraction f = p − ⌊p⌋ (``lattice.blend_corners``):

    n(p) = Σ_c Π_k (c_k ? s(f_k) : 1 − s(f_k)) · g(c)·(p − c)

    version   fade s(t)             gradients g(c)                       hash
    classic   3t² − 2t³  (C¹)       256 random unit vectors, fixed       P[P[X] + Y] (+ Z)
    improved  6t⁵ − 15t⁴ + 10t³ (C²) 12 cube-edge vectors (±1, ±1, 0)…   P[P[P[X] + Y] + Z]
                                    chosen by the hash's low 4 bits

The improved version is Ken Perlin's 2002 reference exactly (his permutation and his
gradient rule: u = h < 8 ? x : y, v = h < 4 ? y : h ∈ {12, 14} ? x : z, signs from bits 0
and 1); in 2-D it is the reference on the plane z = 0. With the classic cubic, s''(0) = 6 and
s''(1) = −6, so the second derivative jumps where a cell meets the next: the creases of
classic Perlin noise. The quintic's s'' is 0 at both ends, so improved noise is C².

Neither is bounded by ±1 in the way it is often assumed: the ranges are measured (over 10⁶
samples, ``rtgp study noise``) and pinned in tests/test_procedural_noise.py.
"""

from __future__ import annotations

from typing import Literal, overload

import numpy as np

from rtgp_lab.procedural.lattice import (
    blend_corners,
    check_points,
    cubic,
    dcubic,
    dquintic,
    lattice_hash,
    quintic,
)

Version = Literal["improved", "classic"]
VERSIONS: tuple[str, ...] = ("improved", "classic")


def _improved_gradients() -> np.ndarray:
    """(16, 3): Perlin's 2002 rule grad(h, x, y, z) = ±u ± v written as vectors g_h."""
    g = np.zeros((16, 3))
    for h in range(16):
        u = 0 if h < 8 else 1  # axis of u: x or y
        v = 1 if h < 4 else (0 if h in (12, 14) else 2)  # axis of v: y, x or z
        g[h, u] += -1.0 if h & 1 else 1.0
        g[h, v] += -1.0 if h & 2 else 1.0
    return g


def _classic_gradients(d: int) -> np.ndarray:
    """(256, d) unit vectors, uniform on the circle / sphere, from a fixed seed (1985's
    gradients were random too; these are the lab's own draw)."""
    rng = np.random.default_rng(1985 + d)
    g = rng.normal(size=(256, d))
    return g / np.linalg.norm(g, axis=1, keepdims=True)


IMPROVED_GRADIENTS = _improved_gradients()
CLASSIC_GRADIENTS = {2: _classic_gradients(2), 3: _classic_gradients(3)}
for _table in (IMPROVED_GRADIENTS, *CLASSIC_GRADIENTS.values()):
    _table.setflags(write=False)


def corner_gradients(cells: np.ndarray, version: Version = "improved") -> np.ndarray:
    """(N, d) the gradient g(c) at lattice points ``cells`` (N, d) int."""
    d = cells.shape[1]
    if version == "improved":
        h = lattice_hash(cells, extra=(0,) * (3 - d)) & 15
        return IMPROVED_GRADIENTS[h][:, :d]
    return CLASSIC_GRADIENTS[d][lattice_hash(cells)]


@overload
def perlin(
    points: np.ndarray, version: str = ..., *, gradient: Literal[False] = ...
) -> np.ndarray: ...
@overload
def perlin(
    points: np.ndarray, version: str = ..., *, gradient: Literal[True]
) -> tuple[np.ndarray, np.ndarray]: ...
def perlin(
    points: np.ndarray, version: str = "improved", *, gradient: bool = False
) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
    """Perlin gradient noise at ``points`` (module docstring).

    Args:
        points: (N, 2) or (N, 3) floats.
        version: ``improved`` (2002, quintic fade) or ``classic`` (1985, cubic fade).
        gradient: also return the analytic gradient.

    Returns:
        (N,) noise values, or (values (N,), gradients (N, d)) with ``gradient=True``.
    """
    p = check_points(points)
    if version not in VERSIONS:
        raise ValueError(f"version must be one of {', '.join(VERSIONS)}, got {version!r}")
    fade, dfade = (quintic, dquintic) if version == "improved" else (cubic, dcubic)

    def corner(c: tuple[int, ...], cells: np.ndarray, rel: np.ndarray):
        g = corner_gradients(cells, version)  # type: ignore[arg-type]
        return np.einsum("nk,nk->n", g, rel), g

    value, grad = blend_corners(p, fade, dfade, corner, gradient)
    return (value, grad) if grad is not None else value
