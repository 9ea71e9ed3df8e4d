"""Ambient occlusion: ray-cast (the truth) and screen-space (SSAO) (notes: "Ambient
occlusion").

The ambient occlusion of a point p with normal n over a distance R is the cosine-weighted
fraction of its hemisphere that is blocked within R:

    AO(p) = (1/π) ∫_Ω [ray p + t·ω hits something for some t ≤ R] cos θ dω
          ≈ (1/N) Σ_k hit_k            ω_k cosine-distributed (``sampling.py``)

**Ray-cast AO** casts those N rays from p + ε·n through the scene's BVH
(``spatial/bvh.py``, watertight triangle tests). Closed forms pin it: a point of an infinite
plane has AO = 0; a point of a floor at distance d from an infinite wall, with x = d / R,
has AO = (acos x − x·√(1 − x²)) / π (the projected ray is uniform on the unit disk and
reaches the wall when its component towards it exceeds x).

**SSAO** (Crytek 2007, with a normal-oriented hemisphere) sees only the depth buffer: for
a pixel of view-space position p (from its depth through the inverse projection) and normal
n, K kernel points s_i = p + R·TBN·k_i lie in the hemisphere about n (|k_i| ≤ 1, more of
them near p: scale lerp(0.1, 1, (i/K)²)); TBN is turned about n by a 4 × 4 tile of random
vectors. Each s_i is projected to a pixel; its sample is

    off-screen     the pixel is outside the image: not occluded (the occluder is missed)
    occluded       the depth buffer there is nearer than s_i (z_scene ≥ z_s + bias) and
                   within range, |z_p − z_scene| < R
    rejected       nearer, but out of range (the range check: a foreground object far in
                   front of p does not darken it; without it, halos)

    SSAO(p) = occluded / K, then a box blur over the 4 × 4 tile of the noise

Its failures are the notes': halos at depth discontinuities (samples of a background pixel
next to a foreground edge land in the foreground; the range check trades them for missed
occlusion), occluders off-screen or hidden behind the first surface (the depth buffer holds
one layer) are missed, and the kernel's volume measure is not the cosine-weighted one.

Shapes: points, normals (n, 3) world; images (H, W) window rows, y up (row 0 = bottom).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from rtgp_lab.gi.sampling import cosine_hemisphere, stratified_square
from rtgp_lab.spatial.bvh import BVH


@dataclass(frozen=True, eq=False)
class RayAo:
    """Ray-cast AO of n points: ``occlusion`` (n,) = ``occluded`` (n,) / ``samples``;
    ``hit_points`` (n, samples, 3) where each ray hit (NaN where it escaped)."""

    occlusion: np.ndarray
    occluded: np.ndarray
    samples: int
    hit_points: np.ndarray


def raycast_ao(
    bvh: BVH,
    points: np.ndarray,
    normals: np.ndarray,
    samples: int,
    max_distance: float,
    seed: int = 0,
    offset: float = 1e-4,
) -> RayAo:
    """AO of each point by ``samples`` cosine-distributed rays (module docstring);
    ``samples`` must be a square (stratified), rays start at p + offset·n."""
    side = round(float(np.sqrt(samples)))
    if side < 1 or side * side != samples:
        raise ValueError(f"raycast_ao: samples must be a positive square, got {samples!r}")
    if not (np.isfinite(max_distance) and max_distance > 0):
        raise ValueError(f"raycast_ao: max_distance must be finite and > 0, got {max_distance!r}")
    p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    n = np.asarray(normals, dtype=np.float64).reshape(-1, 3)
    if p.shape != n.shape or not (np.all(np.isfinite(p)) and np.all(np.isfinite(n))):
        raise ValueError("raycast_ao: points and normals must be finite (n, 3) arrays")
    n = n / np.linalg.norm(n, axis=1, keepdims=True)
    rng = np.random.default_rng(seed)
    u = np.stack([stratified_square(side, rng) for _ in range(len(p))]) if len(p) else (
        np.zeros((0, samples, 2)))  # fmt: skip
    dirs = cosine_hemisphere(n, u).reshape(-1, 3)
    origins = np.repeat(p + offset * n, samples, axis=0)
    hits = bvh.ray_cast(origins, dirs, 0.0, float(max_distance))
    occluded = (hits.prim >= 0).reshape(len(p), samples).sum(axis=1)
    with np.errstate(invalid="ignore"):
        points_hit = np.where((hits.prim >= 0)[:, None], origins + hits.t[:, None] * dirs, np.nan)
    return RayAo(occluded / samples, occluded, samples, points_hit.reshape(len(p), samples, 3))


@dataclass(frozen=True)
class SsaoSettings:
    """SSAO's knobs: ``samples`` K kernel points, ``radius`` R (view units), ``bias`` in
    view z, ``blur`` the box blur's side (1: none), ``range_check``, ``seed`` of the kernel
    and the noise tile."""

    samples: int = 16
    radius: float = 0.5
    bias: float = 0.025
    blur: int = 4
    range_check: bool = True
    seed: int = 0

    def __post_init__(self) -> None:
        if not (isinstance(self.samples, int) and 1 <= self.samples <= 1024):
            raise ValueError(f"SsaoSettings.samples must be an integer in 1 … 1024, got "
                             f"{self.samples!r}")  # fmt: skip
        for name in ("radius", "bias"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v >= 0 and (name == "bias" or v > 0)):
                raise ValueError(f"SsaoSettings.{name} must be finite and positive, got {v!r}")
        if not (isinstance(self.blur, int) and 1 <= self.blur <= 16):
            raise ValueError(f"SsaoSettings.blur must be an integer in 1 … 16, got {self.blur!r}")


def ssao_kernel(settings: SsaoSettings) -> tuple[np.ndarray, np.ndarray]:
    """((K, 3) kernel points in the tangent frame, z along n, |k| ≤ 1; (4, 4, 3) noise
    vectors in the tangent plane) (module docstring)."""
    rng = np.random.default_rng(settings.seed)
    k = settings.samples
    v = rng.uniform(-1.0, 1.0, (k, 3))
    v[:, 2] = rng.uniform(0.0, 1.0, k)
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    scale = 0.1 + 0.9 * (np.arange(k) / k) ** 2
    v *= (rng.uniform(0.0, 1.0, k) * scale)[:, None]
    noise = np.zeros((4, 4, 3))
    noise[..., :2] = rng.uniform(-1.0, 1.0, (4, 4, 2))
    return v, noise


@njit(cache=True, error_model="numpy")
def view_position_one(x, y, depth, width, height, view_from_clip):  # pragma: no cover
    """View-space position of window pixel (x, y) (y up) at window depth d: the NDC point
    (2(x + ½)/W − 1, 2(y + ½)/H − 1, 2d − 1) through the inverse projection, divided by w."""
    nx, ny, nz = 2.0 * (x + 0.5) / width - 1.0, 2.0 * (y + 0.5) / height - 1.0, 2.0 * depth - 1.0
    m = view_from_clip
    out = np.zeros(4)
    for r in range(4):
        out[r] = m[r, 0] * nx + m[r, 1] * ny + m[r, 2] * nz + m[r, 3]
    return out[0] / out[3], out[1] / out[3], out[2] / out[3]


@njit(cache=True, error_model="numpy")
def ssao_pixel_one(x, y, depth, normal, clip_from_view, view_from_clip, kernel, noise,
                   radius, bias, range_check):  # pragma: no cover - numba  # fmt: skip
    """(occluded, rejected, off-screen) of one pixel's K samples (module docstring)."""
    h, w = depth.shape
    px, py, pz = view_position_one(x, y, depth[y, x], w, h, view_from_clip)
    nx, ny, nz = normal[y, x, 0], normal[y, x, 1], normal[y, x, 2]
    # Gram-Schmidt: the noise vector made tangent, then B = n × T.
    rx, ry, rz = noise[y % 4, x % 4, 0], noise[y % 4, x % 4, 1], noise[y % 4, x % 4, 2]
    d = rx * nx + ry * ny + rz * nz
    tx, ty, tz = rx - d * nx, ry - d * ny, rz - d * nz
    tl = np.sqrt(tx * tx + ty * ty + tz * tz)
    if tl < 1e-9:  # the noise vector along n: any tangent
        tx, ty, tz = (0.0, -nz, ny) if abs(nx) < 0.9 else (-nz, 0.0, nx)
        tl = np.sqrt(tx * tx + ty * ty + tz * tz)
    tx, ty, tz = tx / tl, ty / tl, tz / tl
    bx, by, bz = ny * tz - nz * ty, nz * tx - nx * tz, nx * ty - ny * tx
    occluded = rejected = off = 0
    m = clip_from_view
    for i in range(len(kernel)):
        k0, k1, k2 = kernel[i, 0], kernel[i, 1], kernel[i, 2]
        sx = px + radius * (k0 * tx + k1 * bx + k2 * nx)
        sy = py + radius * (k0 * ty + k1 * by + k2 * ny)
        sz = pz + radius * (k0 * tz + k1 * bz + k2 * nz)
        cx = m[0, 0] * sx + m[0, 1] * sy + m[0, 2] * sz + m[0, 3]
        cy = m[1, 0] * sx + m[1, 1] * sy + m[1, 2] * sz + m[1, 3]
        cw = m[3, 0] * sx + m[3, 1] * sy + m[3, 2] * sz + m[3, 3]
        if cw <= 0.0:
            off += 1
            continue
        ix = int(np.floor((cx / cw * 0.5 + 0.5) * w))
        iy = int(np.floor((cy / cw * 0.5 + 0.5) * h))
        if ix < 0 or ix >= w or iy < 0 or iy >= h:
            off += 1
            continue
        if depth[iy, ix] >= 1.0:  # nothing drawn there: the background occludes nothing
            continue
        scene_z = view_position_one(ix, iy, depth[iy, ix], w, h, view_from_clip)[2]
        if scene_z >= sz + bias:
            if range_check and abs(pz - scene_z) >= radius:
                rejected += 1
            else:
                occluded += 1
    return occluded, rejected, off


@njit(cache=True, error_model="numpy")
def _ssao_image(depth, normal, clip_from_view, view_from_clip, kernel, noise, radius, bias,
                range_check):  # pragma: no cover - numba  # fmt: skip
    h, w = depth.shape
    counts = np.zeros((h, w, 3), dtype=np.int64)
    for y in range(h):
        for x in range(w):
            if depth[y, x] < 1.0:
                c = ssao_pixel_one(x, y, depth, normal, clip_from_view, view_from_clip,
                                   kernel, noise, radius, bias, range_check)  # fmt: skip
                counts[y, x, 0], counts[y, x, 1], counts[y, x, 2] = c
    return counts


@njit(cache=True, error_model="numpy")
def box_blur_covered(values, covered, side):  # pragma: no cover - numba
    """The mean of ``values`` over the covered pixels of the side × side box at each covered
    pixel (the box of pixel x spans x − ⌊side/2⌋ … x − ⌊side/2⌋ + side − 1)."""
    h, w = values.shape
    out = np.zeros((h, w))
    lo = side // 2
    for y in range(h):
        for x in range(w):
            if not covered[y, x]:
                continue
            s, n = 0.0, 0
            for j in range(y - lo, y - lo + side):
                for i in range(x - lo, x - lo + side):
                    if 0 <= i < w and 0 <= j < h and covered[j, i]:
                        s += values[j, i]
                        n += 1
            out[y, x] = s / n
    return out


@dataclass(frozen=True, eq=False)
class Ssao:
    """SSAO of a frame, images y up (row 0 = bottom), 0 where nothing was drawn.

    Attributes:
        occlusion: (H, W) blurred occluded / K.
        raw: (H, W) occluded / K before the blur.
        occluded, rejected, off_screen: (H, W) int64 sample counts per pixel.
        samples: K.
        covered: (H, W) bool pixels with geometry (depth < 1).
    """

    occlusion: np.ndarray
    raw: np.ndarray
    occluded: np.ndarray
    rejected: np.ndarray
    off_screen: np.ndarray
    samples: int
    covered: np.ndarray


def ssao(
    depth: np.ndarray, normals: np.ndarray, clip_from_view: np.ndarray, settings: SsaoSettings
) -> Ssao:
    """SSAO from a depth buffer and view-space normals (module docstring).

    Args:
        depth: (H, W) window depth in [0, 1], y up; 1 (the clear depth) where nothing was
            drawn.
        normals: (H, W, 3) unit view-space normals, y up.
        clip_from_view: (4, 4) the projection the depth was made with.
        settings: SsaoSettings.
    """
    d = np.ascontiguousarray(depth, dtype=np.float64)
    nrm = np.ascontiguousarray(normals, dtype=np.float64)
    if d.ndim != 2 or nrm.shape != (*d.shape, 3):
        raise ValueError(f"ssao: depth must be (H, W) and normals (H, W, 3), got {d.shape} "
                         f"and {nrm.shape}")  # fmt: skip
    if not np.all(np.isfinite(d)):
        raise ValueError("ssao: depth must be finite")
    covered = d < 1.0
    if not np.all(np.isfinite(nrm[covered])):
        raise ValueError("ssao: normals must be finite where depth < 1")
    p = np.ascontiguousarray(clip_from_view, dtype=np.float64)
    kernel, noise = ssao_kernel(settings)
    counts = _ssao_image(d, nrm, p, np.linalg.inv(p), kernel, noise, float(settings.radius),
                         float(settings.bias), bool(settings.range_check))  # fmt: skip
    raw = np.where(covered, counts[..., 0] / settings.samples, 0.0)
    blurred = box_blur_covered(raw, covered, settings.blur)
    return Ssao(blurred, raw, counts[..., 0], counts[..., 1], counts[..., 2], settings.samples,
                covered)  # fmt: skip
