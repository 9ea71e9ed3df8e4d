"""FXAA 3.11 as a GLSL pass on llvmpipe: the reference of ``antialias/fxaa.py``.

The image is uploaded as an RGBA32F texture of unorm8 steps (c8, row 0 of the texture =
the image's bottom row); one full-screen triangle runs the fragment shader below into an
RGBA8 framebuffer of the same size (it writes c / 255), read back and flipped to row 0 =
top. The shader is the equations of ``antialias/fxaa.py`` in GLSL (float32): texels by
texelFetch with the index clamped to the image, bilinear reads blended in the shader from
them (the same weights; llvmpipe's sampler would round its own).
"""

from __future__ import annotations

import functools

import moderngl
import numpy as np

from rtgp_lab.antialias.fxaa import PRESETS, QUALITY, FxaaSettings
from rtgp_lab.reference.context import gl_context, make_current

#: A vertex shader drawing one triangle over the viewport from gl_VertexID (3 vertices).
FULLSCREEN_TRIANGLE_VS = """
#version 450 core
void main() {
    vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
    gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
}
"""

_FS = """
#version 450 core
uniform sampler2D tex;
uniform float steps[16];
uniform int n_steps;
uniform float subpix;
uniform float threshold;
uniform float threshold_min;
out vec4 f_color;

ivec2 size;
vec4 texel4(int i, int j) { return texelFetch(tex, clamp(ivec2(i, j), ivec2(0), size - 1), 0); }
float texel(int i, int j) { return texel4(i, j).g; }
vec4 bilinear(float x, float y) {
    float u = x - 0.5, v = y - 0.5;
    int i0 = int(floor(u)), j0 = int(floor(v));
    float a = u - float(i0), b = v - float(j0);
    return (1.0 - b) * ((1.0 - a) * texel4(i0, j0) + a * texel4(i0 + 1, j0))
         + b * ((1.0 - a) * texel4(i0, j0 + 1) + a * texel4(i0 + 1, j0 + 1));
}

void main() {
    size = textureSize(tex, 0);
    int i = int(gl_FragCoord.x), j = int(gl_FragCoord.y);
    vec4 centre = texelFetch(tex, ivec2(i, j), 0);
    float m = centre.g;
    float s_ = texel(i, j + 1), e_ = texel(i + 1, j), n_ = texel(i, j - 1), w_ = texel(i - 1, j);
    float hi = max(max(max(s_, m), e_), max(n_, w_));
    float lo = min(min(min(s_, m), e_), min(n_, w_));
    float rng = hi - lo;
    if (rng < max(threshold_min * 255.0, hi * threshold)) { f_color = centre / 255.0; return; }
    float nw = texel(i - 1, j - 1), se = texel(i + 1, j + 1);
    float ne = texel(i + 1, j - 1), sw = texel(i - 1, j + 1);
    float edge_h = abs(nw + sw - 2.0 * w_) + 2.0 * abs(n_ + s_ - 2.0 * m) + abs(ne + se - 2.0 * e_);
    float edge_v = abs(sw + se - 2.0 * s_) + 2.0 * abs(w_ + e_ - 2.0 * m) + abs(nw + ne - 2.0 * n_);
    bool horz = edge_h >= edge_v;
    float sub_b = ((n_ + s_ + w_ + e_) * 2.0 + (nw + sw + ne + se)) * (1.0 / 12.0) - m;
    if (!horz) { n_ = w_; s_ = e_; }
    float grad_n = n_ - m, grad_s = s_ - m;
    bool pair_n = abs(grad_n) >= abs(grad_s);
    float grad = max(abs(grad_n), abs(grad_s));
    float sign_ = pair_n ? -1.0 : 1.0;
    float pair = pair_n ? n_ + m : s_ + m;
    float sub_c = clamp(abs(sub_b) / rng, 0.0, 1.0);
    vec2 o = horz ? vec2(1.0, 0.0) : vec2(0.0, 1.0);
    vec2 b = vec2(float(i) + 0.5 + (horz ? 0.0 : sign_ * 0.5),
                  float(j) + 0.5 + (horz ? sign_ * 0.5 : 0.0));
    vec2 pn = b - o * steps[0], pp = b + o * steps[0];
    float end_n = bilinear(pn.x, pn.y).g - pair * 0.5;
    float end_p = bilinear(pp.x, pp.y).g - pair * 0.5;
    float scaled = grad * 0.25;
    bool m_below = m - pair * 0.5 < 0.0;
    bool done_n = abs(end_n) >= scaled, done_p = abs(end_p) >= scaled;
    for (int k = 1; k < n_steps; ++k) {
        if (!done_n) pn -= o * steps[k];
        if (!done_p) pp += o * steps[k];
        if (k == n_steps - 1 || (done_n && done_p)) break;
        if (!done_n) end_n = bilinear(pn.x, pn.y).g - pair * 0.5;
        if (!done_p) end_p = bilinear(pp.x, pp.y).g - pair * 0.5;
        done_n = abs(end_n) >= scaled;
        done_p = abs(end_p) >= scaled;
    }
    vec2 c = vec2(float(i) + 0.5, float(j) + 0.5);
    float dst_n = horz ? c.x - pn.x : c.y - pn.y;
    float dst_p = horz ? pp.x - c.x : pp.y - c.y;
    bool good = dst_n < dst_p ? ((end_n < 0.0) != m_below) : ((end_p < 0.0) != m_below);
    float offset = good ? 0.5 - min(dst_n, dst_p) / (dst_n + dst_p) : 0.0;
    float sub_f = (3.0 - 2.0 * sub_c) * sub_c * sub_c;
    float taken = max(offset, sub_f * sub_f * subpix);
    if (horz) c.y += taken * sign_; else c.x += taken * sign_;
    f_color = bilinear(c.x, c.y) / 255.0;
}
"""


@functools.lru_cache(maxsize=1)
def _program() -> moderngl.Program:
    return gl_context().program(vertex_shader=FULLSCREEN_TRIANGLE_VS, fragment_shader=_FS)


@functools.lru_cache(maxsize=8)
def pass_framebuffer(width: int, height: int) -> moderngl.Framebuffer:
    """The pass's RGBA8 target of a size, kept: moderngl binds the framebuffer it last
    used again when it makes the next one, and a released one is an invalid name then
    (GL_INVALID_OPERATION in the next frame of the reference)."""
    ctx = gl_context()
    return ctx.framebuffer(color_attachments=[ctx.texture((width, height), 4)])


def fxaa_gl(image: np.ndarray, settings: FxaaSettings = QUALITY) -> np.ndarray:
    """FXAA over an (H, W, 4) uint8 image (row 0 at the top) by llvmpipe; (H, W, 4) uint8.

    Raises:
        GLUnavailable: no llvmpipe context.
    """
    ctx = gl_context()
    make_current(ctx)
    program = _program()
    h, w = image.shape[:2]
    data = np.ascontiguousarray(image[::-1], dtype=np.float32)
    tex = ctx.texture((w, h), 4, data.tobytes(), dtype="f4")
    try:
        steps = np.zeros(16, dtype=np.float32)
        preset = PRESETS[settings.preset]
        steps[: len(preset)] = preset
        program["steps"].write(steps.tobytes())  # type: ignore[union-attr]
        values = {"n_steps": len(preset), "subpix": settings.subpix, "tex": 0,
                  "threshold": settings.edge_threshold,
                  "threshold_min": settings.edge_threshold_min}  # fmt: skip
        for name, value in values.items():
            program[name].value = value  # type: ignore[union-attr]
        return fullscreen_pass(program, [tex], w, h)
    finally:
        tex.release()


def fullscreen_pass(program: moderngl.Program, textures: list[moderngl.Texture], width: int,
                    height: int) -> np.ndarray:  # fmt: skip
    """One full-screen triangle drawn by ``program`` (its uniforms set) into the RGBA8
    target of the size, ``textures`` on units 0, 1, ... with NEAREST filters, no blending,
    depth test or culling: (H, W, 4) uint8, row 0 at the top."""
    ctx = gl_context()
    vao = ctx.vertex_array(program, [])
    fbo = pass_framebuffer(width, height)
    try:
        for unit, tex in enumerate(textures):
            tex.filter = (moderngl.NEAREST, moderngl.NEAREST)
            tex.use(unit)
        fbo.use()
        ctx.viewport = (0, 0, width, height)
        ctx.disable(moderngl.BLEND | moderngl.DEPTH_TEST | moderngl.CULL_FACE)
        vao.render(moderngl.TRIANGLES, vertices=3)
        out = np.frombuffer(fbo.read(components=4, alignment=1), dtype=np.uint8)
        return np.ascontiguousarray(out.reshape(height, width, 4)[::-1])
    finally:
        vao.release()
