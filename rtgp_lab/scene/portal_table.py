"""Reading and writing the cells and portals of portal culling (``[[cell]]``, ``[[portal]]``).

    [[cell]]                                  [[portal]]
    name = "hall"                             cells = ["hall", "kitchen"]
    lo = [0, 0, 0]                            corners = [[4, 0, 1], [4, 0, 2], [4, 2, 2],
    hi = [4, 3, 6]                                       [4, 2, 1]]

A cell's ``name`` is required and unique, ``lo`` < ``hi`` componentwise (its box, walls
included). A portal's ``cells`` names two different cells, its ``corners`` are three or more
points of a planar convex polygon. Everything is written back by ``to_dicts``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from rtgp_lab.scene import fields as f
from rtgp_lab.scene.fields import Where
from rtgp_lab.scene.model import Cell, Portal

CELL_KEYS = ("name", "lo", "hi")
PORTAL_KEYS = ("cells", "corners")


def read_cells(value: Any, where: Where) -> tuple[Cell, ...]:
    """The cells of a ``cell`` list (module docstring)."""
    out: list[Cell] = []
    for i, x in enumerate(f.table_list(value, where, "cell")):
        at = where.at(i)
        t = f.table(x, at, CELL_KEYS, required=CELL_KEYS)
        name = f.string(t["name"], at.at("name"))
        if any(c.name == name for c in out):
            at.at("name").fail("a name no other cell has", repr(name))
        lo, hi = (
            np.array(f.vector3(t["lo"], at.at("lo"))),
            np.array(f.vector3(t["hi"], at.at("hi"))),
        )
        if not np.all(lo < hi):
            at.at("hi").fail(f"a corner above lo {lo.tolist()} in x, y and z", str(hi.tolist()))
        out.append(Cell(name, lo, hi))
    return tuple(out)


def read_portals(value: Any, where: Where, cells: tuple[Cell, ...]) -> tuple[Portal, ...]:
    """The portals of a ``portal`` list between ``cells`` (module docstring)."""
    names = [c.name for c in cells]
    out = []
    for i, x in enumerate(f.table_list(value, where, "portal")):
        at = where.at(i)
        t = f.table(x, at, PORTAL_KEYS, required=PORTAL_KEYS)
        pair = t["cells"]
        expected = f"two different cell names ({', '.join(names) or 'there are no cells'})"
        if not isinstance(pair, list | tuple) or len(pair) != 2:
            at.at("cells").fail(expected, f.describe(pair))
        ends = [f.string(p, at.at("cells").at(k)) for k, p in enumerate(pair)]
        if ends[0] == ends[1] or not all(e in names for e in ends):
            at.at("cells").fail(expected, repr(ends))
        corners = f.float_array(t["corners"], at.at("corners"), (3,))
        if len(corners) < 3:
            at.at("corners").fail("3 or more corners", f"{len(corners)}")
        out.append(Portal((names.index(ends[0]), names.index(ends[1])), corners))
    return tuple(out)


def to_dicts(cells: tuple[Cell, ...], portals: tuple[Portal, ...]) -> dict[str, Any]:
    """The ``cell`` and ``portal`` lists of a scene description (none when there are no
    cells)."""
    if not cells:
        return {}
    return {
        "cell": [{"name": c.name, "lo": c.lo.tolist(), "hi": c.hi.tolist()} for c in cells],
        "portal": [
            {"cells": [cells[p.cells[0]].name, cells[p.cells[1]].name],
             "corners": np.asarray(p.corners, dtype=np.float64).tolist()}
            for p in portals
        ],
    }  # fmt: skip
