"""Merge: depth functions, blending arithmetic (docs/conformance.md R13–R15) and stencil
operations."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scenes import clip_scene, window_to_clip

from rtgp_lab.pipeline.frame import FrameSettings, run_frame
from rtgp_lab.pipeline.rules import Rules
from rtgp_lab.scene.model import State, StencilState

W, H = 16, 16
FULL = np.array([[-1, -1], [3 * W, -1], [-1, 3 * H]], dtype=float)  # covers the viewport


def _two_layers(c0, c1, z0=0.0, z1=0.0, state=None, rules=None):
    tris = np.stack([window_to_clip(FULL, W, H, z=z0), window_to_clip(FULL, W, H, z=z1)])
    colors = np.stack([np.tile(c0, (3, 1)), np.tile(c1, (3, 1))])
    settings = FrameSettings(rules=rules or Rules())
    return run_frame(clip_scene(tris, colors, state or State()), W, H, settings)


def _over_clear(dst, src, blend, rules=None):
    """One full-screen layer of colour src blended over a clear colour dst."""
    state = State(blend=blend, depth_test="false", clear_color=tuple(dst))
    tris = window_to_clip(FULL, W, H)[None]
    colors = np.tile(src, (1, 3, 1))
    return run_frame(clip_scene(tris, colors, state), W, H, FrameSettings(rules=rules or Rules()))


def _u8(v: float) -> int:
    return int(np.rint(np.float32(v) * np.float32(255)))


def _mul8(a: int, b: int) -> int:
    t = a * b
    return (t + (t >> 8) + 0x80) >> 8


unit = st.floats(0, 1, allow_nan=False)
rgba = st.tuples(unit, unit, unit, unit)


@given(rgba, rgba)
def test_alpha_blend_is_llvmpipes_8_bit_lerp(dst, src):
    """out = min(255, mul8(S, A) + mul8(D, 255 − A)) with S, A, D unorm8 (R15, llvmpipe)."""
    frame = _over_clear(dst, src, "alpha")
    d8, s8 = [_u8(v) for v in dst], [_u8(v) for v in src]
    expected = [
        min(255, _mul8(s, s8[3]) + _mul8(d, 255 - s8[3])) for s, d in zip(s8, d8, strict=True)
    ]
    assert frame.color[0, 0].tolist() == expected


@given(rgba, rgba)
def test_additive_blend_saturates(dst, src):
    """out = min(255, S + D) for blend ONE, ONE."""
    frame = _over_clear(dst, src, "additive")
    d8, s8 = [_u8(v) for v in dst], [_u8(v) for v in src]
    assert frame.color[0, 0].tolist() == [min(255, s + d) for s, d in zip(s8, d8, strict=True)]


def test_float_blend_differs_from_llvmpipe_by_at_most_one():
    """The float-blend teaching variant is within 1 LSB of the 8-bit lerp and differs somewhere."""
    rng = np.random.default_rng(1)
    diffs = []
    for _ in range(60):
        dst, src = rng.uniform(0, 1, 4), rng.uniform(0, 1, 4)
        a = _over_clear(dst, src, "alpha")
        b = _over_clear(dst, src, "alpha", Rules(blend_math="float"))
        diffs.append(np.abs(a.color[0, 0].astype(int) - b.color[0, 0].astype(int)).max())
    assert max(diffs) == 1


@pytest.mark.parametrize(
    ("func", "z_second", "second_wins"),
    [
        ("less", -0.5, True),
        ("less", 0.0, False),
        ("lequal", 0.0, True),
        ("greater", 0.5, True),
        ("greater", -0.5, False),
        ("gequal", 0.0, True),
        ("equal", 0.0, True),
        ("equal", 0.1, False),
        ("notequal", 0.0, False),
        ("notequal", 0.3, True),
        ("always", 0.9, True),
        ("never", -0.9, False),
        ("false", 0.9, True),
    ],
)
def test_depth_functions(func, z_second, second_wins):
    """The second layer is kept exactly when func(z_second, z_first) holds (depth test off:
    always, and the depth buffer is not written)."""
    # A clear depth the first layer (window depth ½) passes against.
    clear = {"greater": 0.0, "gequal": 0.0, "equal": 0.5}.get(func, 1.0)
    state = State(depth_test=func, clear_depth=clear)
    frame = _two_layers((1, 0, 0, 1), (0, 1, 0, 1), 0.0, z_second, state)
    green = frame.color[0, 0, 1] == 255
    if func == "never":
        assert frame.counters["fragments_written"] == 0
        return
    assert green == second_wins
    if func == "false":
        assert np.allclose(frame.depth, 1.0)


def test_truncated_depth_loses_ties_rounding_keeps():
    """Rounding vs truncating to D24 differs by at most one LSB, and somewhere by one."""
    tri = window_to_clip(FULL, W, H)
    tri[:, 2] = [-0.9, 0.3, 0.8]  # depth varies across the pixels
    a = run_frame(clip_scene(tri[None]), W, H, FrameSettings())
    b = run_frame(
        clip_scene(tri[None]), W, H, FrameSettings(rules=Rules(depth_rounding="truncate"))
    )
    lsb = 1 / (2**24 - 1)
    delta = np.abs(a.depth.astype(np.float64) - b.depth.astype(np.float64)).max()
    assert 0 < delta <= lsb * 1.01


def test_stencil_ops_count_overdraw():
    """stencil op incr on depth pass counts the layers drawn at each pixel (no depth test)."""
    sten = StencilState(enabled=True, func="always", depth_pass="incr")
    state = State(depth_test="false", stencil=sten)
    tris = np.stack([window_to_clip(FULL, W, H)] * 3 + [window_to_clip(FULL / 4, W, H)])
    frame = run_frame(clip_scene(tris, state=state), W, H, FrameSettings())
    assert frame.stencil.max() == 4 and frame.stencil.min() == 3


def test_stencil_test_rejects_before_depth():
    """func never: every fragment fails the stencil test, op fail=replace writes ref."""
    sten = StencilState(enabled=True, func="never", ref=7, fail="replace")
    frame = _two_layers((1, 0, 0, 1), (0, 1, 0, 1), state=State(stencil=sten))
    assert frame.counters["stencil_fail"] == frame.counters["fragments"]
    assert frame.counters["fragments_written"] == 0
    assert (frame.stencil == 7).all()
