"""The stage views: which columns of which table each stage shows, and how cells read.

A view is a table of trace rows: a few fixed id columns (provenance) and groups of value
columns side by side (for vertices: model, world, view, clip, NDC and window). Only the rows
on screen are ever formatted, so a view of a million rows costs what a view of forty does.
Every column names its meaning: the trace schema's for recorded columns, DERIVED for the
columns ``data.py`` adds.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from rtgp_lab.pipeline.assemble import PLANES, STATUS_NAMES
from rtgp_lab.pipeline.setup import SETUP_STATUS_NAMES
from rtgp_lab.trace.schema import TABLES
from rtgp_lab.tui.data import DECISIONS, FrameData
from rtgp_lab.tui.follow import VIEW_TABLE


@dataclass(frozen=True)
class Column:
    """A column of a view: the table column, its header, group, width and cell format."""

    name: str
    header: str
    width: int
    kind: str = "float"  # int, float, sig, bool, str, status, setup, decision, plane,
    # outcode, vertex, src, func
    group: str = ""


@dataclass(frozen=True)
class View:
    """A stage's table: the title, the table it reads, fixed and scrolling columns."""

    name: str
    title: str
    fixed: tuple[Column, ...]
    columns: tuple[Column, ...]

    @property
    def table(self) -> str:
        return VIEW_TABLE[self.name]

    @property
    def all_columns(self) -> tuple[Column, ...]:
        return self.fixed + self.columns


#: Meanings of the derived columns (recorded columns take theirs from the schema).
DERIVED: dict[str, str] = {
    "draws.draw_id": "draw call: the mesh's index in the scene (draw order)",
    "draws.name": "mesh name (draw order = scene order)",
    "draws.shading": "fragment shading mode (auto resolved)",
    "draws.vertices": "vertices of the draw",
    "draws.first_vertex": "first global vertex id",
    "draws.triangles": "triangles of the draw",
    "draws.first_prim": "first global primitive id",
    "draws.fragments": "fragments the draw produced",
    "draws.written": "fragments that passed and were written",
    "draws.cull": "glCullFace state (none, back, front)",
    "draws.depth_test": "glDepthFunc ('false' = test disabled)",
    "draws.depth_write": "glDepthMask",
    "draws.blend": "blend mode (none, alpha, additive)",
    "draws.stencil": "stencil test enabled",
    "primitives.area2": "signed twice-area a2 of the first piece after snapping (setup)",
    "primitives.pieces": "pieces handed to setup (clipping can make several)",
    "primitives.decision": "what became of the triangle: " + ", ".join(DECISIONS),
    "setup.src0": "corner 0 source: vN = vertex N, cN = clip vertex N",
    "setup.src1": "corner 1 source: vN = vertex N, cN = clip vertex N",
    "setup.src2": "corner 2 source: vN = vertex N, cN = clip vertex N",
    "setup.w0": "clip w of corner 0 (perspective weights use 1/w)",
    "setup.w1": "clip w of corner 1",
    "setup.w2": "clip w of corner 2",
    "merge.func": "the draw's depth function",
    "culling.name": "mesh name (draw order = scene order)",
    "culling.test": "the test that decided: frustum box, BVH node, HZB or portals",
    "culling.result": "culled (not submitted to the vertex stage) or kept",
    "culling.reason": "why: the plane it is outside, the depth it hides behind, the cell",
}
for _k, _plane in enumerate(PLANES):
    _expr = ("w − x", "w + x", "w − y", "w + y", "w + z", "w − z")[_k]
    DERIVED[f"clip_vertices.d_{_plane}"] = f"distance to the {_plane} plane: {_expr} (≥ 0 inside)"


def describe(view: View, column: Column) -> str:
    """One line: the column's name, dtype, space / unit and meaning."""
    key = f"{view.table}.{column.name}"
    if key in DERIVED:
        return f"{column.name} · derived · {DERIVED[key]}"
    spec = TABLES.get(view.table, {}).get(column.name)
    if spec is None:
        return column.name
    dtype, space, meaning = spec
    unit = f" · {space}" if space else ""
    return f"{column.name} · {dtype}{unit} · {meaning}"


def _xyz(prefix: str, group: str, comps: str = "xyz", width: int = 9) -> tuple[Column, ...]:
    return tuple(Column(f"{prefix}_{c}", c, width, "float", group) for c in comps)


def _k3(prefix: str, group: str, width: int, kind: str = "int") -> tuple[Column, ...]:
    return tuple(Column(f"{prefix}{k}", str(k), width, kind, group) for k in range(3))


def _rgba(prefix: str, group: str, kind: str = "int", width: int = 4) -> tuple[Column, ...]:
    return tuple(Column(f"{prefix}_{c}", c, width, kind, group) for c in "rgba")


def _taps(level: str) -> tuple[Column, ...]:
    """The bilinear taps of texture level ``level`` (a or b): i0, j0, i1, j1, α, β."""
    group = f"texels level {level}"
    ints = tuple(Column(f"{n}_{level}", n, 4, "int", group) for n in ("i0", "j0", "i1", "j1"))
    return (
        *ints,
        Column(f"alpha_{level}", "α", 6, "float", group),
        Column(f"beta_{level}", "β", 6, "float", group),
    )


VIEWS: dict[str, View] = {
    v.name: v
    for v in (
        View(
            "draws",
            "draw calls (application stage)",
            (Column("draw_id", "draw", 4, "int"),),
            (
                Column("name", "name", 10, "str"),
                Column("shading", "shading", 11, "str"),
                Column("vertices", "verts", 6, "int"),
                Column("first_vertex", "v0", 6, "int"),
                Column("triangles", "tris", 6, "int"),
                Column("first_prim", "t0", 6, "int"),
                Column("fragments", "frags", 7, "int"),
                Column("written", "written", 7, "int"),
                Column("cull", "cull", 5, "str"),
                Column("depth_test", "depth", 7, "str"),
                Column("depth_write", "zwrite", 6, "bool"),
                Column("blend", "blend", 7, "str"),
                Column("stencil", "stencil", 7, "bool"),
            ),
        ),
        View(
            "vertices",
            "vertex shading: model → world → view → clip → NDC → window",
            (
                Column("vertex_id", "vertex", 6, "int"),
                Column("draw_id", "draw", 4, "int"),
                Column("local_id", "local", 5, "int"),
            ),
            _xyz("model", "model", "xyzw", 7)
            + _xyz("world", "world")
            + _xyz("view", "view")
            + _xyz("clip", "clip", "xyzw")
            + _xyz("ndc", "NDC")
            + _xyz("window", "window"),
        ),
        View(
            "screen",
            "screen mapping: clip → NDC (÷ w) → window (viewport)",
            (Column("vertex_id", "vertex", 6, "int"), Column("draw_id", "draw", 4, "int")),
            _xyz("clip", "clip", "xyzw") + _xyz("ndc", "NDC = clip / w") + _xyz("window", "window"),
        ),
        View(
            "primitives",
            "projection: primitive assembly, outcodes, facing",
            (
                Column("prim_id", "tri", 6, "int"),
                Column("draw_id", "draw", 4, "int"),
                Column("local_id", "local", 5, "int"),
            ),
            _k3("v", "vertex ids", 6)
            + _k3("outcode", "outcodes RLTBNF", 6, "outcode")
            + (
                Column("status", "status", 9, "status"),
                Column("eye_facing", "eye facing", 10, "float"),
                Column("area2", "signed a2", 12, "int"),
                Column("pieces", "pieces", 6, "int"),
                Column("decision", "decision", 10, "decision"),
            ),
        ),
        View(
            "clip_vertices",
            "clipping: Sutherland–Hodgman in clip space",
            (Column("cv_id", "cv", 5, "int"), Column("prim_id", "tri", 6, "int")),
            (
                Column("vertex_id", "vertex", 6, "vertex"),
                Column("plane", "plane", 6, "plane"),
                Column("t", "t", 8, "float"),
                *_xyz("clip", "clip", "xyzw"),
                *tuple(
                    Column(f"d_{p}", p, 8, "float", "plane distances (≥ 0 inside)") for p in PLANES
                ),
                *_k3("b", "barycentric vs triangle", 7, "float"),
            ),
        ),
        View(
            "setup",
            "triangle setup: snapping, facing, edge functions, bounding box",
            (Column("piece_id", "piece", 6, "int"), Column("prim_id", "tri", 6, "int")),
            (
                Column("status", "status", 9, "setup"),
                Column("facing", "face", 4, "int"),
                Column("area2", "a2", 11, "int"),
                *_k3("src", "corners", 6, "src"),
                *_k3("X", "X (2⁻⁸ px)", 7),
                *_k3("Y", "Y (2⁻⁸ px)", 7),
                *_k3("A", "A (edge k)", 7),
                *_k3("B", "B (edge k)", 7),
                *_k3("C", "C (edge k)", 11),
                *_k3("bias", "tie bias", 4),
                Column("x0", "x0", 5, "int", "bbox"),
                Column("y0", "y0", 5, "int", "bbox"),
                Column("x1", "x1", 5, "int", "bbox"),
                Column("y1", "y1", 5, "int", "bbox"),
                *_k3("wx", "window x", 8, "float"),
                *_k3("wy", "window y", 8, "float"),
                *_k3("wz", "window z", 8, "float"),
                *_k3("w", "clip w", 8, "float"),
            ),
        ),
        View(
            "traversal",
            "triangle traversal: covered pixels, screen barycentrics, depth",
            (
                Column("frag_id", "frag", 7, "int"),
                Column("piece_id", "piece", 6, "int"),
                Column("prim_id", "tri", 6, "int"),
            ),
            (
                Column("x", "x", 5, "int", "pixel"),
                Column("y", "y↑", 5, "int", "pixel"),
                Column("row", "row↓", 5, "int", "pixel"),
                *_k3("lam", "λ in piece", 7, "float"),
                *_k3("b", "b vs triangle", 7, "float"),
                Column("z", "z window", 9, "float"),
            ),
        ),
        View(
            "texturing",
            "texturing: uv, quad derivatives, ρ and λ, levels, bilinear taps",
            (Column("frag_id", "frag", 7, "int"), Column("draw_id", "draw", 4, "int")),
            (
                Column("u", "u", 9, "float", "uv"),
                Column("v", "v", 9, "float", "uv"),
                *(
                    Column(name, head, 9, "sig", "derivatives (uv / px)")
                    for name, head in (
                        ("dudx", "∂u/∂x"),
                        ("dvdx", "∂v/∂x"),
                        ("dudy", "∂u/∂y"),
                        ("dvdy", "∂v/∂y"),
                    )
                ),
                Column("helpers", "help", 4, "int", "derivatives (uv / px)"),
                Column("rho", "ρ", 8, "float", "ρ, λ"),
                Column("lam_raw", "λ", 7, "float", "ρ, λ"),
                Column("lam", "λ'", 7, "float", "ρ, λ"),
                Column("magnified", "mag", 3, "bool", "ρ, λ"),
                Column("level_a", "a", 2, "int", "levels"),
                Column("level_b", "b", 2, "int", "levels"),
                Column("weight", "w", 6, "float", "levels"),
                Column("n_probes", "N", 2, "int", "levels"),
                *_taps("a"),
                *_taps("b"),
                *(Column(c, c, 6, "float", "result (texel)") for c in "rgba"),
                *(
                    Column(name, head, width, kind, "EWA ellipse (llvmpipe anisotropic)")
                    for name, head, width, kind in (
                        ("ewa_a", "A", 8, "sig"),
                        ("ewa_b", "B", 8, "sig"),
                        ("ewa_c", "C", 8, "sig"),
                        ("ewa_f", "F", 8, "sig"),
                        ("ewa_texels", "n", 4, "int"),
                        ("ewa_sum_w", "Σw", 7, "float"),
                    )
                ),
            ),
        ),
        View(
            "shading",
            "fragment shading: perspective-correct weights and colour",
            (
                Column("frag_id", "frag", 7, "int"),
                Column("prim_id", "tri", 6, "int"),
                Column("draw_id", "draw", 4, "int"),
            ),
            (
                Column("x", "x", 5, "int", "pixel"),
                Column("row", "row↓", 5, "int", "pixel"),
                *_k3("p", "perspective-correct", 7, "float"),
                *_rgba("color", "shaded colour (linear)", "float", 7),
            ),
        ),
        View(
            "merge",
            "merging: depth test, blending, writes",
            (Column("frag_id", "frag", 7, "int"),),
            (
                Column("x", "x", 5, "int", "pixel"),
                Column("y", "y↑", 5, "int", "pixel"),
                Column("depth", "z D24", 9, "int", "depth"),
                Column("func", "test", 7, "func", "depth"),
                Column("depth_before", "stored", 9, "int", "depth"),
                Column("depth_pass", "pass", 5, "bool", "depth"),
                Column("stencil_pass", "st ok", 5, "bool"),
                *_rgba("src", "source"),
                *_rgba("before", "destination"),
                *_rgba("after", "result"),
                Column("written", "write", 5, "bool"),
            ),
        ),
        View(
            "culling",
            "culling before the vertex stage: per draw the test, its result and why",
            (Column("draw_id", "draw", 4, "int"),),
            (
                Column("name", "name", 12, "str"),
                Column("test", "test", 11, "str"),
                Column("result", "result", 6, "str"),
                Column("reason", "reason", 36, "str"),
                Column("triangles", "tris", 6, "int"),
            ),
        ),
    )
}


# Cell formatting -----------------------------------------------------------------------------
def fmt_float(v: float, width: int) -> str:
    """A float in at most ``width`` characters, fixed decimals when they fit."""
    if not np.isfinite(v):
        return "nan" if np.isnan(v) else ("inf" if v > 0 else "-inf")
    decimals = 4 if width >= 9 else 3
    s = f"{v:.{decimals}f}"
    if len(s) <= width:
        return s
    for prec in range(max(width - 1, 1), 0, -1):
        s = f"{v:.{prec}g}"
        if len(s) <= width:
            return s
    return s[:width]


def fmt_sig(v: float, width: int) -> str:
    """A float with three significant digits (small derivatives keep theirs), in ``width``."""
    if not np.isfinite(v) or v == 0:
        return fmt_float(v, width)
    s = f"{v:.3g}"
    return s if len(s) <= width else f"{v:.{max(width - 7, 0)}e}"


def _fit_int(v: int, width: int) -> str:
    s = str(v)
    return s if len(s) <= width else f"{v:.{max(width - 6, 0)}e}"


def _bits(code: int) -> str:
    return "".join("RLTBNF"[k] if code >> k & 1 else "·" for k in range(6))


class Formatter:
    """Turns a column's values on the visible rows into strings (needs the frame's names)."""

    def __init__(self, data: FrameData):
        self.data = data
        dt = data.tables["draws"]["depth_test"]
        self._func = [str(x) for x in dt]
        fdraw = data.tables["fragments"]["draw_id"]
        self._frag_draw = fdraw
        self._kinds: dict[str, Callable[[np.ndarray, Column], list[str]]] = {
            "int": lambda v, c: [_fit_int(int(x), c.width) for x in v],
            "float": lambda v, c: [fmt_float(float(x), c.width) for x in v],
            "sig": lambda v, c: [fmt_sig(float(x), c.width) for x in v],
            "bool": lambda v, c: ["yes" if x else "no" for x in v],
            "str": lambda v, c: [str(x) for x in v],
            "status": lambda v, c: [STATUS_NAMES.get(int(x), "?") for x in v],
            "setup": lambda v, c: [SETUP_STATUS_NAMES.get(int(x), "?") for x in v],
            "decision": lambda v, c: [DECISIONS[int(x)] for x in v],
            "plane": lambda v, c: [PLANES[int(x)] if x >= 0 else "—" for x in v],
            "outcode": lambda v, c: [_bits(int(x)) for x in v],
            "vertex": lambda v, c: [str(int(x)) if x >= 0 else "new" for x in v],
            "src": lambda v, c: [f"v{int(x)}" if x >= 0 else f"c{-1 - int(x)}" for x in v],
        }

    def cells(self, view: View, column: Column, rows: np.ndarray) -> list[str]:
        """Right-aligned (str: left-aligned) cells of ``column`` for ``rows``."""
        table = self.data.tables[view.table]
        if column.kind == "func":
            out = [self._func[int(d)] for d in self._frag_draw[rows]]
        else:
            out = self._kinds[column.kind](table[column.name][rows], column)
        w = column.width
        if column.kind in ("str", "func", "decision", "status", "setup", "plane"):
            return [s[:w].ljust(w) for s in out]
        return [s[:w].rjust(w) for s in out]


# Column presets ------------------------------------------------------------------------------
@dataclass(frozen=True)
class Preset:
    """A named choice of a view's value columns, shown after its fixed columns in this order."""

    name: str
    columns: tuple[str, ...]


def _names(prefix: str, comps: str) -> tuple[str, ...]:
    return tuple(f"{prefix}_{c}" for c in comps)


def _three(prefix: str) -> tuple[str, ...]:
    return tuple(f"{prefix}{k}" for k in range(3))


#: Each view's presets, the first being the one a stage opens with: its *key columns*, the
#: ones the layout keeps on screen at every width from 80 columns (``c`` cycles them; the last,
#: ``all``, is every column, scrolled with ← →).
PRESETS: dict[str, tuple[Preset, ...]] = {
    "draws": (
        Preset("calls", ("name", "shading", "triangles", "fragments", "written", "depth_test")),
        Preset("state", ("name", "cull", "depth_test", "depth_write", "blend", "stencil")),
    ),
    "vertices": (
        Preset("clip", _names("clip", "xyzw")),
        Preset("window", _names("window", "xyz")),
        Preset("model", _names("model", "xyzw")),
        Preset("world", _names("world", "xyz")),
        Preset("view", _names("view", "xyz")),
        Preset("ndc", _names("ndc", "xyz")),
    ),
    "screen": (
        Preset("mapping", _names("ndc", "xyz") + _names("window", "xyz")),
        Preset("clip", _names("clip", "xyzw")),
    ),
    "primitives": (
        Preset("status", ("status", "decision", "area2", "eye_facing", "pieces")),
        Preset("outcodes", _three("v") + _three("outcode")),
    ),
    "clip_vertices": (
        Preset("clip", ("vertex_id", "plane", "t", *_names("clip", "xyzw"))),
        Preset("distances", ("plane", "t", *(f"d_{p}" for p in PLANES))),
        Preset("barycentric", ("vertex_id", "plane", "t", *_three("b"))),
    ),
    "setup": (
        Preset("status", ("status", "facing", "area2", "x0", "y0", "x1", "y1")),
        Preset("snapped", _three("X") + _three("Y")),
        Preset("edges", _three("A") + _three("B")),
        Preset("offsets", _three("C") + _three("bias")),
        Preset("window", _three("wx") + _three("wy") + _three("wz")),
    ),
    "traversal": (Preset("coverage", ("x", "y", "row", *_three("lam"), "z")),),
    "culling": (Preset("why", ("name", "test", "result", "reason")),),
    "texturing": (
        Preset("lod", ("u", "v", "rho", "lam_raw", "lam", "level_a", "level_b", "weight")),
        Preset("derivatives", ("u", "v", "dudx", "dvdx", "dudy", "dvdy", "helpers")),
        Preset(
            "taps",
            ("level_a", "i0_a", "j0_a", "alpha_a", "beta_a", "level_b", "i0_b", "j0_b"),
        ),
        Preset("result", ("level_a", "level_b", "weight", "r", "g", "b", "a")),
    ),
    "shading": (
        Preset("colour", ("x", "row", *_names("color", "rgba"))),
        Preset("weights", ("x", "row", *_three("p"))),
    ),
    "merge": (
        Preset("test", ("x", "y", "depth", "func", "depth_before", "depth_pass", "written")),
        Preset(
            "colour", (*_names("src", "rgba"), *_names("before", "rgba"), *_names("after", "rgba"))
        ),
    ),
}


def presets(view: View) -> tuple[Preset, ...]:
    """The view's presets, ending with ``all`` (every value column)."""
    return (*PRESETS.get(view.name, ()), Preset("all", tuple(c.name for c in view.columns)))


def preset_columns(view: View, preset: Preset) -> tuple[Column, ...]:
    """The value columns of ``preset`` (KeyError naming a column the view does not have)."""
    by_name = {c.name: c for c in view.columns}
    return tuple(by_name[name] for name in preset.columns)


def columns_width(columns: tuple[Column, ...] | list[Column]) -> int:
    """Terminal cells the columns take in a RowTable (each is followed by a space)."""
    return sum(c.width + 1 for c in columns)


def key_width(view: View) -> int:
    """Cells a RowTable needs to show ``view``'s fixed and key columns (its first preset)."""
    key = presets(view)[0]
    # The gutter (2), the fixed columns, the separator (1), the key columns.
    return 2 + columns_width(view.fixed) + 1 + columns_width(preset_columns(view, key))
