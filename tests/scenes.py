"""Small scenes for pipeline tests, built straight from the model (no loader involved).

``clip_scene`` gives triangles by their clip coordinates: with identity camera and model
matrices, clip = the given 4-vectors exactly (1·x + 0·y + 0·z + 0·w is exact in float32).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from rtgp_lab.scene.model import Camera, Material, Mesh, Scene, State

I4 = np.eye(4)


def clip_scene(
    triangles: np.ndarray | Sequence[np.ndarray],
    colors: np.ndarray | None = None,
    state: State | None = None,
    per_draw: bool = False,
) -> Scene:
    """Triangles (n, 3, 4) in clip space; one draw, or one draw per triangle.

    Args:
        triangles: clip positions of each corner.
        colors: (n, 3, 4) RGBA per corner, default a distinct opaque colour per triangle.
        state: fixed-function state (default OpenGL's).
        per_draw: put every triangle in a draw of its own (draw order = triangle order).
    """
    tris = np.asarray(triangles, dtype=np.float64).reshape(-1, 3, 4)
    n = len(tris)
    if colors is None:
        rng = np.random.default_rng(n)
        colors = np.repeat(rng.uniform(0.1, 1.0, (n, 1, 4)), 3, axis=1)
        colors[:, :, 3] = 1.0
    colors = np.asarray(colors, dtype=np.float64).reshape(n, 3, 4)
    groups = [[k] for k in range(n)] if per_draw else [list(range(n))]
    meshes = []
    for g, members in enumerate(groups):
        pos = tris[members].reshape(-1, 4)
        col = colors[members].reshape(-1, 4)
        idx = np.arange(len(pos), dtype=np.int64).reshape(-1, 3)
        meshes.append(Mesh(f"m{g}", pos, idx, colors=col, material=Material(shading="unlit")))
    return Scene("test", Camera(I4, I4), tuple(meshes), state=state or State())


def window_to_clip(
    xy: np.ndarray, width: int, height: int, z: float = 0.0, w: float = 1.0
) -> np.ndarray:
    """Window coordinates (k, 2) -> clip 4-vectors with the given z (NDC) and w."""
    xy = np.asarray(xy, dtype=np.float64)
    out = np.empty((len(xy), 4))
    out[:, 0] = (xy[:, 0] / width * 2 - 1) * w
    out[:, 1] = (xy[:, 1] / height * 2 - 1) * w
    out[:, 2] = z * w
    out[:, 3] = w
    return out
