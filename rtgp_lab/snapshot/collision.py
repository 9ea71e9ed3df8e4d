"""A 3D picture of one step of a recorded collision world (pyvista, off-screen).

    picture = collision_picture(trace, step=42, pair=(3, 7), view="world")
    picture.image                       # (H, W, 3) uint8, row 0 at the top
    picture.pixels(points)              # (m, 2) (x, row) where world points (m, 3) land

What it draws, at the poses the step's detection used (``WorldTrace.poses``):

    bodies          boxes, spheres and meshes; static bodies grey; the selected pair's two
                    bodies translucent, so that what lies inside them shows
    AABBs           every dynamic body's recorded AABB as a thin wireframe ("world" view)
    the pair        its two AABBs in the colour of the phase that decided it (FATE_COLOURS),
                    with the volume that dropped it: the bounding spheres (three great
                    circles each) or the OBBs; drawn over everything
    contacts        every contact point of the step (red) and its normal, from A to B, as
                    a white arrow; drawn over everything, so a contact inside a body shows

Views: ``world`` frames every body smaller than the ground; ``pair`` frames the selected
pair. The camera looks from the right, above and in front (+x, +y, +z), y up.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rtgp_lab.collision.bodies import Body
from rtgp_lab.collision.fates import (
    FATE_APART,
    FATE_BROAD,
    FATE_CONTACT,
    FATE_OBBS,
    FATE_SPHERES,
    FATE_STATIC,
    FATES,
    StepPairs,
    step_pairs,
    volumes_at,
    world_obbs,
)
from rtgp_lab.collision.reasons import AXES, OBB_AXIS_NAMES, box_corners
from rtgp_lab.collision.record import WorldTrace
from rtgp_lab.geometry import quat_to_matrix
from rtgp_lab.snapshot.pictures import _bounds, _faces, _lines, _plotter, _screenshot

COLLISION_VIEWS: tuple[str, ...] = ("world", "pair")

#: Fate code -> the colour of the selected pair's volumes (RGB in [0, 1]).
FATE_COLOURS: dict[int, tuple[float, float, float]] = {
    FATE_BROAD: (0.35, 0.55, 1.0),
    FATE_SPHERES: (1.0, 0.55, 0.1),
    FATE_OBBS: (0.95, 0.3, 0.95),
    FATE_STATIC: (0.75, 0.75, 0.75),
    FATE_APART: (1.0, 0.9, 0.15),
    FATE_CONTACT: (0.2, 0.95, 0.4),
}
CONTACT = (1.0, 0.1, 0.1)
NORMAL = (1.0, 1.0, 1.0)
AABB = (0.55, 0.6, 0.65)
STATIC = (0.42, 0.42, 0.45)
KIND_COLOURS = {"box": (0.8, 0.62, 0.4), "sphere": (0.45, 0.7, 0.95), "mesh": (0.7, 0.55, 0.85)}
#: Where the camera looks from (unit vector from the framed centre).
DIRECTION = np.array([0.7, 1.1, 1.0]) / np.linalg.norm([0.7, 1.1, 1.0])
#: A body whose AABB's largest edge exceeds this many times the median body's is left out
#: of the "world" framing (the ground would otherwise shrink everything else to dots).
FRAME_OUTLIER = 4.0
#: Length of the normal arrows as a fraction of the framed region's radius.
ARROW = 0.1
BOX_EDGES = (
    (0, 1),
    (2, 3),
    (4, 5),
    (6, 7),
    (0, 2),
    (1, 3),
    (4, 6),
    (5, 7),
    (0, 4),
    (1, 5),
    (2, 6),
    (3, 7),
)


@dataclass(frozen=True)
class CollisionPicture:
    """The image and the camera that made it.

    Attributes:
        image: (H, W, 3) uint8, row 0 at the top.
        clip_from_world: (4, 4) the camera's projection times view (VTK's composite
            projection), mapping world points to [−1, 1]² in x and y.
    """

    image: np.ndarray
    clip_from_world: np.ndarray

    def pixels(self, points: np.ndarray) -> np.ndarray:
        """(m, 2) float (x from the left, row from the top) of world points (m, 3)."""
        h, w = self.image.shape[:2]
        hom = np.c_[np.asarray(points, dtype=np.float64).reshape(-1, 3), np.ones(len(points))]
        clip = hom @ self.clip_from_world.T
        ndc = clip[:, :2] / clip[:, 3:4]
        return np.stack([(ndc[:, 0] + 1) / 2 * w, (1 - ndc[:, 1]) / 2 * h], axis=1)


def body_surface(body: Body, position: np.ndarray, orientation: np.ndarray):
    """A pyvista surface of the body at a pose (a smooth sphere; the mesh of boxes and
    meshes)."""
    import pyvista as pv

    if body.kind == "sphere":
        return pv.Sphere(
            radius=body.radius, center=position, theta_resolution=24, phi_resolution=16
        )
    points = body.vertices @ quat_to_matrix(orientation).T + position
    return pv.PolyData(points, faces=_faces(body.faces))


def _boxes_wire(lo: np.ndarray, hi: np.ndarray):
    """One PolyData of the 12 edges of each AABB (lo, hi (m, 3))."""
    corners = np.array(
        [
            [
                [(lo, hi)[sx][k, 0], (lo, hi)[sy][k, 1], (lo, hi)[sz][k, 2]]
                for sx in (0, 1)
                for sy in (0, 1)
                for sz in (0, 1)
            ]
            for k in range(len(lo))
        ]
    )
    return _corner_wire(corners.reshape(-1, 8, 3))


def _corner_wire(corners: np.ndarray):
    """The 12 edges of each box given as (m, 8, 3) corners in ``box_corners`` order."""
    m = len(corners)
    edges = (np.array(BOX_EDGES)[None] + 8 * np.arange(m)[:, None, None]).reshape(-1, 2)
    return _lines(corners.reshape(-1, 3), edges)


def _circles(centre: np.ndarray, radius: float, samples: int = 64):
    """Three great circles of a sphere (in the xy, yz and zx planes) as one PolyData."""
    t = np.linspace(0, 2 * np.pi, samples, endpoint=False)
    ring = np.stack([np.cos(t), np.sin(t), np.zeros_like(t)], axis=1) * radius
    points = np.vstack([centre + ring[:, perm] for perm in ([0, 1, 2], [2, 0, 1], [1, 2, 0])])
    base = np.arange(samples)
    loop = np.stack([base, np.roll(base, -1)], axis=1)
    return _lines(points, np.vstack([loop + k * samples for k in range(3)]))


def _overlay(plotter):
    """A second renderer drawn over the first with the same camera (layer 1): what is added
    to it shows through every body."""
    import pyvista as pv

    top = pv.Renderer(plotter)
    top.SetLayer(1)
    top.SetActiveCamera(plotter.renderer.GetActiveCamera())
    top.SetInteractive(False)
    plotter.ren_win.SetNumberOfLayers(2)
    plotter.ren_win.AddRenderer(top)
    return top


def _on_top(plotter, top, mesh, **kwargs) -> None:
    """Add ``mesh`` to the overlay renderer (pyvista's add_mesh, then move the actor)."""
    actor = plotter.add_mesh(mesh, lighting=False, **kwargs)
    plotter.renderer.RemoveActor(actor)
    top.AddActor(actor)


def pair_frame(lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The box a "pair" picture frames, from the pair's AABBs lo, hi (2, 3): both boxes;
    or, when one dwarfs the other (the ground), the small one and the nearest point of the
    big one to it (so the gap shows), grown by half the small one's size."""
    edge = (hi - lo).max(axis=1)
    small, big = (0, 1) if edge[0] <= edge[1] else (1, 0)
    if edge[big] <= FRAME_OUTLIER * edge[small]:
        return lo.min(axis=0), hi.max(axis=0)
    centre = (lo[small] + hi[small]) / 2
    nearest = np.clip(centre, lo[big], hi[big])
    pad = 0.5 * (hi[small] - lo[small])
    return np.minimum(lo[small], nearest) - pad, np.maximum(hi[small], nearest) + pad


def pair_caption(trace: WorldTrace, pairs: StepPairs, row: int) -> str:
    """One line: the pair's bodies, what became of it and the number behind it."""
    names = [b.name or f"body {i}" for i, b in enumerate(trace.bodies())]
    a, b = int(pairs.body_a[row]), int(pairs.body_b[row])
    fate = int(pairs.fate[row])
    text = f"{names[a]} · {names[b]}: {FATES[fate]}"
    if fate == FATE_BROAD:
        text += f" (on {AXES[pairs.broad_axis[row]]} by {pairs.broad_gap[row]:.3f} m)"
    elif fate == FATE_SPHERES:
        text += f" (centre distance {pairs.centre_distance[row]:.3f} > r_a + r_b = "
        text += f"{pairs.radius_sum[row]:.3f} m)"
    elif fate == FATE_OBBS:
        axis = OBB_AXIS_NAMES[pairs.obb_axis[row]]
        text += f" (separating axis {axis}, gap {pairs.obb_gap[row]:.3f} m)"
    elif fate == FATE_CONTACT:
        points = pairs.contacts[row]
        text += f" ({points} point{'s' * int(points > 1)}, depth {pairs.depth[row]:.4f} m)"
    return text


def collision_picture(
    trace: WorldTrace,
    step: int,
    pair: tuple[int, int] | None = None,
    view: str = "world",
    size: tuple[int, int] = (800, 600),
) -> CollisionPicture:
    """The step's bodies, volumes and contacts (module docstring).

    Args:
        trace: a recorded world.
        step: the step (0 .. n_steps − 1).
        pair: (body_a, body_b) to highlight, or None.
        view: ``world`` (every body) or ``pair`` (framed on the pair; needs ``pair``).
        size: (width, height) in pixels.
    """
    import pyvista as pv

    if view not in COLLISION_VIEWS:
        raise ValueError(f"collision view {view!r}: expected one of {', '.join(COLLISION_VIEWS)}")
    if not 0 <= step < trace.n_steps:
        raise ValueError(f"step {step}: the trace has steps 0..{trace.n_steps - 1}")
    bodies = trace.bodies()
    n = len(bodies)
    if pair is not None and not (0 <= min(pair) and max(pair) < n and pair[0] != pair[1]):
        raise ValueError(f"pair {pair}: expected two different bodies of 0..{n - 1}")
    if view == "pair" and pair is None:
        view = "world"
    x, q = trace.poses(step)
    vol = volumes_at(trace, step)
    lo, hi = vol["aabb_lo"], vol["aabb_hi"]
    chosen: tuple[int, ...] = () if pair is None else (min(pair), max(pair))
    plotter = _plotter(size)
    # Bodies.
    for b, body in enumerate(bodies):
        colour = STATIC if body.static else KIND_COLOURS[body.kind]
        opacity = 0.35 if b in chosen else 1.0
        plotter.add_mesh(
            body_surface(body, x[b], q[b]),
            color=colour,
            opacity=opacity,
            smooth_shading=body.kind == "sphere",
        )
    # Every dynamic body's AABB, thin.
    dynamic = np.array([not body.static for body in bodies])
    if view == "world" and dynamic.any():
        plotter.add_mesh(_boxes_wire(lo[dynamic], hi[dynamic]), color=AABB, line_width=1)
    top = _overlay(plotter)
    lines = [
        f"{trace.meta.get('name') or 'world'} · step {step}/{trace.n_steps - 1} · "
        f"t = {float(trace.table('steps')['time'][step]):.3f} s"
    ]
    # The selected pair: its AABBs and the volume that dropped it, over everything.
    if chosen:
        pairs = step_pairs(trace, step, limit=n)
        row = pairs.find(*chosen)
        assert row is not None
        fate = int(pairs.fate[row])
        colour = FATE_COLOURS[fate]
        ids = list(chosen)
        _on_top(plotter, top, _boxes_wire(lo[ids], hi[ids]), color=colour, line_width=4)
        if fate == FATE_SPHERES:
            for b in ids:
                _on_top(
                    plotter,
                    top,
                    _circles(vol["sphere"][b], float(vol["radius"][b])),
                    color=colour,
                    line_width=2,
                )
        if fate == FATE_OBBS:
            centre, axes, half = world_obbs(trace, step)
            corners = np.array([box_corners(centre[b], axes[b], half[b]) for b in ids])
            _on_top(plotter, top, _corner_wire(corners), color=(1.0, 1.0, 1.0), line_width=2)
        lines.append(pair_caption(trace, pairs, row))
    # Contacts and normals, over everything.
    c = trace.step_table("contacts", step)
    points = np.stack([c[f"point_{a}"] for a in "xyz"], axis=1)
    normals = np.stack([c[f"normal_{a}"] for a in "xyz"], axis=1)
    # Frame the picture (the arrows' length follows the framed size).
    if view == "pair":
        lo_f, hi_f = pair_frame(lo[list(chosen)], hi[list(chosen)])
    else:
        edge = (hi - lo).max(axis=1)
        keep = edge <= FRAME_OUTLIER * float(np.median(edge))
        lo_f, hi_f = lo[keep].min(axis=0), hi[keep].max(axis=0)
    centre = (lo_f + hi_f) / 2
    radius = float(np.linalg.norm(hi_f - lo_f)) / 2 or 1.0
    if len(points):
        cloud = pv.PolyData(points)
        cloud["normal"] = normals
        arrows = cloud.glyph(
            orient="normal",
            scale=False,
            factor=ARROW * radius,
            geom=pv.Arrow(tip_length=0.3, tip_radius=0.08, shaft_radius=0.025),
        )
        _on_top(plotter, top, arrows, color=NORMAL)
        _on_top(plotter, top, cloud, color=CONTACT, point_size=9, render_points_as_spheres=True)
    lines.append(f"{len(points)} contact points (red), normals from A to B (white)")
    plotter.add_text("\n".join(lines), font_size=11, color="white")
    plotter.camera_position = [
        tuple(centre + 3 * radius * DIRECTION),
        tuple(centre),
        (0.0, 1.0, 0.0),
    ]
    plotter.reset_camera(bounds=_bounds(np.vstack([lo_f, hi_f])))
    plotter.camera.zoom(1.15 if view == "world" else 0.9)
    camera = plotter.renderer.GetActiveCamera()
    matrix = camera.GetCompositeProjectionTransformMatrix(size[0] / size[1], -1, 1)
    clip_from_world = np.array([[matrix.GetElement(i, j) for j in range(4)] for i in range(4)])
    return CollisionPicture(_screenshot(plotter, size), clip_from_world)
