"""3D pictures with pyvista, off-screen (VTK picks EGL when there is no display).

    world_picture(trace, prim, vertex)   world space: the meshes, the camera's frustum (far
                                         face pulled in to the scene), the eye, the selection
    ndc_picture(trace, prim)             NDC: the canonical view volume [−1, 1]³, the frame's
                                         triangles in front of the eye, and one triangle
                                         before (red, where w > 0) and after (green) clipping

Both return (H, W, 3) uint8 images, row 0 at the top. NDC is left-handed (x right, y up,
z into the screen); the NDC picture draws (x, y, −z) so that, seen from in front of the near
face, x still runs to the right and y up, as in the framebuffer.
"""

from __future__ import annotations

import numpy as np

from rtgp_lab.snapshot.geometry import (
    FRUSTUM_EDGES,
    SceneGeometry,
    clipping,
    culled_geometry,
    default_prim,
    scene_geometry,
    truncated_frustum,
    view_depths,
)
from rtgp_lab.trace.trace import Trace

BACKGROUND = (0.12, 0.12, 0.14)
SELECTED = (1.0, 0.85, 0.1)
#: The colour of the draws culled before the vertex stage.
CULLED = (0.5, 0.5, 0.5)
FLIP_Z = np.array([1.0, 1.0, -1.0])


def _plotter(size: tuple[int, int]):
    import pyvista as pv
    from vtkmodules.vtkCommonCore import vtkLogger

    # Headless, VTK tries an X display before EGL and logs "bad X server connection" on the
    # way: noise, not a fault (the picture is made either way).
    vtkLogger.SetStderrVerbosity(vtkLogger.VERBOSITY_ERROR)
    plotter = pv.Plotter(off_screen=True, window_size=list(size))
    plotter.background_color = pv.Color(BACKGROUND)
    return plotter


def _bounds(pts: np.ndarray) -> tuple[float, float, float, float, float, float]:
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    return (lo[0], hi[0], lo[1], hi[1], lo[2], hi[2])


def _faces(tris: np.ndarray) -> np.ndarray:
    """(n, 3) indices -> VTK's flat [3, i, j, k, 3, ...] cell array."""
    return np.hstack([np.full((len(tris), 1), 3), tris]).astype(np.int64).ravel()


def _lines(points: np.ndarray, pairs: tuple[tuple[int, int], ...] | np.ndarray):
    import pyvista as pv

    pairs = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    cells = np.hstack([np.full((len(pairs), 1), 2), pairs]).ravel()
    return pv.PolyData(np.asarray(points, dtype=np.float64), lines=cells)


def _polyline(points: np.ndarray):
    n = len(points)
    return _lines(points, np.stack([np.arange(n - 1), np.arange(1, n)], axis=1))


def _screenshot(plotter, size: tuple[int, int]) -> np.ndarray:
    try:
        img = plotter.screenshot(return_img=True, window_size=list(size))
    finally:
        plotter.close()
    return np.ascontiguousarray(np.asarray(img)[:, :, :3], dtype=np.uint8)


def _mesh_labels(plotter, trace: Trace, geo: SceneGeometry) -> None:
    """Each mesh's name at the middle of its vertices (world space)."""
    draw = np.asarray(trace.table("vertices")["draw_id"])
    names = [m.name for m in trace.scene().meshes]
    at, text = [], []
    for d, name in enumerate(names):
        pts = geo.points[draw == d]
        if len(pts):
            at.append((pts.min(axis=0) + pts.max(axis=0)) / 2)
            text.append(name)
    if at:
        plotter.add_point_labels(
            np.array(at), text, font_size=11, text_color=(1.0, 0.95, 0.6), shape=None,
            show_points=False, always_visible=True,
        )  # fmt: skip


def _scene_mesh(geo: SceneGeometry):
    import pyvista as pv

    mesh = pv.PolyData(geo.points, faces=_faces(geo.faces))
    mesh.point_data["rgb"] = geo.colors
    return mesh


def world_picture(
    trace: Trace,
    prim: int | None = None,
    vertex: int | None = None,
    size: tuple[int, int] = (800, 600),
) -> np.ndarray:
    """World space with the camera frustum and the selection highlighted; the draws culled
    before the vertex stage greyed."""
    import pyvista as pv

    geo = scene_geometry(trace)
    corners, shown, far = truncated_frustum(geo)
    plotter = _plotter(size)
    if len(geo.faces):
        plotter.add_mesh(
            _scene_mesh(geo), scalars="rgb", rgb=True, show_edges=True, edge_color=(0.3, 0.3, 0.3)
        )
    culled, culled_points, culled_faces = culled_geometry(trace)
    if len(culled_faces):
        plotter.add_mesh(pv.PolyData(culled_points, faces=_faces(culled_faces)), color=CULLED,
                         opacity=0.5)  # fmt: skip
    # The frustum: translucent side faces and its twelve edges; the eye as a dot.
    sides = np.array([[0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7], [4, 5, 6, 7]])
    quads = np.hstack([np.full((len(sides), 1), 4), sides]).ravel()
    plotter.add_mesh(pv.PolyData(corners, faces=quads), color=(0.5, 0.7, 1.0), opacity=0.12)
    plotter.add_mesh(_lines(corners, FRUSTUM_EDGES), color=(0.6, 0.8, 1.0), line_width=2)
    plotter.add_mesh(
        _lines(np.vstack([geo.eye, corners[4:]]), ((0, 1), (0, 2), (0, 3), (0, 4))),
        color=(0.6, 0.8, 1.0),
        line_width=1,
        opacity=0.5,
    )
    extent = float(np.ptp(np.vstack([geo.points, corners]), axis=0).max()) or 1.0
    plotter.add_mesh(pv.Sphere(radius=0.006 * extent, center=geo.eye), color="white")
    plotter.add_point_labels(
        np.array([geo.eye]),
        ["eye"],
        font_size=12,
        text_color="white",
        shape=None,
        show_points=False,
        always_visible=True,
    )
    _mesh_labels(plotter, trace, geo)
    plotter.add_axes(xlabel="x", ylabel="y", zlabel="z", line_width=2)  # world axes, corner
    label = "world space · camera frustum"
    if len(culled):
        label += f" · {len(culled)} culled draws greyed"
    # Where the picture is taken from: the camera's right, above and a little behind.
    world_from_view = np.linalg.inv(geo.view_from_world)
    right, up, back = world_from_view[:3, 0], world_from_view[:3, 1], world_from_view[:3, 2]
    direction = 1.0 * right + 0.55 * up + 0.6 * back
    direction /= np.linalg.norm(direction)
    if prim is not None and 0 <= prim < len(geo.faces):
        tri = geo.points[geo.faces[prim]]
        # Lift the highlight off its triangle towards the viewer (no z-fighting).
        normal = np.cross(tri[1] - tri[0], tri[2] - tri[0])
        normal /= np.linalg.norm(normal) or 1.0
        tri = tri + 0.004 * extent * normal * np.sign(normal @ direction or 1.0)
        plotter.add_mesh(pv.PolyData(tri, faces=_faces(np.array([[0, 1, 2]]))), color=SELECTED)
        plotter.add_mesh(_lines(tri, ((0, 1), (1, 2), (2, 0))), color=SELECTED, line_width=5)
        label += f" · triangle {prim} highlighted"
    if vertex is not None and 0 <= vertex < len(geo.points):
        plotter.add_mesh(
            pv.Sphere(radius=0.008 * extent, center=geo.points[vertex]), color=SELECTED
        )
        label += f" · vertex {vertex}"
    label += f"\nfar face drawn at view depth {shown:.3g} (far plane {far:.3g})"
    plotter.add_text(label, font_size=9, color="white")
    # Frame the drawn frustum and what lies inside its depth (a huge floor may run off).
    depth = view_depths(geo)
    near_enough = geo.points[(depth > 0) & (depth <= shown)]
    pts = np.vstack([near_enough, corners, geo.eye])
    centre = (pts.min(axis=0) + pts.max(axis=0)) / 2
    extent = float(np.ptp(pts, axis=0).max()) or 1.0
    plotter.camera_position = [tuple(centre + extent * direction), tuple(centre), tuple(up)]
    plotter.reset_camera(bounds=_bounds(pts))
    plotter.camera.zoom(1.1)
    return _screenshot(plotter, size)


def ndc_picture(trace: Trace, prim: int | None = None, size: tuple[int, int] = (800, 600)):
    """NDC with the canonical view volume and one triangle before and after clipping."""
    import pyvista as pv

    prim = default_prim(trace) if prim is None else prim
    geo = scene_geometry(trace)
    v = trace.table("vertices")
    plotter = _plotter(size)
    cube = pv.Box(bounds=(-1, 1, -1, 1, -1, 1))
    # NDC is drawn as (x, y, −z): the axes say so.
    plotter.add_axes(xlabel="x", ylabel="y", zlabel="-z", line_width=2)
    plotter.add_mesh(cube, color=(0.5, 0.7, 1.0), opacity=0.08)
    plotter.add_mesh(cube.extract_all_edges(), color=(0.6, 0.8, 1.0), line_width=2)
    ndc = np.stack([v[f"ndc_{c}"] for c in "xyz"], axis=1).astype(np.float64)
    # The frame's triangles with every corner in front of the eye and near the volume.
    ok = np.asarray(v["clip_w"] > 0) & np.asarray((np.abs(ndc) <= 3.0).all(axis=1))
    keep = ok[geo.faces].all(axis=1) if len(geo.faces) else np.zeros(0, dtype=bool)
    if keep.any():
        mesh = pv.PolyData(ndc * FLIP_Z, faces=_faces(geo.faces[keep]))
        mesh.point_data["rgb"] = geo.colors
        plotter.add_mesh(mesh, scalars="rgb", rgb=True, opacity=0.35)
    label = "NDC · canonical view volume [-1, 1]³ (z into the screen)"
    if 0 <= prim < len(geo.faces):
        c = clipping(trace, prim)
        for edge in c.edges_ndc:
            plotter.add_mesh(_polyline(edge * FLIP_Z), color=(0.95, 0.25, 0.25), line_width=4)
        if len(c.pieces_ndc):
            n = len(c.pieces_ndc)
            pts = c.pieces_ndc.reshape(-1, 3) * FLIP_Z
            tris = np.arange(3 * n).reshape(n, 3)
            plotter.add_mesh(
                pv.PolyData(pts, faces=_faces(tris)),
                color=(0.2, 0.85, 0.35),
                show_edges=True,
                edge_color="white",
                line_width=2,
                opacity=0.85,
            )
        if len(c.new_ndc):
            plotter.add_mesh(
                pv.PolyData(c.new_ndc * FLIP_Z),
                color=(0.2, 0.9, 0.95),
                point_size=14,
                render_points_as_spheres=True,
            )
        label += (
            f"\ntriangle {prim}: red before clipping (where w > 0), green the "
            f"{len(c.pieces_ndc)} piece(s) after, cyan the {len(c.new_ndc)} new vertices"
        )
        if c.made > len(c.new_ndc):
            # The clipping table lists every vertex the clipper made; those with w <= 0 lie
            # outside the near or far plane (z >= -w and z <= w cannot both hold), so a later
            # plane cuts them away: they reach no piece and have no NDC point to draw.
            label += (
                f" (the clipping table's {c.made} new rows include "
                f"{c.made - len(c.new_ndc)} with w ≤ 0, cut away by a later plane)"
            )
    plotter.add_text(label, font_size=9, color="white")
    # In front of the near face (z = −1, drawn at +1), to the right and above.
    plotter.camera_position = [(2.4, 2.0, 5.2), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0)]
    return _screenshot(plotter, size)
