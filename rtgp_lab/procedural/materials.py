"""Layered patterns: marble and wood, a noise-driven mask blending two colours.

    marble(p)  m = ½ + ½·sin(frequency·p_x + amplitude·turbulence(p))     veins along x
    wood(p)    r = ‖p.yz‖·rings + grain·fbm(p);  m = fract(r)^sharpness    rings around x
    colour     mix(colour_a, colour_b, m)                                  (RGB in [0, 1])

The mask m is in [0, 1]; both are functions of a point in object (or uv) space.
Shapes: points (N, 2) or (N, 3) (2-D points take y for the radius), masks (N,), colours (N, 3).
"""

from __future__ import annotations

import numpy as np

from rtgp_lab.procedural.fractal import fbm, turbulence
from rtgp_lab.procedural.lattice import check_points
from rtgp_lab.procedural.patterns import fract, mix

MARBLE_COLOURS = ((0.93, 0.92, 0.88), (0.25, 0.27, 0.33))
WOOD_COLOURS = ((0.80, 0.58, 0.34), (0.45, 0.27, 0.12))


def marble(points: np.ndarray, frequency: float = 8.0, amplitude: float = 3.0,
           octaves: int = 5) -> np.ndarray:  # fmt: skip
    """(N,) marble's mask (module docstring)."""
    p = check_points(points)
    return 0.5 + 0.5 * np.sin(frequency * p[:, 0] + amplitude * turbulence(p, octaves))


def wood(points: np.ndarray, rings: float = 8.0, grain: float = 0.6, octaves: int = 3,
         sharpness: float = 2.0) -> np.ndarray:  # fmt: skip
    """(N,) wood's mask (module docstring)."""
    p = check_points(points)
    r = np.linalg.norm(p[:, 1:], axis=1) * rings + grain * fbm(p, octaves)
    return fract(r) ** sharpness


def colourize(mask: np.ndarray, colours: tuple[tuple[float, ...], tuple[float, ...]]) -> np.ndarray:
    """(N, 3) mix(colours[0], colours[1], mask)."""
    a, b = (np.asarray(c, dtype=np.float64) for c in colours)
    return mix(a, b, np.asarray(mask, dtype=np.float64)[:, None])
