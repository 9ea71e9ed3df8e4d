"""llvmpipe timed as an OpenGL program times a frame: everything made once, then drawn.

``render_gl`` (reference/gl.py) is the reference: it rebuilds every vertex array in Python,
uploads it, creates a framebuffer and draws every mesh with one über-shader that branches on
uniforms for the shading mode and the texture, so llvmpipe runs the lighting code under
masks for every fragment even of an unlit mesh. Timing it measures all of that. A
``TimedFrame`` is the frame an OpenGL application would time:

    made once per (scene, width, height)
        one program per (shading mode, textured) pair the scene uses, each doing only what
        its mode needs: unlit (the colour varying passed through), flat and gouraud (lit
        per vertex, a flat or a smooth varying), lambert and blinn_phong (lit per fragment,
        without or with the specular term), brdf (every draw pipeline/lighting.py shades:
        ``brdf_glsl.BRDF_GLSL``'s brdf_lit per fragment, the BRDF's parameter row a per-draw
        uniform), and ``texture()`` only in the textured variants; the light uniforms set
        once;
        per mesh: a vertex buffer per attribute (one row per vertex, float32), an index
        buffer (uint32) and a vertex array object, the texture object, and the per-draw
        uniforms (float64 transforms sent as float32) as bytes;
        a framebuffer of RGBA8 colour + D24S8 depth-stencil, like render_gl's without
        fragment records (so llvmpipe takes the same paths: no guard band, no single-RGBA8
        "linear" path);
    per frame (``draw``)
        bind the framebuffer, set the viewport and the fixed state, clear colour, depth and
        stencil; for every mesh in scene order its draw state (cull, depth, stencil, blend),
        its uniforms, texture and one glDrawElements; glFinish; glReadPixels of the colour
        (RGBA8) and the depth (float).

The equations are render_gl's (``gl.LIT_GLSL``, ``BRDF_GLSL``, the same texture modulation, the same
attribute arrays and uniforms from ``gl.mesh_attributes`` / ``gl.draw_uniforms``), so the
picture is the same: tests/test_reference_gl_timed.py checks colour and depth against
render_gl byte for byte on the benchmark scenes. Images leave with row 0 = the TOP row.
"""

from __future__ import annotations

from dataclasses import dataclass
from types import TracebackType

import moderngl
import numpy as np

from rtgp_lab.pipeline.lighting import uses_brdf
from rtgp_lab.reference import _glraw as glr
from rtgp_lab.reference import gl
from rtgp_lab.reference.brdf_glsl import BRDF_GLSL, brdf_light_uniforms, brdf_uniforms
from rtgp_lab.reference.context import gl_context, make_current
from rtgp_lab.reference.gl import Framebuffer
from rtgp_lab.reference.gl_texture import BoundTexture, bind_texture
from rtgp_lab.scene.model import Scene, State

#: The shading modes, each compiled to its own program (``Material.shading``, auto resolved;
#: ``brdf`` every draw pipeline/lighting.py shades).
MODES: tuple[str, ...] = ("unlit", "flat", "gouraud", "lambert", "blinn_phong", "brdf")
_PER_VERTEX = ("flat", "gouraud")
_PER_FRAGMENT = ("lambert", "blinn_phong", "brdf")


def vertex_shader(mode: str, textured: bool) -> str:
    """GLSL 330 vertex shader of one (mode, textured) program.

    Inputs a_position (vec4), a_color (vec4), and a_normal (vec3) when lit, a_uv (vec2) when
    textured; outputs gl_Position = clip_from_model · a_position and the mode's varyings.
    """
    if mode not in MODES:
        raise ValueError(f"shading mode {mode!r}: expected one of {', '.join(MODES)}")
    lit = mode != "unlit"
    src = ["#version 330 core"]
    if mode in _PER_VERTEX:
        src.append(gl.LIT_GLSL)
    src.append("uniform mat4 clip_from_model;")
    if lit:
        src += [
            "uniform mat4 world_from_model;",
            "uniform mat3 normal_from_model;  // inverse(world_from_model[:3, :3])^T",
        ]
    src += ["in vec4 a_position;", "in vec4 a_color;"]
    if lit:
        src.append("in vec3 a_normal;")
    if textured:
        src += ["in vec2 a_uv;", "smooth out vec2 v_uv;"]
    if mode == "flat":
        src.append("flat out vec4 v_color;")
    elif mode in _PER_FRAGMENT:
        src += ["out vec4 v_base;", "out vec3 v_normal;", "out vec3 v_world;"]
    else:
        src.append("out vec4 v_color;")
    body = ["    gl_Position = clip_from_model * a_position;"]
    if textured:
        body.append("    v_uv = a_uv;")
    if lit:
        body += [
            "    vec4 world = world_from_model * a_position;",
            "    vec3 X = world.xyz / world.w;",
            "    vec3 N = normalize(normal_from_model * a_normal);",
        ]
    if mode in _PER_VERTEX:
        body.append("    v_color = vec4(lit(N, X, a_color.rgb, true), a_color.a);")
    elif mode in _PER_FRAGMENT:
        body += ["    v_base = a_color;", "    v_normal = N;", "    v_world = X;"]
    else:
        body.append("    v_color = a_color;")
    return "\n".join([*src, "void main() {", *body, "}", ""])


def fragment_shader(mode: str, textured: bool) -> str:
    """GLSL 330 fragment shader of one (mode, textured) program: one RGBA output.

    The texel t = texture(tex, v_uv) modulates the interpolated colour (unlit, flat,
    gouraud) or the albedo before lighting (lambert, blinn_phong), as in render_gl.
    """
    if mode not in MODES:
        raise ValueError(f"shading mode {mode!r}: expected one of {', '.join(MODES)}")
    src = ["#version 330 core"]
    if mode in _PER_FRAGMENT:
        src += [gl.LIT_GLSL, "in vec4 v_base;", "in vec3 v_normal;", "in vec3 v_world;"]
    if mode == "brdf":
        src.append(BRDF_GLSL)
    elif mode == "flat":
        src.append("flat in vec4 v_color;")
    else:
        src.append("in vec4 v_color;")
    if textured:
        src += ["uniform sampler2D tex;", "smooth in vec2 v_uv;"]
    src.append("layout(location = 0) out vec4 f_color;")
    modulate = " * texture(tex, v_uv)" if textured else ""
    if mode == "brdf":  # e + k_a·ρ + brdf_lit, as render_gl's shading 5
        body = [
            f"    vec4 albedo = v_base{modulate};",
            "    vec3 rgb = emission + ambient * albedo.rgb;",
            "    f_color = vec4(rgb + brdf_lit(normalize(v_normal), v_world, albedo.rgb), "
            "albedo.a);",
        ]
    elif mode in _PER_FRAGMENT:
        specular = "true" if mode == "blinn_phong" else "false"
        body = [
            f"    vec4 albedo = v_base{modulate};",
            f"    f_color = vec4(lit(normalize(v_normal), v_world, albedo.rgb, {specular}), "
            "albedo.a);",
        ]
    else:
        body = [f"    f_color = v_color{modulate};"]
    return "\n".join([*src, "void main() {", *body, "}", ""])


@dataclass(frozen=True, eq=False)
class TimedImage:
    """One frame read back; row 0 = the top row (flipped views of the bottom-up readback).

    Attributes:
        color: (H, W, 4) uint8 RGBA8 colour buffer.
        depth: (H, W) float32 window depth (the D24 value as a float).
    """

    color: np.ndarray
    depth: np.ndarray


@dataclass(eq=False)
class _Draw:
    """One mesh ready to draw: its VAO, uniform bytes, texture and fixed state."""

    vao: moderngl.VertexArray
    vertices: int
    uniforms: list[tuple[moderngl.Uniform, bytes]]
    texture: BoundTexture | None
    state: State
    name: str


class TimedFrame:
    """A scene made ready for llvmpipe once, then drawn and read back by ``draw`` (module
    docstring). Use it as a context manager, or call ``release``.

    Args:
        scene: the frame; at most ``gl.MAX_LIGHTS`` lights.
        width, height: viewport in pixels (as for render_gl).

    Raises:
        GLUnavailable: no llvmpipe context.
        ValueError: bad size, too many lights or primitives, indices out of range, or a
            procedural material, an environment map, a normal, bump or parallax map or a
            shadow-mapped light (their GLSL twins are in render_gl only).
    """

    def __init__(self, scene: Scene, width: int, height: int) -> None:
        for i, light in enumerate(scene.lights):
            if light.shadow is not None:
                raise ValueError(
                    f"TimedFrame: light[{i}] has a shadow map, whose depth pass the timed "
                    "reference does not draw (render_gl and rtgp compare do)"
                )
        for mesh in scene.meshes:
            odd = ("a procedural material" if mesh.material.procedural is not None
                   else "an environment map" if mesh.material.environment is not None
                   else "a normal, bump or parallax map" if mesh.material.surface is not None
                   else None)  # fmt: skip
            if odd is not None:
                raise ValueError(
                    f"TimedFrame: mesh {mesh.name!r} has {odd}, which the timed "
                    "reference does not draw (render_gl and rtgp compare do)"
                )  # fmt: skip
        self.ctx = gl_context()
        make_current(self.ctx)
        self.gl = glr.GLRaw()
        self.width, self.height = gl.check_frame(self.ctx, scene, width, height, "TimedFrame")
        self.scene = scene
        self.renderer = str(self.ctx.info["GL_RENDERER"])
        self._programs: dict[tuple[str, bool], moderngl.Program] = {}
        self._buffers: list[moderngl.Buffer] = []
        self._draws: list[_Draw] = []
        self._fbo: Framebuffer | None = None
        try:
            for draw_id in range(len(scene.meshes)):
                self._prepare(draw_id)
            self._fbo = Framebuffer(self.gl, self.width, self.height, 0, "TimedFrame")
        except BaseException:
            self.release()
            raise

    def _program(self, mode: str, textured: bool) -> moderngl.Program:
        key = (mode, textured)
        if key not in self._programs:
            program = self.ctx.program(
                vertex_shader=vertex_shader(mode, textured),
                fragment_shader=fragment_shader(mode, textured),
            )
            lights = gl.light_uniforms(self.scene)
            if mode == "brdf":
                lights |= brdf_light_uniforms(self.scene)
            gl.set_uniforms(program, {**lights, "tex": np.int32(0)})
            self._programs[key] = program
        return self._programs[key]

    def _prepare(self, draw_id: int) -> None:
        scene = self.scene
        mesh = scene.meshes[draw_id]
        attrs = gl.mesh_attributes(scene, mesh, "TimedFrame")
        if len(attrs.indices) == 0:
            return
        mt = mesh.material.texture
        mode = "brdf" if uses_brdf(scene, attrs.mode) else attrs.mode
        program = self._program(mode, mt is not None)
        content = []
        for name, data in (
            ("a_position", attrs.position),
            ("a_color", attrs.color),
            ("a_normal", attrs.normal),
            ("a_uv", attrs.uv),
        ):
            if name in program:
                buffer = self.ctx.buffer(np.ascontiguousarray(data, dtype=np.float32).tobytes())
                self._buffers.append(buffer)
                content.append((buffer, f"{data.shape[1]}f", name))
        index = self.ctx.buffer(np.ascontiguousarray(attrs.indices, dtype=np.uint32).tobytes())
        self._buffers.append(index)
        vao = self.ctx.vertex_array(program, content, index_buffer=index, index_element_size=4)
        texture = None
        if mt is not None:
            texture = bind_texture(mt.texture, mt.sampler)
        values = gl.draw_uniforms(scene, mesh, attrs.mode)
        if mode == "brdf":
            values |= brdf_uniforms(mesh.material, attrs.mode)
        uniforms = gl.uniform_bytes(program, values)
        self._draws.append(
            _Draw(vao, attrs.indices.size, uniforms, texture, scene.draw_state(draw_id), mesh.name)
        )

    @property
    def programs(self) -> list[tuple[str, bool]]:
        """The (shading mode, textured) programs this frame compiled, in first-use order."""
        return list(self._programs)

    def draw(self) -> TimedImage:
        """Clear, draw every mesh in scene order, glFinish and read colour and depth back.

        Returns:
            The TimedImage (fresh arrays each frame).
        """
        if self._fbo is None:
            raise RuntimeError("TimedFrame: drawn after release()")
        make_current(self.ctx)
        fbo = self._fbo
        fbo.bind_and_clear(self.scene)
        for d in self._draws:
            fbo.set_draw_state(d.state)
            for member, data in d.uniforms:
                member.write(data)
            if d.texture is not None:
                d.texture.bind()
            d.vao.render(moderngl.TRIANGLES, vertices=d.vertices)
        fbo.finish_and_bind_read()
        color = fbo.read_color()
        depth = fbo.read_depth()
        self.gl.check("TimedFrame.draw")
        return TimedImage(color=color[::-1], depth=depth[::-1])

    def release(self) -> None:
        """Delete every GL object this frame made (idempotent)."""
        make_current(self.ctx)
        for d in self._draws:
            d.vao.release()
            if d.texture is not None:
                d.texture.release()
        for buffer in self._buffers:
            buffer.release()
        for program in self._programs.values():
            program.release()
        if self._fbo is not None:
            self._fbo.release()
        self._draws, self._buffers, self._programs, self._fbo = [], [], {}, None

    def __enter__(self) -> TimedFrame:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.release()
