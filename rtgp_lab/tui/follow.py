"""Following a thing through the pipeline: a selection and the rows related to it.

A selection is one row of one stage (a draw, vertex, triangle, clip vertex, piece or
fragment) or one pixel. Its *sources* and *products* are the rows provenance links it to:

    draw      -> its vertices, triangles and everything they made
    vertex    -> the triangles that use it -> their clip vertices, pieces and fragments
    triangle  -> its three vertices; its clip vertices -> pieces -> fragments -> pixels
    clip vtx  -> its triangle (and original vertex); the pieces with it as a corner -> their
                 fragments
    piece     -> its triangle, corners (vertices or clip vertices) and fragments
    fragment  -> its piece, triangle, vertices, texture sample and pixel (the merge row)
    sample    -> a texture sample (a row of texture_samples): exactly its fragment's relations
    pixel     -> every fragment at it (its history) and where they came from

Related rows are found with sorted searches on the id columns (tables are in pipeline
order), so a selection costs O(related + log n) per table, not O(n).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rtgp_lab.tui.data import FrameData

KINDS: tuple[str, ...] = ("draw", "vertex", "prim", "cv", "piece", "frag", "sample", "pixel")

#: The kind of thing a row of each view's table is.
VIEW_KIND: dict[str, str] = {
    "draws": "draw",
    "vertices": "vertex",
    "screen": "vertex",
    "primitives": "prim",
    "clip_vertices": "cv",
    "setup": "piece",
    "traversal": "frag",
    "texturing": "sample",
    "shading": "frag",
    "merge": "frag",
    "culling": "draw",
}

#: The trace table behind each view.
VIEW_TABLE: dict[str, str] = {
    "draws": "draws",
    "vertices": "vertices",
    "screen": "vertices",
    "primitives": "primitives",
    "clip_vertices": "clip_vertices",
    "setup": "setup",
    "traversal": "fragments",
    "texturing": "texture_samples",
    "shading": "fragments",
    "merge": "merge",
    "culling": "culling",
}


@dataclass(frozen=True)
class Selection:
    """A thing being followed: ``kind`` in KINDS and its id (a pixel: row·W + x)."""

    kind: str
    id: int

    def label(self, width: int = 1) -> str:
        if self.kind == "pixel":
            return f"pixel ({self.id % width}, {self.id // width})"
        names = {
            "prim": "triangle",
            "cv": "clip vertex",
            "frag": "fragment",
            "sample": "texture sample",
        }
        return f"{names.get(self.kind, self.kind)} {self.id}"


def _ranges_mask(n: int, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Boolean (n,) mask of the union of half-open row ranges [lo, hi)."""
    delta = np.zeros(n + 1, dtype=np.int64)
    np.add.at(delta, lo, 1)
    np.add.at(delta, hi, -1)
    return np.cumsum(delta[:n]) > 0


def _rows_of(sorted_keys: np.ndarray, keys: np.ndarray) -> np.ndarray:
    """Rows of a sorted key column whose key is in ``keys``."""
    keys = np.unique(keys)
    lo = np.searchsorted(sorted_keys, keys, side="left")
    hi = np.searchsorted(sorted_keys, keys, side="right")
    if len(keys) == 0 or (hi - lo).sum() == 0:
        return np.zeros(0, dtype=np.int64)
    return np.flatnonzero(_ranges_mask(len(sorted_keys), lo, hi))


class Related:
    """The ids linked to one selection, per table, and row masks computed on demand."""

    def __init__(self, data: FrameData, selection: Selection):
        self.data = data
        self.selection = selection
        t = data.tables
        p, s, cv, f = t["primitives"], t["setup"], t["clip_vertices"], t["fragments"]
        kind, i = selection.kind, int(selection.id)
        if kind == "sample":  # a texture sample relates to what its fragment relates to
            kind, i = "frag", int(t["texture_samples"]["frag_id"][i])
        empty = np.zeros(0, dtype=np.int64)
        prims = pieces = cvs = frags = verts = empty
        frag_from = "prims"  # how the fragments are found: from prims, pieces or frags
        pixel: int | None = None
        if kind == "draw":
            prims = np.flatnonzero(p["draw_id"] == i)
            verts = np.flatnonzero(t["vertices"]["draw_id"] == i)
        elif kind == "vertex":
            verts = np.array([i])
            prims = np.flatnonzero((p["v0"] == i) | (p["v1"] == i) | (p["v2"] == i))
        elif kind == "prim":
            prims = np.array([i])
        elif kind == "cv":
            prims = np.array([int(cv["prim_id"][i])])
            cvs = np.array([i])
            pieces = np.flatnonzero((s["cv0"] == i) | (s["cv1"] == i) | (s["cv2"] == i))
            frag_from = "pieces"
            vid = int(cv["vertex_id"][i])
            verts = np.array([vid]) if vid >= 0 else empty
        elif kind == "piece":
            pieces = np.array([i])
            prims = np.array([int(s["prim_id"][i])])
            frag_from = "pieces"
        elif kind == "frag":
            frags = np.array([i])
            pieces = np.array([int(f["piece_id"][i])])
            prims = np.array([int(f["prim_id"][i])])
            frag_from = "frags"
            pixel = int((data.height - 1 - f["y"][i]) * data.width + f["x"][i])
        elif kind == "pixel":
            x, row = i % data.width, i // data.width
            m = t["merge"]
            frags = np.flatnonzero((m["x"] == x) & (m["y"] == data.height - 1 - row))
            pieces = np.unique(f["piece_id"][frags])
            prims = np.unique(f["prim_id"][frags])
            frag_from = "frags"
            pixel = i
        else:
            raise KeyError(f"no selection kind {kind!r}; kinds are {', '.join(KINDS)}")
        if kind not in ("draw", "vertex") and len(prims):
            verts = np.unique(np.concatenate([verts, *(p[f"v{k}"][prims] for k in range(3))]))
        if kind in ("draw", "vertex", "prim"):
            pieces = _rows_of(s["prim_id"], prims)
            cvs = _rows_of(cv["prim_id"], prims)
        elif kind in ("piece", "frag", "pixel"):
            corner = np.concatenate([s[f"cv{k}"][pieces] for k in range(3)])
            cvs = np.unique(corner[corner >= 0])
        self.ids: dict[str, np.ndarray] = {
            "vertices": verts.astype(np.int64),
            "primitives": prims.astype(np.int64),
            "clip_vertices": cvs.astype(np.int64),
            "setup": pieces.astype(np.int64),
            "draws": np.unique(p["draw_id"][prims]).astype(np.int64)
            if kind != "draw"
            else np.array([i]),
        }
        self.ids["culling"] = self.ids["draws"]  # a row per draw
        self._frag_from = frag_from
        self._frags = frags.astype(np.int64)
        self.pixel = pixel
        self._frag_rows: np.ndarray | None = None

    def frag_rows(self) -> np.ndarray:
        """Rows of the fragments (and merge) table related to the selection."""
        if self._frag_rows is None:
            f = self.data.tables["fragments"]
            if self._frag_from == "frags":
                self._frag_rows = self._frags
            elif self._frag_from == "pieces":
                self._frag_rows = _rows_of(f["piece_id"], self.ids["setup"])
            else:
                self._frag_rows = _rows_of(f["prim_id"], self.ids["primitives"])
        return self._frag_rows

    def sample_rows(self) -> np.ndarray:
        """Rows of texture_samples related to the selection (the related fragments' samples,
        in fragment order)."""
        sample = self.data.tables["fragments"]["sample"][self.frag_rows()]
        return sample[sample >= 0]

    def rows(self, view: str) -> np.ndarray:
        """Sorted rows of ``view``'s table related to the selection."""
        table = VIEW_TABLE[view]
        if table in ("fragments", "merge"):
            return self.frag_rows()
        if table == "texture_samples":
            return self.sample_rows()
        return np.sort(self.ids[table])

    def count(self, view: str) -> int:
        return len(self.rows(view))

    def first_row(self, view: str) -> int | None:
        rows = self.rows(view)
        return int(rows[0]) if len(rows) else None

    def contains(self, view: str, rows: np.ndarray) -> np.ndarray:
        """(len(rows),) bool: which of the given rows are related."""
        related = self.rows(view)
        if len(related) == 0:
            return np.zeros(len(rows), dtype=bool)
        k = np.searchsorted(related, rows)
        k = np.minimum(k, len(related) - 1)
        return related[k] == rows
