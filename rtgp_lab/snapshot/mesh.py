"""A 3D picture of a mesh part way through a simplification (pyvista, off-screen).

    image = mesh_picture(vertices, faces, point)     # (H, W, 3) uint8, row 0 at the top

The faces with their edges drawn, and ``point`` (the last collapse's new position) as a
yellow dot over them.
"""

from __future__ import annotations

import numpy as np

from rtgp_lab.snapshot.pictures import SELECTED, _faces, _plotter, _screenshot

SURFACE = (0.35, 0.6, 0.95)


def mesh_picture(vertices: np.ndarray, faces: np.ndarray, point: np.ndarray | None = None,
                 size: tuple[int, int] = (800, 600)) -> np.ndarray:  # fmt: skip
    """The mesh, its edges and the point."""
    import pyvista as pv

    plotter = _plotter(size)
    surface = pv.PolyData(np.asarray(vertices, dtype=np.float64), _faces(np.asarray(faces)))
    plotter.add_mesh(surface, color=SURFACE, show_edges=True, edge_color=(0.1, 0.1, 0.15))
    if point is not None:
        dot = pv.PolyData(np.asarray(point, dtype=np.float64).reshape(1, 3))
        plotter.add_mesh(dot, color=SELECTED, point_size=14, render_points_as_spheres=True)
    plotter.reset_camera()
    return _screenshot(plotter, size)
