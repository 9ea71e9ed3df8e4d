"""Procedural materials and screen-space derivatives against OpenGL (Mesa llvmpipe).

* dFdx, dFdy of a varying (uv, the world position) at every pixel, helper invocations at
  triangle edges included, equal llvmpipe's within float32 rounding of the values
  differenced; llvmpipe's are fine differences (its dFdxCoarse too), not one per quad;
* dFdx, dFdy of a non-linear expression e(world): ours, differenced along the fragment's
  row and column from our interpolated positions, equal llvmpipe's;
* ``rtgp compare`` on the procedural scene: coverage exact, colour within 1 LSB.

These fail, not skip, without the OpenGL reference (as tests/test_lesson_12.py does).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from rtgp_lab.pipeline.frame import render
from rtgp_lab.reference.compare import clipped_primitives, compare
from rtgp_lab.reference.gl_derivatives import derivatives_gl, expression
from rtgp_lab.reference.tolerances import CONFORMANCE
from rtgp_lab.scene import builtin_scene
from rtgp_lab.scene.model import Camera, Material, MaterialProcedural, Mesh, Scene, State

EPS32 = float(np.finfo(np.float32).eps)


def with_pattern(scene: Scene, space: str) -> Scene:
    """``scene`` with every mesh unlit, shaded by filtered stripes of q = the coordinate."""
    mp = MaterialProcedural(pattern="stripes", space=space, scale=1.0)  # type: ignore[arg-type]
    meshes = tuple(replace(m, material=Material(shading="unlit", procedural=mp))
                   for m in scene.meshes)  # fmt: skip
    return replace(scene, meshes=meshes)


def random_scene(seed: int, n: int = 12) -> Scene:
    """Random perspective triangles with uvs (w from 1 to 8), identity camera, no culling."""
    rng = np.random.default_rng(seed)
    meshes = []
    for k in range(n):
        w = rng.uniform(1.0, 8.0, 3)
        xy = rng.uniform(-0.9, 0.9, (3, 2)) * w[:, None]
        z = rng.uniform(-0.9, 0.9) * w
        pos = np.column_stack([xy, z, w])
        uvs = rng.uniform(-3.0, 3.0, (3, 2))
        meshes.append(Mesh(f"t{k}", pos, np.array([[0, 1, 2]]), uvs=uvs))
    return Scene("random", Camera(np.eye(4), np.eye(4)), tuple(meshes), state=State(cull="none"))


def last_written(scene: Scene, width: int, height: int) -> dict[str, np.ndarray]:
    """Per pixel (row 0 at the top), the procedural_samples row of the last written fragment
    (−1: none) and its primitive, from a fragments trace."""
    frame = render(scene, width, height, trace="fragments")
    fr = frame.trace.table("fragments")
    merge = frame.trace.table("merge")
    ps = frame.trace.table("procedural_samples")
    row_of_frag = np.full(len(fr["frag_id"]), -1, dtype=np.int64)
    row_of_frag[ps["frag_id"]] = np.arange(len(ps["frag_id"]))
    sample = np.full((height, width), -1, dtype=np.int64)
    prim = np.full((height, width), -1, dtype=np.int64)
    written = merge["frag_id"][merge["written"]]  # in draw order: later ones overwrite
    rows = height - 1 - fr["y"][written]
    sample[rows, fr["x"][written]] = row_of_frag[written]
    prim[rows, fr["x"][written]] = fr["prim_id"][written]
    return {"sample": sample, "prim": prim, **{k: v for k, v in ps.items()}}


SCENES = {
    "textured": lambda: builtin_scene("textured"),
    "procedural": lambda: builtin_scene("procedural"),
    "default": lambda: builtin_scene("default"),
    "random-1": lambda: random_scene(1),
    "random-2": lambda: random_scene(2),
}


def corner_size(scene: Scene, space: str) -> np.ndarray:
    """(M,) per primitive, max |coordinate| over its corners (the scale of float32 errors)."""
    out = []
    for m in scene.meshes:
        if space == "uv":
            v = np.zeros((len(m.positions), 2)) if m.uvs is None else np.asarray(m.uvs)
        else:
            p = np.ones((len(m.positions), 4))
            p[:, : m.positions.shape[1]] = m.positions
            wp = p @ np.asarray(m.world_from_model).T
            v = wp[:, :3] / wp[:, 3:4]
        out.append(np.abs(v[m.indices]).max(axis=(1, 2)))
    return np.concatenate(out)


def tolerance(scene: Scene, space: str, prim: np.ndarray, d: np.ndarray) -> np.ndarray:
    """GL's float32 error on a derivative of a varying: twice the barycentric tolerance
    (docs/conformance.md R8, R3 for clipped triangles) times the coordinate's size, plus
    1e-3 of the derivative itself (a sliver's ill-conditioned float32 plane equations:
    measured 2.2e-4 on the worst triangle of random-1)."""
    bary = np.where(np.isin(prim, clipped_primitives(scene)), CONFORMANCE.clipped,
                    CONFORMANCE.bary_persp)  # fmt: skip
    return 2 * bary * corner_size(scene, space)[prim] + 1e-3 * np.abs(d).max(axis=1)


@pytest.mark.parametrize("name", sorted(SCENES))
def test_derivatives_of_varyings_equal_llvmpipe(name: str) -> None:
    """dFdx, dFdy of uv (where the meshes have uvs) and of the world position, per pixel whose
    last fragment is the same primitive in both (measured: within 1.5e-5 of the coordinate's
    size on the built-in scenes, 2e-4 on random slivers)."""
    scene = SCENES[name]()
    w, h = 160, 120
    gl = derivatives_gl(scene, w, h)
    has_uv = any(m.uvs is not None for m in scene.meshes)
    for space in ("uv", "world") if has_uv else ("world",):
        ours = last_written(with_pattern(scene, space), w, h)
        both = (ours["prim"] >= 0) & (ours["prim"] == gl.prim_id)
        assert both.sum() > 0.95 * (gl.prim_id >= 0).sum()
        i, prim = ours["sample"][both], ours["prim"][both]
        axes = "xy" if space == "uv" else "xyz"
        dx = np.stack([ours[f"dqdx_{c}"][i] for c in axes], 1)
        dy = np.stack([ours[f"dqdy_{c}"][i] for c in axes], 1)
        if space == "uv":
            gdx, gdy = gl.uv[both][:, :2], gl.uv[both][:, 2:]
        else:
            gdx, gdy = gl.world_dx[both], gl.world_dy[both]
        tol = tolerance(scene, space, prim, np.concatenate([dx, dy], axis=1))
        err = np.maximum(np.abs(dx - gdx).max(1), np.abs(dy - gdy).max(1))
        assert np.all(err <= tol), (space, float(np.max(err / tol)))


@pytest.mark.parametrize("name", sorted(SCENES))
def test_derivatives_of_a_nonlinear_expression_equal_llvmpipe(name: str) -> None:
    """e = sin(3x)·z + y² of the world position: ours is e(partner) − e(self) along the row
    (dFdx) and the column (dFdy) of the fragment's quad, from our interpolated positions, at
    pixels whose partner is drawn by the same primitive; equal to llvmpipe's dFdx(e), dFdy(e)
    within |∇e| times the positions' float32 error (as above) plus e's own rounding."""
    scene = SCENES[name]()
    w, h = 160, 120
    gl = derivatives_gl(scene, w, h)
    ours = last_written(with_pattern(scene, "world"), w, h)
    world = np.stack([ours["q_x"], ours["q_y"], ours["q_z"]], 1)
    e = expression(world)
    rows, cols = np.mgrid[0:h, 0:w]
    wy = h - 1 - rows  # window y (up)
    checked = 0
    for axis, k in (("x", 0), ("y", 1)):
        # The partner in the quad: x ^ 1 along a row, window y ^ 1 along a column.
        pr = rows if axis == "x" else h - 1 - (wy ^ 1)
        pc = (cols ^ 1) if axis == "x" else cols
        same = (ours["prim"] >= 0) & (ours["prim"] == gl.prim_id)
        same &= ours["prim"][pr, pc] == ours["prim"]
        same &= gl.prim_id[pr, pc] == gl.prim_id
        first = (cols % 2 == 0) if axis == "x" else (wy % 2 == 0)
        a, b = ours["sample"][same], ours["sample"][pr, pc][same]
        ours_d = np.where(first[same], e[b] - e[a], e[a] - e[b])
        gl_d = gl.expr[..., k][same]
        p = world[a]
        grad = 3 * np.abs(p[:, 2]) + 1 + 2 * np.abs(p[:, 1])
        dw = np.abs(world[b] - world[a])
        tol = grad * tolerance(scene, "world", ours["prim"][same], dw) + 8 * EPS32 * (
            np.abs(e[a]) + np.abs(p[:, 2]) + p[:, 1] ** 2
        )
        err = np.abs(ours_d - gl_d)
        assert np.all(err <= tol), (axis, float(np.max(err / tol)))
        checked += int(same.sum())
    assert checked > 1000


def test_llvmpipe_derivatives_are_fine_not_coarse() -> None:
    """On a perspective plane the two members of a quad's upper row have a dFdx different
    from the lower row's (fine), by far more than rounding."""
    scene = builtin_scene("procedural")
    gl = derivatives_gl(scene, 160, 120)
    upper, lower = gl.world_dx[0:120:2, :, 0], gl.world_dx[1:120:2, :, 0]  # rows: top first
    drawn = (gl.prim_id[0:120:2] >= 0) & (gl.prim_id[0:120:2] == gl.prim_id[1:120:2])
    rel = np.abs(upper - lower)[drawn] / (np.abs(lower[drawn]) + 1e-9)
    assert np.median(rel) > 1e-3


def test_compare_on_the_procedural_scene() -> None:
    """rtgp compare: coverage and primitive ids exact, every pixel within 1 LSB (the gates;
    procedural pixels are held to the untextured colour tolerance)."""
    cmp = compare(builtin_scene("procedural"), 320, 240)
    assert cmp.within_tolerance, cmp.failures
    assert cmp.coverage_mismatches == 0 and cmp.prim_mismatches == 0
    assert max(w.value for w in cmp.color_max) <= 1
