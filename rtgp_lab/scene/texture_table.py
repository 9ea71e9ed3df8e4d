"""Reading and writing a material's ``texture`` table (``[mesh.material.texture]``).

The texels come from exactly one of

    image = "file.png"                     one picture (pillow); the chain is generated with
                                           the box filter unless ``mipmaps = false``
                                           (``srgb = true``: gamma-correct averaging)
    levels = ["l0.png", "l1.png", ...]     the chain given level by level (sizes checked)
    data = {format, levels = [{width, height, base64}, ...]}
                                           texels embedded (row 0 at v = 0): what
                                           ``to_dict`` writes for textures built in code
    pass = "NAME.color" | "NAME.depth"     an attachment of a pass the scene declares
                                           (pipeline/passes.py puts its texels in before
                                           the draw; the chain is generated unless
                                           ``mipmaps = false``; a depth attachment is a
                                           float32 texture (d, 0, 0, 1), as GL samples one)

and the sampler from ``min_filter``, ``mag_filter``, ``wrap_s``, ``wrap_t`` (or ``wrap``
for both), ``border_color``, ``lod_bias``, ``min_lod``, ``max_lod``, ``anisotropy``
(max_anisotropy, 1 = off), ``aniso_filter`` (ewa | probes), ``lod`` (exact | llvmpipe) and
``precision`` (llvmpipe | float).
File paths are relative to the scene file's folder (a dict's: to the current folder).

Round trip and replay: ``to_dict`` writes file textures as their resolved path plus
``sha256``, the digest of every level's texels (``Texture.digest``), and every sampler field
explicitly; reading a table with ``sha256`` recomputes the digest and refuses a file whose
texels changed, so a trace replays the frame it recorded or says why it cannot. Textures
without a file are embedded as base64, exactly.
"""

from __future__ import annotations

import base64
from dataclasses import asdict
from pathlib import Path
from typing import Any, cast

import numpy as np

from rtgp_lab.scene import fields as f
from rtgp_lab.scene.fields import Where
from rtgp_lab.scene.model import ATTACHMENTS, SURFACE_KINDS, MaterialSurface, MaterialTexture
from rtgp_lab.texture.image import MAX_SIDE, Texture
from rtgp_lab.texture.sampler import ANISO_FILTERS, MAG_FILTERS, MIN_FILTERS, WRAP_MODES, Sampler

SOURCE_KEYS = ("image", "levels", "data", "pass")
TEXTURE_KEYS = (
    *SOURCE_KEYS,
    "mipmaps",
    "srgb",
    "sha256",
    "min_filter",
    "mag_filter",
    "wrap",
    "wrap_s",
    "wrap_t",
    "border_color",
    "lod_bias",
    "min_lod",
    "max_lod",
    "anisotropy",
    "aniso_filter",
    "lod",
    "precision",
)


def _path(value: Any, where: Where) -> Path:
    path = Path(f.string(value, where))
    if not path.is_absolute() and Path(where.source).is_file():
        path = Path(where.source).parent / path
    if not path.is_file():
        where.fail("an existing image file (relative to the scene file's folder)", str(path))
    return path.resolve()


def _read(path: Path, where: Where, mipmaps: bool, srgb: bool) -> Texture:
    try:
        return Texture.from_file(path, mipmaps=mipmaps, srgb=srgb)
    except (OSError, ValueError) as error:
        where.fail(f"an image pillow can read (png, jpg, tiff, ...), at most {MAX_SIDE} "
                   "texels a side", str(error))  # fmt: skip


def _embedded(value: Any, where: Where) -> Texture:
    t = f.table(value, where, ("format", "levels"), ("format", "levels"))
    fmt = f.choice(t["format"], where.at("format"), ("rgba8", "float32"))
    dtype = np.uint8 if fmt == "rgba8" else np.float32
    if not isinstance(t["levels"], list) or not t["levels"]:
        where.at("levels").fail("a non-empty list of levels", f.describe(t["levels"]))
    levels = []
    for k, lv in enumerate(t["levels"]):
        at = where.at("levels").at(k)
        d = f.table(lv, at, ("width", "height", "base64"), ("width", "height", "base64"))
        w = f.integer(d["width"], at.at("width"), 1, MAX_SIDE)
        h = f.integer(d["height"], at.at("height"), 1, MAX_SIDE)
        try:
            raw = base64.b64decode(f.string(d["base64"], at.at("base64")), validate=True)
            levels.append(np.frombuffer(raw, dtype=dtype).reshape(h, w, 4).copy())
        except ValueError as error:
            at.at("base64").fail(f"base64 of {w}x{h}x4 {fmt} texels", str(error))
    try:
        return Texture.from_levels(levels, name="embedded")
    except ValueError as error:
        where.at("levels").fail("a valid mip chain", str(error))


def pass_source(value: Any, where: Where) -> tuple[str, str]:
    """A ``pass`` source ``"NAME.ATTACHMENT"`` as (pass name, attachment); whether the pass
    exists is checked with the scene's passes (``scene/pass_table.py``)."""
    text = f.string(value, where)
    name, dot, attachment = text.rpartition(".")
    if not dot or not name or attachment not in ATTACHMENTS:
        where.fail(f"a pass attachment 'NAME.{'|'.join(ATTACHMENTS)}'", repr(text))
    return name, attachment


def pass_reference(mt: MaterialTexture | None) -> tuple[str, str] | None:
    """The (pass name, attachment) a material texture samples, or None (a texture of its own)."""
    if mt is None or "pass" not in mt.source:
        return None
    name, _, attachment = str(mt.source["pass"]).rpartition(".")
    return name, attachment


def read_texture(value: Any, where: Where) -> MaterialTexture:
    """A ``texture`` table as a MaterialTexture (module docstring)."""
    t = f.table(value, where, TEXTURE_KEYS)
    given = [k for k in SOURCE_KEYS if k in t]
    if len(given) != 1:
        where.fail("exactly one of image, levels, data", ", ".join(given) or "none of them")
    mipmaps = f.boolean(t.get("mipmaps", True), where.at("mipmaps"))
    srgb = f.boolean(t.get("srgb", False), where.at("srgb"))
    source: dict[str, Any] = {}
    if given[0] == "image":
        path = _path(t["image"], where.at("image"))
        texture = _read(path, where.at("image"), mipmaps, srgb)
        source = {"image": str(path), "mipmaps": mipmaps, "srgb": srgb}
    elif given[0] == "levels":
        items = t["levels"]
        if not isinstance(items, list) or not items:
            where.at("levels").fail("a non-empty list of image files", f.describe(items))
        paths = [_path(p, where.at("levels").at(k)) for k, p in enumerate(items)]
        base = [_read(p, where.at("levels").at(k), False, False) for k, p in enumerate(paths)]
        try:
            texture = Texture.from_levels([b.levels[0] for b in base], name=paths[0].name)
        except ValueError as error:
            where.at("levels").fail("each level half the previous (floor, min 1)", str(error))
        source = {"levels": [str(p) for p in paths]}
    elif given[0] == "pass":  # texels put in by the frame runner (pipeline/passes.py)
        name, attachment = pass_source(t["pass"], where.at("pass"))
        texture = Texture.from_array(np.zeros((1, 1, 4), np.uint8), mipmaps=False,
                                     name=f"{name}.{attachment}")  # fmt: skip
        source = {"pass": f"{name}.{attachment}", "mipmaps": mipmaps}
    else:
        texture = _embedded(t["data"], where.at("data"))
    if "sha256" in t:
        expected = f.string(t["sha256"], where.at("sha256"))
        if texture.digest() != expected:
            where.at("sha256").fail(
                f"texels with digest {expected[:12]}… (the image changed since it was recorded)",
                f"digest {texture.digest()[:12]}…",
            )
    d = Sampler()
    wrap = t.get("wrap")
    try:
        sampler = Sampler(
            wrap_s=cast(Any, f.choice(t.get("wrap_s", wrap or d.wrap_s), where.at("wrap_s"),
                                      WRAP_MODES)),
            wrap_t=cast(Any, f.choice(t.get("wrap_t", wrap or d.wrap_t), where.at("wrap_t"),
                                      WRAP_MODES)),
            mag_filter=cast(Any, f.choice(t.get("mag_filter", d.mag_filter),
                                          where.at("mag_filter"), MAG_FILTERS)),
            min_filter=cast(Any, f.choice(t.get("min_filter", d.min_filter),
                                          where.at("min_filter"), MIN_FILTERS)),
            border_color=f.rgba(t.get("border_color", d.border_color), where.at("border_color")),
            lod_bias=f.number(t.get("lod_bias", d.lod_bias), where.at("lod_bias")),
            min_lod=f.number(t.get("min_lod", d.min_lod), where.at("min_lod")),
            max_lod=f.number(t.get("max_lod", d.max_lod), where.at("max_lod")),
            max_anisotropy=f.number(t.get("anisotropy", d.max_anisotropy),
                                    where.at("anisotropy"), 1.0, 16.0),
            lod=cast(Any, f.choice(t.get("lod", d.lod), where.at("lod"), ("exact", "llvmpipe"))),
            precision=cast(Any, f.choice(t.get("precision", d.precision), where.at("precision"),
                                         ("llvmpipe", "float"))),
            aniso_filter=cast(Any, f.choice(t.get("aniso_filter", d.aniso_filter),
                                            where.at("aniso_filter"), ANISO_FILTERS)),
        )  # fmt: skip
    except ValueError as error:
        where.fail("a consistent sampler (min_lod <= max_lod)", str(error))
    return MaterialTexture(texture=texture, sampler=sampler, source=source)


def texture_to_dict(mt: MaterialTexture) -> dict[str, Any]:
    """The JSON-ready table ``read_texture`` rebuilds the same texture and sampler from."""
    d: dict[str, Any] = dict(mt.source)
    if not d:
        d["data"] = {
            "format": mt.texture.format,
            "levels": [
                {"width": int(lv.shape[1]), "height": int(lv.shape[0]),
                 "base64": base64.b64encode(np.ascontiguousarray(lv).tobytes()).decode()}
                for lv in mt.texture.levels
            ],
        }  # fmt: skip
    elif "pass" not in d:
        d["sha256"] = mt.texture.digest()
    s = asdict(mt.sampler)
    s["border_color"] = [float(c) for c in s["border_color"]]
    s["anisotropy"] = float(s.pop("max_anisotropy"))
    for key in ("lod_bias", "min_lod", "max_lod"):
        s[key] = float(s[key])
    d.update(s)
    return d


SURFACE_KEYS = ("kind", "map", "strength", "scale", "bias")


def read_surface(value: Any, where: Where) -> MaterialSurface:
    """A ``surface`` table (``[mesh.material.surface]``): ``kind`` (normal | bump), ``map``
    (a texture table as above: the normal map's rgb, or the bump map's heights in r) and
    ``strength`` (bump: s ≥ 0, default 1); parallax: the map's rgb a normal and a the
    height, ``scale`` (≥ 0, default 0.04) and ``bias`` (default −0.02), in uv units."""
    t = f.table(value, where, SURFACE_KEYS, ("kind", "map"))
    kind = f.choice(t["kind"], where.at("kind"), SURFACE_KINDS)
    d = MaterialSurface("normal", cast(Any, None))
    strength = f.number(t.get("strength", d.strength), where.at("strength"), 0.0, 1e6)
    scale = f.number(t.get("scale", d.scale), where.at("scale"), 0.0, 1.0)
    bias = f.number(t.get("bias", d.bias), where.at("bias"), -1.0, 1.0)
    texture = read_texture(t["map"], where.at("map"))
    return MaterialSurface(cast(Any, kind), texture, strength, scale, bias)


def surface_to_dict(ms: MaterialSurface) -> dict[str, Any]:
    """The ``surface`` table of ``ms`` (``read_surface`` reads it back)."""
    return {"kind": ms.kind, "map": texture_to_dict(ms.map), "strength": float(ms.strength),
            "scale": float(ms.scale), "bias": float(ms.bias)}  # fmt: skip
