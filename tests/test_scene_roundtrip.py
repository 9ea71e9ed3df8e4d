"""scene_to_dict is exact: scene_from_dict(scene_to_dict(s)) rebuilds s bit for bit, also
through JSON (trace files store the scene this way and replay relies on it)."""

from __future__ import annotations

import json
from dataclasses import replace
from typing import Any

import numpy as np
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from rtgp_lab.scene import (
    Camera,
    Light,
    Material,
    Mesh,
    Scene,
    State,
    StencilState,
    builtin_names,
    builtin_scene,
)
from rtgp_lab.scene.loader import scene_from_dict, scene_to_dict
from rtgp_lab.scene.model import (
    BLEND_MODES,
    CULL_MODES,
    DEPTH_FUNCS,
    SHADINGS,
    STENCIL_FUNCS,
    STENCIL_OPS,
)

# Strategies local to the scene tests. Exactness must hold for every finite float64, so the
# floats are unbounded: subnormals, ±0, ±max and every exponent in between occur. Colours
# are any float in [0, 1] (subnormals included). Sizes stay small: exactness is per element.
ANY_FINITE = st.floats(allow_nan=False, allow_infinity=False, width=64)
UNIT = st.floats(0.0, 1.0, width=64)
NON_NEGATIVE = st.floats(0.0, allow_nan=False, allow_infinity=False, width=64)


def finite_arrays(shape: Any, elements: st.SearchStrategy[float] = ANY_FINITE) -> Any:
    return hnp.arrays(np.float64, shape, elements=elements)


@st.composite
def meshes(draw: st.DrawFn) -> Mesh:
    # n >= 1: an empty positions list is read back as (0, 3) whatever its column count.
    n = draw(st.integers(1, 6))
    m = draw(st.integers(0, 5))
    columns = draw(st.sampled_from([3, 4]))

    def maybe(shape: tuple[int, int], elements: st.SearchStrategy[float] = ANY_FINITE) -> Any:
        return draw(st.none() | finite_arrays(shape, elements))

    return Mesh(
        name=draw(st.text(max_size=8)),
        positions=draw(finite_arrays((n, columns))),
        indices=draw(hnp.arrays(np.int64, (m, 3), elements=st.integers(0, n - 1))),
        colors=maybe((n, 4), UNIT),
        normals=maybe((n, 3)),
        uvs=maybe((n, 2)),
        world_from_model=draw(finite_arrays((4, 4))),
        material=Material(
            shading=draw(st.sampled_from(SHADINGS)),
            color=draw(st.tuples(UNIT, UNIT, UNIT, UNIT)),
            ambient=draw(NON_NEGATIVE),
            specular=draw(NON_NEGATIVE),
            shininess=draw(NON_NEGATIVE),
        ),
    )


@st.composite
def lights(draw: st.DrawFn) -> Light:
    kind = draw(st.sampled_from(["directional", "point"]))
    vector = draw(st.tuples(ANY_FINITE, ANY_FINITE, ANY_FINITE))
    if kind == "directional" and not any(vector):
        vector = (0.0, -1.0, 0.0)  # a directional light needs a non-zero direction
    return Light(kind, vector, draw(st.tuples(UNIT, UNIT, UNIT)), draw(NON_NEGATIVE))


@st.composite
def states(draw: st.DrawFn) -> State:
    byte = st.integers(0, 255)
    stencil = StencilState(
        enabled=draw(st.booleans()),
        func=draw(st.sampled_from(STENCIL_FUNCS)),
        ref=draw(byte),
        mask=draw(byte),
        fail=draw(st.sampled_from(STENCIL_OPS)),
        depth_fail=draw(st.sampled_from(STENCIL_OPS)),
        depth_pass=draw(st.sampled_from(STENCIL_OPS)),
        write_mask=draw(byte),
    )
    return State(
        cull=draw(st.sampled_from(CULL_MODES)),
        depth_test=draw(st.sampled_from(DEPTH_FUNCS)),
        depth_write=draw(st.booleans()),
        blend=draw(st.sampled_from(BLEND_MODES)),
        stencil=stencil,
        clear_color=draw(st.tuples(UNIT, UNIT, UNIT, UNIT)),
        clear_depth=draw(UNIT),
        clear_stencil=draw(byte),
    )


@st.composite
def scenes(draw: st.DrawFn) -> Scene:
    return Scene(
        name=draw(st.text(max_size=8)),
        camera=Camera(draw(finite_arrays((4, 4))), draw(finite_arrays((4, 4)))),
        meshes=tuple(draw(st.lists(meshes(), max_size=3))),
        lights=tuple(draw(st.lists(lights(), max_size=2))),
        state=draw(states()),
    )


def same_bits(a: np.ndarray | None, b: np.ndarray | None) -> bool:
    """Identical dtype, shape and bits (so -0.0 != 0.0 and every subnormal counts)."""
    if a is None or b is None:
        return a is None and b is None
    a, b = np.asarray(a), np.asarray(b)
    return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()


def assert_bit_identical(a: Scene, b: Scene) -> None:
    assert a.name == b.name and a.lights == b.lights and a.state == b.state
    assert same_bits(a.camera.view_from_world, b.camera.view_from_world)
    assert same_bits(a.camera.clip_from_view, b.camera.clip_from_view)
    assert len(a.meshes) == len(b.meshes)
    for ma, mb in zip(a.meshes, b.meshes, strict=True):
        ta, tb = ma.material.texture, mb.material.texture
        sa, sb = ma.material.surface, mb.material.surface
        assert ma.name == mb.name and replace(ma.material, texture=None, surface=None) == replace(
            mb.material, texture=None, surface=None
        )
        assert (sa is None) == (sb is None)
        if sa is not None and sb is not None:  # a normal, bump or parallax map
            assert (sa.kind, sa.strength, sa.scale, sa.bias) == (sb.kind, sb.strength, sb.scale,
                                                                 sb.bias)  # fmt: skip
            pairs = [(ta, tb), (sa.map, sb.map)]
        else:
            pairs = [(ta, tb)]
        # Textures compare by value: their texels' digest, the sampler and the source.
        for ta, tb in pairs:
            assert (ta is None) == (tb is None)
            if ta is not None and tb is not None:
                assert ta.texture.digest() == tb.texture.digest() and ta.sampler == tb.sampler
                assert ta.texture.format == tb.texture.format and ta.source == tb.source
        for key in ("positions", "indices", "colors", "normals", "uvs", "world_from_model"):
            assert same_bits(getattr(ma, key), getattr(mb, key)), key
    # Tuple fields compare with ==, which cannot tell -0.0 from 0.0: compare their bits too.
    assert json.dumps(scene_to_dict(a)) == json.dumps(scene_to_dict(b))


@given(scenes())
def test_to_dict_from_dict_is_bit_exact(scene: Scene) -> None:
    """from_dict(to_dict(s)) == s bit for bit, and also after json.dumps / json.loads."""
    d = scene_to_dict(scene)
    assert_bit_identical(scene_from_dict(d), scene)
    text = json.dumps(d, allow_nan=False)  # plain JSON: no NaN, no numpy types
    assert_bit_identical(scene_from_dict(json.loads(text)), scene)


def test_extreme_values_survive_exactly() -> None:
    """Subnormals, ±0.0, the largest float and 1e30 round-trip bit for bit."""
    extremes = np.array(
        [
            [5e-324, -5e-324, 0.0],
            [-0.0, 1.7976931348623157e308, -1.7976931348623157e308],
            [1e30, 2.2250738585072014e-308, 0.1],
        ]
    )
    scene = Scene("x", Camera(np.eye(4), np.eye(4)), (Mesh("m", extremes, np.array([[0, 1, 2]])),))
    back = scene_from_dict(json.loads(json.dumps(scene_to_dict(scene))))
    assert same_bits(back.meshes[0].positions, extremes)
    assert np.signbit(back.meshes[0].positions[1, 0])


def test_every_builtin_round_trips() -> None:
    """Built-in scenes (primitives, TOML conveniences, code-built arrays) are exact too."""
    for name in builtin_names():
        scene = builtin_scene(name)
        assert_bit_identical(scene_from_dict(scene_to_dict(scene)), scene)


def test_to_dict_is_plain_and_explicit() -> None:
    """Only JSON types, with matrices instead of conveniences."""
    d = scene_to_dict(builtin_scene("default"))

    def plain(x: Any) -> bool:
        if isinstance(x, dict):
            return all(isinstance(k, str) and plain(v) for k, v in x.items())
        if isinstance(x, list):
            return all(plain(v) for v in x)
        return type(x) in (str, int, float, bool)

    assert plain(d)
    assert set(d["camera"]) == {"view", "projection"}
    assert all("transform" in m and "primitive" not in m for m in d["mesh"])
