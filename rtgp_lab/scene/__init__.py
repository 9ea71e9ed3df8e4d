"""Scenes: the application stage's input to the pipeline.

``Scene`` (camera, meshes in draw order, lights, fixed-function state) is a frozen value
built from a TOML file or dict (``loader``), a built-in name (``builtin``), or by hand.
``Node`` is the scene graph that files use to place meshes (``graph``); ``meshes`` has the
primitives, vertex normals and mesh files through trimesh.
"""

from rtgp_lab.scene.builtin import builtin_names, builtin_scene
from rtgp_lab.scene.errors import SceneError
from rtgp_lab.scene.graph import Node
from rtgp_lab.scene.loader import load_scene
from rtgp_lab.scene.model import Camera, Light, Material, Mesh, Scene, State, StencilState

__all__ = [
    "Camera",
    "Light",
    "Material",
    "Mesh",
    "Node",
    "Scene",
    "SceneError",
    "State",
    "StencilState",
    "builtin_names",
    "builtin_scene",
    "load_scene",
]
