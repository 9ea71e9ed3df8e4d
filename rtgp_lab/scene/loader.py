"""Scene descriptions (TOML files or dicts) to :class:`Scene` and back: the scripted-scene
contract that the CLI, lessons, tests and trace files rely on.

Structure (TOML shown; a dict has the same keys, ``[[mesh]]`` being a list under ``mesh``):

``name``
    Optional string; default: the file's stem, or ``"scene"`` for a dict.
``[camera]``
    The view part, one of: ``view`` (view_from_world, 4 rows of 4 numbers, row-major);
    ``eye``, ``target`` and ``up`` (default [0, 1, 0]) for look_at; or nothing (identity).
    The projection part, one of: ``projection`` (clip_from_view, row-major 4x4); ``fovy``
    (vertical field of view in DEGREES), ``near``, ``far`` and ``aspect`` (default 4/3, the
    640x480 frame; it is not adapted to the render size) for a perspective (``far =
    "infinity"``: the far plane at infinity, ``perspective_infinite``); ``ortho =
    [left, right, bottom, top]`` with ``near`` and ``far``; or nothing (identity). A missing
    camera is identity view and projection: positions are clip coordinates.
``[[mesh]]``
    One draw each, in order. ``name`` (default ``mesh<i>``); the geometry, exactly one of
    ``positions`` (n x 3, or n x 4 homogeneous model coordinates, kept as 4 columns) with
    ``indices`` (m x 3 integers; default 0..n-1 as consecutive triangles when n % 3 == 0),
    ``colors`` (n x 4 RGBA in [0, 1]; n x 3 gets alpha 1), ``normals`` (n x 3) and ``uvs``
    (n x 2); ``file`` (a mesh file read by trimesh, relative to the TOML file's folder; a
    dict's relative paths are relative to the current folder); or ``primitive`` (icosphere:
    ``subdivisions`` 3, ``radius`` 1; cube: ``size`` 1; plane: ``size`` [1, 1], ``segments``
    [1, 1]; cylinder: ``radius`` 1, ``height`` 2, ``sections`` 32). ``normals = "auto"``
    computes area-weighted vertex normals for any of the three. world_from_model is
    ``transform`` (row-major 4x4) or ``translate = [x, y, z]``, ``rotate = [ax, ay, az,
    degrees]``, ``scale = s | [sx, sy, sz]`` composed as T · R · S. ``[mesh.material]``:
    ``shading`` (see SHADINGS; the BRDF_SHADINGS evaluate ``rtgp_lab.shading.brdf``),
    ``color`` (RGBA or RGB), ``ambient``, ``specular``, ``shininess``, ``roughness``
    ([0, 1]), ``metallic`` ([0, 1]), ``f0`` ([0, 1]) or ``ior``, ``anisotropy`` ((−1, 1)),
    ``emission`` (RGB), ``[mesh.material.brdf]`` (more ``brdf()`` parameters),
    ``texture`` (see ``scene/texture_table.py``), ``procedural`` (see
    ``scene/procedural_table.py``), ``environment`` (see ``scene/environment_table.py``),
    ``surface`` (a normal, bump or parallax map: ``kind``, ``map`` a texture table,
    ``strength``, ``scale``, ``bias``; see ``scene/texture_table.py``). ``[mesh.state]``: this
    draw's own ``cull``, ``depth_test``, ``depth_write``, ``blend``, ``color_mask`` and
    ``[mesh.state.stencil]``, over the scene's ``[state]`` (GL state set before the draw
    call; transparent meshes after opaque ones, stencil masks).
``[[light]]``
    ``kind`` (directional, point, spot, area or hemisphere), ``color`` (RGB in [0, 1],
    default white), ``intensity`` (>= 0, default 1), and by kind: directional
    ``direction`` (the way the light travels); point ``position`` and ``attenuation``
    ("none", the default, "inverse_square" or [constant, linear, quadratic]); spot the
    point's keys, ``direction`` (its axis), ``inner`` and ``outer`` (cone half-angles in
    degrees, outer >= inner, defaults 20 and 30); area ``position``, ``shape`` (rect: its
    ``size`` [w, h] around ``direction``, the side it lights; sphere: ``radius``) and
    ``samples`` (1 … MAX_AREA_SAMPLES, default 16); hemisphere ``up`` (default [0, 1, 0])
    and ``ground`` (RGB, default black). Spot, area, hemisphere and attenuated point
    lights light per-fragment draws only (shading/lights.py). Directional and spot lights
    take ``shadow = { size, bias, slope_bias = [factor, units], normal_offset, filter,
    kernel }`` (``model.Shadow``; only ``size`` required), a depth pass each
    (pipeline/shadow.py).
``[state]``
    ``cull``, ``depth_test`` (a DEPTH_FUNCS name; TOML ``false`` disables it and ``true``
    means ``less``), ``depth_write``, ``blend``, ``clear_color`` (RGBA), ``clear_depth``,
    ``clear_stencil``, ``color_mask`` (glColorMask: a boolean or [r, g, b, a] booleans) and
    ``[state.stencil]`` (``enabled``, ``func``, ``ref``, ``mask``, ``fail``,
    ``depth_fail``, ``depth_pass``, ``write_mask``, and ``[state.stencil.back]``: the
    back faces' own func, ref, mask, ops and write_mask, two-sided stencil; the keys it
    omits are the front's). Defaults are OpenGL's.
``[[cell]]``, ``[[portal]]``
    The cells and portals of portal culling (``--cull portals``): a cell's ``name``, ``lo``
    and ``hi`` (its world box); a portal's two ``cells`` (names) and ``corners`` (a convex
    polygon, three or more points); see ``scene/portal_table.py``.
``[[pass]]``
    Passes drawn before the frame (``color``, ``depth``: a camera or a light's, a size, the
    meshes drawn) or after it (``post``: a full-screen effect over the previous pass's
    colour and depth); a material samples an attachment with ``texture = { pass =
    "NAME.color" }``; see ``scene/pass_table.py`` and ``pipeline/passes.py``.
``[[node]]``
    The scene graph: ``name`` (required, unique), ``parent`` (a node's name), the transform
    (parent_from_node, same keys as a mesh's) and ``mesh`` (a mesh's name). A mesh that
    nodes refer to is drawn once per referring node, named ``<mesh>@<node>``, with
    world_from_model = world_from_node · the mesh's transform; other meshes are drawn as
    they are. Draw order: meshes in description order, each expanded in node order.

Everything is validated; errors are :class:`SceneError` naming source, field and
expectation. Empty scenes (no meshes) and zero-area triangles are valid.
"""

from __future__ import annotations

import math
import os
import re
import tomllib
from dataclasses import replace
from pathlib import Path
from typing import Any, Literal, cast

import numpy as np

from rtgp_lab.geometry.camera import look_at, orthographic, perspective, perspective_infinite
from rtgp_lab.scene import fields as f
from rtgp_lab.scene.environment_table import environment_to_dict
from rtgp_lab.scene.errors import SceneError
from rtgp_lab.scene.fields import Where
from rtgp_lab.scene.graph import NodeSpec, build_graph, walk
from rtgp_lab.scene.mesh_table import material_brdf_to_dict, read_mesh
from rtgp_lab.scene.model import (
    AREA_SHAPES,
    BLEND_MODES,
    CULL_MODES,
    DEPTH_FUNCS,
    LIGHT_KINDS,
    MAX_AREA_SAMPLES,
    MAX_LIGHTS,
    MAX_SHADOW_SIZE,
    SHADOW_FILTERS,
    SHADOW_KINDS,
    STENCIL_FUNCS,
    STENCIL_OPS,
    BlendMode,
    Camera,
    CullMode,
    DepthFunc,
    Light,
    Mesh,
    Scene,
    Shadow,
    State,
    StencilFunc,
    StencilOp,
    StencilState,
)
from rtgp_lab.scene.pass_table import check_passes, passes_to_dicts, post_to_dict, read_passes
from rtgp_lab.scene.portal_table import read_cells, read_portals
from rtgp_lab.scene.portal_table import to_dicts as portal_dicts
from rtgp_lab.scene.procedural_table import procedural_to_dict
from rtgp_lab.scene.texture_table import surface_to_dict, texture_to_dict

LightKind = Literal["directional", "point", "spot", "area", "hemisphere"]

TOP_KEYS = ("name", "camera", "mesh", "light", "state", "node", "cell", "portal", "pass")
CAMERA_KEYS = (
    "view",
    "eye",
    "target",
    "up",
    "projection",
    "fovy",
    "aspect",
    "near",
    "far",
    "ortho",
)
LIGHT_KEYS = (
    "kind", "direction", "position", "up", "color", "intensity", "attenuation", "inner",
    "outer", "shape", "size", "radius", "samples", "ground", "shadow",
)  # fmt: skip
SHADOW_KEYS = ("size", "bias", "slope_bias", "normal_offset", "filter", "kernel")
#: Largest pcf side / Poisson tap count.
MAX_SHADOW_KERNEL = 15
_COMMON_LIGHT_KEYS = ("kind", "color", "intensity")
#: The keys each kind of light takes.
LIGHT_KIND_KEYS: dict[str, tuple[str, ...]] = {
    "directional": (*_COMMON_LIGHT_KEYS, "direction", "shadow"),
    "point": (*_COMMON_LIGHT_KEYS, "position", "attenuation"),
    "spot": (
        *_COMMON_LIGHT_KEYS,
        "position",
        "direction",
        "attenuation",
        "inner",
        "outer",
        "shadow",
    ),
    "area": (*_COMMON_LIGHT_KEYS, "position", "direction", "shape", "size", "radius", "samples"),
    "hemisphere": (*_COMMON_LIGHT_KEYS, "up", "ground"),
}
ATTENUATIONS: dict[str, tuple[float, float, float]] = {
    "none": (1.0, 0.0, 0.0),
    "inverse_square": (0.0, 0.0, 1.0),
}
STATE_KEYS = (
    "cull",
    "depth_test",
    "depth_write",
    "blend",
    "stencil",
    "color_mask",
    "clear_color",
    "clear_depth",
    "clear_stencil",
)
#: The keys a ``[[mesh]]``'s own ``state`` table may set (clearing is per frame).
DRAW_STATE_KEYS = ("cull", "depth_test", "depth_write", "blend", "stencil", "color_mask")
#: The keys of a ``[state.stencil.back]`` table (the back faces' own, GL_BACK).
STENCIL_FACE_KEYS = ("func", "ref", "mask", "fail", "depth_fail", "depth_pass", "write_mask")
STENCIL_KEYS = ("enabled", *STENCIL_FACE_KEYS, "back")
NODE_KEYS = ("name", "parent", "mesh", *f.TRANSFORM_KEYS)
DEFAULT_ASPECT = 4.0 / 3.0


# ---------------------------------------------------------------------------------------
# Reading


def _camera(value: Any, where: Where) -> Camera:
    t = f.table(value, where, CAMERA_KEYS)
    # The view part: an explicit matrix, a look-at, or the identity.
    look = [k for k in ("eye", "target", "up") if k in t]
    if "view" in t:
        if look:
            where.at(look[0]).fail(
                "either view or eye/target/up, not both", f"both view and {look[0]}"
            )
        view = f.matrix4(t["view"], where.at("view"))
    elif look:
        for key in ("eye", "target"):
            if key not in t:
                where.at(key).fail("a value (eye and target go together)", "nothing")
        eye = f.vector(t["eye"], where.at("eye"), 3)
        target = f.vector(t["target"], where.at("target"), 3)
        up = f.vector(t.get("up", [0.0, 1.0, 0.0]), where.at("up"), 3)
        try:
            view = look_at(eye, target, up)
        except ValueError as error:
            where.fail("eye != target and up not parallel to target - eye", str(error))
    else:
        view = np.eye(4)
    # The projection part: an explicit matrix, a perspective, an orthographic box, or identity.
    lens = [k for k in ("fovy", "ortho", "near", "far", "aspect") if k in t]
    if "projection" in t:
        if lens:
            where.at(lens[0]).fail(
                "either projection or fovy/ortho/near/far, not both",
                f"both projection and {lens[0]}",
            )
        projection = f.matrix4(t["projection"], where.at("projection"))
    elif lens:
        if "fovy" in t and "ortho" in t:
            where.at("ortho").fail("either fovy (perspective) or ortho, not both", "both")
        if "fovy" not in t and "ortho" not in t:
            where.at(lens[0]).fail("fovy or ortho to go with near/far/aspect", f"only {lens}")
        for key in ("near", "far"):
            if key not in t:
                where.at(key).fail(
                    "a value (near and far are required with fovy or ortho)", "nothing"
                )
        # far = "infinity": a perspective's far plane at infinity (z-fail shadow volumes).
        infinite = "fovy" in t and t["far"] == "infinity"
        far = math.inf if infinite else f.number(t["far"], where.at("far"))
        if "fovy" in t:
            fovy = f.number(
                t["fovy"],
                where.at("fovy"),
                0.0,
                180.0,
                lo_open=True,
                hi_open=True,
                unit=" (degrees)",
            )
            aspect = f.number(
                t.get("aspect", DEFAULT_ASPECT), where.at("aspect"), 0.0, lo_open=True
            )
            near = f.number(t["near"], where.at("near"), 0.0, lo_open=True)
            if not far > near:
                where.at("far").fail(f"a finite number > near = {near}", repr(far))
            projection = (perspective_infinite(math.radians(fovy), aspect, near) if infinite
                          else perspective(math.radians(fovy), aspect, near, far))  # fmt: skip
        else:
            if "aspect" in t:
                where.at("aspect").fail(
                    "no aspect with ortho (left/right/bottom/top set it)", repr(t["aspect"])
                )
            left, right, bottom, top = f.vector(t["ortho"], where.at("ortho"), 4)
            near = f.number(t["near"], where.at("near"))
            if left == right or bottom == top or near == far:
                where.fail(
                    "ortho = [left, right, bottom, top] and near, far with left != right,"
                    " bottom != top, near != far",
                    f"{[left, right, bottom, top]}, near={near}, far={far}",
                )
            projection = orthographic(left, right, bottom, top, near, far)
    else:
        projection = np.eye(4)
    return Camera(view_from_world=view, clip_from_view=projection)


def _light(value: Any, where: Where) -> Light:
    t = f.table(value, where, LIGHT_KEYS, required=("kind",))
    kind = f.choice(t["kind"], where.at("kind"), LIGHT_KINDS)
    allowed = LIGHT_KIND_KEYS[kind]
    for key in t:
        if key == "shadow" and kind not in SHADOW_KINDS:
            kinds = " and ".join(SHADOW_KINDS)
            where.at(key).fail(f"no shadow for a {kind} light (shadow maps are made for "
                               f"{kinds} lights)", f.describe(t[key]))  # fmt: skip
        if key not in allowed:
            where.at(key).fail(f"no {key} for a {kind} light (it takes {', '.join(allowed)})",
                               f.describe(t[key]))  # fmt: skip
    key = {"directional": "direction", "hemisphere": "up"}.get(kind, "position")
    if key not in t and kind != "hemisphere":
        where.at(key).fail(f"a value ({key} is required for a {kind} light)", "nothing")
    vector = f.vector3(t.get(key, (0.0, 1.0, 0.0)), where.at(key))
    if kind in ("directional", "hemisphere") and not any(vector):
        where.at(key).fail("a non-zero direction", str(list(vector)))
    d = Light(kind="point", vector=(0.0, 0.0, 0.0))
    extra: dict[str, Any] = {}
    if "attenuation" in t:
        extra["attenuation"] = _attenuation(t["attenuation"], where.at("attenuation"))
    if "direction" in t and kind != "directional":
        extra["direction"] = f.vector3(t["direction"], where.at("direction"))
        if not any(extra["direction"]):
            where.at("direction").fail("a non-zero direction", str(list(extra["direction"])))
    elif kind in ("spot",) or (kind == "area" and t.get("shape", "rect") == "rect"):
        where.at("direction").fail(f"a value (direction is required for a {kind} light)",
                                   "nothing")  # fmt: skip
    if kind == "spot":
        inner = f.number(t.get("inner", d.inner), where.at("inner"), 0.0, 90.0, hi_open=True,
                         unit=" (degrees)")  # fmt: skip
        outer = f.number(t.get("outer", max(d.outer, inner)), where.at("outer"), 0.0, 90.0,
                         hi_open=True, unit=" (degrees)")  # fmt: skip
        if outer < inner:
            where.at("outer").fail(f"an angle >= inner = {inner} (degrees)", repr(outer))
        extra["inner"], extra["outer"] = inner, outer
    if kind == "area":
        extra["shape"] = f.choice(t.get("shape", d.shape), where.at("shape"), AREA_SHAPES)
        other = "radius" if extra["shape"] == "rect" else "size"
        if other in t:
            where.at(other).fail(f"no {other} for a {extra['shape']} area light", f"{other}")
        if "size" in t:
            w, h = f.vector(t["size"], where.at("size"), 2)
            if not (w > 0 and h > 0):
                where.at("size").fail("two sizes > 0", str([w, h]))
            extra["size"] = (w, h)
        if "radius" in t:
            extra["radius"] = f.number(t["radius"], where.at("radius"), 0.0, lo_open=True)
        extra["samples"] = f.integer(t.get("samples", d.samples), where.at("samples"), 1,
                                     MAX_AREA_SAMPLES)  # fmt: skip
    if "ground" in t:
        extra["ground"] = f.rgb(t["ground"], where.at("ground"))
    if "shadow" in t:
        extra["shadow"] = _shadow(t["shadow"], where.at("shadow"))
    return Light(
        kind=cast(LightKind, kind),
        vector=vector,
        color=f.rgb(t.get("color", (1.0, 1.0, 1.0)), where.at("color")),
        intensity=f.number(t.get("intensity", 1.0), where.at("intensity"), 0.0),
        **extra,
    )


def _shadow(value: Any, where: Where) -> Shadow:
    """A light's ``shadow`` table: ``size`` required, the rest ``Shadow``'s defaults."""
    t = f.table(value, where, SHADOW_KEYS, required=("size",))
    d = Shadow(size=1)
    factor, units = f.vector(t.get("slope_bias", d.slope_bias), where.at("slope_bias"), 2)
    return Shadow(
        size=f.integer(t["size"], where.at("size"), 1, MAX_SHADOW_SIZE),
        bias=f.number(t.get("bias", d.bias), where.at("bias"), -1.0, 1.0),
        slope_bias=(factor, units),
        normal_offset=f.number(
            t.get("normal_offset", d.normal_offset), where.at("normal_offset"), 0.0, 64.0
        ),
        filter=cast(Any, f.choice(t.get("filter", d.filter), where.at("filter"), SHADOW_FILTERS)),
        kernel=f.integer(t.get("kernel", d.kernel), where.at("kernel"), 1, MAX_SHADOW_KERNEL),
    )


def _attenuation(value: Any, where: Where) -> tuple[float, float, float]:
    """``"none"``, ``"inverse_square"`` or [constant, linear, quadratic] (not all 0)."""
    if isinstance(value, str):
        name = f.choice(value, where, tuple(ATTENUATIONS))
        return ATTENUATIONS[name]
    if not isinstance(value, list | tuple):
        where.fail("'none', 'inverse_square' or [constant, linear, quadratic]",
                   f.describe(value))  # fmt: skip
    c, lin, q = f.vector(value, where, 3)
    if min(c, lin, q) < 0 or not (c > 0 or lin > 0 or q > 0):
        where.fail("[constant, linear, quadratic] >= 0, not all 0", str([c, lin, q]))
    return c, lin, q


def _stencil(
    value: Any, where: Where, d: StencilState, keys: tuple[str, ...] = STENCIL_KEYS
) -> StencilState:
    """A [state.stencil] table (or its ``back`` table, ``keys`` = STENCIL_FACE_KEYS);
    keys it omits take the values of ``d``. A ``back`` table's omitted keys take the
    front's values as read."""
    t = f.table(value, where, keys)

    def op(key: str) -> StencilOp:
        return cast(StencilOp, f.choice(t.get(key, getattr(d, key)), where.at(key), STENCIL_OPS))

    def byte(key: str) -> int:
        return f.integer(t.get(key, getattr(d, key)), where.at(key), 0, 255)

    front = StencilState(
        enabled=f.boolean(t.get("enabled", d.enabled), where.at("enabled")),
        func=cast(StencilFunc, f.choice(t.get("func", d.func), where.at("func"), STENCIL_FUNCS)),
        ref=byte("ref"),
        mask=byte("mask"),
        fail=op("fail"),
        depth_fail=op("depth_fail"),
        depth_pass=op("depth_pass"),
        write_mask=byte("write_mask"),
    )
    if "back" not in t:
        return replace(front, back=d.back) if keys is STENCIL_KEYS else front
    return replace(front, back=_stencil(t["back"], where.at("back"), front, STENCIL_FACE_KEYS))


def _color_mask(value: Any, where: Where) -> tuple[bool, bool, bool, bool]:
    """glColorMask: one boolean for every channel, or [red, green, blue, alpha]."""
    if isinstance(value, bool):
        return (value, value, value, value)
    if not isinstance(value, list | tuple) or len(value) != 4:
        where.fail("a boolean or a list of 4 booleans [red, green, blue, alpha]",
                   f.describe(value))  # fmt: skip
    r, g, b, a = (f.boolean(v, where.at(k)) for k, v in enumerate(value))
    return (r, g, b, a)


def _state(
    value: Any, where: Where, d: State | None = None, keys: tuple[str, ...] = STATE_KEYS
) -> State:
    """A [state] table; keys it omits take the values of ``d`` (GL's defaults if None)."""
    t = f.table(value, where, keys)
    d = d or State()
    depth_test = t.get("depth_test", d.depth_test)
    if isinstance(depth_test, bool):  # TOML `depth_test = false` (off) or `true` (GL's less)
        depth_test = "less" if depth_test else "false"
    return State(
        cull=cast(CullMode, f.choice(t.get("cull", d.cull), where.at("cull"), CULL_MODES)),
        depth_test=cast(DepthFunc, f.choice(depth_test, where.at("depth_test"), DEPTH_FUNCS)),
        depth_write=f.boolean(t.get("depth_write", d.depth_write), where.at("depth_write")),
        blend=cast(BlendMode, f.choice(t.get("blend", d.blend), where.at("blend"), BLEND_MODES)),
        stencil=_stencil(t.get("stencil", {}), where.at("stencil"), d.stencil),
        color_mask=_color_mask(t.get("color_mask", d.color_mask), where.at("color_mask")),
        clear_color=f.rgba(t.get("clear_color", d.clear_color), where.at("clear_color")),
        clear_depth=f.number(t.get("clear_depth", d.clear_depth), where.at("clear_depth"), 0, 1),
        clear_stencil=f.integer(
            t.get("clear_stencil", d.clear_stencil), where.at("clear_stencil"), 0, 255
        ),
    )


def _node(value: Any, where: Where) -> NodeSpec:
    t = f.table(value, where, NODE_KEYS, required=("name",))
    parent = t.get("parent")
    mesh = t.get("mesh")
    return NodeSpec(
        name=f.string(t["name"], where.at("name")),
        parent=None if parent is None else f.string(parent, where.at("parent")),
        parent_from_node=f.transform(t, where),
        mesh=None if mesh is None else f.string(mesh, where.at("mesh")),
    )


def _instances(meshes_: list[Mesh], specs: list[NodeSpec], source: str) -> list[Mesh]:
    """Expand the meshes that nodes refer to: one draw per referring node, in node order."""
    positions: dict[str, list[int]] = {}
    for i, mesh in enumerate(meshes_):
        positions.setdefault(mesh.name, []).append(i)
    for i, spec in enumerate(specs):
        if spec.mesh is None:
            continue
        found = positions.get(spec.mesh, [])
        if len(found) != 1:
            expected = f"the name of a mesh ({', '.join(positions) or 'there are none'})"
            got = (
                f"{spec.mesh!r}"
                if not found
                else (f"{spec.mesh!r}, the name of several meshes {found}")
            )
            raise SceneError(source, f"node[{i}].mesh", expected, got)
    roots = build_graph(specs, source)
    with np.errstate(over="ignore", invalid="ignore"):  # overflow is reported below
        ctm = {node.name: m for node, m in walk(roots)}
    draws = []
    for mesh in meshes_:
        users = [spec.name for spec in specs if spec.mesh == mesh.name]
        if not users:
            draws.append(mesh)
        for node in users:
            with np.errstate(over="ignore", invalid="ignore"):
                world_from_model = ctm[node] @ mesh.world_from_model
            if not np.isfinite(world_from_model).all():
                raise SceneError(
                    source,
                    f"node[{[s.name for s in specs].index(node)}]",
                    "transforms whose product is finite",
                    f"a non-finite CTM for mesh {mesh.name!r}",
                )
            draws.append(
                replace(mesh, name=f"{mesh.name}@{node}", world_from_model=world_from_model)
            )
    return draws


def scene_from_dict(d: dict[str, Any], source: str = "<dict>") -> Scene:
    """Build and validate a scene from the structure described in this module's docstring.

    Args:
        d: the description, as ``tomllib`` or ``json`` produce it (numpy arrays allowed).
        source: where it came from, for error messages; when it names an existing file,
            relative mesh ``file`` paths are resolved against that file's folder.

    Raises:
        SceneError: naming the source, the field path and what was expected.
    """
    root = Where(source)
    t = f.table(d, root, TOP_KEYS)
    default_name = "scene" if source == "<dict>" else Path(source).stem
    name = f.string(t.get("name", default_name), root.at("name"))
    camera = _camera(t.get("camera", {}), root.at("camera"))
    state = _state(t.get("state", {}), root.at("state"))
    mesh_list = []
    for i, m in enumerate(f.table_list(t.get("mesh", []), root.at("mesh"), "mesh")):
        mesh = read_mesh(m, root.at("mesh").at(i), i)
        if "state" in m:  # this draw's own state, over the scene's
            where = root.at("mesh").at(i).at("state")
            mesh = replace(mesh, state=_state(m["state"], where, state, DRAW_STATE_KEYS))
        mesh_list.append(mesh)
    lights = tuple(
        _light(x, root.at("light").at(i))
        for i, x in enumerate(f.table_list(t.get("light", []), root.at("light"), "light"))
    )
    if len(lights) > MAX_LIGHTS:
        raise SceneError(source, "light", f"at most {MAX_LIGHTS} lights (as many as the "
                         "shaders take)", f"{len(lights)} lights")  # fmt: skip
    specs = [
        _node(x, root.at("node").at(i))
        for i, x in enumerate(f.table_list(t.get("node", []), root.at("node"), "node"))
    ]
    draws = _instances(mesh_list, specs, source) if specs else mesh_list
    cells = read_cells(t.get("cell", []), root.at("cell"))
    portals = read_portals(t.get("portal", []), root.at("portal"), cells)
    passes = read_passes(t.get("pass", []), root.at("pass"), lights, _camera)
    check_passes(passes, draws, source)
    return Scene(name=name, camera=camera, meshes=tuple(draws), lights=lights, state=state,
                 cells=cells, portals=portals, passes=passes)  # fmt: skip


# ---------------------------------------------------------------------------------------
# Writing


def _floats(a: np.ndarray) -> list[Any]:
    return np.asarray(a, dtype=np.float64).tolist()


def _mesh_to_dict(mesh: Mesh, arrays: bool) -> dict[str, Any]:
    def vertex_data(a: np.ndarray, dtype: type) -> Any:
        out: np.ndarray = np.array(a, dtype=dtype)  # a copy either way: the dict owns its data
        return out if arrays else out.tolist()

    d: dict[str, Any] = {
        "name": mesh.name,
        "positions": vertex_data(mesh.positions, np.float64),
        "indices": vertex_data(mesh.indices, np.int64),
    }
    for key in ("colors", "normals", "uvs"):
        value = getattr(mesh, key)
        if value is not None:
            d[key] = vertex_data(value, np.float64)
    m = mesh.material
    d["transform"] = _floats(mesh.world_from_model)
    d["material"] = {
        "shading": m.shading,
        "color": [float(x) for x in m.color],
        "ambient": float(m.ambient),
        "specular": float(m.specular),
        "shininess": float(m.shininess),
    }
    d["material"].update(material_brdf_to_dict(m))
    if m.texture is not None:
        d["material"]["texture"] = texture_to_dict(m.texture)
    if m.procedural is not None:
        d["material"]["procedural"] = procedural_to_dict(m.procedural)
    if m.environment is not None:
        d["material"]["environment"] = environment_to_dict(m.environment)
    if m.surface is not None:
        d["material"]["surface"] = surface_to_dict(m.surface)
    if m.post is not None:
        d["material"]["post"] = post_to_dict(m.post)
    if mesh.state is not None:
        d["state"] = _state_to_dict(mesh.state, clears=False)
    return d


def _stencil_to_dict(st: StencilState) -> dict[str, Any]:
    d: dict[str, Any] = {
        "enabled": bool(st.enabled),
        "func": st.func,
        "ref": int(st.ref),
        "mask": int(st.mask),
        "fail": st.fail,
        "depth_fail": st.depth_fail,
        "depth_pass": st.depth_pass,
        "write_mask": int(st.write_mask),
    }
    if st.back is not None:  # (one-state scenes stay as they were)
        back = _stencil_to_dict(st.back)
        d["back"] = {k: back[k] for k in STENCIL_FACE_KEYS}
    return d


def _state_to_dict(s: State, clears: bool) -> dict[str, Any]:
    d: dict[str, Any] = {
        "cull": s.cull,
        "depth_test": s.depth_test,
        "depth_write": bool(s.depth_write),
        "blend": s.blend,
        "stencil": _stencil_to_dict(s.stencil),
    }
    if s.color_mask != (True, True, True, True):
        d["color_mask"] = [bool(c) for c in s.color_mask]
    if clears:
        d["clear_color"] = [float(x) for x in s.clear_color]
        d["clear_depth"] = float(s.clear_depth)
        d["clear_stencil"] = int(s.clear_stencil)
    return d


def _light_to_dict(light: Light) -> dict[str, Any]:
    """A light's table: the keys of its kind only (a directional or point light's are the
    four they always had)."""
    key = {"directional": "direction", "hemisphere": "up"}.get(light.kind, "position")
    d: dict[str, Any] = {
        "kind": light.kind,
        key: [float(x) for x in light.vector],
        "color": [float(x) for x in light.color],
        "intensity": float(light.intensity),
    }
    allowed = LIGHT_KIND_KEYS[light.kind]
    if "attenuation" in allowed and light.attenuation != (1.0, 0.0, 0.0):
        d["attenuation"] = [float(x) for x in light.attenuation]
    if "direction" in allowed and key != "direction":
        d["direction"] = [float(x) for x in light.direction]
    if light.kind == "spot":
        d["inner"], d["outer"] = float(light.inner), float(light.outer)
    if light.kind == "area":
        d["shape"], d["samples"] = light.shape, int(light.samples)
        if light.shape == "rect":
            d["size"] = [float(x) for x in light.size]
        else:
            d["radius"] = float(light.radius)
    if light.kind == "hemisphere":
        d["ground"] = [float(x) for x in light.ground]
    if light.shadow is not None:
        m = light.shadow
        d["shadow"] = {"size": int(m.size), "bias": float(m.bias),
                       "slope_bias": [float(x) for x in m.slope_bias],
                       "normal_offset": float(m.normal_offset), "filter": m.filter,
                       "kernel": int(m.kernel)}  # fmt: skip
    return d


def scene_to_dict(scene: Scene, arrays: bool = False) -> dict[str, Any]:
    """A plain JSON-ready dict (lists of Python floats and ints) of a scene.

    With ``arrays``, the meshes' per-vertex data and indices stay numpy arrays (copies): what
    trace files store as ``.npy`` members instead of JSON text (``trace.store``).

    Everything is written explicitly (matrices, never look-at or TRS conveniences; meshes
    after node expansion; file and primitive meshes inlined), so that
    ``scene_from_dict(scene_to_dict(s))`` rebuilds bit-identical float64 arrays. An empty
    positions array comes back as (0, 3).
    """
    return (
        {
            "name": scene.name,
            "camera": {
                "view": _floats(scene.camera.view_from_world),
                "projection": _floats(scene.camera.clip_from_view),
            },
            "mesh": [_mesh_to_dict(m, arrays) for m in scene.meshes],
            "light": [_light_to_dict(light) for light in scene.lights],
            "state": _state_to_dict(scene.state, clears=True),
        }
        | portal_dicts(scene.cells, scene.portals)
        | passes_to_dicts(scene.passes)
    )


# ---------------------------------------------------------------------------------------
# Files


def _toml_position(error: tomllib.TOMLDecodeError, text: str) -> str:
    """'line L, column C' from tomllib's message (which has no attributes before 3.14)."""
    match = re.search(r"at line (\d+), column (\d+)", str(error))
    if match:
        return f"line {match.group(1)}, column {match.group(2)}"
    return f"line {text.count(chr(10)) + 1} (end of document)"


def load_toml(path: str | os.PathLike[str]) -> Scene:
    """Read and validate a scene TOML file (see the module docstring for the structure)."""
    path = Path(path)
    source = str(path)
    if path.is_dir():
        raise SceneError(source, "(file)", "a .toml scene file", "a directory")
    if not path.is_file():
        raise SceneError(source, "(file)", "an existing .toml scene file", "no such file")
    try:
        text = path.read_bytes().decode("utf-8")
    except UnicodeDecodeError as error:
        raise SceneError(source, "(file)", "UTF-8 text (TOML)", str(error)) from error
    try:
        d = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise SceneError(source, _toml_position(error, text), "valid TOML", str(error)) from error
    return scene_from_dict(d, source=source)
