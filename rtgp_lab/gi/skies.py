"""Generated environment cube maps (``material.environment.map``): no image files needed.

Each is a radiance function of the unit direction d, stored at the texel centres
(``CubeMap.from_function``, RGBA8, no mipmaps):

    sky       above the horizon (d_y ≥ 0) a blue gradient whitening towards it,
              mix(zenith, horizon, (1 − d_y)⁴), with a sun disc (d·s ≥ cos 4°) of
              colour (1, 0.95, 0.8); below it a brown ground darkening downwards,
              ground · (0.6 + 0.4·(1 + d_y))
    checker   a 4 × 4 checker on every face of the cube, cell (i, j) of the face coordinates
              (sc, tc) ∈ [−1, 1]² light when i + j is even, each face tinted by its own
              colour (FACE_TINTS) so the face a direction reads is visible

``environment_sphere_map`` stores the same radiance as a sphere map for one camera: texel
(i, j) of an n × n map, at (s, t) = ((i + ½)/n, (j + ½)/n), holds the radiance at the world
direction V⁻¹·sphere_map_direction(s, t) (V the rotation of view_from_world), black outside
the disk.
"""

from __future__ import annotations

import functools

import numpy as np

from rtgp_lab.gi.cubemap import CubeMap, face_coords_one
from rtgp_lab.gi.envmap import sphere_map_direction
from rtgp_lab.texture.image import Texture

ZENITH = np.array([0.18, 0.36, 0.78])
HORIZON = np.array([0.85, 0.9, 0.95])
GROUND = np.array([0.35, 0.27, 0.18])
SUN = np.array([1.0, 0.95, 0.8])
SUN_DIRECTION = np.array([0.5, 0.6, -0.62]) / np.linalg.norm([0.5, 0.6, -0.62])
SUN_COS = float(np.cos(np.radians(4.0)))
#: The checker's tint of faces +x, −x, +y, −y, +z, −z.
FACE_TINTS = np.array([[1.0, 0.3, 0.3], [0.3, 1.0, 1.0], [0.3, 1.0, 0.3],
                       [1.0, 0.3, 1.0], [0.3, 0.3, 1.0], [1.0, 1.0, 0.3]])  # fmt: skip
CHECKER_CELLS = 4


def sky_radiance(d: np.ndarray) -> np.ndarray:
    """(k, 3) the ``sky`` environment at unit directions d (module docstring)."""
    y = d[:, 1:2]
    up = np.clip(1.0 - y, 0.0, 1.0) ** 4
    sky = ZENITH * (1.0 - up) + HORIZON * up
    sky = np.where((d @ SUN_DIRECTION)[:, None] >= SUN_COS, SUN, sky)
    ground = GROUND * (0.6 + 0.4 * (1.0 + y))
    return np.where(y >= 0.0, sky, ground)


def checker_radiance(d: np.ndarray) -> np.ndarray:
    """(k, 3) the ``checker`` environment at directions d (module docstring)."""
    out = np.zeros((len(d), 3))
    for k, (x, y, z) in enumerate(d):
        face, sc, tc, ma = face_coords_one(x, y, z)
        i = min(int((sc / ma + 1.0) / 2.0 * CHECKER_CELLS), CHECKER_CELLS - 1)
        j = min(int((tc / ma + 1.0) / 2.0 * CHECKER_CELLS), CHECKER_CELLS - 1)
        out[k] = FACE_TINTS[face] * (0.9 if (i + j) % 2 == 0 else 0.25)
    return out


ENVIRONMENTS = {"sky": sky_radiance, "checker": checker_radiance}


@functools.lru_cache(maxsize=8)
def environment_cube(name: str, size: int) -> CubeMap:
    """The generated cube map ``name`` (one of ENVIRONMENTS) with faces of size × size."""
    if name not in ENVIRONMENTS:
        raise ValueError(f"environment map {name!r}: expected one of {', '.join(ENVIRONMENTS)}")
    return CubeMap.from_function(ENVIRONMENTS[name], int(size))


@functools.lru_cache(maxsize=8)
def _sphere_map(name: str, size: int, rotation: tuple[float, ...]) -> Texture:
    c = (np.arange(size) + 0.5) / size
    t, s = np.meshgrid(c, c, indexing="ij")
    eye_dirs = sphere_map_direction(np.stack([s, t], axis=-1).reshape(-1, 2))
    inside = np.all(np.isfinite(eye_dirs), axis=1)
    world = eye_dirs[inside] @ np.asarray(rotation).reshape(3, 3)  # Vᵀ·d, row by row
    rgb = np.zeros((size * size, 3))
    rgb[inside] = ENVIRONMENTS[name](world / np.linalg.norm(world, axis=1, keepdims=True))
    img = np.ones((size * size, 4))
    img[:, :3] = rgb
    texels = np.rint(np.clip(img, 0, 1) * 255).astype(np.uint8).reshape(size, size, 4)
    return Texture.from_array(texels, mipmaps=False)


def environment_sphere_map(name: str, size: int, view_from_world: np.ndarray) -> Texture:
    """The sphere map (``size`` × ``size`` RGBA8, one level) of environment ``name`` seen by
    a camera with ``view_from_world`` (module docstring)."""
    if name not in ENVIRONMENTS:
        raise ValueError(f"environment map {name!r}: expected one of {', '.join(ENVIRONMENTS)}")
    rotation = np.asarray(view_from_world, dtype=np.float64)[:3, :3]
    return _sphere_map(name, int(size), tuple(float(x) for x in rotation.ravel()))
