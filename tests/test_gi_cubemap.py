"""Cube maps against OpenGL (samplerCube on Mesa llvmpipe, ``reference/gl_cubemap.py``), and
the environment-map vectors against GLSL's definitions and Snell's law.

These tests never skip: without an llvmpipe context they fail and say why.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from rtgp_lab.gi.cubemap import (
    CubeMap,
    direction_of_face_one,
    face_coords_one,
    neighbour_texel_one,
    sample_cube,
    texel_directions,
    texel_solid_angles,
)
from rtgp_lab.gi.envmap import (
    reflect,
    refract,
    sphere_map_direction,
    sphere_map_st,
    sphere_map_texgen,
)
from rtgp_lab.reference.gl_cubemap import sample_cube_gl
from rtgp_lab.texture import MAG_FILTERS, MIN_FILTERS, Sampler, Texture

N = 8
NEAREST = Sampler(mag_filter="nearest", min_filter="nearest")
TRILINEAR = Sampler(mag_filter="linear", min_filter="linear_mipmap_linear")
BILINEAR_NEAREST_LEVEL = Sampler(mag_filter="linear", min_filter="linear_mipmap_nearest")


def index_cube(n: int = N) -> CubeMap:
    """A float32 cube map whose texel (i, j) of face k holds (k, i, j, 0): NEAREST reads back
    which face and texel a lookup chose."""
    j, i = np.mgrid[0:n, 0:n]
    faces = []
    for k in range(6):
        a = np.stack([np.full((n, n), k), i, j, np.zeros((n, n))], -1).astype(np.float32)
        faces.append(Texture((a,), "float32", f"face{k}"))
    return CubeMap(tuple(faces))


def random_cube(seed: int, n: int = N) -> CubeMap:
    rng = np.random.default_rng(seed)
    faces = [Texture.from_array(rng.integers(0, 256, (n, n, 4), dtype=np.uint8))
             for _ in range(6)]  # fmt: skip
    return CubeMap(tuple(faces))


def directions(count: int, seed: int) -> np.ndarray:
    return np.random.default_rng(seed).normal(size=(count, 3))


def test_face_and_texel_choice_equal_gl() -> None:
    """Every face (ties included: the 26 directions of {−1, 0, 1}³) and every NEAREST texel
    of 20 000 random directions is the one llvmpipe picks, exactly."""
    cube = index_cube()
    ties = np.array([v for v in itertools.product((-1.0, 0.0, 1.0), repeat=3) if any(v)])
    d = np.concatenate([ties, directions(20_000, 1)])
    _, value = sample_cube_gl(cube, NEAREST, d)
    ours = sample_cube(cube, NEAREST, d)
    np.testing.assert_array_equal(ours.face, value[:, 0].astype(np.int64))
    np.testing.assert_array_equal(ours.rgba[:, :3], value[:, :3].astype(np.float64))


@pytest.mark.parametrize("seamless", [True, False])
@pytest.mark.parametrize(
    "sampler", [TRILINEAR, BILINEAR_NEAREST_LEVEL], ids=["trilinear", "nearest_level"]
)
def test_filtered_colour_within_one_lsb_of_gl(seamless: bool, sampler: Sampler) -> None:
    """LINEAR and mipmapped lookups (textureLod, λ from −1 to 4 over a 4-level chain) on an
    8 × 8 RGBA8 cube map, seamless or not, are within 1 LSB of llvmpipe; seamless lookups
    near edges and corners read the neighbouring faces (their colour would differ by tens of
    LSB if clamped)."""
    cube = random_cube(2)
    d = directions(20_000, 3)
    lod = np.random.default_rng(4).uniform(-1.0, 4.0, len(d))
    rgba, _ = sample_cube_gl(cube, sampler, d, lod, seamless=seamless)
    ours = sample_cube(cube, sampler, d, lod, seamless=seamless)
    ours8 = np.rint(np.clip(ours.rgba, 0.0, 1.0) * 255.0)
    assert np.abs(ours8 - rgba).max() <= 1
    other = sample_cube(cube, sampler, d, lod, seamless=not seamless)
    assert np.abs(np.rint(other.rgba * 255.0) - rgba).max() > 10


@pytest.mark.parametrize("mag", MAG_FILTERS)
def test_every_filter_and_lod_clamp_within_one_lsb_seamless(mag: str) -> None:
    """Seamless lookups under every minification filter, with and without a LOD bias and a
    min LOD, are within 1 LSB of llvmpipe (directions and lods rounded to float32, as GL
    receives them)."""
    cube = random_cube(6)
    rng = np.random.default_rng(7)
    d = rng.normal(size=(3000, 3)).astype(np.float32).astype(np.float64)
    lod = rng.uniform(-1.0, 4.0, len(d)).astype(np.float32).astype(np.float64)
    for min_filter in MIN_FILTERS:
        for bias, min_lod in ((0.0, -1000.0), (0.75, 0.25)):
            sampler = Sampler(mag_filter=mag, min_filter=min_filter, lod_bias=bias,  # type: ignore[arg-type]
                              min_lod=min_lod)  # fmt: skip
            rgba, _ = sample_cube_gl(cube, sampler, d, lod)
            ours = np.rint(np.clip(sample_cube(cube, sampler, d, lod).rgba, 0, 1) * 255)
            assert np.abs(ours - rgba).max() <= 1, (min_filter, bias)


def test_corner_tap_is_the_mean_of_three() -> None:
    """LINEAR on a 2 × 2 cube map looking exactly at the corner (1, 1, 1): the taps are the
    corner texels of three faces and, for the missing fourth, their mean, so the colour is
    the mean of the three (GL §8.13.1's recommendation). The three texels are read by GL
    with NEAREST just inside each face."""
    cube = random_cube(5, n=2)
    linear = Sampler(mag_filter="linear", min_filter="linear")
    d = np.array([[1.0, 1.0, 1.0]])
    rgba, _ = sample_cube_gl(cube, linear, d)
    ours = sample_cube(cube, linear, d).rgba[0]
    inside = np.ones((3, 3)) + 0.01 * np.eye(3)
    corner, _ = sample_cube_gl(cube, NEAREST, inside)
    assert np.abs(np.rint(ours * 255) - rgba[0]).max() <= 1
    np.testing.assert_allclose(ours * 255, corner.mean(axis=0), atol=1e-9)


@given(st.integers(0, 5), st.integers(0, 7), st.sampled_from([-1, 8]), st.booleans())
def test_texel_past_an_edge_is_where_its_centre_points(face: int, j: int, i: int,
                                                       swap: bool) -> None:  # fmt: skip
    """The texel one step past an edge (the fold) is the texel of the neighbour face that
    the direction of its would-be centre falls in (a NEAREST lookup of that direction)."""
    if swap:
        i, j = j, i
    f2, i2, j2 = neighbour_texel_one(face, i, j, N)
    sc, tc = (2 * i + 1) / N - 1, (2 * j + 1) / N - 1
    r = direction_of_face_one(face, sc, tc, 1.0)
    looked = sample_cube(index_cube(), NEAREST, np.array([r])).rgba[0]
    assert (f2, i2, j2) == tuple(int(v) for v in looked[:3])
    assert f2 != face


def test_face_table() -> None:
    """Table 8.19 at the six axis directions: each picks its face at its centre."""
    for k, axis in enumerate(np.repeat(np.eye(3), 2, axis=0) * np.array([1, -1] * 3)[:, None]):
        face, sc, tc, ma = face_coords_one(*axis)
        assert (face, sc, tc, ma) == (k, 0.0, 0.0, 1.0)


def test_solid_angles_and_directions() -> None:
    """The exact texel solid angles sum to 4π; a texel's centre direction maps back to it."""
    assert 6 * texel_solid_angles(5).sum() == pytest.approx(4 * np.pi, rel=1e-13)
    s = sample_cube(index_cube(), NEAREST, texel_directions(N).reshape(-1, 3))
    k, j, i = np.meshgrid(np.arange(6), np.arange(N), np.arange(N), indexing="ij")
    np.testing.assert_array_equal(s.rgba[:, :3], np.stack([k, i, j], -1).reshape(-1, 3))


def test_bad_input_is_one_line() -> None:
    cube = random_cube(0)
    for bad in ([[0.0, 0.0, 0.0]], [[np.nan, 1.0, 0.0]], [[np.inf, 0.0, 0.0]]):
        with pytest.raises(ValueError, match=r"directions\[0\] = .*finite and non-zero"):
            sample_cube(cube, NEAREST, bad)
    with pytest.raises(ValueError, match="6 faces"):
        CubeMap(cube.faces[:5])
    with pytest.raises(ValueError, match="square"):
        CubeMap(tuple(Texture.from_array(np.zeros((4, 8, 4), np.uint8)) for _ in range(6)))
    with pytest.raises(ValueError, match="face -x is 4x4"):
        small = Texture.from_array(np.zeros((4, 4, 4), np.uint8), mipmaps=False)
        CubeMap((cube.faces[0], small, *cube.faces[2:]))


unit = st.tuples(st.floats(-1, 1), st.floats(-1, 1), st.floats(-1, 1)).map(np.array).filter(
    lambda v: np.linalg.norm(v) > 1e-3).map(lambda v: v / np.linalg.norm(v))  # fmt: skip


@given(unit, unit, st.floats(0.3, 2.5))
def test_reflect_and_refract_obey_the_laws(i: np.ndarray, n: np.ndarray, eta: float) -> None:
    """reflect: equal angles, same plane (|r| = 1, r·n = −i·n, r − i ∥ n). refract: Snell's
    law sin θ_t = η sin θ_i, or 0 exactly when η sin θ_i > 1 (total internal reflection)."""
    r = reflect(i, n)
    assert np.linalg.norm(r) == pytest.approx(1.0, abs=1e-9)
    assert r @ n == pytest.approx(-(i @ n), abs=1e-9)
    assert np.linalg.norm(np.cross(r - i, n)) == pytest.approx(0.0, abs=1e-9)
    if i @ n > 0:  # refract expects I against N
        n = -n
    t = refract(i, n, eta)
    sin_i = np.linalg.norm(np.cross(i, n))
    if eta * sin_i > 1.0 + 1e-9:
        assert np.all(t == 0.0)
    elif eta * sin_i < 1.0 - 1e-6:
        assert np.linalg.norm(t) == pytest.approx(1.0, abs=1e-9)
        assert np.linalg.norm(np.cross(t, n)) == pytest.approx(eta * sin_i, abs=1e-9)
        assert t @ n < 0  # through the surface


def test_sphere_map() -> None:
    """Texgen: a normal facing the eye along the view axis reflects back to the centre
    (½, ½); the map's inverse sends (s, t) to a direction whose texgen is (s, t) again."""
    assert np.allclose(sphere_map_texgen([0.0, 0.0, -3.0], [0.0, 0.0, 1.0]), [0.5, 0.5])
    q = np.random.default_rng(0).uniform(0.05, 0.95, (500, 2))
    q = q[np.sum((2 * q - 1) ** 2, axis=1) < 0.98]
    r = sphere_map_direction(q)
    np.testing.assert_allclose(np.linalg.norm(r, axis=1), 1.0, atol=1e-12)
    np.testing.assert_allclose(sphere_map_st(r), q, atol=1e-12)
