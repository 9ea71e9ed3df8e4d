"""The numba kernels of the BRDF path give numpy's bits: an area light's samples
(shading/lights.py ``_area_sample``) and the tangent-frame change (pipeline/lighting.py
``_in_frame``) against the array expressions they replace, zero distances and signed zeros
included (the rendered images and traces then stay the same, bit for bit)."""

from __future__ import annotations

import numpy as np
import pytest

from rtgp_lab.pipeline.lighting import _in_frame, tangent_frame
from rtgp_lab.scene.model import Light
from rtgp_lab.shading.lights import fibonacci_sphere, incident, sample_points, unit


def _points(rng: np.random.Generator, light: Light) -> np.ndarray:
    x = rng.standard_normal((4000, 3)) * np.array([3.0, 1e-3, 2.0])
    x[:8] = sample_points(light)[:8]  # on the samples: distance 0
    x[8:16, 1] = -0.0
    return x


@pytest.mark.parametrize(
    "light",
    [Light("area", (0.0, 2.0, 0.0), shape="rect", direction=(0.0, -1.0, 0.2), size=(2.0, 1.0),
           samples=16),
     Light("area", (0.5, 1.0, -1.0), shape="sphere", radius=0.7, samples=9)],
)  # fmt: skip
def test_area_samples_are_numpys_bits(light):
    x = _points(np.random.default_rng(7), light)
    points = sample_points(light)
    normals = fibonacci_sphere(light.samples) if light.shape == "sphere" else None
    axis = unit(np.asarray(light.direction, dtype=np.float64))
    got = incident(light, x)
    assert len(got) == len(points)
    for k, p in enumerate(points):
        d = p - x
        dist = np.linalg.norm(d, axis=-1)
        ell = unit(d)
        emitter = normals[k] if normals is not None else axis
        gain = 4.0 if normals is not None else 1.0
        cos_e = np.maximum(-np.sum(ell * emitter, axis=1), 0.0)
        with np.errstate(divide="ignore", invalid="ignore"):
            a = np.where(dist > 0, gain * cos_e / (len(points) * dist * dist), 0.0)
        assert got[k][0].tobytes() == ell.tobytes() and got[k][1].tobytes() == a.tobytes()


def test_the_frame_change_is_numpys_bits():
    rng = np.random.default_rng(3)
    n = unit(rng.standard_normal((5000, 3)))
    w = unit(rng.standard_normal((5000, 3)))
    w[:10] = -0.0
    t, b = tangent_frame(n)
    out = np.empty_like(n)
    _in_frame(w, t, b, n, out)
    expected = np.stack([np.sum(w * t, 1), np.sum(w * b, 1), np.sum(w * n, 1)], axis=-1)
    assert out.tobytes() == expected.tobytes()
