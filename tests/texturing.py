"""Helpers of the texture tests against OpenGL: the reference draw, and our sampler on its uvs.

``gl_quad`` draws ``reference/gl_texture.sample_gl``'s full-viewport quad and turns a missing
llvmpipe context into a test failure (never a skip). ``sample_uv_image`` runs our sampler at
every pixel of a y-up (H, W, 2) uv image, with derivatives per 2 × 2 quad
(``texture/quad.py``) taken from the same image, as llvmpipe takes them.
"""

from __future__ import annotations

import numpy as np
import pytest

from rtgp_lab.reference.gl import GLUnavailable
from rtgp_lab.reference.gl_texture import GLSamples, sample_gl
from rtgp_lab.texture import Sampler, Samples, Texture, quad_derivatives, sample


def gl_quad(texture: Texture, sampler: Sampler, m: np.ndarray, w: int, h: int) -> GLSamples:
    """sample_gl, turning a missing context into a test failure (never a skip)."""
    try:
        return sample_gl(texture, sampler, w, h, m)
    except GLUnavailable as exc:
        pytest.fail(f"the OpenGL reference is unavailable (EGL / llvmpipe): {exc}")


def sample_uv_image(texture: Texture, sampler: Sampler, uv_image: np.ndarray) -> Samples:
    """Our sampler at every pixel of a y-up (H, W, 2) uv image (rows in row-major order)."""
    h, w = uv_image.shape[:2]
    y, x = np.mgrid[0:h, 0:w]
    x, y = x.reshape(-1), y.reshape(-1)

    def uv_at(piece: np.ndarray, px: np.ndarray, py: np.ndarray) -> np.ndarray:
        return uv_image[(py - 0.5).astype(int), (px - 0.5).astype(int)].astype(np.float64)

    derivs, _ = quad_derivatives(x, y, np.zeros_like(x), uv_at)
    return sample(texture, sampler, uv_image[y, x].astype(np.float64), derivs)
