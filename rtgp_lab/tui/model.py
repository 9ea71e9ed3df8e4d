"""DebuggerModel: everything the debugger shows, as plain Python that tests drive directly.

It holds the frame (FrameData), the step cursor on the timeline (and the framebuffer built up
to it), the current stage and its table cursor, the selection being followed, the pixel
cursor and the overlay. Widgets only draw what it says; the app turns keys into its methods.

    model.step(+1)            one unit of work forward (model.unit), selects what it did
    model.jump_stage(-1)      to the start of the stage segment
    model.set_stage("setup")  show a stage's table; the cursor lands on a related row,
                              which the formula explains (model.focus)
    model.move_row(+1)        move in the table, selecting the row under the cursor
    model.go("pixel 3,4")     the goto prompt: a pixel, triangle, vertex, fragment, draw
    model.find("x > 3")       the find prompt: the cursor to the next matching row
    model.follow(+1)          to the next stage that holds products of the selection
    model.image()             (H, W, 3) uint8 of the frame so far under model.overlay
    model.texture_sample()    the texture sample the texture screen opens on (or why none)
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from rtgp_lab.trace.trace import PixelEvent
from rtgp_lab.tui.buildup import FrameBuildup
from rtgp_lab.tui.data import FrameData
from rtgp_lab.tui.follow import VIEW_KIND, VIEW_TABLE, Related, Selection
from rtgp_lab.tui.overlays import GeometryLayer, OverlayPainter
from rtgp_lab.tui.query import (
    QueryError,
    Resolved,
    enum_encoder,
    evaluate,
    parse_find,
    parse_goto,
)
from rtgp_lab.tui.stages import SEGMENT_STAGE, SEGMENTS, STAGE_KEYS, STAGES, Stage, stage
from rtgp_lab.tui.timeline import UNITS, Timeline
from rtgp_lab.tui.views import VIEWS, Column, Formatter, Preset, View, preset_columns, presets

#: The stage a goto of each kind shows, and the trace table its ids index.
GOTO_STAGE: dict[str, tuple[str, str]] = {
    "draw": ("application", "draws"),
    "vertex": ("vertex", "vertices"),
    "prim": ("projection", "primitives"),
    "cv": ("clipping", "clip_vertices"),
    "piece": ("setup", "setup"),
    "frag": ("traversal", "fragments"),
    "sample": ("texturing", "texture_samples"),
}


@dataclass(frozen=True)
class Search:
    """A find in the current view: the expression and the rows matching it (sorted)."""

    text: str
    rows: np.ndarray

    def index(self, row: int) -> int | None:
        """The match's number (0-based) when ``row`` is a match."""
        k = int(np.searchsorted(self.rows, row))
        return k if k < len(self.rows) and int(self.rows[k]) == row else None


#: The trace table whose rows are the units of work of each step segment.
SEGMENT_TABLE: dict[str, str] = {
    "vertices": "vertices",
    "primitives": "primitives",
    "setup": "setup",
    "fragments": "fragments",
}


class DebuggerModel:
    """Selection, step cursor, stage, pixel cursor and overlay over one frame."""

    def __init__(self, data: FrameData):
        self.data = data
        t = data.tables
        p = t["primitives"]
        self.timeline = Timeline(
            t["vertices"]["draw_id"],
            np.stack([p[f"v{k}"] for k in range(3)], axis=1),
            p["draw_id"],
            t["setup"]["prim_id"],
            t["fragments"]["prim_id"],
        )
        self.buildup = FrameBuildup(data)
        self.geometry = GeometryLayer(data)
        self.painter = OverlayPainter(data, self.buildup, self.geometry)
        self.formatter = Formatter(data)
        self.unit = "triangle"
        self.overlay = "colour"
        self.stage_key = "application"
        self.rows: dict[str, int] = dict.fromkeys(VIEWS, 0)
        self.columns: dict[str, int] = dict.fromkeys(VIEWS, 0)
        self.presets: dict[str, int] = dict.fromkeys(VIEWS, 0)
        self.selection: Selection | None = None
        # What the formula panel explains: the selection, or the table row the cursor landed
        # on when a stage was shown (the selection then stays the thing being followed).
        self.explained: Selection | None = None
        self._related: Related | None = None
        self.pixel = (data.width // 2, data.height // 2)
        self.cursor = 0
        self._image: tuple[tuple[int, str], np.ndarray] | None = None
        self._history: tuple[tuple[int, int], list[PixelEvent]] | None = None
        self.message = ""
        self._mask: tuple[Selection, np.ndarray] | None = None
        self.search: Search | None = None
        self.filtering = False  # show only the search's rows
        # The traces of the passes drawn before this frame (shadow maps' depth passes,
        # ``Trace.passes``); the navigator lists them (app.py).
        self.passes: list[Any] = []
        # Open on the finished frame (the step label says so), at the draw-call list, with
        # its first row under the cursor and explained.
        self.goto(self.timeline.end)
        self.select(None)
        self.stage_key = "application"
        self.rows = dict.fromkeys(VIEWS, 0)
        self.pixel = (data.width // 2, data.height // 2)
        self.set_stage("application")

    # Stages and views ---------------------------------------------------------------------
    @property
    def stage(self) -> Stage:
        return stage(self.stage_key)

    @property
    def view(self) -> View:
        return VIEWS[self.stage.view]

    def n_rows(self, view: View | None = None) -> int:
        return self.data.n_rows((view or self.view).table)

    def set_stage(self, key: str) -> None:
        """Show stage ``key``; with a selection, put the table cursor on its first related row.

        The formula then explains the row under the cursor; the selection stays what ●
        marks and what f / b follow.
        """
        self.stage_key = stage(key).key
        self.message = ""
        self.search = None
        self.filtering = False
        if self.selection is not None:
            row = self.related.first_row(self.view.name)
            if row is not None:
                self.rows[self.view.name] = row
        self.explained = self.cursor_selection()

    def cursor_selection(self) -> Selection | None:
        """The row under the table cursor as a selection (None: the table is empty)."""
        if self.n_rows() == 0:
            return None
        return Selection(VIEW_KIND[self.view.name], self.row)

    @property
    def focus(self) -> Selection | None:
        """What the formula panel explains (the cursor row, or an explicit selection)."""
        return self.explained if self.explained is not None else self.selection

    def next_stage(self, direction: int) -> None:
        """Show the next (+1) or previous (−1) stage of the list (wrapping)."""
        k = STAGE_KEYS.index(self.stage_key)
        self.set_stage(STAGE_KEYS[(k + direction) % len(STAGE_KEYS)])

    # Table cursor and selection -----------------------------------------------------------
    @property
    def row(self) -> int:
        return self.rows[self.view.name]

    def move_row(self, delta: int = 0, to: int | None = None) -> None:
        """Move the table cursor (by ``delta`` or ``to`` a row) and select the row under it."""
        n = self.n_rows()
        if n == 0:
            return
        row = self.row + delta if to is None else to
        row = min(max(row, 0), n - 1)
        self.rows[self.view.name] = row
        self.message = ""  # a message is about the last action, not this one
        self.select(Selection(VIEW_KIND[self.view.name], row))

    # Showing only the rows of a find ------------------------------------------------------
    @property
    def shown(self) -> np.ndarray | None:
        """The table rows shown when only a find's matches are (None: every row is)."""
        s = self.search
        return s.rows if s is not None and self.filtering and len(s.rows) else None

    def toggle_filter(self) -> None:
        """Show only the rows of the last find, or every row again."""
        if self.search is None or len(self.search.rows) == 0:
            self.filtering = False
            self.message = "nothing to filter by: / finds rows first (e.g. status == clipped)"
            return
        self.filtering = not self.filtering
        if self.filtering and self.search.index(self.row) is None:
            self.find_next(1)
        n = len(self.search.rows)
        self.message = (
            f"showing the {n} rows where {self.search.text} (F: every row)"
            if self.filtering
            else f"showing every row ({n} match {self.search.text}; F: only those)"
        )

    def shown_position(self) -> int:
        """The cursor's position among the rows shown."""
        shown = self.shown
        if shown is None:
            return self.row
        return min(int(np.searchsorted(shown, self.row)), len(shown) - 1)

    def move_shown(self, delta: int = 0, to: int | None = None) -> None:
        """``move_row`` counted in the rows shown (a position ``to``, ``delta`` positions)."""
        shown = self.shown
        if shown is None:
            self.move_row(delta, to)
            return
        pos = self.shown_position() + delta if to is None else to
        self.move_row(to=int(shown[min(max(pos, 0), len(shown) - 1)]))
        self._search_message()

    def move_column(self, delta: int) -> None:
        n = len(self.view.fixed) + len(self.value_columns())
        self.columns[self.view.name] = min(max(self.columns[self.view.name] + delta, 0), n - 1)

    @property
    def preset(self) -> Preset:
        """The current view's column preset (``views.PRESETS``; the last is ``all``)."""
        return presets(self.view)[self.presets[self.view.name]]

    def value_columns(self, view: View | None = None) -> tuple[Column, ...]:
        """The value columns ``view`` (default: the current one) shows under its preset: the
        preset's first, then the others from the one after its last (wrapping round), so a
        wide table shows more and ← → still reach every column."""
        view = view or self.view
        key = preset_columns(view, presets(view)[self.presets[view.name]])
        names = {c.name for c in key}
        cols = view.columns
        if not key:
            return cols
        after = cols.index(key[-1]) + 1
        rest = [c for c in (*cols[after:], *cols[:after]) if c.name not in names]
        return (*key, *rest)

    def cycle_preset(self, direction: int = 1) -> None:
        """The next (or previous) column preset of the current view."""
        name = self.view.name
        self.presets[name] = (self.presets[name] + direction) % len(presets(self.view))
        self.columns[name] = min(self.columns[name], len(self.view.fixed))

    @property
    def column(self) -> int:
        return self.columns[self.view.name]

    def select(self, selection: Selection | None) -> None:
        """Follow ``selection``; a fragment moves the pixel cursor to its pixel."""
        self.selection = selection
        self.explained = selection
        self._related = None
        if selection is not None and selection.kind in ("frag", "sample"):
            f = self.data.tables["fragments"]
            i = selection.id
            if selection.kind == "sample":
                i = int(self.data.tables["texture_samples"]["frag_id"][i])
            self.pixel = (int(f["x"][i]), int(f["row"][i]))

    @property
    def related(self) -> Related:
        assert self.selection is not None, "no selection"
        if self._related is None or self._related.selection != self.selection:
            self._related = Related(self.data, self.selection)
        return self._related

    def related_mask(self, rows: np.ndarray) -> np.ndarray:
        """Which of ``rows`` of the current view relate to the selection."""
        if self.selection is None:
            return np.zeros(len(rows), dtype=bool)
        return self.related.contains(self.view.name, rows)

    def follow(self, direction: int) -> bool:
        """To the next (+1: products) or previous (−1: sources) stage holding related rows."""
        if self.selection is None:
            self.message = "nothing selected: move the table cursor first"
            return False
        k = STAGE_KEYS.index(self.stage_key)
        for j in range(k + direction, -1 if direction < 0 else len(STAGE_KEYS), direction):
            view = VIEWS[STAGES[j].view].name
            if (view == "draws" and direction > 0) or view == "culling":
                continue  # culling lists draws; it is no step of a selection's data flow
            if self.related.count(view):
                self.set_stage(STAGE_KEYS[j])
                self.message = f"following {self.selection.label(self.data.width)}"
                return True
        if direction > 0 and self.related.pixel is not None:
            w = self.data.width
            self.pixel = (self.related.pixel % w, self.related.pixel // w)
            self.message = f"its pixel: ({self.pixel[0]}, {self.pixel[1]})"
            return True
        self.message = "no further stage holds rows related to the selection"
        return False

    # Prompts ------------------------------------------------------------------------------
    def go(self, text: str) -> None:
        """Go to what ``text`` names (``pixel 320,240``, ``tri 5``, ``clipping``, …): show its
        stage with the cursor on it, selected. QueryError (one line) when it does not exist."""
        g = parse_goto(text, STAGE_KEYS)
        if g.kind == "stage":
            self.set_stage(g.stage)
            self.message = ""
            return
        if g.kind == "pixel":
            x, row = g.values
            w, h = self.data.width, self.data.height
            if not (0 <= x < w and 0 <= row < h):
                raise QueryError(f"pixel ({x}, {row}) is outside the {w}x{h} frame")
            self.set_pixel(x, row)
            self.select_pixel()
            self.set_stage("merge")
            self.explained = self.selection  # the formula shows the pixel's history
            n = self.related.count("merge")
            self.message = f"pixel ({x}, {row}): {n} fragment{'s' * (n != 1)}"
            return
        key, table = GOTO_STAGE[g.kind]
        (i,) = g.values
        n = self.data.n_rows(table)
        names = {"prim": "triangle", "cv": "clip vertex", "frag": "fragment"}
        name = names.get(g.kind, g.kind)
        if i >= n:
            have = f"ids 0..{n - 1}" if n else "none"
            raise QueryError(f"no {name} {i}: the frame has {n} ({have})")
        self.select(Selection(g.kind, i))
        self.set_stage(key)
        self.rows[self.view.name] = i
        self.explained = self.selection
        self.message = f"{name} {i}"

    def column_values(self, name: str) -> Resolved | None:
        """The current view's column ``name`` (or header) over every row, for a find."""
        from rtgp_lab.pipeline.assemble import PLANES, STATUS
        from rtgp_lab.pipeline.setup import SETUP_STATUS
        from rtgp_lab.tui.data import DECISIONS

        view = self.view
        table = self.data.tables[view.table]
        col = next((c for c in view.all_columns if c.name == name), None)
        if col is None:
            col = next((c for c in view.all_columns if c.header.lower() == name.lower()), None)
        if col is None:
            if name in table:
                return np.asarray(table[name]), None
            return None
        if col.kind == "func":
            funcs = np.asarray([str(x) for x in self.data.tables["draws"]["depth_test"]])
            return funcs[self.data.tables["fragments"]["draw_id"]], None
        values = np.asarray(table[col.name])
        encoders = {
            "status": lambda: enum_encoder(col.name, STATUS),
            "setup": lambda: enum_encoder(col.name, SETUP_STATUS),
            "decision": lambda: enum_encoder(col.name, {d: k for k, d in enumerate(DECISIONS)}),
            "plane": lambda: enum_encoder(
                col.name, {**{p: k for k, p in enumerate(PLANES)}, "none": -1}
            ),
            "vertex": lambda: enum_encoder(col.name, {"new": -1}),
        }
        if col.kind == "src":

            def src(word: str) -> float:
                if len(word) > 1 and word[0] in "vc" and word[1:].isdigit():
                    k = int(word[1:])
                    return float(k if word[0] == "v" else -1 - k)
                raise QueryError(f"{col.name} is vN (vertex N) or cN (clip vertex N); not {word!r}")

            return values, src
        make = encoders.get(col.kind)
        return values, (make() if make else None)

    def find(self, text: str) -> None:
        """Find the rows of the current table where ``text`` holds; the cursor goes to the
        first one at or after it (wrapping). QueryError (one line) on a bad expression."""
        node = parse_find(text)
        names = [c.name for c in self.view.all_columns]
        rows = np.flatnonzero(evaluate(node, self.column_values, names))
        self.search = Search(text.strip(), rows)
        if len(rows) == 0:
            self.filtering = False
            self.message = f"no row of {self.stage.title} has {text.strip()}"
            return
        k = int(np.searchsorted(rows, self.row))
        self.move_row(to=int(rows[k % len(rows)]))
        self._search_message()

    def find_next(self, direction: int) -> None:
        """To the next (+1) or previous (−1) row of the last find (wrapping)."""
        s = self.search
        if s is None or len(s.rows) == 0:
            self.message = "nothing to repeat: / finds rows (e.g. status == clipped)"
            return
        rows = s.rows
        if direction > 0:
            k = int(np.searchsorted(rows, self.row, side="right")) % len(rows)
        else:
            k = (int(np.searchsorted(rows, self.row, side="left")) - 1) % len(rows)
        self.move_row(to=int(rows[k]))
        self._search_message()

    def _search_message(self) -> None:
        s = self.search
        assert s is not None
        k = s.index(self.row)
        where = f"match {k + 1} of {len(s.rows)}" if k is not None else f"{len(s.rows)} matches"
        self.message = f"/{s.text}: {where} (> < · F only these)"

    def texture_sample(self, at_pixel: bool = False) -> tuple[int | None, str]:
        """The texture sample to show: the selection's, else (or with ``at_pixel`` first) the
        one of the fragment shown at the pixel cursor; (None, what to do) when there is none.
        """
        if not self.data.textured:
            return None, "this frame has no textured draws (try: rtgp tui textured)"
        sample_of = self.data.tables["fragments"]["sample"]
        sel = None if at_pixel else self.focus
        if sel is not None and sel.kind == "sample":
            return sel.id, ""
        if sel is not None and sel.kind == "frag" and sample_of[sel.id] >= 0:
            return int(sample_of[sel.id]), ""
        x, row = self.pixel
        frag = int(self.buildup.frag[row * self.data.width + x])
        if frag >= 0 and sample_of[frag] >= 0:
            return int(sample_of[frag]), ""
        return None, (
            "no texture sample selected or at the pixel cursor: pick a row of the texturing "
            "stage, or put the pixel cursor on a textured pixel (overlay λ level), then t"
        )

    def select_sample(self, row: int) -> None:
        """Select texture sample ``row`` and put the texturing table's cursor on it."""
        self.rows["texturing"] = int(row)
        self.select(Selection("sample", int(row)))

    # Stepping -----------------------------------------------------------------------------
    def set_unit(self, unit: str) -> None:
        if unit not in UNITS:
            raise KeyError(f"no step unit {unit!r}; units are {', '.join(UNITS)}")
        self.unit = unit

    def cycle_unit(self) -> None:
        self.unit = UNITS[(UNITS.index(self.unit) + 1) % len(UNITS)]

    def step(self, direction: int) -> None:
        """One unit of work forward (+1) or back (−1); forward at the end wraps to the start."""
        tl = self.timeline
        if direction > 0:
            if self.cursor >= tl.end:
                self.goto(tl.next(0, self.unit))
                self.message = "wrapped to the start of the frame"
                return
            self.goto(tl.next(self.cursor, self.unit))
        else:
            self.goto(tl.prev(self.cursor, self.unit))

    def jump_stage(self, direction: int) -> None:
        tl = self.timeline
        self.goto(tl.next_stage(self.cursor) if direction > 0 else tl.prev_stage(self.cursor))

    def goto(self, cursor: int) -> None:
        """Put the step cursor at ``cursor``; select and show the event just done."""
        tl = self.timeline
        self.cursor = min(max(int(cursor), 0), tl.end)
        self.buildup.seek(tl.done(self.cursor, "fragments"))
        self.message = ""
        event = tl.event(self.cursor)
        if event is None:
            return
        if self.stage.segment != event.segment:
            self.stage_key = SEGMENT_STAGE[event.segment]
        table = SEGMENT_TABLE[event.segment]
        kind = {"vertices": "vertex", "primitives": "prim", "setup": "piece"}.get(
            event.segment, "frag"
        )
        self.select(Selection(kind, event.row))
        view = self.view.name
        if VIEW_TABLE[view] == table or (table == "fragments" and VIEW_TABLE[view] == "merge"):
            self.rows[view] = event.row
        else:
            row = self.related.first_row(view)
            if row is not None:
                self.rows[view] = row

    def step_to_row(self) -> bool:
        """Put the step cursor just after the table cursor's row (run the frame up to it)."""
        table = self.view.table
        if table == "texture_samples" and self.n_rows():
            frag = int(self.data.tables["texture_samples"]["frag_id"][self.row])
            self.goto(self.timeline.position("fragments", frag))
            return True
        for seg, tab in SEGMENT_TABLE.items():
            if table == tab or (tab == "fragments" and table == "merge"):
                self.goto(self.timeline.position(seg, self.row))
                return True
        if table == "clip_vertices":
            prim = int(self.data.tables["clip_vertices"]["prim_id"][self.row])
            self.goto(self.timeline.position("primitives", prim))
            return True
        if table == "draws" and self.n_rows():
            draw = self.row
            self.goto(self.after_draw(draw))
            # Stay on the draw list, the draw selected: the framebuffer shows what it left.
            self.stage_key = "application"
            self.rows["draws"] = draw
            self.select(Selection("draw", draw))
            self.message = f"the frame after draw {draw} ({self.data.draw_name(draw)})"
            return True
        return False

    def after_draw(self, draw: int) -> int:
        """The step cursor just after draw ``draw``'s last fragment: the framebuffer as the
        draw left it (every vertex, triangle and piece of the frame is done by then: our
        pipeline runs each stage over the whole frame)."""
        frag_draw = self.data.tables["fragments"]["draw_id"]
        done = int(np.searchsorted(frag_draw, draw, side="right"))
        return int(self.timeline.bounds[3]) + done

    def step_row(self, view: View) -> int | None:
        """The row of ``view`` the step cursor just did, if it is a row of that table."""
        event = self.timeline.event(self.cursor)
        if event is None:
            return None
        table = SEGMENT_TABLE[event.segment]
        if view.table == table or (table == "fragments" and view.table == "merge"):
            return event.row
        if table == "fragments" and view.table == "texture_samples":
            sample = int(self.data.tables["fragments"]["sample"][event.row])
            return sample if sample >= 0 else None
        return None

    def rows_done(self, view: View) -> int | None:
        """How many rows of ``view``'s table the step cursor has done (None: not stepped)."""
        tl, c = self.timeline, self.cursor
        table = view.table
        for seg, tab in SEGMENT_TABLE.items():
            if table == tab or (tab == "fragments" and table == "merge"):
                return tl.done(c, seg)
        if table == "clip_vertices":
            prims = tl.done(c, "primitives")
            return int(np.searchsorted(self.data.tables["clip_vertices"]["prim_id"], prims))
        if table == "texture_samples":
            frags = tl.done(c, "fragments")
            return int(np.searchsorted(self.data.tables["texture_samples"]["frag_id"], frags))
        return None

    def step_label(self) -> str:
        """Where the step cursor is, e.g. ``fragments 120/10817 · unit triangle``."""
        tl = self.timeline
        event = tl.event(self.cursor)
        if event is None:
            where = "start of the frame"
        elif self.cursor >= tl.end:
            where = "end of frame (n restarts)"
        else:
            seg = event.segment
            where = f"{seg} {tl.done(self.cursor, seg)}/{tl.sizes[seg]}"
        return f"step: {where} · unit {self.unit}"

    @property
    def segment(self) -> str | None:
        event = self.timeline.event(self.cursor)
        return event.segment if event is not None else SEGMENTS[0]

    # Framebuffer --------------------------------------------------------------------------
    def set_overlay(self, mode: str) -> None:
        modes = self.painter.modes
        if mode not in modes:
            raise KeyError(f"no overlay {mode!r}; overlays are {', '.join(modes)}")
        self.overlay = mode

    def cycle_overlay(self, direction: int = 1) -> None:
        modes = self.painter.modes
        k = modes.index(self.overlay)
        self.overlay = modes[(k + direction) % len(modes)]

    def image(self) -> np.ndarray:
        """(H, W, 3) uint8: the frame built up to the step cursor, under the overlay."""
        key = (self.cursor, self.overlay)
        if self._image is None or self._image[0] != key:
            tl = self.timeline
            geometry = None
            if self.cursor < int(tl.bounds[3]):
                geometry = (
                    tl.done(self.cursor, "vertices"),
                    tl.done(self.cursor, "primitives"),
                    tl.done(self.cursor, "setup"),
                )
            self._image = (key, self.painter.paint(self.overlay, geometry))
        return self._image[1]

    @property
    def image_pool(self) -> str:
        """How a shrunk view should pool the image: ``max`` keeps wireframes visible."""
        return "max" if self.cursor < int(self.timeline.bounds[3]) else "mean"

    def selection_mask(self) -> np.ndarray | None:
        """(H, W) bool: the pixels of the fragments of what the formula explains (a pixel:
        itself), for the framebuffer to tint; None when nothing is."""
        sel = self.focus
        if sel is None:
            return None
        if self._mask is not None and self._mask[0] == sel:
            return self._mask[1]
        w, h = self.data.width, self.data.height
        mask = np.zeros(h * w, dtype=bool)
        if sel.kind == "pixel":
            mask[sel.id] = True
        else:
            related = self.related if sel == self.selection else Related(self.data, sel)
            frags = related.frag_rows()
            f = self.data.tables["fragments"]
            mask[np.asarray(f["row"])[frags] * w + np.asarray(f["x"])[frags]] = True
        self._mask = (sel, mask.reshape(h, w))
        return self._mask[1]

    def set_pixel(self, x: int, row: int) -> None:
        self.pixel = (min(max(x, 0), self.data.width - 1), min(max(row, 0), self.data.height - 1))

    def move_pixel(self, dx: int, drow: int) -> None:
        self.set_pixel(self.pixel[0] + dx, self.pixel[1] + drow)

    def select_pixel(self) -> None:
        """Follow the pixel under the pixel cursor (its fragments in every table)."""
        x, row = self.pixel
        self.select(Selection("pixel", row * self.data.width + x))

    def pixel_history(self) -> list[PixelEvent]:
        """Every fragment at the pixel cursor (the trace replays if it holds less)."""
        if self._history is None or self._history[0] != self.pixel:
            self._history = (self.pixel, self.data.trace.pixel_history(*self.pixel))
        return self._history[1]

    def pixel_value(self) -> str:
        """The buffers at the pixel cursor as the step cursor left them, one line."""
        x, row = self.pixel
        i = row * self.data.width + x
        b = self.buildup
        r, g, bl, a = (int(c) for c in b.color[i])
        depth = "clear" if b.prim[i] < 0 and b.depth[i] == b.clear_depth else f"{b.depth[i]:.6f}"
        tri = int(b.prim[i])
        value = (
            f"rgba {r},{g},{bl},{a}  depth {depth}  tri {tri if tri >= 0 else '—'}  "
            f"writes {int(b.overdraw[i])}  z-fails {int(b.fails[i])}"
        )
        if self.overlay == "λ level":
            return f"{self.pixel_lod()}  ·  {value}"
        return value

    def pixel_lod(self) -> str:
        """λ' and the level(s) read by the fragment last written at the pixel cursor."""
        x, row = self.pixel
        frag = int(self.buildup.frag[row * self.data.width + x])
        if frag < 0:
            return "no fragment written"
        sample = int(self.data.tables["fragments"]["sample"][frag])
        if sample < 0:
            draw = int(self.data.tables["fragments"]["draw_id"][frag])
            return f"untextured ({self.data.draw_name(draw)})"
        t = self.data.tables["texture_samples"]
        lam, a, b = float(t["lam"][sample]), int(t["level_a"][sample]), int(t["level_b"][sample])
        if bool(t["magnified"][sample]):
            read = "magnified, level 0"
        elif a == b:
            read = f"level {a}"
        else:
            read = f"levels {a}, {b} w {float(t['weight'][sample]):.2f}"
        return f"λ' {lam:.2f} {read} · ρ {float(t['rho'][sample]):.3g} · sample {sample}"
