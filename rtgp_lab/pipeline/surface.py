"""Normal, bump and parallax maps in the shading stage: the normal a draw's fragments are lit with,
perturbed by its material's map (``scene.model.MaterialSurface``) in the tangent frame of
its uvs, by the equations of ``texture/mapping.py``:

    tangents  per vertex T, w of ``tangent_frames`` (model space), T_world = W₃·T
    frame     N = normalize(Σ p_i N_i), T' = normalize(T − (N·T) N) at T = Σ p_i T_i,
              w = sign(Σ p_i w_i), B' = w·(N × T')
    normal    n' = normalize(TBN · (2·rgb − 1)),          rgb = map(uv)
    bump      n' = normalize(N − s·(∂h/∂i·T' + ∂h/∂j·B')),
              ∂h/∂i = ½·(h(uv + (1/W, 0)) − h(uv − (1/W, 0))),  ∂h/∂j likewise with 1/H,
              h = map(·).r, W × H the map's level 0
    parallax  uv' = uv + (scale·h + bias)·V_ts.xy / V_ts.z,  h = map(uv).a,
              V_ts = TBNᵀ·normalize(eye − X);  n' = normalize(TBN · (2·map(uv').rgb − 1)),
              and the material texture read at uv' too (``texturing.texture_run``'s shift)

Every lookup is the texture stage's (``texture/sample.py``) at the fragment's uv or that
uv offset by a constant, with the derivatives of the uv (GL's implicit derivatives of
``uv + c`` are those of ``uv``). The lit colour then takes n' where it took N (pipeline
/lighting.py, pipeline/shade.py), forward and in the G-buffer alike; the
``surface_samples`` table records each fragment's frame, texels and n'.

Shapes: F fragments of the draw (a contiguous run of the frame's fragments).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rtgp_lab.pipeline.interpolate import Fragments, interpolate_varying
from rtgp_lab.pipeline.setup import Setup
from rtgp_lab.pipeline.texturing import quad_uv
from rtgp_lab.scene.meshes import vertex_normals
from rtgp_lab.scene.model import Mesh
from rtgp_lab.shading.lights import unit
from rtgp_lab.texture.mapping import (
    bump_normals,
    normal_mapped,
    orthonormal_tangents,
    parallax_uv,
    tangent_frames,
    to_tangent_space,
)
from rtgp_lab.texture.sample import sample

#: ``kind`` codes of the surface_samples table and the GL twin (0: no map).
SURFACE_CODES = {"normal": 1, "bump": 2, "parallax": 3}


def model_tangents(mesh: Mesh) -> np.ndarray:
    """The mesh's per-vertex tangents (n, 4), model space (``tangent_frames`` of its
    positions, normals (or vertex normals) and uvs)."""
    positions = np.asarray(mesh.positions, dtype=np.float64)[:, :3]
    normals = mesh.normals if mesh.normals is not None else vertex_normals(positions, mesh.indices)
    uvs = np.zeros((len(positions), 2)) if mesh.uvs is None else mesh.uvs
    return tangent_frames(positions, normals, uvs, mesh.indices)


def world_tangents(mesh: Mesh) -> np.ndarray:
    """(n, 4) the tangents in world space: T_world = W₃·T (a direction in the surface,
    carried by the model matrix itself), w unchanged."""
    t = model_tangents(mesh)
    w3 = np.asarray(mesh.world_from_model, dtype=np.float64)[:3, :3]
    return np.concatenate([t[:, :3] @ w3.T, t[:, 3:]], axis=1)


@dataclass(frozen=True)
class SurfaceSamples:
    """What the map did per fragment (the ``surface_samples`` table)."""

    kind: int
    uv: np.ndarray  # (F, 2)
    normal: np.ndarray  # (F, 3) N, the interpolated normal renormalized
    tangent: np.ndarray  # (F, 4) T', w
    texel: np.ndarray  # (F, 4) the map at uv
    heights: np.ndarray  # (F, 4) bump: h at uv + (1/W, 0), − (1/W, 0), + (0, 1/H), − (0, 1/H)
    slopes: np.ndarray  # (F, 2) bump: ∂h/∂i, ∂h/∂j
    view: np.ndarray  # (F, 3) parallax: V_ts
    shift: np.ndarray  # (F, 2) parallax: uv' − uv
    shifted: np.ndarray  # (F, 4) parallax: the map at uv'
    perturbed: np.ndarray  # (F, 3) n'

    def columns(self) -> dict[str, np.ndarray]:
        n = len(self.uv)
        cols: dict[str, np.ndarray] = {"kind": np.full(n, self.kind, np.int8)}
        cols["u"], cols["v"] = self.uv[:, 0], self.uv[:, 1]
        for name, a in (("n0", self.normal), ("t", self.tangent), ("n", self.perturbed)):
            for k, c in enumerate("xyz"):
                cols[f"{name}_{c}"] = a[:, k]
        cols["w"] = self.tangent[:, 3]
        for k, c in enumerate("rgba"):
            cols[f"map_{c}"] = self.texel[:, k]
        for k, name in enumerate(("h_i1", "h_i0", "h_j1", "h_j0")):
            cols[name] = self.heights[:, k]
        cols["dh_di"], cols["dh_dj"] = self.slopes[:, 0], self.slopes[:, 1]
        for k, c in enumerate("xyz"):
            cols[f"view_ts_{c}"] = self.view[:, k]
        cols["shift_u"], cols["shift_v"] = self.shift[:, 0], self.shift[:, 1]
        for k, c in enumerate("rgba"):
            cols[f"shifted_{c}"] = self.shifted[:, k]
        return cols


def surface_run(
    mesh: Mesh,
    normal: np.ndarray,
    vertices,  # vertex.Vertices
    vertex_ids: np.ndarray,
    st: Setup,
    frags: Fragments,
    run: slice,
    perspective: bool,
    position: np.ndarray,
    eye: np.ndarray,
) -> tuple[np.ndarray, SurfaceSamples, np.ndarray, np.ndarray | None]:
    """The perturbed normals n' (F, 3) of the fragments ``frags[run]`` of ``mesh``'s draw,
    the record, the helpers (F,) of their quads and a parallax map's uv shift (F, 2)
    (None for the other kinds).

    Args:
        mesh: the draw's mesh; its material has a ``surface``.
        normal: (F, 3) the interpolated world normal.
        vertices: the frame's vertex stage output (uvs, local vertex ids).
        vertex_ids: (M, 3) corner vertex ids of every primitive.
        st, frags, run, perspective: as ``texturing.texture_run`` takes them.
        position: (F, 3) the interpolated world position X; eye: (3,) the eye.
    """
    surface = mesh.material.surface
    assert surface is not None
    prim = frags.prim_id[run]
    corners = vertices.local_id[vertex_ids[prim]]
    t_frag = interpolate_varying(world_tangents(mesh), corners, np.arange(len(prim)),
                                 frags.p[run])  # fmt: skip
    tangents = orthonormal_tangents(normal, t_frag)
    uv, derivs, helpers = quad_uv(vertices.uv, vertex_ids, st, frags, run, perspective)
    texture, sampler = surface.map.texture, surface.map.sampler
    texel = sample(texture, sampler, uv, derivs).rgba
    heights, slopes = np.zeros((len(uv), 4)), np.zeros((len(uv), 2))
    view, shift, shifted = np.zeros((len(uv), 3)), None, np.zeros((len(uv), 4))
    if surface.kind == "normal":
        perturbed = normal_mapped(normal, tangents, texel[:, :3])
    elif surface.kind == "parallax":
        view = to_tangent_space(unit(np.asarray(eye, dtype=np.float64) - position), normal,
                                tangents)  # fmt: skip
        shift = parallax_uv(uv, texel[:, 3], view, surface.scale, surface.bias) - uv
        shifted = sample(texture, sampler, uv + shift, derivs).rgba
        perturbed = normal_mapped(normal, tangents, shifted[:, :3])
    else:
        steps = ((1.0 / texture.width, 0.0), (-1.0 / texture.width, 0.0),
                 (0.0, 1.0 / texture.height), (0.0, -1.0 / texture.height))  # fmt: skip
        for k, step in enumerate(steps):
            heights[:, k] = sample(texture, sampler, uv + np.asarray(step), derivs).rgba[:, 0]
        slopes[:, 0] = 0.5 * (heights[:, 0] - heights[:, 1])
        slopes[:, 1] = 0.5 * (heights[:, 2] - heights[:, 3])
        perturbed = bump_normals(normal, tangents, slopes[:, 0], slopes[:, 1], surface.strength)
    n0 = normal / np.linalg.norm(normal, axis=1, keepdims=True)
    record = SurfaceSamples(SURFACE_CODES[surface.kind], uv, n0, tangents, texel, heights,
                            slopes, view, np.zeros((len(uv), 2)) if shift is None else shift,
                            shifted, perturbed)  # fmt: skip
    return perturbed, record, helpers, shift
