"""Normal, bump and parallax maps in GLSL: the reference's twin of ``pipeline/surface.py``, in
float32 by llvmpipe.

The vertex shader carries the tangent (``surface.world_tangents``' T_world = W₃·T, w) as
``v_tangent``; the fragment shader reads the map (texture unit 1) in uniform control flow
with ``texture()`` at v_uv and, for bump maps, at v_uv ± one texel along u and v, then
``surface_normal`` builds the frame and perturbs N as pipeline/surface.py's docstring says;
a parallax map's shift ``surface_shift`` moves the map's and the material texture's lookups
to uv' with ``textureGrad`` and the derivatives of v_uv.
"""

from __future__ import annotations

import numpy as np

from rtgp_lab.pipeline.surface import SURFACE_CODES
from rtgp_lab.scene.model import Mesh

#: The texture unit of the map (the material texture has unit 0).
SURFACE_UNIT = 1

SURFACE_GLSL = """
uniform int surface_kind;       // 0 none, 1 normal map, 2 bump map, 3 parallax map
uniform float surface_strength; // s of the bump map
uniform vec2 surface_parallax;  // scale, bias of the parallax map
uniform vec2 surface_step;      // one texel of level 0: (1/W, 1/H)
uniform sampler2D surface_map;

mat3 surface_frame(vec3 N, vec4 t) {
    vec3 T = normalize(t.xyz - dot(N, t.xyz) * N);
    return mat3(T, (t.w < 0.0 ? -1.0 : 1.0) * cross(N, T), N);
}

vec2 surface_shift(mat3 tbn, vec3 V, float h) {  // parallax: uv' − uv
    vec3 v = vec3(dot(V, tbn[0]), dot(V, tbn[1]), dot(V, tbn[2]));
    float z = abs(v.z) > 1e-6 ? v.z : 1e-6;
    return (surface_parallax.x * h + surface_parallax.y) * v.xy / z;
}

vec3 surface_normal(vec3 N, vec4 t, vec4 texel, float dhdi, float dhdj) {
    mat3 tbn = surface_frame(N, t);
    vec3 T = tbn[0], B = tbn[1];
    if (surface_kind != 2) {
        return normalize(mat3(T, B, N) * (2.0 * texel.rgb - 1.0));
    }
    return normalize(N - surface_strength * (dhdi * T + dhdj * B));
}
"""


def surface_uniforms(mesh: Mesh) -> dict[str, np.ndarray | np.generic]:
    """The uniforms of ``SURFACE_GLSL`` for the mesh's material (surface_kind 0: no map)."""
    ms = mesh.material.surface
    if ms is None:
        return {"surface_kind": np.int32(0), "surface_map": np.int32(SURFACE_UNIT)}
    t = ms.map.texture
    return {
        "surface_kind": np.int32(SURFACE_CODES[ms.kind]),
        "surface_strength": np.float32(ms.strength),
        "surface_step": np.array([1.0 / t.width, 1.0 / t.height], dtype=np.float32),
        "surface_parallax": np.array([ms.scale, ms.bias], dtype=np.float32),
        "surface_map": np.int32(SURFACE_UNIT),
    }
