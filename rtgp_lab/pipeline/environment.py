"""Environment mapping in the shading stage: a cube map reflected or refracted per fragment
(the recording driver, like ``procedural.py``).

    n     normalize(Σ_i p_i n_i)        the interpolated world normal, renormalized
    v     normalize(eye − Σ_i p_i x_i)  towards the eye from the world position
    r     reflect(−v, n)  or  refract(−v, n, 1/ior)      (``gi/envmap.py``)
    e     texture(cube, r)               LINEAR, one level, seamless as the material says
                                          (``gi/cubemap.py``: face, (s, t), the taps)
  or, mode ``sphere`` (a sphere map, ``gi/skies.environment_sphere_map``):
    r     reflect(V·(−v), V·n)           in eye space (V: view_from_world's rotation)
    e     texture(sphere, sphere_map_st(r))   LINEAR, CLAMP_TO_EDGE, one level (face −1)
    rgb   (1 − mix)·rgb + mix·e.rgb      the shaded colour's alpha kept

A fragment whose r is not a usable direction (a zero normal) looks along +z; a sphere-map
lookup along r = (0, 0, −1) (the ball's rim, no single (s, t)) reads (s, t) = (½, ½);
only a fragment facing exactly away from the eye can ask for it.

Shapes: F fragments of the draw (a contiguous run of the frame's fragments).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rtgp_lab.gi.cubemap import sample_cube
from rtgp_lab.gi.envmap import reflect, refract, sphere_map_st
from rtgp_lab.gi.skies import environment_cube, environment_sphere_map
from rtgp_lab.pipeline.interpolate import Fragments, interpolate_varying
from rtgp_lab.pipeline.vertex import Vertices
from rtgp_lab.scene.model import Camera, MaterialEnvironment
from rtgp_lab.texture.sample import filter_level, uses_eight_bit
from rtgp_lab.texture.sampler import Sampler

#: The environment's sampler: bilinear on the one level (no LOD needed).
ENVIRONMENT_SAMPLER = Sampler(mag_filter="linear", min_filter="linear")
#: The sphere map's: the same, clamped to its edge.
SPHERE_SAMPLER = Sampler(mag_filter="linear", min_filter="linear", wrap_s="clamp_to_edge",
                         wrap_t="clamp_to_edge")  # fmt: skip


@dataclass(frozen=True)
class EnvironmentSamples:
    """What the shader computed per fragment (the ``environment_samples`` trace table)."""

    normal: np.ndarray  # (F, 3) unit world normal
    view: np.ndarray  # (F, 3) unit vector to the eye
    direction: np.ndarray  # (F, 3) r, the lookup direction (eye space for a sphere map)
    face: np.ndarray  # (F,) int64 cube face (gi/cubemap.FACE_NAMES), −1 for a sphere map
    st: np.ndarray  # (F, 2) face (or sphere-map) coordinates
    rgba: np.ndarray  # (F, 4) the sampled colour

    def columns(self) -> dict[str, np.ndarray]:
        cols: dict[str, np.ndarray] = {}
        for name, a in (("n", self.normal), ("v", self.view), ("dir", self.direction)):
            for k, c in enumerate("xyz"):
                cols[f"{name}_{c}"] = a[:, k]
        cols["face"] = self.face.astype(np.int8)
        cols["s"], cols["t"] = self.st[:, 0], self.st[:, 1]
        for k, c in enumerate("rgba"):
            cols[c] = self.rgba[:, k]
        return cols


def _unit(a: np.ndarray) -> np.ndarray:
    with np.errstate(invalid="ignore", divide="ignore"):
        return a / np.linalg.norm(a, axis=1, keepdims=True)


def lookup_direction(me: MaterialEnvironment, normal: np.ndarray, view: np.ndarray) -> np.ndarray:
    """(F, 3) r = reflect(−v, n) or refract(−v, n, 1/ior) (module docstring)."""
    if me.mode == "refract":
        return refract(-view, normal, 1.0 / me.ior)
    return reflect(-view, normal)


def environment_run(
    me: MaterialEnvironment,
    vertices: Vertices,
    vertex_ids: np.ndarray,
    frags: Fragments,
    run: slice,
    camera: Camera,
) -> EnvironmentSamples:
    """The environment lookups of the fragments ``frags[run]`` of one draw."""
    eye = camera.eye
    prim, weights = frags.prim_id[run], frags.p[run]
    normal = _unit(interpolate_varying(vertices.normal, vertex_ids, prim, weights))
    position = interpolate_varying(vertices.position, vertex_ids, prim, weights)
    view = _unit(np.asarray(eye, dtype=np.float64)[None, :] - position)
    if me.mode == "sphere":
        return _sphere_run(me, normal, view, camera)
    r = lookup_direction(me, normal, view)
    bad = ~np.all(np.isfinite(r), axis=1) | ~np.any(r != 0.0, axis=1)
    r[bad] = (0.0, 0.0, 1.0)
    got = sample_cube(environment_cube(me.map, me.size), ENVIRONMENT_SAMPLER, r,
                      seamless=me.seamless)  # fmt: skip
    return EnvironmentSamples(normal, view, r, got.face, got.st, got.rgba)


def _sphere_run(me: MaterialEnvironment, normal: np.ndarray, view: np.ndarray,
                camera: Camera) -> EnvironmentSamples:  # fmt: skip
    """The sphere-map lookups (module docstring)."""
    rotation = np.asarray(camera.view_from_world, dtype=np.float64)[:3, :3]
    r = reflect(-view @ rotation.T, normal @ rotation.T)
    st = sphere_map_st(r)
    st[~np.all(np.isfinite(st), axis=1)] = 0.5
    sphere = environment_sphere_map(me.map, 2 * me.size, camera.view_from_world)
    eight = uses_eight_bit(sphere, SPHERE_SAMPLER)
    values, _ = filter_level(sphere, 0, st, True, SPHERE_SAMPLER, eight)
    rgba = values / 255.0 if eight else values
    return EnvironmentSamples(normal, view, r, np.full(len(r), -1), st, rgba)


def mix_environment(me: MaterialEnvironment, color: np.ndarray, env: np.ndarray) -> np.ndarray:
    """(F, 4) rgb = (1 − mix)·rgb + mix·env.rgb, alpha of ``color``."""
    out = np.array(color, dtype=np.float64)
    out[:, :3] = (1.0 - me.mix) * out[:, :3] + me.mix * env[:, :3]
    return out
