"""The Trace object: tables, metadata, queries and exact replay.

Queries answer a learner's questions directly:
    vertex_journey(v)    model -> world -> view -> clip -> NDC -> window of one vertex
    triangle_journey(t)  assembly, clipping, setup and fragments of one triangle
    pixel_history(x, y)  every fragment at a pixel in draw order, with its depth test and
                         the colour before and after (replayed exactly when the trace holds
                         less than the fragments of that pixel)
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from rtgp_lab.trace.schema import (
    DERIVED,
    FORMAT,
    ROW_NUMBERS,
    SCHEMA_VERSION,
    TABLES,
    level_index,
)
from rtgp_lab.trace.store import TraceError, read_trace, write_trace

#: The pipeline's replay: (trace, level, scissor) -> the re-run frame's trace.
Replayer = Callable[["Trace", str, "tuple[int, int, int, int] | None"], "Trace"]
#: The pipeline's derivation of the columns a trace does not store (``schema.DERIVED``):
#: (trace, table name, its stored columns, the column read) -> derived columns of those
#: rows, that one and those computed with it.
Deriver = Callable[["Trace", str, Mapping[str, np.ndarray], str], dict[str, np.ndarray]]


class Table(Mapping[str, np.ndarray]):
    """A table's columns, in schema order; the derived ones are computed on first read
    (the group the deriver computes together, then kept), and so is the row-number column
    where the table leaves it out (``schema.ROW_NUMBERS``)."""

    def __init__(self, trace: Trace, name: str, stored: Mapping[str, np.ndarray]):
        self._trace, self._name, self._stored = trace, name, stored
        self._derived: dict[str, np.ndarray] = {}
        missing = set(DERIVED.get(name, ())) - set(stored)
        if name in ROW_NUMBERS and ROW_NUMBERS[name] not in stored:
            missing.add(ROW_NUMBERS[name])
        self._columns = [c for c in TABLES[name] if c in stored or c in missing]

    def __getitem__(self, column: str) -> np.ndarray:
        if column in self._stored:
            return self._stored[column]
        if column not in self._columns:
            raise KeyError(column)
        if column == ROW_NUMBERS.get(self._name):
            return self._trace._row_numbers(len(next(iter(self._stored.values()))))
        if column not in self._derived:
            self._derived |= self._trace._derive(self._name, self._stored, column)
        return self._derived[column]

    def __iter__(self) -> Iterator[str]:
        return iter(self._columns)

    def __len__(self) -> int:
        return len(self._columns)


@dataclass(frozen=True)
class PixelEvent:
    """One fragment's passage through merge at a pixel."""

    piece_id: int  # the rasterized piece (stable across replays, unlike fragment ids)
    prim_id: int
    draw_id: int
    depth: float  # fragment window depth as stored: float32(fixed point / (2^b − 1))
    depth_before: float  # as Frame.depth shows it
    depth_pass: bool
    stencil_pass: bool
    written: bool
    src: tuple[int, int, int, int]
    color_before: tuple[int, int, int, int]
    color_after: tuple[int, int, int, int]
    barycentric: tuple[float, float, float]  # perspective-correct, against the triangle
    # Multisampled frames: per covered sample (sample k, depth as depth, depth test passed,
    # written); empty for single-sampled ones.
    samples: tuple[tuple[int, float, bool, bool], ...] = ()
    # The stencil value before and after the fragment's tests and op (after = before
    # where the stencil test is off).
    stencil_before: int = 0
    stencil_after: int = 0


def _samples_by_fragment(
    trace: Trace, scale: float
) -> dict[int, tuple[tuple[int, float, bool, bool], ...]]:
    """frag_id -> its covered samples' (sample, depth, depth passed, written), from the
    samples table of a multisampled trace (empty otherwise)."""
    if "samples" not in trace.table_names:
        return {}
    s = trace.table("samples")
    out: dict[int, list[tuple[int, float, bool, bool]]] = {}
    for i in range(len(s["frag_id"])):
        out.setdefault(int(s["frag_id"][i]), []).append(
            (int(s["sample"][i]), float(np.float32(s["depth"][i] / scale)),
             bool(s["depth_pass"][i]), bool(s["written"][i]))
        )  # fmt: skip
    return {k: tuple(v) for k, v in out.items()}


class Trace:
    """A recorded frame: ``meta`` (scene, sizes, level, rules, counters) and tables.

    A freshly rendered trace holds its Scene and serializes it into ``meta["scene"]`` only
    when ``meta`` is read or the trace is saved (on an 80k-triangle mesh that costs ~0.1 s,
    which a render that is never saved should not pay); a loaded trace rebuilds the Scene
    from ``meta["scene"]`` on first use. The meshes' arrays in ``meta["scene"]`` are numpy
    arrays, saved as ``.npy`` members beside meta.json.

    Columns of ``schema.DERIVED`` that a table does not store (a filtered or multisampled
    trace stores its fragments' piece_id, x, y) ``table()`` computes on first read with the
    pipeline's ``deriver`` (given by the runner, or by ``rtgp_lab.load_trace``).

    A multi-pass frame (shadow maps' depth passes, pipeline/shadow.py) holds the passes
    drawn before it as traces of their own, ``passes`` in order; the frame itself is the
    last pass. They are saved in its file (``store.py``).
    """

    def __init__(
        self,
        meta: dict[str, Any],
        tables: dict[str, dict[str, np.ndarray]],
        scene: Any = None,
        replayer: Replayer | None = None,
        deriver: Deriver | None = None,
        passes: list[Trace] | None = None,
    ):
        if "scene" not in meta and scene is None:
            raise ValueError("Trace: meta has no 'scene' and no Scene was given")
        self._meta = meta
        self._tables = tables
        self._scene = scene  # the Scene itself when known (rebuilt from meta once otherwise)
        # The pipeline's replay (the trace asks the pipeline to re-run its frame; it does
        # not import the runner, which builds traces).
        self._replayer = replayer
        self._deriver = deriver  # the same for the columns it does not store
        self._views: dict[str, Table] = {}
        self._rows: np.ndarray | None = None  # the row numbers (``_row_numbers``)
        self.passes: list[Trace] = list(passes or [])

    @property
    def meta(self) -> dict[str, Any]:
        """Format, versions, sizes, level, scope, rules, counters and the serialized scene
        (and the passes' metas, ``passes``, when it has passes)."""
        if "scene" not in self._meta:
            from rtgp_lab.scene.loader import scene_to_dict

            self._meta["scene"] = scene_to_dict(self._scene, arrays=True)
        if self.passes and "passes" not in self._meta:
            self._meta["passes"] = [p.meta for p in self.passes]
        return self._meta

    @classmethod
    def new(
        cls,
        meta: dict[str, Any],
        tables: dict[str, dict[str, np.ndarray]],
        scene: Any = None,
        replayer: Replayer | None = None,
        deriver: Deriver | None = None,
        passes: list[Trace] | None = None,
    ) -> Trace:
        from rtgp_lab import __version__

        full = {"format": FORMAT, "schema_version": SCHEMA_VERSION, "version": __version__}
        full.update(meta)
        return cls(full, tables, scene, replayer, deriver, passes)

    def regrouped(self, scene: Any, passes: list[Trace]) -> Trace:
        """This trace's meta and tables as the frame of ``scene`` (one that declares passes,
        pipeline/passes.py), its sections ``passes``."""
        meta = {k: v for k, v in self._meta.items() if k not in ("scene", "passes")}
        return Trace(meta, self._tables, scene, self._replayer, self._deriver, passes)

    # Accessors ---------------------------------------------------------------------------
    @property
    def level(self) -> str:
        return str(self._meta["level"])

    @property
    def width(self) -> int:
        return int(self._meta["width"])

    @property
    def height(self) -> int:
        return int(self._meta["height"])

    @property
    def counters(self) -> dict[str, float]:
        return dict(self._meta["counters"])

    @property
    def table_names(self) -> list[str]:
        return sorted(self._tables)

    def table(self, name: str) -> Table:
        """The named table: a mapping of equal-length columns, in schema order."""
        if name not in TABLES:
            raise KeyError(f"no table {name!r}; tables are {', '.join(TABLES)}")
        if name not in self._tables:
            raise KeyError(
                f"table {name!r} is not in this trace (level {self.level!r}); record it with "
                f"a higher trace level"
            )
        if name not in self._views:
            self._views[name] = Table(self, name, self._tables[name])
        return self._views[name]

    def _row_numbers(self, n: int) -> np.ndarray:
        """0, 1, ..., n − 1 (int64, read-only): a table's ROW_NUMBERS column; one array for
        the fragments and merge tables, which have the same rows."""
        if self._rows is None or len(self._rows) != n:
            self._rows = np.arange(n, dtype=np.int64)
            self._rows.flags.writeable = False
        return self._rows

    def _derive(
        self, name: str, stored: Mapping[str, np.ndarray], column: str
    ) -> dict[str, np.ndarray]:
        """Derived columns of table ``name`` (``schema.DERIVED``), ``column`` and those
        computed with it, by the pipeline."""
        if self._deriver is None:
            raise TraceError(
                f"table {name!r}: columns {', '.join(DERIVED[name])} are computed from the "
                f"frame's geometry; load the trace with rtgp_lab.load_trace"
            )
        return self._deriver(self, name, stored, column)

    def scene(self):
        """The traced scene (rebuilt exactly from the trace's metadata, once)."""
        if self._scene is None:
            from rtgp_lab.scene.loader import scene_from_dict

            self._scene = scene_from_dict(self.meta["scene"], source="trace metadata")
        return self._scene

    # Files --------------------------------------------------------------------------------
    def save(self, path: str | os.PathLike[str]) -> None:
        """Write the trace and its passes (deterministic bytes, atomic)."""
        tables = dict(self._tables)
        for k, p in enumerate(self.passes):
            tables.update({f"passes/{k}/{name}": cols for name, cols in p._tables.items()})
        write_trace(path, self.meta, tables)

    @classmethod
    def load(
        cls,
        path: str | os.PathLike[str],
        replayer: Replayer | None = None,
        deriver: Deriver | None = None,
    ) -> Trace:
        """Read a trace file; a foreign, truncated or unknown-version file is a TraceError.

        ``rtgp_lab.load_trace`` loads it with the pipeline's replay, which pixel histories
        of a counters trace need, and its derivation of the columns not stored.
        """
        meta, tables = read_trace(path)
        passes = []
        for k, pass_meta in enumerate(meta.get("passes", [])):
            prefix = f"passes/{k}/"
            own = {t[len(prefix) :]: c for t, c in tables.items() if t.startswith(prefix)}
            passes.append(cls(pass_meta, own, replayer=replayer, deriver=deriver))
        tables = {t: c for t, c in tables.items() if not t.startswith("passes/")}
        return cls(meta, tables, replayer=replayer, deriver=deriver, passes=passes)

    # Queries ------------------------------------------------------------------------------
    def summary(self) -> dict[str, Any]:
        """Sizes, level, scope and counters, JSON-ready."""
        return {
            "scene": self.scene().name,
            "width": self.width,
            "height": self.height,
            "level": self.level,
            "roi": self._meta.get("roi"),
            "prims": self._meta.get("prims"),
            "tables": {n: len(next(iter(t.values()), [])) for n, t in self._tables.items()},
            "counters": self.counters,
            **({"passes": [p.summary() for p in self.passes]} if self.passes else {}),
        }

    def _full_geometry(self) -> Trace:
        """This trace if it holds the primitives tables unfiltered, else an exact replay."""
        if level_index(self.level) >= level_index("primitives") and self._meta.get("prims") is None:
            return self
        return self.replay(level="primitives")

    def vertex_journey(self, vertex_id: int) -> dict[str, Any]:
        """The spaces one vertex passes through, with the triangles that use it."""
        tr = self._full_geometry()
        v = tr.table("vertices")
        rows = np.flatnonzero(v["vertex_id"] == vertex_id)
        if len(rows) == 0:
            raise KeyError(
                f"vertex {vertex_id} is not in this frame "
                f"(vertex ids are 0..{len(v['vertex_id']) - 1})"
            )
        r = int(rows[0])
        out: dict[str, Any] = {
            "vertex_id": vertex_id,
            "draw_id": int(v["draw_id"][r]),
            "local_id": int(v["local_id"][r]),
        }
        for space, comps in (
            ("model", "xyzw"),
            ("world", "xyz"),
            ("view", "xyz"),
            ("clip", "xyzw"),
            ("ndc", "xyz"),
            ("window", "xyz"),
        ):
            out[space] = [float(v[f"{space}_{c}"][r]) for c in comps]
        p = tr.table("primitives")
        uses = (p["v0"] == vertex_id) | (p["v1"] == vertex_id) | (p["v2"] == vertex_id)
        out["triangles"] = [int(t) for t in p["prim_id"][uses]]
        return out

    def triangle_journey(self, prim_id: int) -> dict[str, Any]:
        """Assembly, clipping, setup and fragment counts of one triangle."""
        from rtgp_lab.pipeline.assemble import STATUS_NAMES
        from rtgp_lab.pipeline.setup import SETUP_STATUS_NAMES

        tr = self._full_geometry()
        p = tr.table("primitives")
        rows = np.flatnonzero(p["prim_id"] == prim_id)
        if len(rows) == 0:
            raise KeyError(
                f"triangle {prim_id} is not in this frame "
                f"(primitive ids are 0..{len(p['prim_id']) - 1})"
            )
        r = int(rows[0])
        out: dict[str, Any] = {
            "prim_id": prim_id,
            "draw_id": int(p["draw_id"][r]),
            "local_id": int(p["local_id"][r]),
            "vertices": [int(p[f"v{k}"][r]) for k in range(3)],
            "outcodes": [int(p[f"outcode{k}"][r]) for k in range(3)],
            "status": STATUS_NAMES[int(p["status"][r])],
        }
        cv = tr.table("clip_vertices")
        sel = cv["prim_id"] == prim_id
        out["clip_vertices"] = [
            {
                "cv_id": int(cv["cv_id"][i]),
                "vertex_id": int(cv["vertex_id"][i]),
                "plane": int(cv["plane"][i]),
                "t": float(cv["t"][i]),
                "clip": [float(cv[f"clip_{c}"][i]) for c in "xyzw"],
            }
            for i in np.flatnonzero(sel)
        ]
        s = tr.table("setup")
        out["pieces"] = [
            {
                "piece_id": int(s["piece_id"][i]),
                "status": SETUP_STATUS_NAMES[int(s["status"][i])],
                "facing": int(s["facing"][i]),
                "area2": int(s["area2"][i]),
                "X": [int(s[f"X{k}"][i]) for k in range(3)],
                "Y": [int(s[f"Y{k}"][i]) for k in range(3)],
                "bbox": [int(s[c][i]) for c in ("x0", "y0", "x1", "y1")],
            }
            for i in np.flatnonzero(s["prim_id"] == prim_id)
        ]
        if (
            level_index(self.level) >= level_index("fragments")
            and self._meta.get("roi") is None
            and self._meta.get("prims") is None
        ):
            f = self.table("fragments")
            m = self.table("merge")
            sel = f["prim_id"] == prim_id
            out["fragments"] = int(sel.sum())
            out["fragments_written"] = int(m["written"][sel].sum())
        return out

    def _has_pixel(self, x: int, y: int) -> bool:
        if (
            level_index(self.level) < level_index("fragments")
            or self._meta.get("prims") is not None
        ):
            return False
        roi = self._meta.get("roi")
        return roi is None or (roi[0] <= x < roi[2] and roi[1] <= y < roi[3])

    def pixel_history(self, x: int, y: int) -> list[PixelEvent]:
        """Every fragment at image pixel (x from the left, y from the top), in draw order."""
        if not (0 <= x < self.width and 0 <= y < self.height):
            raise KeyError(f"pixel ({x}, {y}) is outside the {self.width}x{self.height} frame")
        source = (
            self
            if self._has_pixel(x, y)
            else self.replay(level="fragments", scissor=(x, y, x + 1, y + 1))
        )
        f = source.table("fragments")
        m = source.table("merge")
        wy = self.height - 1 - y
        rows = np.flatnonzero((m["x"] == x) & (m["y"] == wy))
        scale = float((1 << int(self._meta["rules"]["depth_bits"])) - 1)
        per_sample = _samples_by_fragment(source, scale)
        events = []
        for r in rows:
            events.append(
                PixelEvent(
                    piece_id=int(f["piece_id"][r]),
                    prim_id=int(f["prim_id"][r]),
                    draw_id=int(f["draw_id"][r]),
                    depth=float(np.float32(m["depth"][r] / scale)),
                    depth_before=float(np.float32(m["depth_before"][r] / scale)),
                    depth_pass=bool(m["depth_pass"][r]),
                    stencil_pass=bool(m["stencil_pass"][r]),
                    written=bool(m["written"][r]),
                    src=tuple(int(m[f"src_{c}"][r]) for c in "rgba"),  # type: ignore[arg-type]
                    color_before=tuple(int(m[f"before_{c}"][r]) for c in "rgba"),  # type: ignore[arg-type]
                    color_after=tuple(int(m[f"after_{c}"][r]) for c in "rgba"),  # type: ignore[arg-type]
                    barycentric=tuple(float(f[f"p{k}"][r]) for k in range(3)),  # type: ignore[arg-type]
                    samples=per_sample.get(int(f["frag_id"][r]), ()),
                    stencil_before=int(m["stencil_before"][r]),
                    stencil_after=int(m["stencil_after"][r]),
                )
            )
        return events

    def replay(self, level: str, scissor: tuple[int, int, int, int] | None = None) -> Trace:
        """Re-run the traced frame exactly, at ``level``, optionally only inside ``scissor``.

        The pipeline is deterministic, so the replayed rows equal those a full trace of the
        original frame would hold (fragment ids are those of the scissored run).
        """
        if self._replayer is None:
            raise TraceError(
                "this trace was loaded without the pipeline, which replays it: load it with "
                "rtgp_lab.load_trace"
            )
        return self._replayer(self, level, scissor)
