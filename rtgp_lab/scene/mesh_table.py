"""Reading one ``[[mesh]]`` table of a scene description into a :class:`Mesh`.

The geometry comes from exactly one of ``positions`` (inline arrays), ``file`` (a mesh file
through trimesh) or ``primitive`` (built by ``scene/meshes.py``); the transform and material
are read the same way for all three. The structure is documented in ``scene/loader.py``.

Shapes: as in ``scene/model.py`` (positions (n, 3) or (n, 4), indices (m, 3) int64, ...).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, cast

import numpy as np

from rtgp_lab.scene import fields as f
from rtgp_lab.scene import meshes
from rtgp_lab.scene.environment_table import read_environment
from rtgp_lab.scene.fields import Where
from rtgp_lab.scene.model import BRDF_SHADINGS, SHADINGS, Material, Mesh, Shading
from rtgp_lab.scene.pass_table import read_post
from rtgp_lab.scene.procedural_table import read_procedural
from rtgp_lab.scene.texture_table import read_surface, read_texture
from rtgp_lab.shading.material import material_brdf

#: Keys of ``[mesh.material.brdf]``: ``rtgp_lab.shading.brdf`` parameters beside the
#: material's own fields.
BRDF_PARAMETERS = (
    "alpha", "alpha_x", "alpha_y", "normalized", "normalization", "g", "d", "fresnel", "k",
    "sigma", "nu", "nv", "specular",
)  # fmt: skip

MESH_COMMON_KEYS = ("name", "normals", "material", "state", *f.TRANSFORM_KEYS)
INLINE_KEYS = ("positions", "indices", "colors", "uvs")
PRIMITIVE_PARAMS: dict[str, tuple[str, ...]] = {
    "icosphere": ("subdivisions", "radius"),
    "cube": ("size",),
    "plane": ("size", "segments"),
    "cylinder": ("radius", "height", "sections"),
}
MATERIAL_KEYS = (
    "shading", "color", "ambient", "specular", "shininess", "texture", "procedural",
    "environment", "roughness", "metallic", "f0", "ior", "anisotropy", "emission", "brdf",
    "surface", "post",
)  # fmt: skip


def _material(value: Any, where: Where) -> Material:
    t = f.table(value, where, MATERIAL_KEYS)
    d = Material()

    def unit(key: str, lo: float = 0.0, hi: float = 1.0, open_: bool = False) -> float:
        return f.number(t.get(key, getattr(d, key)), where.at(key), lo, hi, lo_open=open_,
                        hi_open=open_)  # fmt: skip

    if "f0" in t and "ior" in t:
        where.at("ior").fail("f0 or ior, not both", "both")
    brdf_params = f.table(t.get("brdf", {}), where.at("brdf"), BRDF_PARAMETERS)
    m = Material(
        shading=cast(Shading, f.choice(t.get("shading", d.shading), where.at("shading"), SHADINGS)),
        color=f.rgba(t.get("color", d.color), where.at("color")),
        ambient=f.number(t.get("ambient", d.ambient), where.at("ambient"), 0.0),
        specular=f.number(t.get("specular", d.specular), where.at("specular"), 0.0),
        shininess=f.number(t.get("shininess", d.shininess), where.at("shininess"), 0.0),
        texture=read_texture(t["texture"], where.at("texture")) if "texture" in t else None,
        procedural=(
            read_procedural(t["procedural"], where.at("procedural")) if "procedural" in t else None
        ),
        environment=(
            read_environment(t["environment"], where.at("environment"))
            if "environment" in t
            else None
        ),
        roughness=unit("roughness"),
        metallic=unit("metallic"),
        f0=unit("f0") if "f0" in t else None,
        ior=f.number(t["ior"], where.at("ior"), 0.0, 100.0, lo_open=True) if "ior" in t else None,
        anisotropy=unit("anisotropy", -1.0, 1.0, open_=True),
        emission=f.rgb(t.get("emission", d.emission), where.at("emission")),
        brdf=tuple(sorted(brdf_params.items())),
        surface=read_surface(t["surface"], where.at("surface")) if "surface" in t else None,
        post=read_post(t["post"], where.at("post")) if "post" in t else None,
    )
    if m.shading in BRDF_SHADINGS:
        try:  # the BRDF's own checks (its parameters' ranges, combinations)
            material_brdf(m, m.shading)
        except ValueError as error:
            where.at("brdf" if brdf_params else "shading").fail(
                "parameters the BRDF takes", str(error)
            )
    return m


def material_brdf_to_dict(m: Material) -> dict[str, Any]:
    """The BRDF keys of a material's table that differ from the defaults."""
    d = Material()
    out: dict[str, Any] = {}
    for key in ("roughness", "metallic", "f0", "ior", "anisotropy"):
        value = getattr(m, key)
        if value != getattr(d, key):
            out[key] = float(value)
    if m.emission != d.emission:
        out["emission"] = [float(x) for x in m.emission]
    if m.brdf:
        out["brdf"] = dict(m.brdf)
    return out


def _pair(value: Any, where: Where, integer: bool, lo: float, hi: float) -> tuple[Any, Any]:
    """A scalar used for both axes, or a list of two."""
    one = (
        (lambda x, w: f.integer(x, w, int(lo), int(hi)))
        if integer
        else (lambda x, w: f.number(x, w, lo, hi, lo_open=lo == 0.0))
    )
    if isinstance(value, list | tuple):
        if len(value) != 2:
            where.fail("a number or a list of 2", f.describe(value))
        return one(value[0], where.at(0)), one(value[1], where.at(1))
    x = one(value, where)
    return x, x


def _primitive(t: dict[str, Any], where: Where) -> meshes.MeshData:
    kind = f.choice(t["primitive"], where.at("primitive"), tuple(PRIMITIVE_PARAMS))
    f.table(t, where, (*MESH_COMMON_KEYS, "primitive", *PRIMITIVE_PARAMS[kind]))

    def positive(key: str, default: float) -> float:
        return f.number(t.get(key, default), where.at(key), 0.0, lo_open=True)

    if kind == "icosphere":
        subdivisions = f.integer(t.get("subdivisions", 3), where.at("subdivisions"), 0, 8)
        return meshes.icosphere(subdivisions, positive("radius", 1.0))
    if kind == "cube":
        return meshes.cube(positive("size", 1.0))
    if kind == "plane":
        size = _pair(t.get("size", 1.0), where.at("size"), False, 0.0, math.inf)
        segments = _pair(t.get("segments", 1), where.at("segments"), True, 1, 4096)
        return meshes.plane(size, segments)
    sections = f.integer(t.get("sections", 32), where.at("sections"), 3, 65536)
    return meshes.cylinder(positive("radius", 1.0), positive("height", 2.0), sections)


def _mesh_file(t: dict[str, Any], where: Where) -> meshes.MeshData:
    f.table(t, where, (*MESH_COMMON_KEYS, "file"))
    name = f.string(t["file"], where.at("file"))
    path = Path(name)
    if not path.is_absolute() and Path(where.source).is_file():
        path = Path(where.source).parent / path
    if not path.is_file():
        where.at("file").fail(
            "an existing mesh file (relative to the scene file's folder)",
            f"{name!r}, and {path} does not exist",
        )
    try:
        return meshes.load_mesh_file(path)
    except meshes.MeshFileError as error:
        where.at("file").fail("a mesh file trimesh can read (obj, ply, stl, glb, ...)", str(error))


def _inline(t: dict[str, Any], where: Where) -> meshes.MeshData:
    f.table(t, where, (*MESH_COMMON_KEYS, *INLINE_KEYS))
    positions = f.float_array(t["positions"], where.at("positions"), (3, 4))
    n = len(positions)
    if "indices" in t:
        indices = f.int_array(t["indices"], where.at("indices"), 3)
        bad = np.argwhere((indices < 0) | (indices >= n))
        if len(bad):
            i, j = (int(k) for k in bad[0])
            where.at("indices").at(i).at(j).fail(
                f"an index in [0, {n}) ({where.path} has {n} positions)", str(indices[i, j])
            )
    elif n % 3 == 0:
        indices = np.arange(n, dtype=np.int64).reshape(-1, 3)
    else:
        where.at("indices").fail(
            "indices (they may be left out only when the number of positions is a multiple of 3)",
            f"nothing, with {n} positions",
        )
    colors = None
    if "colors" in t:
        colors = f.float_array(t["colors"], where.at("colors"), (3, 4), rows=n)
        bad = np.argwhere((colors < 0.0) | (colors > 1.0))
        if len(bad):
            i, j = (int(k) for k in bad[0])
            where.at("colors").at(i).at(j).fail(
                "a colour channel in [0, 1]", repr(float(colors[i, j]))
            )
        if colors.shape[1] == 3:
            colors = np.concatenate([colors, np.ones((n, 1))], axis=1)
    normals = None
    if "normals" in t and not isinstance(t["normals"], str):
        normals = f.float_array(t["normals"], where.at("normals"), (3,), rows=n)
    uvs = f.float_array(t["uvs"], where.at("uvs"), (2,), rows=n) if "uvs" in t else None
    return meshes.MeshData(positions, indices, colors, normals, uvs)


def read_mesh(value: Any, where: Where, index: int) -> Mesh:
    """One ``[[mesh]]`` table (``mesh[index]``) as a Mesh; see the loader's docstring."""
    sources = ("positions", "file", "primitive")
    if not isinstance(value, dict):
        where.fail("a table", f.describe(value))
    t = value
    given = [k for k in sources if k in t]
    if len(given) != 1:
        where.fail(
            "exactly one of positions, file, primitive",
            ", ".join(given) if given else "none of them",
        )
    if given[0] == "positions":
        data = _inline(t, where)
    elif given[0] == "file":
        data = _mesh_file(t, where)
    else:
        data = _primitive(t, where)
    normals = data.normals
    if isinstance(t.get("normals"), str):
        f.choice(t["normals"], where.at("normals"), ("auto",))
        if data.positions.shape[1] != 3:
            where.at("normals").fail(
                "(n, 3) positions for normals = 'auto'",
                f"positions of shape {data.positions.shape}",
            )
        normals = meshes.vertex_normals(data.positions, data.indices)
    elif "normals" in t and given[0] != "positions":
        where.at("normals").fail(
            "'auto' (a file or primitive brings its own normals)", f.describe(t["normals"])
        )
    world_from_model = f.transform(t, where)
    material = _material(t.get("material", {}), where.at("material"))
    if material.procedural is not None:
        if material.texture is not None:
            where.at("material").at("procedural").fail(
                "a texture or a procedural pattern, not both", "both"
            )
        if material.procedural.space == "uv" and data.uvs is None:
            where.at("material").at("procedural").at("space").fail(
                "'object' or 'world' for a mesh without uvs (or give the mesh uvs)", "'uv'"
            )
    if material.surface is not None and data.uvs is None:
        where.at("material").at("surface").fail(
            "a mesh with uvs (the map's tangent frame comes from them)", "a mesh without uvs"
        )
    return Mesh(
        name=f.string(t.get("name", f"mesh{index}"), where.at("name")),
        positions=data.positions,
        indices=data.indices,
        colors=data.colors,
        normals=normals,
        uvs=data.uvs,
        world_from_model=world_from_model,
        material=material,
    )
