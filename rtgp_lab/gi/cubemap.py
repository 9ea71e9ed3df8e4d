"""Cube maps: face selection, face coordinates and seamless filtering as OpenGL defines them.

A direction r = (r_x, r_y, r_z) picks the face of its major axis, the component of largest
magnitude, and two face coordinates (GL 4.6 §8.13, Table 8.19):

    major axis   face   sc     tc     ma
    +r_x         0      −r_z   −r_y   r_x
    −r_x         1      +r_z   −r_y   r_x
    +r_y         2      +r_x   +r_z   r_y
    −r_y         3      +r_x   −r_z   r_y
    +r_z         4      +r_x   −r_y   r_z
    −r_z         5      −r_x   −r_y   r_z

    s = ½·(sc / |ma| + 1),   t = ½·(tc / |ma| + 1)

and (s, t) is then sampled on that face as a 2D texture (``texture/kernel.py``: NEAREST or
LINEAR, mipmap level selection, the blend of two levels). Ties of magnitude are the
implementation's choice; llvmpipe's (measured, ``tests/test_gi_cubemap.py``): z wins when
|r_z| ≥ max(|r_x|, |r_y|), else x when |r_x| > |r_y|, else y. s and t are computed in float32
as sc·(0.5/|ma|) + 0.5.

Seamless filtering (GL_TEXTURE_CUBE_MAP_SEAMLESS, §8.13.1): a LINEAR tap that falls off its
face is read from the neighbouring face instead of being clamped. In texel-centre units
(a = 2i + 1 − n along an axis of n texels, so the face spans −n … n) the tap is the point
n·major + a_s·S + a_t·T of the cube of half-size n; a tap past one edge (|a_s| > n) is folded
over that edge onto the neighbour (the overhanging component becomes ±n, the major one
±(2n − |a_s|)) and its face and texel found by the table again, all in integers. A tap past
two edges lies in a corner, where no face has it: the spec recommends the average of the
three other taps, which is what llvmpipe does. Without seamless filtering every face is
sampled with CLAMP_TO_EDGE.

Shapes: a :class:`CubeMap` holds six square ``Texture`` faces of one size and level count
(face k = GL_TEXTURE_CUBE_MAP_POSITIVE_X + k); directions (n, 3) float64.
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numba import njit

from rtgp_lab.texture import kernel as tk
from rtgp_lab.texture.image import Texture, generate_mipmaps
from rtgp_lab.texture.sampler import Sampler

FACE_NAMES: tuple[str, ...] = ("+x", "-x", "+y", "-y", "+z", "-z")
F32 = np.float32


@njit(cache=True, error_model="numpy")
def face_coords_one(rx, ry, rz):  # pragma: no cover - numba
    """(face, sc, tc, |ma|) of direction r by Table 8.19 with llvmpipe's tie rule."""
    ax, ay, az = abs(rx), abs(ry), abs(rz)
    if az >= max(ax, ay):
        if rz >= 0.0:
            return 4, rx, -ry, az
        return 5, -rx, -ry, az
    if ax > ay:
        if rx >= 0.0:
            return 0, -rz, -ry, ax
        return 1, rz, -ry, ax
    if ry >= 0.0:
        return 2, rx, rz, ay
    return 3, rx, -rz, ay


@njit(cache=True, error_model="numpy")
def direction_of_face_one(face, sc, tc, ma):  # pragma: no cover - numba
    """The point r with face_coords_one(r) = (face, sc, tc, ma): Table 8.19 inverted."""
    if face == 0:
        return ma, -tc, -sc
    if face == 1:
        return -ma, -tc, sc
    if face == 2:
        return sc, ma, tc
    if face == 3:
        return sc, -ma, -tc
    if face == 4:
        return sc, -tc, ma
    return -sc, -tc, -ma


@njit(cache=True, error_model="numpy")
def st_one(sc, tc, ma):  # pragma: no cover - numba
    """s = sc·(½/|ma|) + ½, t likewise, in float32 (llvmpipe's order of operations)."""
    k = F32(0.5) / F32(ma)
    return np.float64(F32(sc) * k + F32(0.5)), np.float64(F32(tc) * k + F32(0.5))


@njit(cache=True, error_model="numpy")
def neighbour_texel_one(face, i, j, n):  # pragma: no cover - numba
    """(face', i', j') holding texel (i, j) of a face of n × n texels, folded over the edge
    it lies past (module docstring); (−1, −1, −1) past two edges (a corner)."""
    out_i, out_j = i < 0 or i >= n, j < 0 or j >= n
    if not (out_i or out_j):
        return face, i, j
    if out_i and out_j:
        return -1, -1, -1
    a_s, a_t = 2 * i + 1 - n, 2 * j + 1 - n
    x, y, z = direction_of_face_one(face, np.float64(a_s), np.float64(a_t), np.float64(n))
    # The overhanging component (|·| > n) becomes ±n; the major one (|·| = n) folds inwards.
    over = abs(a_s) if out_i else abs(a_t)
    c = np.array([x, y, z])
    for k in range(3):
        if abs(c[k]) == over:
            c[k] = n if c[k] > 0 else -n
        elif abs(c[k]) == n:
            c[k] = (2 * n - over) if c[k] > 0 else -(2 * n - over)
    f2, sc, tc, _ = face_coords_one(c[0], c[1], c[2])
    return f2, (int(sc) + n - 1) // 2, (int(tc) + n - 1) // 2


@njit(cache=True, error_model="numpy")
def seamless_linear_one(texels, table, face, level, n_levels, s, t, p):  # pragma: no cover
    """LINEAR at (s, t) on one level of a face, taps past an edge read from the neighbour
    face and a corner tap replaced by the mean of the other three (module docstring).

    Returns:
        (r, g, b, a, i0, j0, α, β): the blended texel and the first tap and weights.
    """
    row = face * n_levels + level
    n = table[row, 1]
    u, v = s * n - 0.5, t * n - 0.5
    fi, fj = np.floor(u), np.floor(v)
    alpha, beta = u - fi, v - fj
    i0, j0 = int(fi), int(fj)
    taps = np.zeros((4, 4))
    missing = -1
    for k in range(4):
        f2, i2, j2 = neighbour_texel_one(face, i0 + (k & 1), j0 + (k >> 1), n)
        if f2 < 0:
            missing = k
            continue
        r2 = f2 * n_levels + level
        at = table[r2, 0] + (j2 * table[r2, 1] + i2) * 4
        for c in range(4):
            taps[k, c] = texels[at + c] / p[tk.P_SCALE]
    if missing >= 0:
        for c in range(4):
            taps[missing, c] = (taps[0, c] + taps[1, c] + taps[2, c] + taps[3, c]) / 3.0
    a, b = alpha, beta
    w = ((1 - a) * (1 - b), a * (1 - b), (1 - a) * b, a * b)
    out = np.zeros(4)
    for c in range(4):
        out[c] = w[0] * taps[0, c] + w[1] * taps[1, c] + w[2] * taps[2, c] + w[3] * taps[3, c]
    return out[0], out[1], out[2], out[3], i0, j0, alpha, beta


@njit(cache=True, error_model="numpy")
def cube_sample_one(texels, table, n_levels, rx, ry, rz, lod, seamless, p):  # pragma: no cover
    """textureLod(samplerCube, r, lod): face, (s, t), λ = clamp(lod + bias, min, max), the
    levels (``texture/kernel.select_one``), each filtered (seamless LINEAR here, otherwise
    the 2D filters of ``texture/kernel.levels_one`` on the face), blended by the level weight.

    Returns:
        (r, g, b, a, face, s, t, level_a, level_b, weight).
    """
    face, sc, tc, ma = face_coords_one(rx, ry, rz)
    s, t = st_one(sc, tc, ma)
    lam = min(max(lod + p[tk.P_BIAS], p[tk.P_MIN_LOD]), p[tk.P_MAX_LOD])
    level_a, level_b, weight = tk.select_one(lam, n_levels, p)
    magnified = not lam > 0.0
    linear = (p[tk.P_MAG_LINEAR] if magnified else p[tk.P_MIN_LINEAR]) != 0.0
    if not (seamless and linear):
        c = tk.levels_one(texels, table, face * n_levels, s, t, level_a, level_b, weight,
                          magnified, p)  # fmt: skip
        return c[0], c[1], c[2], c[3], face, s, t, level_a, level_b, weight
    ca = seamless_linear_one(texels, table, face, level_a, n_levels, s, t, p)
    cb = ca
    if level_b != level_a:
        cb = seamless_linear_one(texels, table, face, level_b, n_levels, s, t, p)
    f = weight
    return ((1 - f) * ca[0] + f * cb[0], (1 - f) * ca[1] + f * cb[1],
            (1 - f) * ca[2] + f * cb[2], (1 - f) * ca[3] + f * cb[3],
            face, s, t, level_a, level_b, weight)  # fmt: skip


@njit(cache=True, error_model="numpy")
def _sample_many(texels, table, n_levels, dirs, lods, seamless, p):  # pragma: no cover
    n = len(dirs)
    rgba = np.zeros((n, 4))
    face = np.zeros(n, dtype=np.int64)
    st = np.zeros((n, 2))
    levels = np.zeros((n, 2), dtype=np.int64)
    weight = np.zeros(n)
    for k in range(n):
        c = cube_sample_one(texels, table, n_levels, dirs[k, 0], dirs[k, 1], dirs[k, 2],
                            lods[k], seamless, p)  # fmt: skip
        rgba[k, 0], rgba[k, 1], rgba[k, 2], rgba[k, 3] = c[0], c[1], c[2], c[3]
        face[k], st[k, 0], st[k, 1] = c[4], c[5], c[6]
        levels[k, 0], levels[k, 1], weight[k] = c[7], c[8], c[9]
    return rgba, face, st, levels, weight


@dataclass(frozen=True, eq=False)
class CubeSamples:
    """What n cube-map lookups read.

    Attributes:
        rgba: (n, 4) float64 texel values in [0, 1] (rgba8: value / 255).
        face: (n,) int64 face index (FACE_NAMES).
        st: (n, 2) float64 the face coordinates (s, t).
        levels: (n, 2) int64 the two mip levels blended; weight (n,) float64 of the second.
    """

    rgba: np.ndarray
    face: np.ndarray
    st: np.ndarray
    levels: np.ndarray
    weight: np.ndarray


@dataclass(frozen=True, eq=False)
class CubeMap:
    """Six square faces of one size and level count, in GL's order +x, −x, +y, −y, +z, −z;
    a face's row j is texel row j along t (as ``Texture``)."""

    faces: tuple[Texture, ...]

    def __post_init__(self) -> None:
        if len(self.faces) != 6:
            raise ValueError(f"CubeMap needs 6 faces, got {len(self.faces)}")
        f0 = self.faces[0]
        if f0.width != f0.height:
            raise ValueError(f"CubeMap faces must be square, face +x is {f0.width}x{f0.height}")
        for k, f in enumerate(self.faces):
            if (f.width, f.height, f.n_levels, f.format) != (
                f0.width, f0.height, f0.n_levels, f0.format
            ):  # fmt: skip
                raise ValueError(
                    f"CubeMap face {FACE_NAMES[k]} is {f.width}x{f.height}, {f.n_levels} "
                    f"levels, {f.format}; face +x is {f0.width}x{f0.height}, {f0.n_levels} "
                    f"levels, {f0.format}"
                )

    @property
    def size(self) -> int:
        return self.faces[0].width

    @property
    def n_levels(self) -> int:
        return self.faces[0].n_levels

    @property
    def format(self) -> str:
        return self.faces[0].format

    @functools.cached_property
    def packed(self) -> tuple[np.ndarray, np.ndarray]:
        """(texels, table): the faces' levels in one flat array; row face·n_levels + k of
        the (6·n_levels, 3) table is level k of that face (``Texture.packed``)."""
        parts, tables, offset = [], [], 0
        for f in self.faces:
            texels, table = f.packed
            t = table.copy()
            t[:, 0] += offset
            offset += len(texels)
            parts.append(texels)
            tables.append(t)
        return np.concatenate(parts), np.ascontiguousarray(np.concatenate(tables))

    @classmethod
    def from_function(
        cls,
        radiance: Callable[[np.ndarray], np.ndarray],
        size: int,
        *,
        mipmaps: bool = False,
        rgba8: bool = True,
    ) -> CubeMap:
        """A cube map whose texel (i, j) of each face holds ``radiance`` at the unit
        direction of its centre (``texel_directions``): (k, 3) -> (k, 3) RGB or (k, 4) RGBA;
        rgba8 values are clamped to [0, 1] and rounded."""
        if not (isinstance(size, int | np.integer) and size >= 1):
            raise ValueError(f"CubeMap size must be a positive integer, got {size!r}")
        faces = []
        dirs = texel_directions(int(size))
        for k in range(6):
            c = np.asarray(radiance(dirs[k].reshape(-1, 3)), dtype=np.float64)
            if c.shape[-1] == 3:
                c = np.concatenate([c, np.ones((len(c), 1))], axis=1)
            img = c.reshape(size, size, 4)
            base = np.rint(np.clip(img, 0, 1) * 255).astype(np.uint8) if rgba8 else (
                img.astype(np.float32))  # fmt: skip
            levels = generate_mipmaps(base) if mipmaps else [base]
            faces.append(Texture(tuple(levels), "rgba8" if rgba8 else "float32", FACE_NAMES[k]))
        return cls(tuple(faces))


def texel_directions(size: int) -> np.ndarray:
    """(6, size, size, 3) unit directions of the texel centres: face k, row j (t), column i
    (s), sc = (2i + 1)/n − 1 and tc = (2j + 1)/n − 1 put through Table 8.19 inverted."""
    c = (2.0 * np.arange(size) + 1.0) / size - 1.0
    tc, sc = np.meshgrid(c, c, indexing="ij")
    out = np.zeros((6, size, size, 3))
    one = np.ones_like(sc)
    for k in range(6):
        x, y, z = direction_of_face_one(k, sc, tc, one)
        v = np.stack(np.broadcast_arrays(x, y, z), axis=-1)
        out[k] = v / np.linalg.norm(v, axis=-1, keepdims=True)
    return out


def texel_solid_angles(size: int) -> np.ndarray:
    """(size, size) solid angle of each texel of a face (the same on every face): with
    A(x, y) = atan2(x·y, √(x² + y² + 1)) the solid angle of [0, x] × [0, y] on the plane at
    distance 1, a texel [x0, x1] × [y0, y1] subtends A(x1, y1) − A(x0, y1) − A(x1, y0) + A(x0, y0);
    the six faces sum to 4π."""
    e = 2.0 * np.arange(size + 1) / size - 1.0

    def a(x: np.ndarray, y: np.ndarray) -> np.ndarray:
        return np.arctan2(x * y, np.sqrt(x * x + y * y + 1.0))

    y, x = np.meshgrid(e, e, indexing="ij")
    big = a(x, y)
    return big[1:, 1:] - big[:-1, 1:] - big[1:, :-1] + big[:-1, :-1]


def cube_sampler_row(cube: CubeMap, sampler: Sampler, seamless: bool) -> np.ndarray:
    """The kernel's sampler row for a cube map: CLAMP_TO_EDGE on both axes (a face is never
    repeated); llvmpipe filters a seamless cube map in float, a non-seamless RGBA8 one on
    its 8-bit path (R12), measured against it (``tests/test_gi_cubemap.py``). One known
    exception: a non-seamless map with a NEAREST magnification and a LINEAR minification
    filter is filtered in float by llvmpipe, 2 LSB apart from the 8-bit path on about 1
    lookup in 4000."""
    edge = dataclasses.replace(sampler, wrap_s="clamp_to_edge", wrap_t="clamp_to_edge")
    row = tk.sampler_row(edge, cube.faces[0])
    if seamless:
        row[tk.P_EIGHT_BIT] = 0.0
    return row


def check_directions(directions: np.ndarray, what: str = "directions") -> np.ndarray:
    """(n, 3) float64 finite, non-zero directions, or a ValueError naming the first bad row."""
    d = np.ascontiguousarray(np.asarray(directions, dtype=np.float64).reshape(-1, 3))
    bad = ~np.all(np.isfinite(d), axis=1) | ~np.any(d != 0.0, axis=1)
    if bad.any():
        k = int(np.flatnonzero(bad)[0])
        raise ValueError(f"{what}[{k}] = {d[k].tolist()}: a direction must be finite and non-zero")
    return d


def sample_cube(
    cube: CubeMap,
    sampler: Sampler,
    directions: np.ndarray,
    lod: float | np.ndarray = 0.0,
    *,
    seamless: bool = True,
) -> CubeSamples:
    """textureLod(cube, r, lod) for each direction (n, 3) (need not be unit), lod a scalar
    or (n,); ``seamless``: GL_TEXTURE_CUBE_MAP_SEAMLESS on (module docstring)."""
    d = check_directions(directions)
    lods = np.ascontiguousarray(np.broadcast_to(np.asarray(lod, dtype=np.float64), len(d)))
    if not np.all(np.isfinite(lods)):
        raise ValueError("sample_cube: lod must be finite")
    texels, table = cube.packed
    p = cube_sampler_row(cube, sampler, bool(seamless))
    rgba, face, st, levels, weight = _sample_many(texels, table, cube.n_levels, d, lods,
                                                  bool(seamless), p)  # fmt: skip
    return CubeSamples(rgba, face, st, levels, weight)
