"""Built-in scenes of stencil shadows (lesson 14, ``rtgp study shadow-volumes``).

A floor (8 x 8 at y = 0) and a box of edge 1 turned 30° about y with its centre at
(0, 1.5, 0), lit by a point light at LIGHT; 320x240-sized (any size draws them).

    planar_shadow      the box's shadow flattened onto the floor by the planar shadow
                       matrix (``geometry/planar_shadow.py``) and blended over it (black,
                       alpha ½) after the lit floor has set the stencil to 1; each shadow
                       fragment that passes sets it to 0, so a pixel is darkened once though
                       the flattened box covers most of its pixels twice (front and back)
    shadow_volume_zpass, shadow_volume_zfail
                       the shadow volume of the box (``geometry/shadow_volume.py``) in
                       three passes: the floor and box ambient (unlit, depth written); the
                       volume with colour writes off, depth writes off and two-sided
                       stencil, counted z-pass (+1 front, −1 back where the depth test
                       passes) or z-fail (+1 back, −1 front where it fails); the floor and
                       box again, Lambert-lit without ambient, added where the stencil is 0
                       (depth ``equal``; back faces culled, but not the volume's). The
                       camera's far plane is at infinity (the volume's far cap stays
                       inside the frustum)
    shadow_volume_inside_zpass, shadow_volume_inside_zfail
                       the same with the eye under the box, inside its shadow volume,
                       looking along the floor: z-pass counts the faces in front of every
                       floor pixel off by one (inside the shadow lit, outside it dark);
                       z-fail counts those behind, which the eye's place does not change
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from rtgp_lab.geometry.camera import look_at, perspective_infinite
from rtgp_lab.geometry.planar_shadow import plane_from_point_normal, shadow_matrix
from rtgp_lab.geometry.shadow_rays import first_hits, in_shadow, pixel_rays
from rtgp_lab.geometry.shadow_volume import ShadowVolume, homogeneous_light, shadow_volume
from rtgp_lab.geometry.transforms import rotate_y, translate
from rtgp_lab.scene import meshes
from rtgp_lab.scene.model import Camera, Light, Material, Mesh, Scene, State, StencilState

#: The point light's position.
LIGHT = (0.6, 4.0, 0.4)
#: The box's world_from_model.
BOX_FROM_MODEL = translate([0.0, 1.5, 0.0]) @ rotate_y(math.radians(30.0))
#: The frame the scenes are sized for.
SIZE = (320, 240)
#: (eye, target) of the outside view and of the eye inside the volume.
VIEWS: dict[str, tuple[tuple[float, float, float], tuple[float, float, float]]] = {
    "outside": ((0.5, 4.5, 6.0), (0.0, 0.3, 0.0)),
    "inside": ((0.0, 0.6, 0.0), (0.2, 0.0, 1.3)),
}
FLOOR_COLOR = (0.75, 0.75, 0.7, 1.0)
BOX_COLOR = (0.8, 0.35, 0.2, 1.0)
#: The ambient passes' share of the base colour.
AMBIENT = 0.2
#: The stencil of each counting method: (front faces, back faces).
VOLUME_STENCIL: dict[str, StencilState] = {
    "zpass": StencilState(
        enabled=True, depth_pass="incr_wrap", back=StencilState(depth_pass="decr_wrap")
    ),
    "zfail": StencilState(
        enabled=True, depth_fail="decr_wrap", back=StencilState(depth_fail="incr_wrap")
    ),
}


View = str | tuple[tuple[float, float, float], tuple[float, float, float]]


def camera(view: View = "outside", near: float = 0.1) -> Camera:
    """A 50° camera of the view ``view`` (a VIEWS name, or an (eye, target) pair) with
    the far plane at infinity."""
    eye, target = VIEWS[view] if isinstance(view, str) else view
    return Camera(
        view_from_world=look_at(eye, target, [0.0, 1.0, 0.0]),
        clip_from_view=perspective_infinite(math.radians(50.0), SIZE[0] / SIZE[1], near),
    )


def _floor(material: Material, state: State | None = None, name: str = "floor") -> Mesh:
    positions, indices, _, normals, _ = meshes.plane((8.0, 8.0))
    return Mesh(name, positions, indices, normals=normals, material=material, state=state)


def _box(material: Material, state: State | None = None, name: str = "box") -> Mesh:
    positions, indices, _, normals, _ = meshes.cube(1.0)
    return Mesh(name, positions, indices, normals=normals, world_from_model=BOX_FROM_MODEL,
                material=material, state=state)  # fmt: skip


def box_volume() -> ShadowVolume:
    """The box's shadow volume from LIGHT, in the box's model space: drawn with the box's
    world_from_model, its near cap's corners go through the very products the box's do, so
    both have the same depth, in our pipeline and in OpenGL."""
    box = _box(Material())
    light = np.linalg.inv(box.world_from_model) @ homogeneous_light("point", LIGHT)
    return shadow_volume(box.positions, box.indices, light, box.name)


def volume_scene(method: str, view: View = "outside", caps: bool = True) -> Scene:
    """A shadow-volume scene (module docstring), counted by ``method`` (zpass or zfail)
    seen from ``view`` (``camera``); without ``caps`` the volume is its sides only (all
    z-pass needs with the eye outside)."""
    volume = box_volume()
    indices = volume.indices if caps else volume.indices[sum(volume.parts[:2]) :]
    ambient = [
        (AMBIENT * r, AMBIENT * g, AMBIENT * b, 1.0) for r, g, b, _ in (FLOOR_COLOR, BOX_COLOR)
    ]
    lit = State(cull="back", blend="additive", depth_test="equal", depth_write=False,
                stencil=StencilState(enabled=True, func="equal", ref=0))  # fmt: skip
    counting = State(depth_write=False, color_mask=(False, False, False, False),
                     stencil=VOLUME_STENCIL[method])  # fmt: skip
    suffix = "_inside" if view == "inside" else ""
    return Scene(
        name=f"shadow_volume{suffix}_{method}",
        camera=camera(view),
        meshes=(
            _floor(Material(shading="unlit", color=ambient[0]), name="floor (ambient)"),
            _box(Material(shading="unlit", color=ambient[1]), name="box (ambient)"),
            Mesh(
                "box shadow volume",
                volume.positions,
                indices,
                world_from_model=BOX_FROM_MODEL,
                material=Material(shading="unlit"),
                state=counting,
            ),
            _floor(Material(shading="lambert", color=FLOOR_COLOR, ambient=0.0), lit, "floor (lit)"),
            _box(Material(shading="lambert", color=BOX_COLOR, ambient=0.0), lit, "box (lit)"),
        ),
        lights=(Light("point", LIGHT),),
        state=State(cull="back", clear_color=(0.1, 0.1, 0.15, 1.0)),
    )


def eye_in_shadow(eye: ArrayLike) -> bool:
    """Whether the point ``eye`` is inside the box's shadow volume: its ray to LIGHT hits
    the box (``shadow_rays.in_shadow``)."""
    point = np.asarray(eye, dtype=np.float64).reshape(1, 3)
    box = _world_triangles(_box(Material()))
    return bool(in_shadow(point, homogeneous_light("point", LIGHT), box)[0])


def planar_shadow_scene(stencil: bool = True) -> Scene:
    """The ``planar_shadow`` scene (module docstring); without ``stencil`` the shadow is
    blended wherever it falls, as often as it covers a pixel (double blending)."""
    floor_plane = plane_from_point_normal([0.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    flatten = shadow_matrix(floor_plane, homogeneous_light("point", LIGHT))
    mark = StencilState(enabled=True, ref=1, depth_pass="replace") if stencil else StencilState()
    once = (StencilState(enabled=True, func="equal", ref=1, depth_pass="zero") if stencil
            else StencilState())  # fmt: skip
    box = _box(Material(shading="lambert", color=BOX_COLOR))
    shadow = Mesh(
        "box shadow", box.positions, box.indices, world_from_model=flatten @ BOX_FROM_MODEL,
        material=Material(shading="unlit", color=(0.0, 0.0, 0.0, 0.5)),
        state=State(depth_test="false", blend="alpha", stencil=once),
    )  # fmt: skip
    return Scene(
        name="planar_shadow" if stencil else "planar_shadow_unstenciled",
        camera=camera("outside"),
        meshes=(
            _floor(Material(shading="lambert", color=FLOOR_COLOR), State(stencil=mark)),
            shadow,
            box,
        ),
        lights=(Light("point", LIGHT),),
        state=State(clear_color=(0.1, 0.1, 0.15, 1.0)),
    )


SCENES: dict[str, Callable[[], Scene]] = {
    "planar_shadow": planar_shadow_scene,
    "shadow_volume_zpass": lambda: volume_scene("zpass"),
    "shadow_volume_zfail": lambda: volume_scene("zfail"),
    "shadow_volume_inside_zpass": lambda: volume_scene("zpass", "inside"),
    "shadow_volume_inside_zfail": lambda: volume_scene("zfail", "inside"),
}


def _world_triangles(mesh: Mesh) -> np.ndarray:
    """(m, 3, 3) the mesh's triangles in world space."""
    p = np.column_stack([mesh.positions[:, :3], np.ones(len(mesh.positions))])
    world = (p @ mesh.world_from_model.T)[:, :3]
    return world[np.asarray(mesh.indices, dtype=np.int64)]


@dataclass(frozen=True, eq=False)
class ShadowTruth:
    """Ray-traced shadows of a volume scene's floor (``geometry/shadow_rays.py``).

    Attributes:
        floor: (H, W) bool pixels whose eye ray first hits the floor.
        shadowed: (H, W) bool of those, the ones whose ray to the light hits the box.
    """

    floor: np.ndarray
    shadowed: np.ndarray

    def mismatches(self, scene: Scene, stencil: np.ndarray, prim_id: np.ndarray) -> int:
        """Floor pixels (by the rays and by the frame's last primitive, ``prim_id``) whose
        stencil verdict (in shadow: not 0) differs from the rays'."""
        return int((self.floor & floor_pixels(scene, prim_id)
                    & ((stencil != 0) != self.shadowed)).sum())  # fmt: skip


def floor_pixels(scene: Scene, prim_id: np.ndarray) -> np.ndarray:
    """(H, W) bool pixels whose last written primitive is one of a floor draw's."""
    first = np.cumsum([0, *(len(m.indices) for m in scene.meshes)])
    floor = [np.arange(first[d], first[d + 1]) for d, m in enumerate(scene.meshes)
             if m.name.startswith("floor")]  # fmt: skip
    return np.isin(prim_id, np.concatenate(floor))


def shadow_truth(view: View, width: int, height: int) -> ShadowTruth:
    """The floor's ray-traced shadows seen from ``view`` (``camera``) at width x height."""
    cam = camera(view)
    floor = _world_triangles(_floor(Material()))
    box = _world_triangles(_box(Material()))
    origins, directions = pixel_rays(cam.eye, cam.clip_from_view @ cam.view_from_world,
                                     width, height)  # fmt: skip
    t, k = first_hits(origins, directions, np.concatenate([floor, box]))
    on_floor = (k >= 0) & (k < len(floor))
    points = origins[on_floor] + t[on_floor, None] * directions[on_floor]
    shadowed = np.zeros(len(t), dtype=bool)
    shadowed[on_floor] = in_shadow(points, homogeneous_light("point", LIGHT), box)
    return ShadowTruth(on_floor.reshape(height, width), shadowed.reshape(height, width))
