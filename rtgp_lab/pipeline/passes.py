"""Multi-pass frames: the passes a scene declares (``[[pass]]``, scene/pass_table.py), each
a frame of the runner, their attachments textures of the passes after them.

    order       the color, depth and gbuffer passes as declared, the frame (the scene's
                own draws), then the post passes as declared
    pass        a color pass draws its meshes (``pass_table.pass_draws``) from its camera
                (its own, a light's fitted one, or the scene's) at its size, with the scene's
                lights and state; a depth pass draws them as a shadow map's pass does
                (shadow.depth_only: unlit, untextured, depth less, no blending or stencil);
                a gbuffer pass draws them as ``rtgp render --deferred`` does
                (pipeline/deferred.py: a geometry pass into the G-buffer, then a lighting
                pass over it; opaque draws, no shadow-mapped light). The frame itself
                stays forward unless rendered with ``--deferred``: a gbuffer pass is a
                deferred frame of its own, whose lit colour is NAME.color
    attachment  NAME.color: the pass's colour as an rgba8 texture, texel (i, j) = window
                pixel (x, y) = (i, j) (row 0 at v = 0 is the bottom row), its mip chain
                generated (the box filter) unless the texture table says ``mipmaps = false``;
                NAME.depth: its window depth as a float32 texture (d, 0, 0, 1), as GL
                samples a depth texture; a gbuffer pass's NAME.albedo (the base colour
                rgba), NAME.normal (the interpolated world normal, not renormalized, alpha
                1), NAME.position (world position, alpha 1) and NAME.material (the draw
                id = material id in r, alpha 1) as float32 textures, 0 where no BRDF draw
                wrote the pixel (GBuffer.images). Sampled through the material
                texture's sampler like any texture (pipeline/texturing.py)
    post        a full-screen quad (two triangles over the clip square, depth test off) at
                the frame's size, its fragments coloured by post.py's effect of its input's
                attachments (an ssao pass's also its gbuffer pass's depth and normals,
                post.gbuffer_occlusion, at the frame's size: ``passes_problem``); a post
                pass's depth attachment is its input's. The frame
                presents the last post pass's colour; its depth, stencil and primitive ids
                stay the frame's (post passes write colour only)
    trace       one section per pass (``Trace.passes``): the color, depth and gbuffer
                passes (a gbuffer pass's is a deferred frame's trace: its lighting
                table the lighting pass's rows, the TUI's G-buffer overlays), the
                frame's own shadow-map passes, the post passes; a section's meta ``pass``
                names it and its kind; its scene holds the attachments it sampled embedded,
                so it replays alone. The frame's own section is the trace itself, whose
                scene declares the passes (a replay draws them again)
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from rtgp_lab.pipeline.deferred import GBuffer
from rtgp_lab.pipeline.post import gbuffer_occlusion
from rtgp_lab.pipeline.shadow import depth_only, light_camera
from rtgp_lab.scene.model import (
    Camera,
    Material,
    MaterialPost,
    MaterialTexture,
    Mesh,
    RenderPass,
    Scene,
    State,
)
from rtgp_lab.scene.pass_table import pass_draws
from rtgp_lab.scene.texture_table import pass_reference
from rtgp_lab.texture.image import Texture
from rtgp_lab.texture.sampler import Sampler


@dataclass(frozen=True, eq=False)
class Attachments:
    """What a pass leaves for the passes after it; images row 0 at the top.

    Attributes:
        color: (H, W, 4) uint8, or None (a depth pass).
        depth: (H, W) float32 window depth.
        camera: the camera it was drawn from (a post pass: its input's).
        gbuffer: a gbuffer pass's G-buffer, else None.
    """

    color: np.ndarray | None
    depth: np.ndarray
    camera: Camera
    gbuffer: GBuffer | None = None


#: A gbuffer pass's G-buffer attachments: the ``GBuffer.images`` each one is.
GBUFFER_IMAGES = {"albedo": "albedo", "normal": "normal", "position": "position",
                  "material": "draw_id"}  # fmt: skip


def attachment_texture(a: Attachments, attachment: str, mipmaps: bool) -> Texture:
    """The texture of attachment ``attachment`` of ``a`` (module docstring)."""
    if attachment in GBUFFER_IMAGES:
        assert a.gbuffer is not None
        images = a.gbuffer.images(a.depth.shape[0])
        image = images[GBUFFER_IMAGES[attachment]]
        texels = np.zeros((*a.depth.shape, 4), np.float32)
        texels[..., 3] = 1.0
        texels[..., : image.shape[2]] = image
        texels[images["draw_id"][..., 0] < 0] = 0.0
        return Texture.from_array(np.ascontiguousarray(texels[::-1]), mipmaps=mipmaps,
                                  name=f"{attachment} attachment")  # fmt: skip
    if attachment == "color":
        assert a.color is not None
        return Texture.from_array(np.ascontiguousarray(a.color[::-1]), mipmaps=mipmaps,
                                  name="color attachment")  # fmt: skip
    d = np.zeros((*a.depth.shape, 4), np.float32)
    d[..., 0], d[..., 3] = a.depth[::-1], 1.0
    return Texture.from_array(d, mipmaps=mipmaps, name="depth attachment")


def resolve(meshes: tuple[Mesh, ...], done: dict[str, Attachments],
            embed: bool) -> tuple[Mesh, ...]:  # fmt: skip
    """``meshes`` with each pass attachment they sample put in as their texture (kept as a
    reference in the texture's source, or ``embed``-ded: texels of their own)."""
    out = []
    for mesh in meshes:
        mt = mesh.material.texture
        ref = pass_reference(mt)
        if ref is not None:
            assert mt is not None
            texture = attachment_texture(done[ref[0]], ref[1], bool(mt.source.get("mipmaps")))
            mt = MaterialTexture(texture, mt.sampler, {} if embed else mt.source)
            mesh = replace(mesh, material=replace(mesh.material, texture=mt))
        out.append(mesh)
    return tuple(out)


def pass_camera(scene: Scene, p: RenderPass) -> Camera:
    """A color, depth or gbuffer pass's camera: its own, its light's fitted one, or the scene's."""
    if p.camera is not None:
        return p.camera
    if p.light is not None:
        return light_camera(scene, scene.lights[p.light])
    return scene.camera


def pass_scene(scene: Scene, p: RenderPass, done: dict[str, Attachments]) -> Scene:
    """The scene a color, depth or gbuffer pass draws (module docstring), the attachments of the
    passes ``done`` embedded."""
    drawn = tuple(scene.meshes[d] for d in pass_draws(p, scene.meshes))
    own = Scene(f"{scene.name} / {p.kind} pass {p.name}", pass_camera(scene, p),
                resolve(drawn, done, embed=True), scene.lights, scene.state)  # fmt: skip
    return depth_only(own, own.camera, own.name) if p.kind == "depth" else own


def post_scene(scene_name: str, p: RenderPass, source: Attachments,
               gbuffer: Attachments | None = None) -> Scene:  # fmt: skip
    """A post pass's full-screen quad over ``source``'s attachments (module docstring); an
    ssao pass's AO from its ``gbuffer`` pass's (post.gbuffer_occlusion)."""
    occlusion = None
    if p.effect == "ssao":
        assert gbuffer is not None and gbuffer.gbuffer is not None
        h, w = gbuffer.depth.shape
        ao = gbuffer_occlusion(gbuffer.gbuffer, h, gbuffer.camera, p.radius, p.samples)
        texels = np.zeros((h, w, 4), np.float32)
        texels[..., 0], texels[..., 3] = ao, 1.0
        occlusion = MaterialTexture(Texture.from_array(texels, mipmaps=False, name="occlusion"),
                                    Sampler())  # fmt: skip
    post = MaterialPost(
        p.effect,
        MaterialTexture(attachment_texture(source, "color", False), Sampler()),
        MaterialTexture(attachment_texture(source, "depth", False), Sampler()),
        np.linalg.inv(source.camera.clip_from_view),
        p.fog_color,
        p.density,
        occlusion,
    )
    corners = np.array([[-1.0, -1.0, 0.0], [1.0, -1.0, 0.0], [1.0, 1.0, 0.0], [-1.0, 1.0, 0.0]])
    quad = Mesh("full-screen quad", corners, np.array([[0, 1, 2], [0, 2, 3]]),
                material=Material(shading="unlit", post=post))  # fmt: skip
    return Scene(f"{scene_name} / post pass {p.name}", Camera(np.eye(4), np.eye(4)), (quad,),
                 state=State(depth_test="false"))  # fmt: skip


def post_input(passes: tuple[RenderPass, ...], k: int) -> str:
    """The name of the pass post pass ``k`` reads (its ``input``, else the previous one:
    the frame for the first post pass)."""
    p = passes[k]
    if p.input is not None:
        return p.input
    return passes[k - 1].name if k and passes[k - 1].kind == "post" else "frame"


#: ``draw(scene, width, height, pass)``: a frame of a scene without passes (``pass`` None:
#: the frame itself; a gbuffer pass deferred) as (colour, depth, what to keep, its
#: G-buffer or None); ``post(pass, input, gbuffer)``: a post pass (an ssao one's gbuffer
#: pass's attachments, else None) as (colour, what to keep).
Draw = Callable[[Scene, int, int, RenderPass | None],
                tuple[np.ndarray, np.ndarray, Any, GBuffer | None]]  # fmt: skip
Post = Callable[[RenderPass, Attachments, Attachments | None], tuple[np.ndarray, Any]]


def walk_passes(scene: Scene, width: int, height: int, draw: Draw, post: Post):
    """Draw a scene's passes and frame in order (module docstring) with ``draw`` and
    ``post``: (the frame's kept, the presented colour, the kept of each pass in order)."""
    done: dict[str, Attachments] = {}
    kept = []
    for p in scene.passes:
        if p.kind != "post":
            s = pass_scene(scene, p, done)
            color, depth, keep, gbuffer = draw(s, p.size[0], p.size[1], p)
            done[p.name] = Attachments(None if p.kind == "depth" else color, depth, s.camera,
                                       gbuffer)  # fmt: skip
            kept.append(keep)
    frame = replace(scene, meshes=resolve(scene.meshes, done, embed=False), passes=())
    color, depth, main, _ = draw(frame, width, height, None)
    done["frame"] = Attachments(color, depth, scene.camera)
    for k, p in enumerate(scene.passes):
        if p.kind == "post":
            source = done[post_input(scene.passes, k)]
            color, keep = post(p, source, None if p.gbuffer is None else done[p.gbuffer])
            done[p.name] = Attachments(color, source.depth, source.camera)
            kept.append(keep)
    return main, color, kept


def passes_problem(scene: Scene, width: int, height: int) -> str | None:
    """Why ``scene``'s passes cannot be drawn at ``width`` x ``height`` (an ssao pass's
    gbuffer pass of another size: SSAO reads it pixel for pixel), or None."""
    size = {p.name: p.size for p in scene.passes}
    for p in scene.passes:
        if p.gbuffer is not None and size[p.gbuffer] != (width, height):
            w, h = size[p.gbuffer]
            return (f"post pass {p.name!r}: gbuffer pass {p.gbuffer!r} is {w}x{h}, the frame "
                    f"{width}x{height} (ssao reads it pixel for pixel)")  # fmt: skip
    return None


def run_passes(scene: Scene, width: int, height: int, settings: Any,
               run: Callable[[Scene, int, int, Any], Any]) -> Any:  # fmt: skip
    """The frame of a scene that declares passes, by ``run(scene, width, height,
    settings)`` (the runner's frame of a scene without passes): module docstring."""
    untraced = settings.scissor is not None  # (a replay draws the passes untraced)
    own = replace(settings, roi=None, prims=None, scissor=None, samples=1, centroid=False,
                  deferred=False, cull="none",
                  trace="off" if untraced else settings.trace)  # fmt: skip

    def draw(s: Scene, w: int, h: int, p: RenderPass | None):
        if p is None:
            frame = run(s, w, h, settings)
            return frame.color, frame.depth, frame, None
        try:
            frame = run(s, w, h, replace(own, deferred=p.kind == "gbuffer"))
        except ValueError as error:  # (RenderError: which pass could not be drawn)
            raise type(error)(f"pass {p.name!r} ({p.kind}): {error}") from None
        return frame.color, frame.depth, _sections(frame.trace, p), frame.gbuffer

    def post(p: RenderPass, source: Attachments, gbuffer: Attachments | None):
        frame = run(post_scene(scene.name, p, source, gbuffer), source.depth.shape[1],
                    source.depth.shape[0], own)  # fmt: skip
        return frame.color, _sections(frame.trace, p)

    main, color, sections = walk_passes(scene, width, height, draw, post)
    trace = main.trace
    if trace is not None:
        n = sum(p.kind != "post" for p in scene.passes)
        before = [t for part in sections[:n] for t in part]
        after = [t for part in sections[n:] for t in part]
        trace = trace.regrouped(scene, [*before, *trace.passes, *after])
        trace.meta["counters"]["passes_declared"] = len(scene.passes)
    return replace(main, color=color, trace=trace)


def _sections(trace: Any, p: RenderPass) -> list[Any]:
    """The sections of pass ``p``'s ``trace`` (none untraced): the shadow-map passes it
    drew first (a pass's lights keep their shadows), then itself, its meta's ``pass`` its
    name and kind."""
    if trace is None:
        return []
    inner, trace.passes = trace.passes, []
    trace.meta["pass"] = {"name": p.name, "kind": p.kind}
    return [*inner, trace]
