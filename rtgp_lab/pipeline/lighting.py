"""BRDF shading in the shading stage: every fragment of a draw under every light sample, by
a BRDF of ``rtgp_lab.shading`` in the fragment's tangent frame, each term recorded (the
recording driver's batches, like ``procedural.py``).

    n        the interpolated normal, renormalized;  v = normalize(eye − X)
    frame    t = normalize(ŷ − (ŷ·n)n) (x̂ where n ∥ ŷ), b = n × t: l, v → (l·t, l·b, l·n)
    terms    (diffuse, D, F, G, specular) of ``shading/brdf.py`` at (l, v), ρ = the base colour
    light    l_k and a_k of ``shading/lights.py``; shadow s: the light's shadow-map
             visibility (pipeline/shadow.py; 1 without a map)
    sky      a hemisphere light's row: l = its up axis, a = ½(1 + n·up), contribution ρ·H(n)
    colour   e + k_a·ρ + Σ_hemisphere ρ·H(n) + Σ_lights Σ_k π·I·a_k·s·f(l_k, v)·max(n·l_k, 0)

e the material's emission, k_a its ambient, H a hemisphere light's ambient colour. The
material's parameters map onto ``brdf()`` in ``shading/material.py``.

Shapes: F fragments of the draw; one record row per (light sample, fragment).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numba import njit

from rtgp_lab.scene.model import BRDF_SHADINGS, Light, Material, Scene
from rtgp_lab.shading.lights import hemisphere_weight, incident, radiance, unit
from rtgp_lab.shading.material import material_brdf

#: Vector and term columns of the ``lighting`` trace table, in order.
LIGHTING_VECTORS = ("n", "l", "v", "h")
LIGHTING_DOTS = ("n_dot_l", "n_dot_v", "n_dot_h", "v_dot_h")


def uses_brdf(scene: Scene, mode: str) -> bool:
    """Whether a draw of shading ``mode`` is shaded here: a BRDF shading, or lambert and
    blinn_phong in a scene with a light only this path has (``Light.legacy``)."""
    if mode in BRDF_SHADINGS:
        return True
    return mode in ("lambert", "blinn_phong") and not all(x.legacy for x in scene.lights)


def light_samples(lights: Sequence[Light]) -> int:
    """BRDF evaluations per fragment: the samples of every light but the hemispheres."""
    return sum(x.samples if x.kind == "area" else 1 for x in lights if x.kind != "hemisphere")


def vertex_lit_problem(scene: Scene, modes: Sequence[str]) -> str | None:
    """Why the frame cannot be drawn: a gouraud or flat draw (lit per vertex, by
    ``pipeline/shade.py``'s directional and point lights) under a light only BRDF shading
    has; None if it can."""
    odd = [i for i, x in enumerate(scene.lights) if not x.legacy]
    for mesh, mode in zip(scene.meshes, modes, strict=True):
        if mode in ("gouraud", "flat") and odd:
            return (f"mesh {mesh.name!r}: {mode} shading lights with directional and "
                    f"unattenuated point lights only, light[{odd[0]}] is a "
                    f"{scene.lights[odd[0]].kind} light (give the mesh a per-fragment "
                    "shading: lambert, blinn_phong or a BRDF)")  # fmt: skip
    return None


@dataclass(frozen=True)
class LightingSamples:
    """What the shader computed per (light sample, fragment): the ``lighting`` table."""

    light: np.ndarray  # (R,) light index
    sample: np.ndarray  # (R,) sample index of the light
    vectors: dict[str, np.ndarray]  # LIGHTING_VECTORS → (R, 3) world space
    dots: dict[str, np.ndarray]  # LIGHTING_DOTS → (R,)
    terms: dict[str, np.ndarray]  # diffuse, D, F, G, specular → (R, 3)
    attenuation: np.ndarray  # (R,)
    shadow: np.ndarray  # (R,)
    contribution: np.ndarray  # (R, 3)

    def columns(self) -> dict[str, np.ndarray]:
        cols: dict[str, np.ndarray] = {"light": self.light, "sample": self.sample}
        for name, a in self.vectors.items():
            for k, c in enumerate("xyz"):
                cols[f"{name}_{c}"] = a[:, k]
        cols.update(self.dots)
        for name, a in self.terms.items():
            if name in ("D", "G"):
                cols[name] = a[:, 0]
            else:
                for k, c in enumerate("rgb"):
                    cols[f"{name}_{c}"] = a[:, k]
        cols["attenuation"] = self.attenuation
        cols["shadow"] = self.shadow
        for k, c in enumerate("rgb"):
            cols[f"contribution_{c}"] = self.contribution[:, k]
        return cols


@njit(cache=True)
def _in_frame(w, t, b, n, out):  # pragma: no cover - numba
    """out[i] = (w·t, w·b, w·n) per row, summed as numpy's np.sum(w * t, 1) does (from 0.0,
    left to right: the same bits, a −0.0 product sum included)."""
    for i in range(w.shape[0]):
        out[i, 0] = 0.0 + w[i, 0] * t[i, 0] + w[i, 1] * t[i, 1] + w[i, 2] * t[i, 2]
        out[i, 1] = 0.0 + w[i, 0] * b[i, 0] + w[i, 1] * b[i, 1] + w[i, 2] * b[i, 2]
        out[i, 2] = 0.0 + w[i, 0] * n[i, 0] + w[i, 1] * n[i, 1] + w[i, 2] * n[i, 2]


def tangent_frame(n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(t, b) of the module docstring at unit normals n (F, 3)."""
    y = np.array([0.0, 1.0, 0.0])
    x = np.array([1.0, 0.0, 0.0])
    a = np.where((np.abs(n[:, 1]) > 0.999)[:, None], x, y)
    t = unit(a - np.sum(a * n, axis=1, keepdims=True) * n)
    return t, np.cross(n, t)


def _hemisphere_row(
    i: int, light: Light, n: np.ndarray, v: np.ndarray, rho: np.ndarray, ambient: np.ndarray
) -> LightingSamples:
    """A hemisphere light's lighting rows: l = the sky's up axis, f = ρ/π (its diffuse
    part; D, F, G and the specular part 0), a = ½(1 + n·up) the sky's weight and the
    contribution ρ·H(n) the light adds."""
    up = np.broadcast_to(unit(np.asarray(light.vector, dtype=np.float64)), n.shape)
    h = unit(up + v)
    n_dot_l = np.sum(n * up, axis=1)
    zero = np.zeros((len(n), 3))
    return LightingSamples(
        light=np.full(len(n), i, np.int32),
        sample=np.zeros(len(n), np.int32),
        vectors={"n": n, "l": up, "v": v, "h": h},
        dots={"n_dot_l": n_dot_l, "n_dot_v": np.sum(n * v, 1), "n_dot_h": np.sum(n * h, 1),
              "v_dot_h": np.sum(v * h, 1)},
        terms={"diffuse": rho / math.pi, "D": zero, "F": zero, "G": zero, "specular": zero},
        attenuation=0.5 * (1.0 + n_dot_l),
        shadow=np.ones(len(n)),
        contribution=ambient,
    )  # fmt: skip


def shade_brdf(
    material: Material,
    shading: str,
    color: np.ndarray,
    normal: np.ndarray,
    position: np.ndarray,
    lights: Sequence[Light],
    eye: np.ndarray,
    record: bool = True,
    shadow: Callable[[int, np.ndarray, np.ndarray], np.ndarray] | None = None,
) -> tuple[np.ndarray, list[tuple[int, LightingSamples]], int]:
    """The colour of the module docstring, (F, 4) unclamped (alpha the base's), with
    ``record`` one record per light sample (as ``(light index, LightingSamples)``), and the
    number of BRDF evaluations (fragments × light samples).

    Args:
        color: (F, 4) the base colour (vertex colour · texel), ρ = its RGB.
        normal, position: (F, 3) interpolated world normal and position.
        shadow: s of light i at (position, n) (``shadow.ShadowLookups.factor``); None: 1.
    """
    b = material_brdf(material, shading)
    n = unit(np.asarray(normal, dtype=np.float64))
    x = np.asarray(position, dtype=np.float64)
    rho = np.ascontiguousarray(color[:, :3], dtype=np.float64)
    v = unit(np.asarray(eye, dtype=np.float64) - x)
    t, bt = tangent_frame(n)

    def local(w: np.ndarray) -> np.ndarray:
        out = np.empty_like(n)
        _in_frame(np.ascontiguousarray(w), t, bt, n, out)
        return out

    v_local = local(v)
    out = np.zeros((len(n), 4))
    out[:, :3] = np.asarray(material.emission) + material.ambient * rho
    out[:, 3] = color[:, 3]
    records: list[tuple[int, LightingSamples]] = []
    evaluations = 0
    for i, light in enumerate(lights):
        if light.kind == "hemisphere":
            ambient = rho * hemisphere_weight(light, n)
            out[:, :3] += ambient
            if record:
                records.append((i, _hemisphere_row(i, light, n, v, rho, ambient)))
            continue
        intensity = radiance(light)
        s = np.ones(len(n)) if shadow is None else shadow(i, x, n)
        for k, (l, a) in enumerate(incident(light, x)):
            terms = b.terms(local(l), v_local, rho)
            n_dot_l = np.sum(n * l, axis=1)
            f = terms["diffuse"] + terms["specular"]
            contribution = (math.pi * intensity * (a * s * np.maximum(n_dot_l, 0.0))[:, None]) * f
            out[:, :3] += contribution
            evaluations += len(n)
            if not record:
                continue
            h = unit(l + v)
            records.append((i, LightingSamples(
                light=np.full(len(n), i, np.int32),
                sample=np.full(len(n), k, np.int32),
                vectors={"n": n, "l": l, "v": v, "h": h},
                dots={"n_dot_l": n_dot_l, "n_dot_v": np.sum(n * v, 1),
                      "n_dot_h": np.sum(n * h, 1), "v_dot_h": np.sum(v * h, 1)},
                terms=terms,
                attenuation=a,
                shadow=s,
                contribution=contribution,
            )))  # fmt: skip
    return out, records, evaluations
