"""Sums of octaves: fractional Brownian motion, turbulence, the ridged multifractal.

An octave i is the basis noise at frequency lacunarity^i with amplitude gain^i:

    fbm(p)        = Σ_{i<octaves} gain^i · n(lacunarity^i · p)
    turbulence(p) = Σ_{i<octaves} gain^i · |n(lacunarity^i · p)|
    ridged(p)     = Σ_i a_i · r_i,   r_i = (offset − |n(lacunarity^i · p)|)², a_0 = 1,
                    a_i = gain^i · clamp(r_{i−1} · weight_gain, 0, 1)    (Musgrave's ridged
                    multifractal: each octave weighted by the previous one, so ridges stay
                    sharp and valleys smooth)

With lacunarity 2 and gain ½ these are the notes' Σ 2^−i · noise(2^i x). ``octave_terms``
returns the weighted terms one by one (the lesson prints them, a trace stores them).
Shapes: points (N, d), values (N,), terms (octaves, N).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from rtgp_lab.procedural.lattice import check_points
from rtgp_lab.procedural.perlin import perlin

Noise = Callable[[np.ndarray], np.ndarray]
KINDS: tuple[str, ...] = ("fbm", "turbulence", "ridged")


def _improved(points: np.ndarray) -> np.ndarray:
    return perlin(points, "improved")


def octave_terms(
    points: np.ndarray,
    octaves: int = 5,
    lacunarity: float = 2.0,
    gain: float = 0.5,
    kind: str = "fbm",
    noise: Noise = _improved,
    offset: float = 1.0,
    weight_gain: float = 2.0,
) -> np.ndarray:
    """(octaves, N): the weighted term of every octave of ``kind`` (module docstring)."""
    p = check_points(points)
    if not isinstance(octaves, int | np.integer) or octaves < 1:
        raise ValueError(f"octaves must be an integer >= 1, got {octaves!r}")
    if not lacunarity > 0:
        raise ValueError(f"lacunarity must be > 0, got {lacunarity!r}")
    if kind not in KINDS:
        raise ValueError(f"kind must be one of {', '.join(KINDS)}, got {kind!r}")
    terms = np.empty((int(octaves), len(p)))
    previous = np.ones(len(p))
    for i in range(int(octaves)):
        n = noise(p * lacunarity**i)
        if kind == "fbm":
            terms[i] = gain**i * n
        elif kind == "turbulence":
            terms[i] = gain**i * np.abs(n)
        else:
            r = (offset - np.abs(n)) ** 2
            weight = 1.0 if i == 0 else np.clip(previous * weight_gain, 0.0, 1.0)
            terms[i] = gain**i * weight * r
            previous = r
    return terms


def fbm(points: np.ndarray, octaves: int = 5, lacunarity: float = 2.0, gain: float = 0.5,
        noise: Noise = _improved) -> np.ndarray:  # fmt: skip
    """(N,) Σ gain^i · n(lacunarity^i p)."""
    return octave_terms(points, octaves, lacunarity, gain, "fbm", noise).sum(axis=0)


def turbulence(points: np.ndarray, octaves: int = 5, lacunarity: float = 2.0,
               gain: float = 0.5, noise: Noise = _improved) -> np.ndarray:  # fmt: skip
    """(N,) Σ gain^i · |n(lacunarity^i p)|."""
    return octave_terms(points, octaves, lacunarity, gain, "turbulence", noise).sum(axis=0)


def ridged(points: np.ndarray, octaves: int = 5, lacunarity: float = 2.0, gain: float = 0.5,
           noise: Noise = _improved, offset: float = 1.0,
           weight_gain: float = 2.0) -> np.ndarray:  # fmt: skip
    """(N,) the ridged multifractal (module docstring)."""
    return octave_terms(points, octaves, lacunarity, gain, "ridged", noise, offset,
                        weight_gain).sum(axis=0)  # fmt: skip
