"""Pixel replay: a counters trace re-runs its frame scissored to one pixel, setting up only
the triangles whose window boxes come near it and building the per-draw tables (constant
colours, packed textures) only of the draws that still have a piece to rasterize.

The oracle is the full fragments trace of the same frame: its history of the pixel, and the
frame's own pixel, must be what the replay gives, on scenes of several draws scattered over
the frame, textured and untextured, constant-coloured and lit, some far from the pixel.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

import rtgp_lab
from rtgp_lab.scene.model import Camera, Light, Material, Mesh, Scene
from rtgp_lab.texture.sampler import Sampler

W, H = 29, 21
TEXTURE = rtgp_lab.load_scene("textured").meshes[0].material.texture
#: A sampler the streaming kernel runs, and one that takes the recording batches (EWA).
TRILINEAR = Sampler(min_filter="linear_mipmap_linear", mag_filter="linear")
EWA = Sampler(min_filter="linear_mipmap_linear", mag_filter="linear", max_anisotropy=4.0,
              aniso_filter="ewa")  # fmt: skip

unit = st.floats(0.0, 1.0, allow_nan=False)


@st.composite
def quads(draw: st.DrawFn, index: int) -> Mesh:
    """A textured-or-not quad somewhere in (or across the border of) the frame, in clip
    coordinates (identity camera), with a random depth slope."""
    cx, cy = draw(st.floats(-1.3, 1.3)), draw(st.floats(-1.3, 1.3))
    rx, ry = draw(st.floats(0.05, 0.8)), draw(st.floats(0.05, 0.8))
    z0, z1 = draw(st.floats(-0.9, 0.9)), draw(st.floats(-0.9, 0.9))
    w = draw(st.floats(0.5, 2.0))
    corners = np.array([[cx - rx, cy - ry, z0, 1.0], [cx + rx, cy - ry, z1, 1.0],
                        [cx + rx, cy + ry, z1, 1.0], [cx - rx, cy + ry, z0, 1.0]]) * w  # fmt: skip
    constant = draw(st.booleans())
    colors = (np.tile([draw(unit), draw(unit), draw(unit), draw(unit)], (4, 1)) if constant
              else np.array([[draw(unit) for _ in range(4)] for _ in range(4)]))  # fmt: skip
    shading = draw(st.sampled_from(["unlit", "gouraud", "lambert"]))
    texture = None
    if draw(st.booleans()):
        sampler = draw(st.sampled_from([TRILINEAR, EWA]))
        texture = replace(TEXTURE, sampler=sampler)
    return Mesh(
        name=f"q{index}",
        positions=corners,
        indices=np.array([[0, 1, 2], [0, 2, 3]]),
        colors=colors,
        normals=np.tile([0.0, 0.0, 1.0], (4, 1)),
        uvs=np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]]),
        material=Material(shading=shading, texture=texture),
    )


@st.composite
def scenes(draw: st.DrawFn) -> Scene:
    count = draw(st.integers(1, 6))
    return Scene(
        name="scattered",
        camera=Camera(np.eye(4), np.eye(4)),
        meshes=tuple(draw(quads(i)) for i in range(count)),
        lights=(Light("directional", (-0.3, -0.5, -1.0)),),
    )


@given(scene=scenes(), pixels=st.lists(st.tuples(st.integers(0, W - 1),
                                                 st.integers(0, H - 1)), min_size=1,
                                       max_size=3))  # fmt: skip
def test_replayed_history_equals_the_full_trace(scene, pixels):
    """history replayed from a counters trace == history in the full fragments trace, and
    its last written colour is the frame's pixel."""
    full = rtgp_lab.render(scene, W, H, trace="fragments")
    light = rtgp_lab.render(scene, W, H, trace="counters")
    for x, y in pixels:
        history = light.trace.pixel_history(x, y)
        assert history == full.trace.pixel_history(x, y)
        written = [e for e in history if e.written]
        if written:
            assert written[-1].color_after == tuple(int(c) for c in full.color[y, x])
            assert written[-1].prim_id == full.prim_id[y, x]
        else:
            assert full.prim_id[y, x] == -1
