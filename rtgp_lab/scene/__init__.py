"""Scenes: the application stage's input to the pipeline.

``Scene`` (camera, meshes in draw order, lights, fixed-function state) is a frozen value
built from a TOML file or dict (``loader``), a built-in name (``builtin``), or by hand;
``load_scene`` takes any of the three (``load``). ``Node`` is the scene graph that files use
to place meshes (``graph``); ``meshes`` has the primitives, vertex normals and mesh files
through trimesh. ``catalog`` knows the built-in names without building a scene.

The names below load lazily, so ``import rtgp_lab.scene.errors`` (or listing the built-in
scenes) does not pull in trimesh.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

_EXPORTS: dict[str, str] = {
    "Camera": "rtgp_lab.scene.model",
    "Light": "rtgp_lab.scene.model",
    "Material": "rtgp_lab.scene.model",
    "Mesh": "rtgp_lab.scene.model",
    "Node": "rtgp_lab.scene.graph",
    "Scene": "rtgp_lab.scene.model",
    "SceneError": "rtgp_lab.scene.errors",
    "State": "rtgp_lab.scene.model",
    "StencilState": "rtgp_lab.scene.model",
    "builtin_names": "rtgp_lab.scene.catalog",
    "builtin_scene": "rtgp_lab.scene.builtin",
    "load_scene": "rtgp_lab.scene.load",
    "scene_from_dict": "rtgp_lab.scene.loader",
    "scene_to_dict": "rtgp_lab.scene.loader",
}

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
    "scene_from_dict",
    "scene_to_dict",
]

if TYPE_CHECKING:
    from rtgp_lab.scene.builtin import builtin_scene
    from rtgp_lab.scene.catalog import builtin_names
    from rtgp_lab.scene.errors import SceneError
    from rtgp_lab.scene.graph import Node
    from rtgp_lab.scene.load import load_scene
    from rtgp_lab.scene.loader import scene_from_dict, scene_to_dict
    from rtgp_lab.scene.model import Camera, Light, Material, Mesh, Scene, State, StencilState


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'rtgp_lab.scene' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value
