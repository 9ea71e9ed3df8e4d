"""Light maps: direct light and ambient occlusion baked into a texture (notes: "Light maps").

A planar receiver (a floor, a wall) is charted by one parallelogram: texel (i, j) of a
w × h map is the point

    p_ij = origin + ((i + ½)/w)·U + ((j + ½)/h)·V          (row j along v, as ``Texture``)

with normal n = U × V / |U × V|. Per texel, offline, with the scene's BVH:

    direct(p) = max(n·l, 0)·[the shadow ray p + ε·n + t·l, t > 0, hits nothing]
    AO(p)     = ray-cast ambient occlusion within R (``ao.py``)
    texel     = colour·(direct(p) + ambient·(1 − AO(p)))

for a directional light travelling along d (l = −d / |d|). At run time the texel is fetched
and multiplied by the albedo: the shadow's edge and the contact darkening cost one texture
read, and they are only as sharp as the texels and only right while nothing moves.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rtgp_lab.gi.ao import raycast_ao
from rtgp_lab.spatial.bvh import BVH
from rtgp_lab.texture.image import Texture


@dataclass(frozen=True)
class Chart:
    """A parallelogram receiver: ``origin`` + s·``u_axis`` + t·``v_axis`` for s, t in [0, 1]."""

    origin: tuple[float, float, float]
    u_axis: tuple[float, float, float]
    v_axis: tuple[float, float, float]

    @property
    def normal(self) -> np.ndarray:
        n = np.cross(self.u_axis, self.v_axis)
        return n / np.linalg.norm(n)

    def texel_points(self, width: int, height: int) -> np.ndarray:
        """(height, width, 3) the texel centres p_ij (module docstring)."""
        s = (np.arange(width) + 0.5) / width
        t = (np.arange(height) + 0.5) / height
        tt, ss = np.meshgrid(t, s, indexing="ij")
        o, u, v = (np.asarray(a, dtype=np.float64) for a in (self.origin, self.u_axis,
                                                             self.v_axis))  # fmt: skip
        return o + ss[..., None] * u + tt[..., None] * v


@dataclass(frozen=True, eq=False)
class LightMap:
    """A baked map: ``direct`` and ``ao`` (h, w) float64 and the float32 ``texture``."""

    direct: np.ndarray
    ao: np.ndarray
    texture: Texture


def bake_lightmap(
    bvh: BVH,
    chart: Chart,
    width: int,
    height: int,
    light_direction: tuple[float, float, float],
    colour: tuple[float, float, float] = (1.0, 1.0, 1.0),
    ambient: float = 0.3,
    ao_rays: int = 64,
    ao_distance: float = 1.0,
    offset: float = 1e-4,
) -> LightMap:
    """Bake ``chart``'s w × h light map in the scene ``bvh`` (module docstring)."""
    for name, v in (("width", width), ("height", height)):
        if not (isinstance(v, int) and 1 <= v <= 4096):
            raise ValueError(f"bake_lightmap: {name} must be an integer in 1 … 4096, got {v!r}")
    d = np.asarray(light_direction, dtype=np.float64)
    if d.shape != (3,) or not np.all(np.isfinite(d)) or not np.any(d):
        raise ValueError(f"bake_lightmap: light_direction must be a finite non-zero 3-vector, "
                         f"got {light_direction!r}")  # fmt: skip
    if not (np.isfinite(ambient) and ambient >= 0):
        raise ValueError(f"bake_lightmap: ambient must be finite and >= 0, got {ambient!r}")
    l = -d / np.linalg.norm(d)
    n = chart.normal
    p = chart.texel_points(width, height).reshape(-1, 3)
    cos = max(float(n @ l), 0.0)
    lit = np.zeros(len(p))
    if cos > 0:
        hits = bvh.ray_cast(p + offset * n, np.broadcast_to(l, p.shape), 0.0, np.inf)
        lit = (hits.prim < 0).astype(np.float64)
    direct = (cos * lit).reshape(height, width)
    normals = np.broadcast_to(n, p.shape)
    ao = raycast_ao(bvh, p, normals, ao_rays, ao_distance, offset=offset).occlusion
    ao = ao.reshape(height, width)
    value = (direct + ambient * (1.0 - ao))[..., None] * np.asarray(colour, dtype=np.float64)
    rgba = np.concatenate([value, np.ones((height, width, 1))], axis=-1).astype(np.float32)
    return LightMap(direct, ao, Texture((rgba,), "float32", "lightmap"))
