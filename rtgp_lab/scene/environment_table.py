"""Reading and writing a material's ``environment`` table (``[mesh.material.environment]``).

    environment = { map = "sky", size = 64, mode = "reflect", ior = 1.5, mix = 1.0,
                    seamless = true }

``map`` (required) is one of ENVIRONMENT_MAPS (cube maps generated in ``gi/skies.py``, no
image files), ``size`` its face side in 1 … MAX_ENVIRONMENT_SIZE texels, ``mode`` one of
ENVIRONMENT_MODES, ``ior`` in [1, 4], ``mix`` in [0, 1], ``seamless`` a boolean. Every field
is written back by ``environment_to_dict``.
"""

from __future__ import annotations

from typing import Any, cast

from rtgp_lab.scene import fields as f
from rtgp_lab.scene.fields import Where
from rtgp_lab.scene.model import (
    ENVIRONMENT_MAPS,
    ENVIRONMENT_MODES,
    MAX_ENVIRONMENT_SIZE,
    MaterialEnvironment,
)

ENVIRONMENT_KEYS = ("map", "size", "mode", "ior", "mix", "seamless")
#: Largest index of refraction accepted (diamond is 2.42).
MAX_IOR = 4.0


def read_environment(value: Any, where: Where) -> MaterialEnvironment:
    """The MaterialEnvironment of an ``environment`` table (module docstring)."""
    t = f.table(value, where, ENVIRONMENT_KEYS, required=("map",))
    d = MaterialEnvironment(map="sky")
    return MaterialEnvironment(
        map=cast(Any, f.choice(t["map"], where.at("map"), ENVIRONMENT_MAPS)),
        size=f.integer(t.get("size", d.size), where.at("size"), 1, MAX_ENVIRONMENT_SIZE),
        mode=cast(Any, f.choice(t.get("mode", d.mode), where.at("mode"), ENVIRONMENT_MODES)),
        ior=f.number(t.get("ior", d.ior), where.at("ior"), 1.0, MAX_IOR),
        mix=f.number(t.get("mix", d.mix), where.at("mix"), 0.0, 1.0),
        seamless=f.boolean(t.get("seamless", d.seamless), where.at("seamless")),
    )


def environment_to_dict(me: MaterialEnvironment) -> dict[str, Any]:
    """The table ``read_environment`` reads back to ``me``."""
    return {
        "map": me.map,
        "size": int(me.size),
        "mode": me.mode,
        "ior": float(me.ior),
        "mix": float(me.mix),
        "seamless": bool(me.seamless),
    }
