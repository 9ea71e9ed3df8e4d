"""Environment mapping in the shading stage: a cube map reflected or refracted per fragment
(the recording driver, like ``procedural.py``).

    n     normalize(Σ_i p_i n_i)        the interpolated world normal, renormalized
    v     normalize(eye − Σ_i p_i x_i)  towards the eye from the world position
    r     reflect(−v, n)  or  refract(−v, n, 1/ior)      (``gi/envmap.py``)
    e     texture(cube, r)               LINEAR, one level, seamless as the material says
                                          (``gi/cubemap.py``: face, (s, t), the taps)
    rgb   (1 − mix)·rgb + mix·e.rgb      the shaded colour's alpha kept

A fragment whose r is not a usable direction (a zero normal) looks along +z.

Shapes: F fragments of the draw (a contiguous run of the frame's fragments).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rtgp_lab.gi.cubemap import sample_cube
from rtgp_lab.gi.envmap import reflect, refract
from rtgp_lab.gi.skies import environment_cube
from rtgp_lab.pipeline.interpolate import Fragments, interpolate_varying
from rtgp_lab.pipeline.vertex import Vertices
from rtgp_lab.scene.model import MaterialEnvironment
from rtgp_lab.texture.sampler import Sampler

#: The environment's sampler: bilinear on the one level (no LOD needed).
ENVIRONMENT_SAMPLER = Sampler(mag_filter="linear", min_filter="linear")


@dataclass(frozen=True)
class EnvironmentSamples:
    """What the shader computed per fragment (the ``environment_samples`` trace table)."""

    normal: np.ndarray  # (F, 3) unit world normal
    view: np.ndarray  # (F, 3) unit vector to the eye
    direction: np.ndarray  # (F, 3) r, the cube map's lookup direction
    face: np.ndarray  # (F,) int64 cube face (gi/cubemap.FACE_NAMES)
    st: np.ndarray  # (F, 2) face coordinates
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
    if me.mode == "reflect":
        return reflect(-view, normal)
    return refract(-view, normal, 1.0 / me.ior)


def environment_run(
    me: MaterialEnvironment,
    vertices: Vertices,
    vertex_ids: np.ndarray,
    frags: Fragments,
    run: slice,
    eye: np.ndarray,
) -> EnvironmentSamples:
    """The environment lookups of the fragments ``frags[run]`` of one draw."""
    prim, weights = frags.prim_id[run], frags.p[run]
    normal = _unit(interpolate_varying(vertices.normal, vertex_ids, prim, weights))
    position = interpolate_varying(vertices.position, vertex_ids, prim, weights)
    view = _unit(np.asarray(eye, dtype=np.float64)[None, :] - position)
    r = lookup_direction(me, normal, view)
    bad = ~np.all(np.isfinite(r), axis=1) | ~np.any(r != 0.0, axis=1)
    r[bad] = (0.0, 0.0, 1.0)
    got = sample_cube(environment_cube(me.map, me.size), ENVIRONMENT_SAMPLER, r,
                      seamless=me.seamless)  # fmt: skip
    return EnvironmentSamples(normal, view, r, got.face, got.st, got.rgba)


def mix_environment(me: MaterialEnvironment, color: np.ndarray, env: np.ndarray) -> np.ndarray:
    """(F, 4) rgb = (1 − mix)·rgb + mix·env.rgb, alpha of ``color``."""
    out = np.array(color, dtype=np.float64)
    out[:, :3] = (1.0 - me.mix) * out[:, :3] + me.mix * env[:, :3]
    return out
