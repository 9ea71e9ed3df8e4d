"""The names of the built-in scenes, known without building one (``rtgp scenes`` lists them
without importing trimesh or the texture code that ``scene/builtin.py`` needs)."""

from __future__ import annotations

from importlib import resources

#: The built-in scenes built in code by ``scene/builtin.py``; the others are the TOML files
#: in ``scene/builtin/``.
CODE_SCENES: tuple[str, ...] = (
    "aa_edges",
    "aa_fine_texture",
    "aa_star",
    "aa_wire",
    "aa_zone_plate",
    "city",
    "icosphere",
    "layers",
    "near_plane",
    "planar_shadow",
    "rooms",
    "shadow_volume_inside_zfail",
    "shadow_volume_inside_zpass",
    "shadow_volume_zfail",
    "shadow_volume_zpass",
    "small_triangles",
    "terrain",
    "textured",
    "textured_levels",
    "wall",
)


def toml_names() -> list[str]:
    """The built-in scenes that are TOML files in ``scene/builtin/``."""
    folder = resources.files("rtgp_lab.scene").joinpath("builtin")
    return [p.name.removesuffix(".toml") for p in folder.iterdir() if p.name.endswith(".toml")]


def builtin_names() -> list[str]:
    """The names of the built-in scenes, sorted."""
    return sorted({*toml_names(), *CODE_SCENES})
