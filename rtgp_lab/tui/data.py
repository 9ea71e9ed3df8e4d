"""FrameData: a full trace with the scene it came from and the columns the views derive.

The debugger always works on a whole-frame trace at level ``fragments`` (``source.py``
replays a lighter trace once at load). Then every id equals its row: ``vertex_id``,
``prim_id``, ``cv_id``, ``piece_id`` and ``frag_id`` index their tables directly, and the
tables are in pipeline order (fragments sorted by piece, pieces by triangle).

Derived tables and columns (all computed once, vectorized):
    draws: one row per draw call (mesh): name, ranges, shading and fixed-function state.
    primitives.area2, .pieces, .decision: signed snapped area of the first piece (setup), the
        number of pieces and what became of the triangle (DECISIONS).
    clip_vertices.d_right .. d_far: the clip-space plane distances w ∓ x, w ∓ y, w ± z.
    setup.w0 .. w2: clip w of each corner in setup order; .src0 .. src2 the corner's source,
        a vertex id (≥ 0) or a clip vertex as −1 − cv_id.
    fragments.sample: the fragment's row of ``texture_samples`` (−1: its draw has no
        texture). That table is always there, empty (schema columns, no rows) when the frame
        has no textured draw; its rows are in fragment order.
    culling.name, .test, .result, .reason: per draw the mesh's name, the test that decided
        (frustum box, BVH node, HZB, portals), culled or kept, and why (for portals, the cell
        whose rectangle admitted the draw or the first its box meets). The table is always
        there: a frame rendered without culling gets a row per draw, every one kept untested.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from rtgp_lab.geometry.camera import FRUSTUM_PLANE_NAMES
from rtgp_lab.pipeline.assemble import PLANES, STATUS
from rtgp_lab.pipeline.setup import SETUP_STATUS
from rtgp_lab.pipeline.vertex import resolve_shading
from rtgp_lab.scene.model import MaterialTexture, Scene
from rtgp_lab.trace.schema import TABLES
from rtgp_lab.trace.trace import Trace

Table = dict[str, np.ndarray]

#: What became of a triangle, the ``primitives.decision`` codes.
DECISIONS: tuple[str, ...] = (
    "raster",  # accepted or clipped, at least one piece rasterized
    "culled",  # facing test in setup (window space)
    "eye-cull",  # facing test in eye space (assembly)
    "rejected",  # all corners outside one plane
    "non-finite",
    "degenerate",  # snapped area 0
    "off-screen",  # bounding box outside the viewport (or scissor)
    "clipped away",  # the clipper left no polygon
)


def _ids_are_rows(table: Table, column: str, what: str) -> None:
    ids = table[column]
    if len(ids) and not np.array_equal(ids, np.arange(len(ids))):
        raise ValueError(
            f"the debugger needs a whole-frame trace: {what} ids are not 0..n−1 "
            f"(replay the trace at level 'fragments' without a primitive filter)"
        )


@dataclass(eq=False)
class FrameData:
    """The trace, its scene and every table the views show (trace tables + derived)."""

    trace: Trace
    scene: Scene
    title: str
    tables: dict[str, Table]
    clear_rgba8: tuple[int, int, int, int]
    clear_depth: float

    @property
    def width(self) -> int:
        return self.trace.width

    @property
    def height(self) -> int:
        return self.trace.height

    @property
    def counters(self) -> dict[str, float]:
        c = dict(self.trace.counters)
        c["draws"] = float(len(self.scene.meshes))
        return c

    def n_rows(self, table: str) -> int:
        cols = self.tables[table]
        return len(next(iter(cols.values()))) if cols else 0

    def draw_name(self, draw_id: int) -> str:
        return self.scene.meshes[int(draw_id)].name

    def draw_texture(self, draw_id: int) -> MaterialTexture | None:
        """The draw's material texture (None: untextured)."""
        return self.scene.meshes[int(draw_id)].material.texture

    @property
    def textured(self) -> bool:
        """Whether any fragment of the frame was textured."""
        return self.n_rows("texture_samples") > 0

    @property
    def depth_scale(self) -> float:
        return float((1 << int(self.trace.meta["rules"]["depth_bits"])) - 1)

    @classmethod
    def from_trace(cls, trace: Trace, title: str) -> FrameData:
        """Check the trace is a whole-frame fragments trace and derive the view columns."""
        tables = {name: dict(trace.table(name)) for name in trace.table_names}
        for name, col in (
            ("vertices", "vertex_id"),
            ("primitives", "prim_id"),
            ("clip_vertices", "cv_id"),
            ("setup", "piece_id"),
            ("fragments", "frag_id"),
        ):
            if name not in tables:
                raise ValueError(f"the debugger needs the {name!r} table (trace level fragments)")
            _ids_are_rows(tables[name], col, name)
        scene = trace.scene()
        state = scene.state
        r, g, b, a = (round(min(max(c, 0.0), 1.0) * 255) for c in state.clear_color)
        data = cls(trace, scene, title, tables, (r, g, b, a), float(state.clear_depth))
        data._derive()
        return data

    # Derived columns ------------------------------------------------------------------------
    def _derive(self) -> None:
        t = self.tables
        p, s, cv, v = t["primitives"], t["setup"], t["clip_vertices"], t["vertices"]
        n_prims = len(p["prim_id"])
        # Pieces per triangle: setup rows are sorted by prim_id.
        first = np.searchsorted(s["prim_id"], np.arange(n_prims), side="left")
        last = np.searchsorted(s["prim_id"], np.arange(n_prims), side="right")
        p["pieces"] = (last - first).astype(np.int64)
        has = last > first
        area = np.zeros(n_prims, dtype=np.int64)
        idx = np.minimum(first, max(len(s["prim_id"]) - 1, 0))
        if len(s["prim_id"]):
            area[has] = (s["facing"][idx] * s["area2"][idx])[has]
        p["area2"] = area
        p["decision"] = self._decisions(first, last)
        # Plane distances in clip space (positive inside), in PLANES order.
        x, y, z, w = (cv[f"clip_{c}"].astype(np.float64) for c in "xyzw")
        for name, d in zip(PLANES, (w - x, w + x, w - y, w + y, w + z, w - z), strict=True):
            cv[f"d_{name}"] = d
        self._corner_sources(s, p, cv, v)
        self._texture_samples()
        t["draws"] = self._draws_table()
        t["screen"] = v  # the screen-mapping view shows the vertices' later spaces
        self._culling()

    def _culling(self) -> None:
        """The culling table with its derived columns (module docstring)."""
        n = len(self.scene.meshes)
        mode = str(self.trace.meta.get("cull", "none"))
        if "culling" not in self.tables:
            sizes = np.array([len(m.indices) for m in self.scene.meshes], dtype=np.int64)
            self.tables["culling"] = {"draw_id": np.arange(n, dtype=np.int32),
                                      "outcome": np.ones(n, dtype=np.int8),
                                      "plane": np.full(n, -1, dtype=np.int8),
                                      "node": np.full(n, -1, dtype=np.int64),
                                      "triangles": sizes}  # fmt: skip
        c = self.tables["culling"]
        zeros = np.zeros(n, dtype=bool)
        occluded, occluder = c.get("occluded", zeros), c.get("occluder", zeros)
        portal, cell = c.get("portal_culled", zeros), c.get("cell", np.full(n, -1))
        hzb = c.get("hzb_depth", np.full(n, np.nan))
        cells = self.scene.cells
        reached = set(self.tables.get("portals", {}).get("cell", np.zeros(0)).tolist())
        test, result, reason = [], [], []
        for d in range(n):
            node, plane, outcome = int(c["node"][d]), int(c["plane"][d]), int(c["outcome"][d])
            box = f"BVH node {node}" if node >= 0 else "frustum box"
            where = cells[int(cell[d])].name if 0 <= int(cell[d]) < len(cells) else ""
            if mode == "none":
                row = ("none", "kept", "not culled (rendered without --cull)")
            elif outcome == 0:
                row = (box, "culled", f"outside the {FRUSTUM_PLANE_NAMES[plane]} plane")
            elif occluded[d]:
                row = ("HZB", "culled", f"behind the prepass depth {float(hzb[d]):.5f}")
            elif portal[d]:
                seen = int(cell[d]) in reached
                why = (f"box misses the rectangle of {where}" if seen
                       else f"its cells not reached through portals ({where}, ...)")  # fmt: skip
                row = ("portals", "culled", why)
            else:
                inside = "inside the frustum" if outcome == 2 else "crosses the frustum"
                extra = ", occluder" if occluder[d] else ""
                extra += f", via {where}" if where and mode == "portals" else ""
                row = (box, "kept", inside + extra)
            test.append(row[0])
            result.append(row[1])
            reason.append(row[2])
        c["name"] = np.array([m.name for m in self.scene.meshes], dtype=object)
        c["test"], c["result"] = np.array(test, dtype=object), np.array(result, dtype=object)
        c["reason"] = np.array(reason, dtype=object)

    def _texture_samples(self) -> None:
        """An empty texture_samples table if there is none; each fragment's sample row."""
        t = self.tables
        if "texture_samples" not in t:
            t["texture_samples"] = {
                name: np.zeros(0, dtype=np.dtype(dtype))
                for name, (dtype, _, _) in TABLES["texture_samples"].items()
            }
        f, ts = t["fragments"], t["texture_samples"]
        sample = np.full(len(f["frag_id"]), -1, dtype=np.int64)
        sample[ts["frag_id"]] = np.arange(len(ts["frag_id"]))
        f["sample"] = sample

    def _decisions(self, first: np.ndarray, last: np.ndarray) -> np.ndarray:
        p, s = self.tables["primitives"], self.tables["setup"]
        status = p["status"]
        out = np.full(len(status), DECISIONS.index("clipped away"), dtype=np.int8)
        # Setup decides for triangles that reached it: raster if any piece rasterized, else
        # the first piece's status.
        raster = np.zeros(len(status), dtype=bool)
        if len(s["status"]):
            r = (s["status"] == SETUP_STATUS["raster"]).astype(np.int64)
            csum = np.concatenate([[0], np.cumsum(r)])
            raster = (csum[last] - csum[first]) > 0
            firsts = s["status"][np.minimum(first, len(s["status"]) - 1)]
            reached = last > first
            for name, code in (
                ("culled", "culled"),
                ("degenerate", "degenerate"),
                ("offscreen", "off-screen"),
            ):
                out[reached & (firsts == SETUP_STATUS[name])] = DECISIONS.index(code)
        out[raster] = DECISIONS.index("raster")
        for name, code in (
            ("rejected", "rejected"),
            ("nonfinite", "non-finite"),
            ("culled_eye", "eye-cull"),
        ):
            out[status == STATUS[name]] = DECISIONS.index(code)
        return out

    def _corner_sources(self, s: Table, p: Table, cv: Table, v: Table) -> None:
        """Clip w and source of each setup corner (setup order may swap corners 1 and 2)."""
        n = len(s["piece_id"])
        prim = s["prim_id"]
        corners = np.stack([p[f"v{k}"][prim] for k in range(3)], axis=1) if n else np.zeros((0, 3))
        corners = corners.astype(np.int64)
        # Unclipped pieces keep (v0, v1, v2) or, when setup reordered a clockwise triangle,
        # (v0, v2, v1): compare the float32 window x, y of corner 1.
        wx1 = v["window_x"][corners[:, 1]].astype(np.float32) if n else np.zeros(0)
        wy1 = v["window_y"][corners[:, 1]].astype(np.float32) if n else np.zeros(0)
        same = (wx1 == s["wx1"]) & (wy1 == s["wy1"])
        swapped = corners.copy()
        swapped[:, [1, 2]] = corners[:, [2, 1]]
        ordered = np.where(same[:, None], corners, swapped)
        for k in range(3):
            c = s[f"cv{k}"]
            clipped = c >= 0
            src = np.where(clipped, -1 - c, ordered[:, k])
            w = np.where(
                clipped,
                cv["clip_w"][np.maximum(c, 0)] if len(cv["clip_w"]) else 0.0,
                v["clip_w"][np.maximum(ordered[:, k], 0)] if n else 0.0,
            )
            s[f"src{k}"] = src.astype(np.int64)
            s[f"w{k}"] = np.asarray(w, dtype=np.float64)

    def _draws_table(self) -> Table:
        scene, t = self.scene, self.tables
        d = len(scene.meshes)
        v_draw, p_draw, f_draw = (
            t["vertices"]["draw_id"],
            t["primitives"]["draw_id"],
            t["fragments"]["draw_id"],
        )
        written = self.tables["merge"]["written"]
        cols: dict[str, Any] = {
            "draw_id": np.arange(d, dtype=np.int64),
            "vertices": np.bincount(v_draw, minlength=d)[:d],
            "first_vertex": np.searchsorted(v_draw, np.arange(d)),
            "triangles": np.bincount(p_draw, minlength=d)[:d],
            "first_prim": np.searchsorted(p_draw, np.arange(d)),
            "fragments": np.bincount(f_draw, minlength=d)[:d],
            "written": np.bincount(f_draw[written], minlength=d)[:d],
        }
        modes = resolve_shading(scene)
        cols["name"] = np.array([m.name for m in scene.meshes], dtype=object)
        cols["shading"] = np.array(modes, dtype=object)
        states = [scene.draw_state(k) for k in range(d)]
        cols["cull"] = np.array([st.cull for st in states], dtype=object)
        cols["depth_test"] = np.array([st.depth_test for st in states], dtype=object)
        cols["depth_write"] = np.array([st.depth_write for st in states], dtype=bool)
        cols["blend"] = np.array([st.blend for st in states], dtype=object)
        cols["stencil"] = np.array([st.stencil.enabled for st in states], dtype=bool)
        return {k: np.asarray(val) for k, val in cols.items()}

    def depth_writes(self) -> np.ndarray:
        """(D,) bool: whether each draw writes depth (a disabled test writes nothing, as GL)."""
        dr = self.tables["draws"]
        return np.asarray(dr["depth_write"] & (dr["depth_test"] != "false"), dtype=bool)
