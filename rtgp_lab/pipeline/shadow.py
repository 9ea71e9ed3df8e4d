"""Shadow maps: a depth-only pass from each shadowed light, and the lookup of the lit pass.

    camera     the light's view_from_world and clip_from_view, fitted to the scene: a
               directional light's orthographic box around every vertex seen along its
               direction; a spot light's perspective frustum of half-angle ``outer``
    depth pass the frame runner's frame of ``depth_scene`` at size × size, with
               glPolygonOffset(factor, units): z' = z + factor·DZ + units·r,
               DZ = max(|∂z/∂x|, |∂z/∂y|) of the triangle's window plane, r = 1/(2^24 − 1)
               (llvmpipe's minimum resolvable difference of a D24 buffer), clamped to [0, 1]
    lookup     x' = x + n·normal_offset·t (t: the world size of a texel at x),
               (u, v, r) = window(clip_from_world · x') / size, compared depth
               d = clamp(r − bias, 0, 1), per tap (i, j): lit = d ≤ D[j, i]
               (GL_COMPARE_REF_TO_TEXTURE with GL_LEQUAL, CLAMP_TO_EDGE)
    filters    nearest    one tap (⌊u·S⌋, ⌊v·S⌋)
               hardware   GL_LINEAR: the four taps around (u·S − ½, v·S − ½) weighted
                          bilinearly, (1 − α)(1 − β), α(1 − β), (1 − α)β, αβ
               pcf        kernel × kernel nearest taps one texel apart, averaged
               poisson    kernel nearest taps of a fixed Poisson disc of radius kernel/2
                          texels, averaged
    s          the visibility (lit fraction), which scales the light's term in
               pipeline/lighting.py

Shapes: F fragments; a map's depth D is (S, S) float64 indexed [j, i] with j the window y
(row 0 at the bottom, as a GL texture).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from rtgp_lab.geometry.camera import look_at, orthographic, perspective
from rtgp_lab.scene.model import Camera, Light, Material, Scene, Shadow, State
from rtgp_lab.shading.lights import unit

#: llvmpipe's minimum resolvable depth difference r of a D24 buffer (glPolygonOffset units).
MRD_D24 = 1.0 / ((1 << 24) - 1)
#: Fraction of the fitted box added on each side, so no caster touches the map's edge.
FIT_MARGIN = 0.02
#: Seed of the Poisson disc (fixed: the same scene gives the same bits).
POISSON_SEED = 13

#: Columns of the ``shadow`` trace table after frag_id, draw_id and helpers.
SHADOW_COLUMNS = ("light", "u", "v", "ref", "bias", "compared", "texel_i", "texel_j",
                  "stored", "taps", "lit_taps", "visibility")  # fmt: skip


def shadowed(lights: Sequence[Light]) -> list[int]:
    """The indices of the lights with a shadow map."""
    return [i for i, x in enumerate(lights) if x.shadow is not None]


def _world_points(scene: Scene) -> np.ndarray:
    """(N, 3) every mesh's vertices in world space (the finite ones)."""
    out = [np.zeros((0, 3))]
    for mesh in scene.meshes:
        p = np.asarray(mesh.positions, dtype=np.float64)
        if len(p) == 0:
            continue
        h = np.concatenate([p[:, :3], np.ones((len(p), 1))], 1) if p.shape[1] == 3 else p
        w = h @ np.asarray(mesh.world_from_model, dtype=np.float64).T
        with np.errstate(divide="ignore", invalid="ignore"):
            w = w[:, :3] / w[:, 3:]
        out.append(w[np.all(np.isfinite(w), axis=1)])
    return np.concatenate(out)


def _up_for(direction: np.ndarray) -> np.ndarray:
    """An up hint not parallel to ``direction``."""
    return np.array([1.0, 0.0, 0.0]) if abs(direction[1]) > 0.99 else np.array([0.0, 1.0, 0.0])


def light_camera(scene: Scene, light: Light) -> Camera:
    """The light's camera fitted to the scene (module docstring)."""
    points = _world_points(scene)
    if len(points) == 0:
        points = np.zeros((1, 3))
    if light.kind == "directional":
        d = unit(np.asarray(light.vector, dtype=np.float64))
        centre = 0.5 * (points.min(0) + points.max(0))
        radius = max(float(np.linalg.norm(points - centre, axis=1).max()), 1e-6)
        view = look_at(centre - 2.0 * radius * d, centre, _up_for(d))
        p = points @ view[:3, :3].T + view[:3, 3]
        lo, hi = p.min(0), p.max(0)
        pad = FIT_MARGIN * max(float((hi - lo).max()), 1e-6)
        lo, hi = lo - pad, hi + pad
        return Camera(view, orthographic(lo[0], hi[0], lo[1], hi[1], -hi[2], -lo[2]))
    position = np.asarray(light.vector, dtype=np.float64)
    axis = unit(np.asarray(light.direction, dtype=np.float64))
    view = look_at(position, position + axis, _up_for(axis))
    depth = -(points @ view[:3, :3].T + view[:3, 3])[:, 2]
    far = max(float(depth.max()) * (1.0 + FIT_MARGIN), 1e-3)
    near = max(float(depth[depth > 0].min(initial=far)) * (1.0 - FIT_MARGIN), far * 1e-3)
    return Camera(view, perspective(2.0 * np.radians(light.outer), 1.0, near, far))


def depth_scene(scene: Scene, index: int) -> Scene:
    """The depth pass of light ``index``: every mesh from the light's camera (``depth_only``)."""
    return depth_only(scene, light_camera(scene, scene.lights[index]),
                      f"{scene.name} / shadow pass of light {index}")  # fmt: skip


def depth_only(scene: Scene, camera: Camera, name: str) -> Scene:
    """``scene``'s meshes from ``camera``, unlit and untextured, depth test ``less`` with
    writes, no blending or stencil, no lights: a depth-only pass."""
    state = replace(scene.state, depth_test="less", depth_write=True, blend="none",
                    stencil=State().stencil)  # fmt: skip
    meshes = tuple(
        replace(m, material=Material(), state=None, colors=None, uvs=None) for m in scene.meshes
    )
    return Scene(name, camera, meshes, (), state)


def offset_depth(window: np.ndarray, z: np.ndarray, factor: float, units: float) -> np.ndarray:
    """glPolygonOffset as llvmpipe applies it: z + factor·DZ + units·r, clamped to [0, 1],
    float32 like the window depth it moves.

    Args:
        window: (F, 3, 3) the window x, y, z of each fragment's triangle corners.
        z: (F,) window depth.
    """
    w = np.asarray(window, dtype=np.float64)
    e1, e2 = w[:, 1] - w[:, 0], w[:, 2] - w[:, 0]
    det = e1[:, 0] * e2[:, 1] - e2[:, 0] * e1[:, 1]
    with np.errstate(divide="ignore", invalid="ignore"):
        dzdx = np.where(det != 0, (e1[:, 2] * e2[:, 1] - e2[:, 2] * e1[:, 1]) / det, 0.0)
        dzdy = np.where(det != 0, (e2[:, 2] * e1[:, 0] - e1[:, 2] * e2[:, 0]) / det, 0.0)
    dz = np.maximum(np.abs(dzdx), np.abs(dzdy))
    out = np.asarray(z, dtype=np.float64) + factor * dz + units * MRD_D24
    return np.clip(out, 0.0, 1.0).astype(np.float32)


@dataclass(frozen=True, eq=False)
class ShadowMap:
    """One light's depth pass: its camera, its depth texture and the pass's frame."""

    light: int
    shadow: Shadow
    camera: Camera
    depth: np.ndarray  # (S, S) float64, [j, i], j = window y
    frame: Any  # the depth pass's frame.Frame (its trace is the pass's section)

    @property
    def clip_from_world(self) -> np.ndarray:
        return self.camera.clip_from_view @ self.camera.view_from_world

    def texel_size(self, x: np.ndarray) -> np.ndarray:
        """(F,) the world size t of one texel at world points x (``texel_size``)."""
        return texel_size(self.camera, self.shadow.size, x)


def texel_size(camera: Camera, size: int, x: np.ndarray) -> np.ndarray:
    """(F,) the world size of one of a size² map's texels at world points x: a directional
    light's box width / S, a spot light's frustum width at the point's distance / S."""
    p = camera.clip_from_view
    if p[3, 3] == 1.0:  # orthographic
        return np.full(len(x), 2.0 / p[0, 0] / size)
    v = camera.view_from_world
    distance = -(np.asarray(x) @ v[:3, :3].T + v[:3, 3])[:, 2]
    return 2.0 * np.maximum(distance, 0.0) / p[0, 0] / size


def shadow_maps(
    scene: Scene, depth_frame: Callable[[Scene, int, Shadow], Any]
) -> dict[int, ShadowMap]:
    """light index -> its map, by ``depth_frame(pass scene, light index, shadow)`` (the
    frame runner's frame of the depth pass)."""
    out = {}
    for i in shadowed(scene.lights):
        shadow = scene.lights[i].shadow
        assert shadow is not None
        pass_scene = depth_scene(scene, i)
        frame = depth_frame(pass_scene, i, shadow)
        depth = np.ascontiguousarray(frame.depth[::-1], dtype=np.float64)
        out[i] = ShadowMap(i, shadow, pass_scene.camera, depth, frame)
    return out


def poisson_disc(n: int) -> np.ndarray:
    """(n, 2) points in the unit disc at least ~0.7/√n apart (dart throwing, fixed seed;
    the first is the centre)."""
    rng = np.random.default_rng(POISSON_SEED)
    points = [np.zeros(2)]
    spacing = 0.7 / np.sqrt(n)
    while len(points) < n:
        for _ in range(64):
            c = rng.uniform(-1.0, 1.0, 2)
            if c @ c <= 1.0 and min(np.linalg.norm(c - p) for p in points) >= spacing:
                break
        points.append(c)  # the last candidate when the disc is full
    return np.array(points)


def _taps(shadow: Shadow, s: np.ndarray, t: np.ndarray):
    """(i, j, weight) (F, K) of the filter's taps at texel coordinates (s, t) = (u·S, v·S)."""
    if shadow.filter == "nearest":
        return np.floor(s)[:, None], np.floor(t)[:, None], np.ones((len(s), 1))
    if shadow.filter == "hardware":
        a, b = s - 0.5, t - 0.5
        i0, j0 = np.floor(a), np.floor(b)
        al, be = a - i0, b - j0
        i = np.stack([i0, i0 + 1, i0, i0 + 1], 1)
        j = np.stack([j0, j0, j0 + 1, j0 + 1], 1)
        w = np.stack([(1 - al) * (1 - be), al * (1 - be), (1 - al) * be, al * be], 1)
        return i, j, w
    if shadow.filter == "pcf":
        k = shadow.kernel
        o = np.arange(k) - (k - 1) / 2.0
        ox, oy = (a.reshape(-1) for a in np.meshgrid(o, o))
    else:
        disc = poisson_disc(shadow.kernel) * (shadow.kernel / 2.0)
        ox, oy = disc[:, 0], disc[:, 1]
    w = np.full((len(s), len(ox)), 1.0 / len(ox))
    return np.floor(s[:, None] + ox), np.floor(t[:, None] + oy), w


@dataclass(frozen=True)
class ShadowSamples:
    """What the lookup computed per fragment: the ``shadow`` table's rows of one light."""

    cols: dict[str, np.ndarray]

    def columns(self) -> dict[str, np.ndarray]:
        return self.cols


def lookup(m: ShadowMap, x: np.ndarray, n: np.ndarray) -> tuple[np.ndarray, ShadowSamples]:
    """The visibility s (F,) of world points x with unit normals n (F, 3), and its record
    (module docstring)."""
    sh, size = m.shadow, m.shadow.size
    x = np.asarray(x, dtype=np.float64)
    moved = x + n * (sh.normal_offset * m.texel_size(x))[:, None]
    clip = np.concatenate([moved, np.ones((len(x), 1))], 1) @ m.clip_from_world.T
    with np.errstate(divide="ignore", invalid="ignore"):
        ndc = clip[:, :3] / clip[:, 3:]
    u, v, r = (0.5 * ndc[:, k] + 0.5 for k in range(3))
    compared = np.clip(r - sh.bias, 0.0, 1.0)
    i, j, w = _taps(sh, u * size, v * size)
    i = np.clip(np.nan_to_num(i, nan=0.0), 0, size - 1).astype(np.int64)
    j = np.clip(np.nan_to_num(j, nan=0.0), 0, size - 1).astype(np.int64)
    stored = m.depth[j, i]
    lit = compared[:, None] <= stored
    visibility = np.sum(w * lit, axis=1)
    record = ShadowSamples({
        "light": np.full(len(x), m.light, np.int32), "u": u, "v": v, "ref": r,
        "bias": np.full(len(x), sh.bias), "compared": compared, "texel_i": i[:, 0],
        "texel_j": j[:, 0], "stored": stored[:, 0],
        "taps": np.full(len(x), i.shape[1], np.int32),
        "lit_taps": lit.sum(1).astype(np.int32), "visibility": visibility,
    })  # fmt: skip
    return visibility, record


class ShadowLookups:
    """The lit pass's shadow factor: ``factor(light, x, n)`` for pipeline/lighting.py
    (1 for a light without a map), its records kept per call when ``record``."""

    def __init__(self, maps: dict[int, ShadowMap], record: bool):
        self.maps = maps
        self.record = record
        self.records: list[ShadowSamples] = []
        self.lookups = 0

    def factor(self, light: int, x: np.ndarray, n: np.ndarray) -> np.ndarray:
        if light not in self.maps:
            return np.ones(len(x))
        s, rec = lookup(self.maps[light], x, n)
        self.lookups += len(x)
        if self.record:
            self.records.append(rec)
        return s

    def take(self) -> list[ShadowSamples]:
        """The records since the last call (one per shadowed light of the draw)."""
        out, self.records = self.records, []
        return out
