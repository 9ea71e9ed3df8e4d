"""A 3D picture of one frame of a recorded physics world (pyvista, off-screen).

    image = physics_picture(trace, step=42, body=3)     # (H, W, 3) uint8, row 0 at the top

What it draws, at the poses after the frame (``bodies`` table, x1 and q1):

    bodies     boxes and spheres (particles as small spheres); static bodies grey, the
               selected body yellow
    joints     each joint's two anchor points joined by a line (orange; a stretched joint
               shows as a gap); the fixed world's anchors as white dots
    springs    every spring of a ``springs`` term from end to end (cyan)
    (joints, forces and contacts are drawn over the bodies, so that they show through them)
    forces     the selected body's total force at the start of the frame, as a red arrow
               from its centre (length ∝ |F|, the largest force of the frame = ¼ of the view)
    contacts   the frame's contact points (magenta)
"""

from __future__ import annotations

import numpy as np

from rtgp_lab.physics.record import PhysicsTrace
from rtgp_lab.physics.rigid import rotation_matrices
from rtgp_lab.snapshot.collision import _on_top, _overlay
from rtgp_lab.snapshot.pictures import _bounds, _lines, _plotter, _screenshot

STATIC = (0.6, 0.6, 0.6)
DYNAMIC = (0.35, 0.6, 0.95)
SELECTED = (1.0, 0.85, 0.1)
JOINT = (1.0, 0.55, 0.1)
SPRING = (0.2, 0.9, 0.9)
FORCE = (1.0, 0.2, 0.2)
CONTACT = (1.0, 0.2, 1.0)
DIRECTION = np.array([0.35, 0.45, 1.0]) / np.linalg.norm([0.35, 0.45, 1.0])


def poses(trace: PhysicsTrace, step: int) -> tuple[np.ndarray, np.ndarray]:
    """(x (n, 3), q (n, 4)) after frame ``step``."""
    b = trace.step_table("bodies", step)
    return (np.stack([b[f"x1_{c}"] for c in "xyz"], 1), np.stack([b[f"q1_{c}"] for c in "wxyz"], 1))


def physics_picture(trace: PhysicsTrace, step: int, body: int | None = None,
                    size: tuple[int, int] = (800, 600)) -> np.ndarray:  # fmt: skip
    """The frame's bodies, joints, springs, the selected body's force, contacts."""
    import pyvista as pv

    if not 0 <= step < trace.n_steps:
        raise ValueError(f"step {step}: the trace has frames 0..{trace.n_steps - 1}")
    meta = trace.meta
    n = len(meta["bodies"])
    if body is not None and not 0 <= body < n:
        raise ValueError(f"body {body}: expected one of 0..{n - 1}")
    x, q = poses(trace, step)
    rot = rotation_matrices(q)
    plotter = _plotter(size)
    shown = []
    for i, d in enumerate(meta["bodies"]):
        static = d["mass"] == float("inf")
        colour = SELECTED if i == body else STATIC if static else DYNAMIC
        half = np.asarray(d["size"], dtype=np.float64)
        if d["shape"] == "box":
            mesh = pv.Box(bounds=(-half[0], half[0], -half[1], half[1], -half[2], half[2]))
            if not (static and half.max() > 3):  # a ground: frame the bodies, not the ground
                shown.append(x[i])
        else:
            mesh = pv.Sphere(radius=float(half[0]), theta_resolution=12, phi_resolution=12)
            shown.append(x[i])
        matrix = np.eye(4)
        matrix[:3, :3], matrix[:3, 3] = rot[i], x[i]
        plotter.add_mesh(mesh.transform(matrix, inplace=False), color=colour)
    # Joints: anchor to anchor.
    ends, fixed = [], []
    for j in meta["joints"]:
        pa = x[j["a"]] + rot[j["a"]] @ np.asarray(j["local_a"])
        if j["b"] < 0:
            pb = np.asarray(j["local_b"], dtype=np.float64)
            fixed.append(pb)
        else:
            pb = x[j["b"]] + rot[j["b"]] @ np.asarray(j["local_b"])
        if j["kind"] != "cone":
            ends += [pa, pb]
    top = _overlay(plotter)  # joints, forces and contacts show through the bodies
    if ends:
        pts = np.array(ends)
        _on_top(plotter, top, _lines(pts, np.arange(len(pts)).reshape(-1, 2)), color=JOINT,
                line_width=4)  # fmt: skip
        _on_top(plotter, top, pv.PolyData(pts), color=JOINT, point_size=8,
                render_points_as_spheres=True)  # fmt: skip
    if fixed:
        _on_top(plotter, top, pv.PolyData(np.array(fixed)), color=(1.0, 1.0, 1.0),
                point_size=10, render_points_as_spheres=True)  # fmt: skip
        shown += fixed
    # Springs.
    for t in meta["terms"]:
        if t["kind"] != "springs" or not t["ends"]:
            continue
        e = np.asarray(t["ends"], dtype=np.int64)
        la, lb = np.asarray(t["local_a"]), np.asarray(t["local_b"])
        pa = x[e[:, 0]] + np.einsum("mij,mj->mi", rot[e[:, 0]], la)
        b_ = np.where(e[:, 1] < 0, 0, e[:, 1])
        pb = np.where((e[:, 1] < 0)[:, None], np.asarray(t["anchor"]),
                      x[b_] + np.einsum("mij,mj->mi", rot[b_], lb))  # fmt: skip
        pts = np.concatenate([pa, pb])
        m = len(e)
        plotter.add_mesh(_lines(pts, np.stack([np.arange(m), np.arange(m) + m], 1)),
                         color=SPRING, line_width=2)  # fmt: skip
    points = np.array(shown) if shown else np.zeros((1, 3))
    lo, hi = points.min(axis=0) - 0.3, points.max(axis=0) + 0.3
    radius = float(np.linalg.norm(hi - lo)) / 2 or 1.0
    caption = [f"{meta.get('name') or 'world'} · frame {step}/{trace.n_steps - 1}"]
    # The selected body's force.
    if body is not None:
        fo = trace.step_table("forces", step)
        first = (fo["substep"] == 0) & (fo["stage"] == 0)
        total = np.zeros(3)
        for k in np.flatnonzero(first & (fo["body"] == body)):
            total += [fo[f"force_{c}"][k] for c in "xyz"]
        per_body = np.zeros((n, 3))
        np.add.at(per_body, fo["body"][first],
                  np.stack([fo[f"force_{c}"][first] for c in "xyz"], 1))  # fmt: skip
        biggest = float(np.linalg.norm(per_body, axis=1).max()) or 1.0
        length = 0.5 * radius * float(np.linalg.norm(total)) / biggest
        if length > 0:
            arrow = pv.Arrow(start=x[body], direction=total, scale=length, tip_length=0.25,
                             tip_radius=0.06, shaft_radius=0.02)  # fmt: skip
            _on_top(plotter, top, arrow, color=FORCE)
        force = ", ".join(f"{c:.3g}" for c in total)
        caption.append(f"{meta['bodies'][body]['name']}: ΣF = ({force}) N (red)")
    c = trace.step_table("contacts", step)
    if len(c["depth"]):
        pts = np.stack([c[f"point_{a}"] for a in "xyz"], 1)
        _on_top(plotter, top, pv.PolyData(pts), color=CONTACT, point_size=7,
                render_points_as_spheres=True)  # fmt: skip
        caption.append(f"{len(pts)} contact points (magenta)")
    caption.append("joints orange, fixed anchors white, springs cyan")
    plotter.add_text("\n".join(caption), font_size=10, color="white")
    centre = (lo + hi) / 2
    plotter.camera_position = [tuple(centre + 3 * radius * DIRECTION), tuple(centre), (0, 1, 0)]
    plotter.reset_camera(bounds=_bounds(np.vstack([lo, hi])))
    return _screenshot(plotter, size)
