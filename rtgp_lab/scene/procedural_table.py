"""Reading and writing a material's ``procedural`` table (``[mesh.material.procedural]``).

    procedural = { pattern = "checker", space = "uv", scale = 8, octaves = 4,
                   filtered = true, color_a = [1, 1, 1], color_b = [0, 0, 0] }

``pattern`` (required) is one of PROCEDURAL_PATTERNS, ``space`` one of PROCEDURAL_SPACES
(``uv`` needs the mesh's uvs), ``scale`` > 0, ``octaves`` in 1 … MAX_OCTAVES, ``filtered`` a
boolean, the colours RGB or RGBA in [0, 1]. Every field is written back by ``to_dict``.
"""

from __future__ import annotations

from typing import Any, cast

from rtgp_lab.scene import fields as f
from rtgp_lab.scene.fields import Where
from rtgp_lab.scene.model import (
    MAX_OCTAVES,
    PROCEDURAL_PATTERNS,
    PROCEDURAL_SPACES,
    MaterialProcedural,
)

PROCEDURAL_KEYS = ("pattern", "space", "scale", "octaves", "filtered", "color_a", "color_b")


def read_procedural(value: Any, where: Where) -> MaterialProcedural:
    """The MaterialProcedural of a ``procedural`` table (module docstring)."""
    t = f.table(value, where, PROCEDURAL_KEYS, required=("pattern",))
    d = MaterialProcedural(pattern="checker")
    return MaterialProcedural(
        pattern=cast(Any, f.choice(t["pattern"], where.at("pattern"), PROCEDURAL_PATTERNS)),
        space=cast(Any, f.choice(t.get("space", d.space), where.at("space"), PROCEDURAL_SPACES)),
        scale=f.number(t.get("scale", d.scale), where.at("scale"), 0.0, lo_open=True),
        octaves=f.integer(t.get("octaves", d.octaves), where.at("octaves"), 1, MAX_OCTAVES),
        filtered=f.boolean(t.get("filtered", d.filtered), where.at("filtered")),
        color_a=f.rgba(t.get("color_a", d.color_a), where.at("color_a")),
        color_b=f.rgba(t.get("color_b", d.color_b), where.at("color_b")),
    )


def procedural_to_dict(mp: MaterialProcedural) -> dict[str, Any]:
    """The table ``read_procedural`` reads back to ``mp``."""
    return {
        "pattern": mp.pattern,
        "space": mp.space,
        "scale": float(mp.scale),
        "octaves": int(mp.octaves),
        "filtered": bool(mp.filtered),
        "color_a": [float(c) for c in mp.color_a],
        "color_b": [float(c) for c in mp.color_b],
    }
