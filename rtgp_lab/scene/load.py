"""``load_scene``: a scene from a TOML file, a built-in name or a dict, the one call the CLI,
the debugger and the lessons use."""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import Any

from rtgp_lab.scene.builtin import builtin_scene
from rtgp_lab.scene.loader import load_toml, scene_from_dict
from rtgp_lab.scene.model import Scene


def load_scene(source: str | os.PathLike[str] | Mapping[str, Any]) -> Scene:
    """A scene from a TOML file path, a built-in scene name or a dict.

    A path-like object, or a string ending in ``.toml`` or containing a path separator, is a
    file; any other string is a built-in name (see ``scene.catalog.builtin_names``); a dict
    has the structure of the TOML files (``scene/loader.py``).

    Raises:
        SceneError: a missing or invalid file, or an unknown built-in name.
    """
    if isinstance(source, Mapping):
        return scene_from_dict(dict(source))
    if isinstance(source, os.PathLike):
        return load_toml(source)
    text = str(source)
    if text.endswith(".toml") or "/" in text or os.sep in text:
        return load_toml(text)
    return builtin_scene(text)
