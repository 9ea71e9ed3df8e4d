"""Multi-pass frames in OpenGL (llvmpipe): the reference's twin of ``pipeline/passes.py``.

Each color or depth pass is the reference's frame of the pass's scene (``passes.pass_scene``,
the attachments of the passes before it as OpenGL drew them); its colour and depth, read
back, become the textures of the passes after it as the pipeline makes them
(``passes.attachment_texture``: the same texels, the box-filtered chain), so the frame
samples OpenGL's attachment through OpenGL's sampler. A gbuffer pass is drawn as a color
pass (the deferred image is the forward one bit for bit, pipeline/deferred.py), so its
colour and depth are OpenGL's; the reference has no G-buffer, so a scene sampling a
gbuffer pass's albedo, normal, position or material, or an ssao post pass, is refused. A
post pass is one full-screen
triangle whose fragment shader below reads its input's colour (an RGBA8 texture) and depth
(R32F) by texelFetch at gl_FragCoord and runs ``post.py``'s effect in float32, into an
RGBA8 framebuffer.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import replace
from typing import Any

import moderngl
import numpy as np

from rtgp_lab.pipeline.passes import GBUFFER_IMAGES, Attachments, walk_passes
from rtgp_lab.reference.context import gl_context, make_current
from rtgp_lab.reference.gl_fxaa import FULLSCREEN_TRIANGLE_VS, fullscreen_pass
from rtgp_lab.scene.model import RenderPass, Scene
from rtgp_lab.scene.texture_table import pass_reference

_FS = """
#version 450 core
uniform sampler2D color_tex;
uniform sampler2D depth_tex;
uniform mat4 view_from_clip;
uniform vec3 fog_color;
uniform float density;
out vec4 f_color;

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    vec4 c = texelFetch(color_tex, p, 0);
    float z = texelFetch(depth_tex, p, 0).r;
    vec4 v = view_from_clip * vec4(0.0, 0.0, 2.0 * z - 1.0, 1.0);
    float f = exp(-density * max(-v.z / v.w, 0.0));
    f_color = vec4(f * c.rgb + (1.0 - f) * fog_color, c.a);
}
"""


@functools.lru_cache(maxsize=1)
def _program() -> moderngl.Program:
    return gl_context().program(vertex_shader=FULLSCREEN_TRIANGLE_VS, fragment_shader=_FS)


def post_gl(p: RenderPass, source: Attachments) -> np.ndarray:
    """Post pass ``p`` over ``source``'s attachments by llvmpipe: (H, W, 4) uint8, row 0 at
    the top."""
    assert source.color is not None
    ctx = gl_context()
    make_current(ctx)
    program = _program()
    h, w = source.color.shape[:2]
    color = ctx.texture((w, h), 4, np.ascontiguousarray(source.color[::-1]).tobytes())
    depth = ctx.texture((w, h), 1, np.ascontiguousarray(source.depth[::-1], np.float32).tobytes(),
                        dtype="f4")  # fmt: skip
    try:
        m = np.linalg.inv(source.camera.clip_from_view).T.astype(np.float32)
        program["view_from_clip"].write(m.tobytes())  # type: ignore[union-attr]
        values = {"color_tex": 0, "depth_tex": 1, "fog_color": tuple(map(float, p.fog_color)),
                  "density": float(p.density)}  # fmt: skip
        for name, value in values.items():
            program[name].value = value  # type: ignore[union-attr]
        return fullscreen_pass(program, [color, depth], w, h)
    finally:
        color.release()
        depth.release()


def render_passes_gl(scene: Scene, width: int, height: int, render: Callable[..., Any],
                     **options: Any) -> Any:  # fmt: skip
    """The reference's frame of a scene that declares passes (``passes.walk_passes``), by
    ``render(scene, width, height, **options)`` (``render_gl`` of a scene without passes;
    ``options`` go to the frame's draws only): module docstring."""

    for mesh in scene.meshes:
        ref = pass_reference(mesh.material.texture)
        if ref is not None and ref[1] in GBUFFER_IMAGES:
            raise ValueError(f"render_gl: mesh {mesh.name!r} samples {'.'.join(ref)}; the GL "
                             "reference draws a gbuffer pass's color and depth only")  # fmt: skip

    for p in scene.passes:
        if p.kind == "post" and p.effect == "ssao":
            raise ValueError(f"render_gl: post pass {p.name!r} is ssao; the GL reference has "
                             "no G-buffer to run it on")  # fmt: skip

    def draw(s: Scene, w: int, h: int, p: RenderPass | None):
        g = render(s, w, h) if p is not None else render(s, w, h, **options)
        return g.color, g.depth, g, None

    main, color, _ = walk_passes(scene, width, height, draw,
                                 lambda p, a, _: (post_gl(p, a), None))  # fmt: skip
    return replace(main, color=color)
