"""The CPU pipeline against OpenGL (Mesa llvmpipe): the gates of docs/conformance.md.

For each scene both renderers draw the same frame and we require:
    prim_id_cpu(p) = prim_id_gl(p) at every pixel p        (coverage and last writer, exact)
    |z_cpu(p) − z_gl(p)| ≤ CONFORMANCE.depth at every pixel
    |rgba_cpu(p) − rgba_gl(p)| ≤ CONFORMANCE.color (0 with blending: R15 llvmpipe mode)
    quantile_0.999 |b_cpu − b_gl| ≤ CONFORMANCE.bary_persp / bary_screen over covered
        pixels (CONFORMANCE.clipped for triangles that needed clipping)
where b_cpu are the barycentrics of the fragment the CPU wrote last at p (trace level
``fragments``) and b_gl those GL recorded (one-hot attributes, see reference/gl.py).

Scenes use an identity camera, so the (n, 4) positions are the clip coordinates both
pipelines rasterize, except the one test of a perspective camera. Hypothesis draws the
geometry with fixed seeds and a small number of examples (each costs a few milliseconds).
These tests never skip: without an llvmpipe context they fail and say why.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import rtgp_lab
from rtgp_lab.reference import CONFORMANCE, GLFrame, GLUnavailable, render_gl
from rtgp_lab.reference.compare import float32_slack, last_written
from rtgp_lab.scene.loader import scene_to_dict
from rtgp_lab.scene.model import Camera, Mesh, Scene, State

TOL = CONFORMANCE
W, H = 64, 48
I4 = np.eye(4).tolist()

FEW = settings(
    max_examples=30,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)


# --- scenes -------------------------------------------------------------------------------


def clip_scene(
    draws: list[np.ndarray],
    state: dict[str, Any] | None = None,
    colors: list[np.ndarray] | None = None,
) -> Scene:
    """A scene of one mesh per entry of ``draws``, given in clip space (identity camera).

    Args:
        draws: per draw, (m, 3, 4) clip coordinates of un-shared triangles.
        state: the ``[state]`` table.
        colors: per draw, (m, 3, 4) RGBA in [0, 1] (default: a colour per draw).
    """
    meshes = []
    for k, tri in enumerate(draws):
        m = len(tri)
        if colors is None:
            rgba = np.broadcast_to([0.2 + 0.3 * (k % 3), 0.9 - 0.2 * (k % 4), 0.5, 1.0], (m, 3, 4))
        else:
            rgba = colors[k]
        meshes.append(
            {
                "name": f"draw{k}",
                "positions": np.asarray(tri, dtype=np.float64).reshape(-1, 4).tolist(),
                "indices": np.arange(3 * m).reshape(m, 3).tolist(),
                "colors": np.asarray(rgba, dtype=np.float64).reshape(-1, 4).tolist(),
            }
        )
    d: dict[str, Any] = {"camera": {"view": I4, "projection": I4}, "mesh": meshes}
    if state:
        d["state"] = state
    return rtgp_lab.load_scene(d)


def ndc_triangles(ndc: np.ndarray, w: np.ndarray) -> np.ndarray:
    """(m, 3, 4) clip coordinates from (m, 3, 3) NDC and (m, 3) w: (x·w, y·w, z·w, w)."""
    return np.concatenate([ndc * w[..., None], w[..., None]], axis=-1)


def needs_clipping(tri: np.ndarray) -> bool:
    """Some vertex of (3, 4) ``tri`` is outside −w ≤ x, y, z ≤ w."""
    w = tri[:, 3:4]
    return not bool(np.all((tri[:, :3] >= -w) & (tri[:, :3] <= w)))


def clipped_primitives(scene: Scene) -> set[int]:
    """Global ids of the triangles that need clipping (clip coordinates in float64)."""
    cam = scene.camera
    out: set[int] = set()
    base = 0
    for mesh in scene.meshes:
        p = np.asarray(mesh.positions, dtype=np.float64)
        model = np.concatenate([p, np.ones((len(p), 1))], axis=1) if p.shape[1] == 3 else p
        clip = model @ (cam.clip_from_view @ cam.view_from_world @ mesh.world_from_model).T
        tris = clip[np.asarray(mesh.indices)]
        out |= {base + k for k, t in enumerate(tris) if needs_clipping(t)}
        base += len(mesh.indices)
    return out


# --- comparison ---------------------------------------------------------------------------


@dataclass(frozen=True)
class Comparison:
    """Both frames and the CPU's last written fragment at every pixel."""

    cpu: Any
    gl: GLFrame
    bary_cpu: dict[str, np.ndarray]  # "p", "b": (H, W, 3), NaN where nothing was written


def gl_frame(scene: Scene, width: int, height: int) -> GLFrame:
    try:
        return render_gl(scene, width, height, fragments=True)
    except GLUnavailable as exc:
        pytest.fail(f"the OpenGL reference is unavailable (EGL / llvmpipe): {exc}")


def compare(scene: Scene, width: int = W, height: int = H) -> Comparison:
    cpu = rtgp_lab.render(scene, width, height, trace="fragments")
    return Comparison(cpu, gl_frame(scene, width, height), last_written(cpu))


def pixels(mask: np.ndarray, *images: tuple[str, np.ndarray], limit: int = 8) -> str:
    """Describe the first ``limit`` pixels of ``mask`` with the named images' values."""
    rows, cols = np.nonzero(mask)
    lines = [f"{len(rows)} pixels differ, first ones (row, col):"]
    for r, c in list(zip(rows.tolist(), cols.tolist(), strict=True))[:limit]:
        values = ", ".join(f"{name}={np.asarray(img[r, c]).tolist()}" for name, img in images)
        lines.append(f"  ({r}, {c}): {values}")
    return "\n".join(lines)


def assert_coverage(c: Comparison) -> None:
    """prim_id images equal pixel for pixel (coverage, tie rule, depth order, ids)."""
    assert c.gl.prim_id is not None
    cpu_id, gl_id = c.cpu.prim_id.astype(np.int64), c.gl.prim_id.astype(np.int64)
    bad = cpu_id != gl_id
    assert not bad.any(), "coverage: " + pixels(bad, ("cpu", cpu_id), ("gl", gl_id))


def within_quantile(err: np.ndarray, tol: float) -> bool:
    """The 99.9th-percentile gate on a finite sample: at most ⌈(1 − q)·n⌉ values above tol.

    (With n < 1000 pixels an interpolated quantile would be the maximum itself.)
    """
    allowed = int(np.ceil((1.0 - TOL.quantile) * len(err)))
    return int((err > tol).sum()) <= allowed


def assert_depth(c: Comparison, clipped_prims: set[int]) -> None:
    """Window depth within TOL.depth at every pixel of an unclipped triangle (R4, R8), once
    GL's float32 error on thin triangles (reference.compare.float32_slack) is allowed for.

    At pixels of clipped triangles the R3 bound applies at the 99.9th percentile: llvmpipe
    interpolates z on each clipped piece's own float32 plane equation, and a thin piece
    can carry an error of a few 1e-5 (measured: 3.1e-5 against the closed form at a pixel
    where the CPU was within 2e-7).
    """
    diff = np.abs(c.cpu.depth.astype(np.float64) - c.gl.depth.astype(np.float64))
    clipped = np.isin(c.gl.prim_id, list(clipped_prims)) & (c.gl.prim_id >= 0)
    _, slack = float32_slack(c.cpu, c.bary_cpu["piece"], TOL.conditioning)
    bad = (diff - slack > TOL.depth) & ~clipped
    assert not bad.any(), "depth: " + pixels(
        bad, ("cpu", c.cpu.depth), ("gl", c.gl.depth), ("prim", c.gl.prim_id)
    )
    if clipped.any():
        assert within_quantile(diff[clipped], TOL.clipped), "depth of clipped triangles: " + (
            pixels(clipped & (diff > TOL.clipped), ("cpu", c.cpu.depth), ("gl", c.gl.depth))
        )


def assert_color(c: Comparison, tol: int = TOL.color) -> None:
    diff = np.abs(c.cpu.color.astype(np.int64) - c.gl.color.astype(np.int64)).max(-1)
    bad = diff > tol
    assert not bad.any(), f"colour (tolerance {tol}): " + pixels(
        bad, ("cpu", c.cpu.color), ("gl", c.gl.color), ("prim", c.gl.prim_id)
    )


def assert_barycentrics(
    c: Comparison, clipped_prims: set[int] | frozenset[int] = frozenset()
) -> None:
    """At the 99.9th percentile over covered pixels; clipped primitives use the R3 bound.

    Screen-space barycentrics are compared only for primitives without clipping (for a
    clipped triangle they depend on how each implementation interpolates new vertices).
    GL's own float32 error on thin triangles (reference.compare.float32_slack) comes off
    the differences first.
    """
    assert c.gl.prim_id is not None and c.gl.bary_persp is not None
    assert c.gl.bary_screen is not None
    ids = c.gl.prim_id
    covered = ids >= 0
    clipped = covered & np.isin(ids, list(clipped_prims))
    plain = covered & ~clipped
    for key, gl_img, tol, mask in (
        ("p", c.gl.bary_persp, TOL.bary_persp, plain),
        ("b", c.gl.bary_screen, TOL.bary_screen, plain),
        ("p", c.gl.bary_persp, TOL.clipped, clipped),
    ):
        if not mask.any():
            continue
        slack, _ = float32_slack(c.cpu, c.bary_cpu["piece"], TOL.conditioning)
        full = np.maximum(np.abs(c.bary_cpu[key] - gl_img).max(-1) - slack, 0.0)
        err = full[mask]
        assert not np.isnan(err).any(), "a covered pixel has no written CPU fragment"
        q = float(np.quantile(err, TOL.quantile))
        assert within_quantile(err, tol), (
            f"barycentrics {key}: 99.9th percentile {q:.3g} > {tol:g} over {mask.sum()} "
            "pixels; those above: "
            + pixels(
                mask & (full > tol),
                ("cpu", c.bary_cpu[key]),
                ("gl", gl_img),
                ("prim", ids),
            )
        )


def assert_conformant(
    scene: Scene,
    width: int = W,
    height: int = H,
    color_tol: int = TOL.color,
    clipped_prims: set[int] | None = None,
) -> Comparison:
    """All four gates on one scene."""
    if clipped_prims is None:
        clipped_prims = clipped_primitives(scene)
    c = compare(scene, width, height)
    assert_coverage(c)
    assert_depth(c, clipped_prims)
    assert_color(c, color_tol)
    assert_barycentrics(c, clipped_prims)
    return c


# --- strategies ---------------------------------------------------------------------------

# NDC inside the viewport (nothing clipped), w in [0.5, 8] as in docs/conformance.md's cross-checks.
ndc_inside = st.floats(-1.0, 1.0, allow_nan=False)
z_inside = st.floats(-0.95, 0.95, allow_nan=False)
w_range = st.floats(0.5, 8.0, allow_nan=False)


@st.composite
def perspective_triangles(draw: Any, m_max: int = 6, spread: float = 1.0) -> np.ndarray:
    """(m, 3, 4) triangles with x/w, y/w in ±spread, z/w in ±0.95, w in [0.5, 8]."""
    m = draw(st.integers(1, m_max))
    xy = draw(hnp.arrays(np.float64, (m, 3, 2), elements=ndc_inside)) * spread
    z = draw(hnp.arrays(np.float64, (m, 3, 1), elements=z_inside))
    w = draw(hnp.arrays(np.float64, (m, 3), elements=w_range))
    return ndc_triangles(np.concatenate([xy, z], axis=-1), w)


@st.composite
def lattice_triangles(draw: Any, m_max: int = 8) -> np.ndarray:
    """Vertices on the half-pixel lattice of the W x H window, w a power of two (exact)."""
    m = draw(st.integers(1, m_max))
    xw = draw(hnp.arrays(np.int64, (m, 3), elements=st.integers(0, 2 * W))) / 2.0
    yw = draw(hnp.arrays(np.int64, (m, 3), elements=st.integers(0, 2 * H))) / 2.0
    w = 2.0 ** draw(hnp.arrays(np.int64, (m, 3), elements=st.integers(-1, 3)))
    z = draw(hnp.arrays(np.float64, (m, 3), elements=z_inside))
    ndc = np.stack([xw / (W / 2) - 1.0, yw / (H / 2) - 1.0, z], axis=-1)
    return ndc_triangles(ndc, w)


@st.composite
def crossing_triangles(draw: Any) -> np.ndarray:
    """Triangles with one or two vertices in front of the near plane (z < −w), behind the
    far plane (z > w), or with w ≤ 0; the others inside, x/y possibly off-screen."""
    tris = draw(perspective_triangles(m_max=4, spread=1.5))
    for tri in tris:
        for k in draw(st.lists(st.integers(0, 2), min_size=1, max_size=2, unique=True)):
            kind = draw(st.sampled_from(["near", "far", "w"]))
            if kind == "near":
                tri[k, 2] = -tri[k, 3] * draw(st.floats(1.01, 4.0))
            elif kind == "far":
                tri[k, 2] = tri[k, 3] * draw(st.floats(1.01, 4.0))
            else:
                tri[k, 3] = -draw(st.floats(0.0, 3.0))
    return tris


# --- the gates ------------------------------------------------------------------------------


@FEW
@given(tris=perspective_triangles())
def test_random_perspective_triangles(tris: np.ndarray) -> None:
    """Depth-tested random triangles, w in [0.5, 8]: all four gates."""
    assert_conformant(clip_scene([tris]))


@FEW
@given(tris=lattice_triangles())
def test_half_pixel_lattice_triangles_with_additive_counts(tris: np.ndarray) -> None:
    """Ties on the half-pixel lattice; additive 1/255 per fragment counts the writes."""
    colors = [np.full((len(tris), 3, 4), 1 / 255)]
    state = {"depth_test": "false", "blend": "additive"}
    assert_conformant(clip_scene([tris], state, colors), color_tol=0)


@FEW
@given(tris=crossing_triangles())
def test_near_plane_and_w_nonpositive_crossings(tris: np.ndarray) -> None:
    """Triangles that need near/far clipping or have w ≤ 0 vertices (R2, R3)."""
    assert_conformant(clip_scene([tris], {"depth_test": "always"}))


@FEW
@given(tris=perspective_triangles(m_max=3, spread=4.0))
def test_large_triangles_beyond_the_viewport(tris: np.ndarray) -> None:
    """Vertices up to 4x outside a 160x120 window: triangles of hundreds of pixels, x/y
    clipping, 64-bit edge functions."""
    assert_conformant(clip_scene([tris * np.array([3.0, 3.0, 1.0, 1.0])]), 160, 120)


def test_triangles_crossing_the_viewport_edge() -> None:
    """Vertices just outside the viewport (|x/w| or |y/w| in (1, 2)): llvmpipe clips x and y
    at ±w here (no guard band with a depth buffer or several colour buffers), and the new
    vertices move the clipped edges by a fraction of a sub-pixel, which flips the odd pixel
    centre. Additive 1/255 per fragment makes every fragment count, not only the last."""
    rng = np.random.default_rng(64)
    for _ in range(6):
        m = 50
        centre = rng.uniform(-1.6, 1.6, (m, 1, 2))
        xy = centre + rng.uniform(-0.6, 0.6, (m, 3, 2))
        z = rng.uniform(-0.9, 0.9, (m, 3, 1))
        tris = ndc_triangles(np.concatenate([xy, z], axis=-1), rng.uniform(0.5, 8.0, (m, 3)))
        colors = [np.full((m, 3, 4), 1 / 255)]
        state = {"depth_test": "false", "blend": "additive"}
        assert_conformant(clip_scene([tris], state, colors), color_tol=0)


def test_slivers_with_zero_snapped_area_draw_nothing() -> None:
    """Float area > 0 but all three vertices snap onto one line: no fragments (R5)."""
    # Window x = 10.5 + k·s and y = 20.5 + k·s·(1 + ε): collinear after 8-bit snapping.
    slivers = []
    for s, eps in ((3.0, 1e-4), (17.0, 2e-5), (0.5, 1e-3), (40.0, 3e-6)):
        xw = np.array([10.5, 10.5 + s, 10.5 + 2 * s])
        yw = np.array([20.5, 20.5 + s, 20.5 + 2 * s * (1 + eps)])
        assert (xw[1] - xw[0]) * (yw[2] - yw[0]) - (xw[2] - xw[0]) * (yw[1] - yw[0]) != 0
        ndc = np.stack([xw / (W / 2) - 1, yw / (H / 2) - 1, np.zeros(3)], axis=-1)
        slivers.append(ndc_triangles(ndc, np.ones(3)))
    c = assert_conformant(clip_scene([np.array(slivers)]))
    assert np.all(c.gl.prim_id == -1)


@pytest.mark.parametrize("value", [np.nan, np.inf, -np.inf, 0.0, -1.0, 1e-30, 1e30])
def test_non_finite_and_degenerate_w_vertices(value: float) -> None:
    """NaN / inf / w ≤ 0 in any coordinate: no crash, coverage equals GL's.

    The loader rejects non-finite numbers, so the scene is built from the model directly.
    """
    base = np.array([[-0.5, -0.5, 0.0, 1.0], [0.6, -0.4, 0.2, 1.0], [0.1, 0.7, -0.2, 1.0]])
    for corner in range(3):
        tris = []
        for coord in range(4):
            tri = base.copy()
            tri[corner, coord] = value
            tris.append(tri)
        mesh = Mesh(
            name="bad",
            positions=np.concatenate(tris),
            indices=np.arange(12).reshape(4, 3),
            colors=np.tile([0.3, 0.6, 0.9, 1.0], (12, 1)),
        )
        scene = Scene(
            "bad", Camera(np.eye(4), np.eye(4)), (mesh,), state=State(depth_test="always")
        )
        with np.errstate(all="ignore"):
            cpu = rtgp_lab.render(scene, W, H)
        gl = gl_frame(scene, W, H)
        assert gl.prim_id is not None
        bad = cpu.prim_id != gl.prim_id
        assert not bad.any(), f"value {value}, corner {corner}: " + pixels(
            bad, ("cpu", cpu.prim_id), ("gl", gl.prim_id)
        )


@pytest.mark.parametrize(
    "depth_test", ["less", "lequal", "greater", "gequal", "equal", "notequal", "always", "never"]
)
def test_overlapping_depth_tested_draws(depth_test: str) -> None:
    """Three overlapping draws under each depth function, with a coplanar pair (ties)."""
    rng = np.random.default_rng(123)
    draws = []
    for _ in range(3):
        ndc = np.concatenate(
            [rng.uniform(-1, 1, (6, 3, 2)), rng.uniform(-0.8, 0.8, (6, 3, 1))], axis=-1
        )
        draws.append(ndc_triangles(ndc, rng.uniform(0.5, 8.0, (6, 3))))
    draws.append(draws[0].copy())  # the same triangles again: equal depths
    clear = 0.6 if depth_test in ("greater", "gequal") else 1.0
    state = {"depth_test": depth_test, "clear_depth": clear}
    assert_conformant(clip_scene(draws, state))
    assert_conformant(clip_scene(draws, {**state, "depth_write": False}))


@pytest.mark.parametrize("blend", ["alpha", "additive"])
def test_blending_is_exact(blend: str) -> None:
    """R15 llvmpipe mode: blended RGBA8 equal bit for bit."""
    rng = np.random.default_rng(7 if blend == "alpha" else 8)
    draws, colors = [], []
    for _ in range(4):
        ndc = np.concatenate(
            [rng.uniform(-1.1, 1.1, (5, 3, 2)), rng.uniform(-0.9, 0.9, (5, 3, 1))], axis=-1
        )
        draws.append(ndc_triangles(ndc, rng.uniform(0.5, 8.0, (5, 3))))
        colors.append(rng.uniform(0.0, 1.0, (5, 3, 4)))
    state = {"depth_test": "false", "blend": blend, "clear_color": [0.2, 0.4, 0.6, 0.5]}
    assert_conformant(clip_scene(draws, state, colors), color_tol=0)


@pytest.mark.parametrize("cull", ["back", "front"])
def test_face_culling(cull: str) -> None:
    """Both windings in one draw; facing decided on the snapped area (R5)."""
    rng = np.random.default_rng(31)
    ndc = np.concatenate(
        [rng.uniform(-1.2, 1.2, (20, 3, 2)), rng.uniform(-0.9, 0.9, (20, 3, 1))], axis=-1
    )
    tris = ndc_triangles(ndc, rng.uniform(0.5, 8.0, (20, 3)))
    c = assert_conformant(clip_scene([tris], {"cull": cull, "depth_test": "lequal"}))
    assert (c.gl.prim_id >= 0).any()


def test_perspective_camera_scene() -> None:
    """A look-at camera and a perspective projection over quads at several depths.

    Clip coordinates now come out of each pipeline's own float32 vertex transform.
    """
    quads = []
    for k, (cx, cy, cz, size) in enumerate(
        [(0.0, 0.0, 0.0, 2.0), (0.6, 0.3, -1.5, 1.5), (-0.7, -0.2, 1.2, 1.0), (0.1, 0.9, 0.4, 3.0)]
    ):
        h = size / 2
        corners = [
            [cx - h, cy - h, cz],
            [cx + h, cy - h, cz],
            [cx + h, cy + h, cz + 0.3 * k],
            [cx - h, cy + h, cz + 0.3 * k],
        ]
        quads.append(
            {
                "name": f"quad{k}",
                "positions": corners,
                "indices": [[0, 1, 2], [0, 2, 3]],
                "colors": [[0.2 * k, 0.5, 1.0 - 0.2 * k, 1.0]] * 4,
            }
        )
    camera = {
        "eye": [0.7, 0.4, 5.0],
        "target": [0.0, 0.0, 0.0],
        "up": [0.0, 1.0, 0.0],
        "fovy": 50.0,
        "near": 0.5,
        "far": 20.0,
        "aspect": W / H,
    }
    scene = rtgp_lab.load_scene({"camera": camera, "mesh": quads})
    assert_conformant(scene)


@pytest.mark.parametrize("shading", ["flat", "gouraud", "lambert", "blinn_phong"])
def test_lit_shading_modes(shading: str) -> None:
    """A lit icosphere-like fan under a perspective camera: colour within 1/255."""
    camera = {
        "eye": [0.0, 0.5, 3.0],
        "target": [0.0, 0.0, 0.0],
        "up": [0.0, 1.0, 0.0],
        "fovy": 45.0,
        "near": 0.5,
        "far": 10.0,
        "aspect": W / H,
    }
    mesh = {
        "name": "ball",
        "primitive": "icosphere",
        "subdivisions": 1,
        "material": {
            "shading": shading,
            "color": [0.8, 0.5, 0.3, 1.0],
            "specular": 0.6,
            "shininess": 16.0,
        },
    }
    lights = [
        {"kind": "directional", "direction": [-0.4, -0.6, -0.7], "color": [1.0, 0.9, 0.8]},
        {"kind": "point", "position": [1.5, 1.0, 2.0], "intensity": 0.8},
    ]
    scene = rtgp_lab.load_scene(
        {"camera": camera, "mesh": [mesh], "light": lights, "state": {"cull": "back"}}
    )
    assert_conformant(scene)


def test_stencil() -> None:
    """Stencil EQUAL 0 with INCR on pass: later draws only where earlier ones did not."""
    rng = np.random.default_rng(5)
    draws = []
    for _ in range(3):
        ndc = np.concatenate(
            [rng.uniform(-1, 1, (4, 3, 2)), rng.uniform(-0.9, 0.9, (4, 3, 1))], axis=-1
        )
        draws.append(ndc_triangles(ndc, rng.uniform(0.5, 8.0, (4, 3))))
    stencil = {"enabled": True, "func": "equal", "ref": 0, "depth_pass": "incr"}
    scene = clip_scene(draws, {"depth_test": "always", "stencil": stencil})
    c = assert_conformant(scene)
    assert np.array_equal(c.cpu.stencil, c.gl.stencil)


def _with_draw_states(scene: Scene, states: list[dict[str, Any] | None]) -> Scene:
    """The same scene with a ``state`` table on each mesh (None: the scene's)."""
    d = scene_to_dict(scene)
    for mesh, state in zip(d["mesh"], states, strict=True):
        mesh.pop("state", None)
        if state is not None:
            mesh["state"] = state
    return rtgp_lab.load_scene(d)


def test_per_draw_state_opaque_then_transparent() -> None:
    """GL state changes between draws: opaque depth-tested draws, then alpha-blended ones
    without depth writes, then a back-face-culled draw: equal to GL pixel for pixel."""
    rng = np.random.default_rng(11)
    draws = []
    for _ in range(4):
        ndc = np.concatenate(
            [rng.uniform(-1, 1, (5, 3, 2)), rng.uniform(-0.9, 0.9, (5, 3, 1))], axis=-1
        )
        draws.append(ndc_triangles(ndc, rng.uniform(0.5, 8.0, (5, 3))))
    # Unorm8 values a quarter step off the rounding ties: GL interpolates colour in float32
    # and a value at k + ½ may round either way (±1, then amplified by blending).
    unorm = [[230, 51, 26, 255], [26, 204, 51, 255], [51, 77, 230, 102], [255, 255, 0, 179]]
    colors = [np.broadcast_to((np.array(c) + 0.25) / 255.25, (5, 3, 4)) for c in unorm]
    base = clip_scene(draws, colors=colors)
    transparent = {"blend": "alpha", "depth_write": False}
    scene = _with_draw_states(base, [None, None, transparent, {"cull": "back", **transparent}])
    c = assert_conformant(scene)
    assert c.cpu.counters["triangles_culled"] > 0


def test_per_draw_stencil_mask() -> None:
    """Draw 0 writes stencil 1 where it covers (without depth writes); draw 1 is drawn only
    where stencil = 1 (a mask), draw 2 only where it is not."""
    rng = np.random.default_rng(12)
    draws = []
    for _ in range(3):
        ndc = np.concatenate(
            [rng.uniform(-1, 1, (4, 3, 2)), rng.uniform(-0.9, 0.9, (4, 3, 1))], axis=-1
        )
        draws.append(ndc_triangles(ndc, rng.uniform(0.5, 8.0, (4, 3))))
    write = {
        "depth_write": False,
        "stencil": {"enabled": True, "func": "always", "ref": 1, "depth_pass": "replace"},
    }
    inside = {"depth_test": "always", "stencil": {"enabled": True, "func": "equal", "ref": 1}}
    outside = {"depth_test": "always", "stencil": {"enabled": True, "func": "notequal", "ref": 1}}
    scene = _with_draw_states(clip_scene(draws), [write, inside, outside])
    c = assert_conformant(scene)
    assert np.array_equal(c.cpu.stencil, c.gl.stencil)
    assert c.cpu.counters["stencil_fail"] > 0
