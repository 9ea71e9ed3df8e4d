"""Shadow maps in OpenGL (llvmpipe): the reference's twin of ``pipeline/shadow.py``.

The depth pass draws the light's depth scene (``shadow.depth_scene``: the same camera and
meshes) into a DEPTH_COMPONENT24 texture with glPolygonOffset(factor, units); the lit pass
samples it through a ``sampler2DShadow`` (GL_TEXTURE_COMPARE_MODE = COMPARE_REF_TO_TEXTURE,
GL_LEQUAL, CLAMP_TO_EDGE) with GL_NEAREST (``nearest``) or GL_LINEAR (``hardware``: the
2×2 comparisons weighted bilinearly), at the normal-offset point with the constant bias
subtracted. One shadowed light per frame; the k×k and Poisson filters have no GL twin
here.
"""

from __future__ import annotations

import ctypes
from collections.abc import Callable
from typing import Any

import moderngl
import numpy as np

from rtgp_lab.pipeline.shadow import depth_scene, shadowed
from rtgp_lab.reference import _glraw as glr
from rtgp_lab.scene.model import Scene

#: The texture unit of the shadow map (the material texture is on unit 0).
SHADOW_UNIT = 1
#: The filters with a GL twin: GL_NEAREST and GL_LINEAR.
GL_FILTERS = {"nearest": moderngl.NEAREST, "hardware": moderngl.LINEAR}

#: Goes before BRDF_GLSL: ``s_map`` is the lookup at the fragment (``shadow_visibility``,
#: called by main() in uniform control flow), SHADOW_OF(i) its value for the shadowed light.
SHADOW_GLSL = """
uniform int shadow_light;          // the shadowed light (-1: none)
uniform sampler2DShadow shadow_map;
uniform mat4 shadow_view;          // the light's view_from_world
uniform mat4 shadow_proj;          // its clip_from_view
uniform mat4 shadow_clip;          // clip_from_world = shadow_proj · shadow_view
uniform float shadow_size;
uniform float shadow_bias;
uniform float shadow_normal_offset;
float s_map = 1.0;
#define SHADOW_OF(i) ((i) == shadow_light ? s_map : 1.0)

float shadow_visibility(vec3 X, vec3 N) {
    float depth = max(-(shadow_view * vec4(X, 1.0)).z, 0.0);
    float texel = (shadow_proj[3][3] == 1.0 ? 2.0 : 2.0 * depth) / shadow_proj[0][0]
                  / shadow_size;
    vec4 c = shadow_clip * vec4(X + N * (shadow_normal_offset * texel), 1.0);
    vec3 w = 0.5 * (c.xyz / c.w) + 0.5;
    return texture(shadow_map, vec3(w.xy, clamp(w.z - shadow_bias, 0.0, 1.0)));
}
"""


def check_shadows(scene: Scene) -> None:
    """ValueError unless the reference draws the scene's shadows: at most one shadowed
    light, filtered nearest or hardware."""
    lights = shadowed(scene.lights)
    if len(lights) > 1:
        raise ValueError(f"render_gl: one shadow-mapped light per frame, the scene has "
                         f"{len(lights)} (lights {lights})")  # fmt: skip
    for i in lights:
        shadow = scene.lights[i].shadow
        assert shadow is not None
        if shadow.filter not in GL_FILTERS:
            raise ValueError(f"render_gl: light[{i}].shadow.filter {shadow.filter!r} has no "
                             f"GL twin (it has {', '.join(GL_FILTERS)})")  # fmt: skip


def depth_pass(
    ctx: moderngl.Context,
    gl: glr.GLRaw,
    scene: Scene,
    set_state: Callable[[Any], None],
    draw: Callable[[Scene, Any, int], None],
) -> tuple[dict[str, np.ndarray | np.generic], list[Any]]:
    """Draw the shadowed light's depth pass (if any) into its depth texture, bound on
    SHADOW_UNIT: the lit pass's uniforms of SHADOW_GLSL and the GL objects to release.

    Args:
        set_state: the reference's draw state setter (cull, depth, stencil, blend).
        draw: the reference's draw call of one mesh (scene, mesh, primitive base).
    """
    check_shadows(scene)
    off: dict[str, np.ndarray | np.generic] = {
        "shadow_light": np.int32(-1),
        "shadow_map": np.int32(SHADOW_UNIT),
    }
    lights = shadowed(scene.lights)
    if not lights:
        return off, []
    i = lights[0]
    shadow = scene.lights[i].shadow
    assert shadow is not None
    pass_scene = depth_scene(scene, i)
    size = int(shadow.size)
    texture = ctx.depth_texture((size, size))
    fbo = ctx.framebuffer(depth_attachment=texture)
    gl.glBindFramebuffer(glr.FRAMEBUFFER, fbo.glo)
    none = np.zeros(1, dtype=np.uint32)  # GL_NONE: no colour attachment
    gl.glDrawBuffers(1, none.ctypes.data)
    gl.glViewport(0, 0, size, size)
    gl.glDepthRange(0.0, 1.0)
    gl.glDepthMask(1)
    gl.glClearBufferfv(glr.DEPTH, 0, (ctypes.c_float * 1)(1.0))
    gl.glEnable(glr.POLYGON_OFFSET_FILL)
    gl.glPolygonOffset(float(shadow.slope_bias[0]), float(shadow.slope_bias[1]))
    base = 0
    for d, mesh in enumerate(pass_scene.meshes):
        set_state(pass_scene.draw_state(d))
        draw(pass_scene, mesh, base)
        base += len(mesh.indices)
    gl.glDisable(glr.POLYGON_OFFSET_FILL)
    gl.check("shadow map depth pass")
    texture.compare_func = "<="
    texture.filter = (GL_FILTERS[shadow.filter], GL_FILTERS[shadow.filter])
    texture.repeat_x = texture.repeat_y = False
    texture.use(location=SHADOW_UNIT)
    cam = pass_scene.camera
    return {
        "shadow_light": np.int32(i),
        "shadow_map": np.int32(SHADOW_UNIT),
        "shadow_view": np.asarray(cam.view_from_world, np.float64).T.astype(np.float32),
        "shadow_proj": np.asarray(cam.clip_from_view, np.float64).T.astype(np.float32),
        "shadow_clip": (cam.clip_from_view @ cam.view_from_world).T.astype(np.float32),
        "shadow_size": np.float32(size),
        "shadow_bias": np.float32(shadow.bias),
        "shadow_normal_offset": np.float32(shadow.normal_offset),
    }, [fbo, texture]
