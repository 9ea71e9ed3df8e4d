"""Reading and writing the passes a scene declares (``[[pass]]``) and a post quad's material.

    [[pass]]
    name = "monitor"            unique, not ``frame`` (the scene's own draws)
    kind = "color"              color | depth | gbuffer | post
    camera = { eye, target, fovy, near, far, ... }   (color, depth, gbuffer; the [camera]
                                keys)
    light = 0                   (color, depth, gbuffer; instead of camera) a directional or
                                spot light's fitted camera (pipeline/shadow.py)
    size = 256 | [w, h]         (color, depth, gbuffer) 1 … MAX_PASS_SIZE texels, default 256
    draws = ["floor", "box"]    (color, depth, gbuffer) the meshes it draws, by name; default every
                                mesh that samples no pass
    effect = "fog"              (post) one of POST_EFFECTS: fog, with fog_color (RGB) and
                                density (≥ 0, per world unit); ssao, with gbuffer (an
                                earlier gbuffer pass drawn from the scene's camera, at the
                                frame's size), radius (> 0, view units, default 0.5) and
                                samples (1 … 1024, default 16)
    input = "frame"             (post) the pass whose attachments it reads: ``frame`` or
                                an earlier post pass (a post pass is the frame's size);
                                default the previous one (the frame for the first)

Color, depth and gbuffer passes are drawn before the frame, post passes after it, so post
passes come last. A gbuffer pass is drawn deferred (pipeline/deferred.py); it has the
G-buffer's attachments besides color and depth (PASS_ATTACHMENTS). A material samples an
attachment with ``texture = { pass = "monitor.color", ... }`` (``scene/texture_table.py``);
``check_passes`` refuses a pass that does not exist, an attachment its pass does not have
(a depth pass's colour, a color pass's normal), a post pass (drawn after every mesh), and
a pass drawing a mesh that samples that pass or a later one (a cycle).

A post pass's quad carries ``material.post = { effect, color, depth, view_from_clip,
fog_color, density, occlusion }`` (texture tables, occlusion for ssao only, and a 4x4
matrix): what the runner draws
(pipeline/passes.py), written into the post pass's trace.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any, cast

import numpy as np

from rtgp_lab.scene import fields as f
from rtgp_lab.scene.errors import SceneError
from rtgp_lab.scene.fields import Where
from rtgp_lab.scene.model import (
    MAX_PASS_SIZE,
    PASS_ATTACHMENTS,
    PASS_KINDS,
    POST_EFFECTS,
    SHADOW_KINDS,
    Camera,
    Light,
    MaterialPost,
    Mesh,
    RenderPass,
)
from rtgp_lab.scene.texture_table import pass_reference, read_texture, texture_to_dict

_DRAWN_KEYS = ("name", "kind", "camera", "light", "size", "draws")
#: The keys each kind of pass takes.
PASS_KIND_KEYS: dict[str, tuple[str, ...]] = {
    "color": _DRAWN_KEYS,
    "depth": _DRAWN_KEYS,
    "gbuffer": _DRAWN_KEYS,
    "post": ("name", "kind", "effect", "input", "fog_color", "density", "gbuffer", "radius",
             "samples"),
}  # fmt: skip
#: The keys only one post effect takes.
EFFECT_KEYS: dict[str, tuple[str, ...]] = {"fog": ("fog_color", "density"),
                                           "ssao": ("gbuffer", "radius", "samples")}  # fmt: skip
PASS_KEYS = tuple(dict.fromkeys(k for keys in PASS_KIND_KEYS.values() for k in keys))
POST_KEYS = ("effect", "color", "depth", "view_from_clip", "fog_color", "density", "occlusion")


def _size(value: Any, where: Where) -> tuple[int, int]:
    if isinstance(value, list | tuple):
        if len(value) != 2:
            where.fail(f"a side or [width, height] in 1 … {MAX_PASS_SIZE} texels",
                       f.describe(value))  # fmt: skip
        w, h = (f.integer(v, where.at(k), 1, MAX_PASS_SIZE) for k, v in enumerate(value))
        return w, h
    side = f.integer(value, where, 1, MAX_PASS_SIZE)
    return side, side


def _pass(value: Any, where: Where, lights: Sequence[Light],
          read_camera: Callable[[Any, Where], Camera]) -> RenderPass:  # fmt: skip
    t = f.table(value, where, PASS_KEYS, required=("name", "kind"))
    name = f.string(t["name"], where.at("name"))
    if name == "frame" or not name:
        where.at("name").fail("a pass name other than 'frame' (the scene's own draws)", repr(name))
    kind = f.choice(t["kind"], where.at("kind"), PASS_KINDS)
    allowed = PASS_KIND_KEYS[kind]
    for key in t:
        if key not in allowed:
            where.at(key).fail(f"no {key} for a {kind} pass (it takes {', '.join(allowed)})",
                               f.describe(t[key]))  # fmt: skip
    d = RenderPass(name, cast(Any, kind))
    if kind == "post":
        fog = f.rgb(t.get("fog_color", d.fog_color), where.at("fog_color"))
        density = f.number(t.get("density", d.density), where.at("density"), 0.0, 1e6)
        effect = f.choice(t.get("effect", d.effect), where.at("effect"), POST_EFFECTS)
        for other, keys in EFFECT_KEYS.items():
            for key in keys:
                if other != effect and key in t:
                    where.at(key).fail(f"no {key} for a {effect} post pass (it is {other}'s)",
                                       f.describe(t[key]))  # fmt: skip
        if effect == "ssao" and "gbuffer" not in t:
            where.at("gbuffer").fail("the name of a gbuffer pass (ssao reads its depth and "
                                     "normals)", "nothing")  # fmt: skip
        gbuffer = None if "gbuffer" not in t else f.string(t["gbuffer"], where.at("gbuffer"))
        radius = f.number(t.get("radius", d.radius), where.at("radius"), 0.0, 1e6, lo_open=True)
        samples = f.integer(t.get("samples", d.samples), where.at("samples"), 1, 1024)
        source = None if "input" not in t else f.string(t["input"], where.at("input"))
        return RenderPass(name, "post", effect=cast(Any, effect), fog_color=fog, density=density,
                          input=source, gbuffer=gbuffer, radius=radius,
                          samples=samples)  # fmt: skip
    if "camera" in t and "light" in t:
        where.at("light").fail("a camera or a light, not both", "both")
    camera = read_camera(t["camera"], where.at("camera")) if "camera" in t else None
    light = None
    if "light" in t:
        light = f.integer(t["light"], where.at("light"), 0, max(len(lights) - 1, 0))
        if not lights or lights[light].kind not in SHADOW_KINDS:
            got = f"light {light}" + (f", a {lights[light].kind} light" if lights else " (none)")
            where.at("light").fail(f"the index of a {' or '.join(SHADOW_KINDS)} light", got)
    draws = None
    if "draws" in t:
        items = t["draws"]
        if not isinstance(items, list):
            where.at("draws").fail("a list of mesh names", f.describe(items))
        draws = tuple(f.string(x, where.at("draws").at(k)) for k, x in enumerate(items))
    size = _size(t.get("size", d.size), where.at("size"))
    return RenderPass(name, cast(Any, kind), camera, light, size, draws)


def read_passes(value: Any, where: Where, lights: Sequence[Light],
                read_camera: Callable[[Any, Where], Camera]) -> tuple[RenderPass, ...]:  # fmt: skip
    """The ``[[pass]]`` list (module docstring): names unique, post passes last, a post
    pass's input the frame or an earlier post pass."""
    passes: list[RenderPass] = []
    for i, x in enumerate(f.table_list(value, where, "pass")):
        p = _pass(x, where.at(i), lights, read_camera)
        names = [q.name for q in passes]
        if p.name in names:
            where.at(i).at("name").fail("a name no other pass has", repr(p.name))
        if p.kind != "post" and passes and passes[-1].kind == "post":
            where.at(i).at("kind").fail(
                "post passes last (color and depth passes are drawn before the frame, post "
                "passes after it)",
                f"a {p.kind} pass after post pass {passes[-1].name!r}")  # fmt: skip
        if p.kind == "post" and p.input is not None and p.input != "frame":
            earlier = [q.name for q in passes if q.kind == "post"]
            if p.input not in earlier:
                where.at(i).at("input").fail(
                    f"'frame' or an earlier post pass ({', '.join(earlier) or 'there are none'}"
                    "; a post pass is the frame's size)", repr(p.input))  # fmt: skip
        if p.gbuffer is not None:
            frames = [q.name for q in passes if q.kind == "gbuffer" and q.camera is None
                      and q.light is None]  # fmt: skip
            if p.gbuffer not in frames:
                where.at(i).at("gbuffer").fail(
                    "an earlier gbuffer pass with the scene's camera (no camera, no light): "
                    f"{', '.join(frames) or 'there are none'}", repr(p.gbuffer))  # fmt: skip
        passes.append(p)
    return tuple(passes)


def check_passes(passes: Sequence[RenderPass], meshes: Sequence[Mesh], source: str) -> None:
    """The scene's attachment references (module docstring), or a SceneError naming the
    mesh or pass."""
    order = {p.name: k for k, p in enumerate(passes)}
    names = ", ".join(order) or "the scene declares none"
    samples: dict[str, int] = {}  # mesh name -> index of the pass it samples
    for i, mesh in enumerate(meshes):
        ref = pass_reference(mesh.material.texture)
        if ref is None:
            continue
        where = f"mesh[{i}].material.texture.pass"
        name, attachment = ref
        if name not in order:
            raise SceneError(source, where, f"the name of a pass ({names})", repr(name))
        p = passes[order[name]]
        if p.kind == "post":
            raise SceneError(source, where, "a color, depth or gbuffer pass (post passes are "
                             "drawn after every mesh)", f"post pass {name!r}")  # fmt: skip
        has = PASS_ATTACHMENTS[p.kind]
        if attachment not in has:
            raise SceneError(source, where, f"an attachment of {p.kind} pass {name!r} "
                             f"({', '.join(f'{name}.{a}' for a in has)})",
                             f"{name}.{attachment}")  # fmt: skip
        samples[mesh.name] = order[name]
    mesh_names = [m.name for m in meshes]
    for k, p in enumerate(passes):
        if p.draws is None:
            continue
        for j, draw in enumerate(p.draws):
            where = f"pass[{k}].draws[{j}]"
            if draw not in mesh_names:
                raise SceneError(source, where, f"the name of a mesh ({', '.join(mesh_names)})",
                                 repr(draw))  # fmt: skip
            if samples.get(draw, -1) >= k:
                later = passes[samples[draw]].name
                raise SceneError(source, where, f"a mesh that samples only passes drawn before "
                                 f"{p.name!r} (no cycles)",
                                 f"{draw!r}, which samples pass {later!r}")  # fmt: skip


def pass_draws(p: RenderPass, meshes: Sequence[Mesh]) -> list[int]:
    """The draw ids a color, depth or gbuffer pass draws (``draws``; default the meshes that sample
    no pass)."""
    if p.draws is None:
        return [d for d, m in enumerate(meshes) if pass_reference(m.material.texture) is None]
    return [d for d, m in enumerate(meshes) if m.name in p.draws]


def passes_to_dicts(passes: Sequence[RenderPass]) -> dict[str, Any]:
    """``{"pass": [...]}`` (nothing without passes): the tables ``read_passes`` reads back;
    a camera as its two matrices."""
    if not passes:
        return {}
    out = []
    for p in passes:
        d: dict[str, Any] = {"name": p.name, "kind": p.kind}
        if p.kind == "post":
            d.update(effect=p.effect, fog_color=[float(c) for c in p.fog_color],
                     density=float(p.density))  # fmt: skip
            if p.input is not None:
                d["input"] = p.input
            if p.effect == "ssao":
                del d["fog_color"], d["density"]
                d.update(gbuffer=p.gbuffer, radius=float(p.radius), samples=int(p.samples))
        else:
            d["size"] = [int(p.size[0]), int(p.size[1])]
            if p.camera is not None:
                d["camera"] = {
                    "view": np.asarray(p.camera.view_from_world, float).tolist(),
                    "projection": np.asarray(p.camera.clip_from_view, float).tolist(),
                }
            if p.light is not None:
                d["light"] = int(p.light)
            if p.draws is not None:
                d["draws"] = list(p.draws)
        out.append(d)
    return {"pass": out}


def read_post(value: Any, where: Where) -> MaterialPost:
    """A quad's ``material.post`` table (module docstring)."""
    t = f.table(value, where, POST_KEYS, POST_KEYS[:-1])
    effect = f.choice(t["effect"], where.at("effect"), POST_EFFECTS)
    occlusion = None
    if effect == "ssao" or "occlusion" in t:
        occlusion = read_texture(t.get("occlusion"), where.at("occlusion"))
    return MaterialPost(
        cast(Any, effect), read_texture(t["color"], where.at("color")),
        read_texture(t["depth"], where.at("depth")),
        f.matrix4(t["view_from_clip"], where.at("view_from_clip")),
        f.rgb(t["fog_color"], where.at("fog_color")),
        f.number(t["density"], where.at("density"), 0.0, 1e6), occlusion,
    )  # fmt: skip


def post_to_dict(post: MaterialPost) -> dict[str, Any]:
    """The ``material.post`` table ``read_post`` rebuilds ``post`` from."""
    return {"effect": post.effect, "color": texture_to_dict(post.color),
            "depth": texture_to_dict(post.depth),
            "view_from_clip": np.asarray(post.view_from_clip, float).tolist(),
            "fog_color": [float(c) for c in post.fog_color],
            "density": float(post.density),
            **({} if post.occlusion is None else
               {"occlusion": texture_to_dict(post.occlusion)})}  # fmt: skip
