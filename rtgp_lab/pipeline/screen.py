"""Perspective divide (clip -> NDC) and the viewport transform (NDC -> window).

docs/conformance.md R4: computed in float32 as x·(1/w)·scale + trans, window y up, pixel centres at
half-integers, depth range [0, 1]:

    x_w = (W/2)·x_d + W/2,  y_w = (H/2)·y_d + H/2,  z_w = ½·z_d + ½

Shapes: clip (..., 4) float32 -> ndc (..., 3) float32, window (..., 3) float32.
"""

from __future__ import annotations

import numpy as np


def perspective_divide(clip: np.ndarray) -> np.ndarray:
    """NDC = (x, y, z)·(1/w), in float32 like the GPU (reciprocal first, then multiply)."""
    clip = np.asarray(clip, dtype=np.float32)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        inv_w = np.float32(1.0) / clip[..., 3:4]
        return (clip[..., :3] * inv_w).astype(np.float32)


def viewport_transform(ndc: np.ndarray, width: int, height: int) -> np.ndarray:
    """window_from_ndc for glViewport(0, 0, W, H) and glDepthRange(0, 1), float32."""
    scale = np.array([width / 2, height / 2, 0.5], dtype=np.float32)
    trans = np.array([width / 2, height / 2, 0.5], dtype=np.float32)
    with np.errstate(over="ignore", invalid="ignore"):
        return (np.asarray(ndc, dtype=np.float32) * scale + trans).astype(np.float32)
