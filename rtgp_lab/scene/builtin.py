"""Built-in scenes: TOML files in ``scene/builtin/`` and benchmark scenes built in code.

From TOML (read them for the details):
    default: every stage at once for 640x480 — a floor triangle crossing the near plane
        (clipping), a lit icosphere (Blinn-Phong, directional light), two overlapping
        triangles at different depths drawn near first (depth test passes and fails), and a
        clockwise triangle culled by ``cull = "back"``; dark grey opaque clear colour.
    triangles: two overlapping vertex-coloured triangles in clip coordinates (identity
        camera), unlit, the nearer drawn first.

Built in code (their arrays are too big for a readable file), for benchmarks:
    icosphere: a lit 81920-triangle icosphere (subdivisions 6) filling most of the frame.
    layers: 20 full-screen quads drawn back to front with alpha blending (fill-bound).
    near_plane: a 9800-triangle vertex-coloured floor grid running from behind the camera
        to in front of it, so a band of triangles straddles the near plane on screen.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from importlib import resources

import numpy as np

from rtgp_lab.geometry.camera import look_at, perspective
from rtgp_lab.scene import meshes
from rtgp_lab.scene.errors import SceneError
from rtgp_lab.scene.loader import DEFAULT_ASPECT, load_toml
from rtgp_lab.scene.model import Camera, Light, Material, Mesh, Scene, State


def _camera(
    eye: list[float], target: list[float], fovy_degrees: float, near: float, far: float
) -> Camera:
    return Camera(
        view_from_world=look_at(eye, target, [0.0, 1.0, 0.0]),
        clip_from_view=perspective(math.radians(fovy_degrees), DEFAULT_ASPECT, near, far),
    )


def icosphere_scene() -> Scene:
    """A lit icosphere of 81920 triangles (40962 vertices) seen from 3 units away."""
    positions, indices, _, normals, _ = meshes.icosphere(subdivisions=6, radius=1.0)
    sphere = Mesh(
        name="icosphere",
        positions=positions,
        indices=indices,
        normals=normals,
        material=Material(shading="blinn_phong", color=(0.8, 0.5, 0.3, 1.0)),
    )
    return Scene(
        name="icosphere",
        camera=_camera([0.0, 0.0, 3.0], [0.0, 0.0, 0.0], 60.0, 0.5, 50.0),
        meshes=(sphere,),
        lights=(Light("directional", (-1.0, -1.0, -1.0)),),
        state=State(clear_color=(0.2, 0.2, 0.2, 1.0)),
    )


def layers_scene(count: int = 20) -> Scene:
    """``count`` full-screen quads in clip coordinates, back to front, alpha 0.25 each.

    Identity camera; quad k lies at NDC depth z = 0.95 - 1.9 k / (count - 1), so each one is
    nearer than the last and passes the depth test; depth writes are off, as usual for
    blended layers. Every pixel is covered ``count`` times: the frame is fill-bound.
    """
    quads = []
    corners = np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])
    for k in range(count):
        z = 0.95 - 1.9 * k / max(count - 1, 1)
        hue = 2.0 * math.pi * k / count
        rgb = [0.5 + 0.5 * math.cos(hue + shift) for shift in (0.0, 2.1, 4.2)]
        quads.append(
            Mesh(
                name=f"layer{k}",
                positions=np.column_stack([corners, np.full(4, z)]),
                indices=np.array([[0, 1, 2], [0, 2, 3]], dtype=np.int64),
                colors=np.tile([*rgb, 0.25], (4, 1)),
                material=Material(shading="unlit"),
            )
        )
    return Scene(
        name="layers",
        camera=Camera(np.eye(4), np.eye(4)),
        meshes=tuple(quads),
        state=State(blend="alpha", depth_write=False, clear_color=(0.0, 0.0, 0.0, 1.0)),
    )


def near_plane_scene() -> Scene:
    """A 2 x 3 floor grid of 140 x 35 cells (9800 triangles) running under the camera.

    The eye is 0.15 above the floor looking slightly down, with near = 0.5: the floor is in
    view right at the near plane, so the band of triangles crossing it (about one per cell
    across the frustum, a hundred or so) is clipped into new vertices that stay on screen;
    the part behind the camera and beside the frustum is trivially rejected.
    """
    positions, indices, _, normals, uvs = meshes.plane(size=(2.0, 3.0), segments=(140, 35))
    positions[:, 2] -= 1.2  # from 0.3 behind the eye to 2.7 in front of it
    x, z = positions[:, 0], positions[:, 2]
    colors = np.column_stack(
        [
            0.5 + 0.5 * np.sin(6.0 * x),
            0.5 + 0.5 * np.cos(6.0 * z),
            np.full(len(x), 0.6),
            np.ones(len(x)),
        ]
    )
    floor = Mesh(
        name="grid",
        positions=positions,
        indices=indices,
        colors=colors,
        normals=normals,
        uvs=uvs,
        material=Material(shading="unlit"),
    )
    return Scene(
        name="near_plane",
        camera=_camera([0.0, 0.15, 0.0], [0.0, 0.0, -1.0], 60.0, 0.5, 50.0),
        meshes=(floor,),
        state=State(clear_color=(0.2, 0.2, 0.2, 1.0)),
    )


_BUILDERS: dict[str, Callable[[], Scene]] = {
    "icosphere": icosphere_scene,
    "layers": layers_scene,
    "near_plane": near_plane_scene,
}


def _toml_names() -> list[str]:
    folder = resources.files("rtgp_lab.scene").joinpath("builtin")
    return [p.name.removesuffix(".toml") for p in folder.iterdir() if p.name.endswith(".toml")]


def builtin_names() -> list[str]:
    """The names of the built-in scenes, sorted."""
    return sorted({*_toml_names(), *_BUILDERS})


def builtin_scene(name: str) -> Scene:
    """The built-in scene ``name`` (see the module docstring).

    Raises:
        SceneError: ``name`` is not one of :func:`builtin_names`.
    """
    if name in _BUILDERS:
        return _BUILDERS[name]()
    if name in _toml_names():
        file = resources.files("rtgp_lab.scene").joinpath("builtin", f"{name}.toml")
        with resources.as_file(file) as path:
            return load_toml(path)
    raise SceneError(
        "<builtin>",
        "name",
        f"a built-in scene name ({', '.join(builtin_names())}) or a path to a .toml file",
        repr(name),
    )
