"""The persistent llvmpipe frame (reference/gl_timed.py) draws what render_gl draws.

``rtgp bench`` times llvmpipe with a TimedFrame: programs per shading mode, buffers, textures
and framebuffer made once, then clear, draw, glFinish and readback per frame. Its figure
means something only if the picture is the reference's, so colour and depth must equal
render_gl's byte for byte, and one frame must not leak into the next.

These tests never skip: without an llvmpipe context they fail and say why.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from rtgp_lab.geometry.camera import look_at, perspective
from rtgp_lab.geometry.transforms import rotate_y, scale, translate
from rtgp_lab.reference import GLUnavailable, render_gl
from rtgp_lab.reference.gl_timed import MODES, TimedFrame, fragment_shader, vertex_shader
from rtgp_lab.reference.scenes import resolve_scene
from rtgp_lab.scene import meshes
from rtgp_lab.scene.model import Camera, Light, Material, MaterialTexture, Mesh, Scene, State
from rtgp_lab.study.bench import STANDARD_SCENES
from rtgp_lab.texture.image import Texture
from rtgp_lab.texture.patterns import checker
from rtgp_lab.texture.sampler import Sampler

W, H = 160, 120


def timed(scene: Scene, width: int = W, height: int = H) -> TimedFrame:
    """A TimedFrame, turning a missing context into a test failure (never a skip)."""
    try:
        return TimedFrame(scene, width, height)
    except GLUnavailable as exc:
        pytest.fail(f"the OpenGL reference is unavailable (EGL / llvmpipe): {exc}")


def every_mode_scene() -> Scene:
    """Twelve spheres: each shading mode (brdf: GGX) without and with a texture, under a
    directional and a point light, turned and unevenly scaled (normal_from_model is not a
    rotation); the untextured row has a colour per vertex, the textured row the material colour."""
    sphere = meshes.icosphere(subdivisions=2, radius=0.4)
    p = sphere.positions
    uvs = np.column_stack(
        [
            0.5 + np.arctan2(p[:, 2], p[:, 0]) / (2 * math.pi),
            0.5 + np.arcsin(p[:, 1] / 0.4) / math.pi,
        ]
    )
    colors = np.column_stack([0.5 + 0.5 * p / 0.4, np.ones(len(p))])
    tex = MaterialTexture(
        Texture.from_array(checker(32, 4), name="checker 32"),
        Sampler(min_filter="linear_mipmap_linear"),
    )
    parts = []
    for row, textured in enumerate((False, True)):
        for col, mode in enumerate(MODES):
            world = (
                translate([(col - 2) * 0.95, 0.5 - row, 0.0])
                @ rotate_y(0.4 * col + row)
                @ scale([1.0, 1.3, 0.8])
            )
            parts.append(
                Mesh(
                    name=f"{mode}{'_tex' if textured else ''}",
                    positions=p,
                    indices=sphere.indices,
                    normals=sphere.normals,
                    uvs=uvs,
                    colors=None if textured else colors,
                    world_from_model=world,
                    material=Material(
                        shading="ggx" if mode == "brdf" else mode,  # type: ignore[arg-type]
                        color=(0.9, 0.7, 0.5, 1.0),
                        texture=tex if textured else None,
                        shininess=16.0,
                    ),
                )
            )
    return Scene(
        name="every_mode",
        camera=Camera(
            look_at([0.0, 0.3, 3.2], [0.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
            perspective(math.radians(60.0), W / H, 0.5, 20.0),
        ),
        meshes=tuple(parts),
        lights=(
            Light("directional", (-1.0, -0.5, -1.0), intensity=0.8),
            Light("point", (1.5, 1.5, 2.0), color=(1.0, 0.9, 0.8)),
        ),
        state=State(cull="back", clear_color=(0.1, 0.1, 0.15, 1.0)),
    )


def assert_same_as_render_gl(scene: Scene, frame: TimedFrame) -> None:
    ref = render_gl(scene, W, H)
    image = frame.draw()
    assert image.color.shape == (H, W, 4) and image.color.dtype == np.uint8
    assert image.depth.shape == (H, W) and image.depth.dtype == np.float32
    np.testing.assert_array_equal(image.color, ref.color)
    np.testing.assert_array_equal(image.depth, ref.depth)


@pytest.mark.parametrize("name", STANDARD_SCENES)
def test_bench_scenes_equal_render_gl_and_repeat(name: str) -> None:
    """Colour and depth byte for byte; a second frame gives the same bytes (it clears)."""
    scene = resolve_scene(name, W, H)
    with timed(scene) as frame:
        assert_same_as_render_gl(scene, frame)
        first, second = frame.draw(), frame.draw()
        assert np.array_equal(first.color, second.color)
        assert np.array_equal(first.depth, second.depth)
        assert frame.renderer and "llvmpipe" in frame.renderer


@pytest.mark.parametrize("name", ["spheres", "ward", "area"])
def test_brdf_scenes_equal_render_gl(name: str) -> None:
    """The BRDF programs (``brdf_glsl.BRDF_GLSL``): what ``rtgp bench`` times on them."""
    scene = resolve_scene(name, W, H)
    with timed(scene) as frame:
        assert frame.programs == [("brdf", False)]
        assert_same_as_render_gl(scene, frame)


def test_every_shading_mode_and_texture_equals_render_gl() -> None:
    scene = every_mode_scene()
    with timed(scene) as frame:
        assert sorted(frame.programs) == sorted((m, t) for t in (False, True) for m in MODES)
        assert_same_as_render_gl(scene, frame)


def test_frames_do_not_leak_state_between_each_other() -> None:
    """render_gl of another scene (its own framebuffer, blending, culling, texture, program)
    between two frames changes nothing: every frame binds and sets what it needs."""
    layers, textured = resolve_scene("layers", W, H), resolve_scene("textured", W, H)
    with timed(layers) as frame, timed(textured) as other:
        before = frame.draw()
        render_gl(textured, W, H, fragments=True)
        other.draw()
        after = frame.draw()
        assert np.array_equal(before.color, after.color)
        assert np.array_equal(before.depth, after.depth)
        assert_same_as_render_gl(layers, frame)


def test_shaders_do_only_what_their_mode_needs() -> None:
    """No branch on a mode or texture uniform; lighting only where the mode lights; a
    texture sample only in the textured variants."""
    for mode in MODES:
        for textured in (False, True):
            vs, fs = vertex_shader(mode, textured), fragment_shader(mode, textured)
            for src in (vs, fs):
                assert "uniform int shading" not in src and "textured" not in src
            assert ("texture(" in fs) == textured and "texture(" not in vs
            assert ("lit(" in vs) == (mode in ("flat", "gouraud"))
            assert ("lit(" in fs) == (mode in ("lambert", "blinn_phong", "brdf"))
            assert ("brdf_lit(" in fs) == (mode == "brdf")
            assert ("flat in" in fs) == (mode == "flat")
    assert ", true)" in fragment_shader("blinn_phong", False)
    assert ", false)" in fragment_shader("lambert", False)
    with pytest.raises(ValueError, match="shading mode"):
        vertex_shader("phong", False)


def test_bad_size_and_use_after_release() -> None:
    scene = resolve_scene("triangles", W, H)
    with pytest.raises(ValueError, match="TimedFrame: width"):
        TimedFrame(scene, 0, H)
    frame = timed(scene)
    frame.release()
    frame.release()  # idempotent
    with pytest.raises(RuntimeError, match="after release"):
        frame.draw()
