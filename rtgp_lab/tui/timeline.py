"""The step timeline: every unit of work of the frame, in pipeline order.

Our pipeline runs in whole batches, so its order is: shade every vertex, then assemble (and
clip) every triangle, then set up every piece, then traverse, shade and merge every fragment.
The timeline lays these out as four segments, SEGMENTS, of V, T, P and F events:

    position:  0 ........ V ........ V+T ........ V+T+P ........ E = V+T+P+F
               | vertices | triangles | pieces    | fragments     |

A cursor c in 0..E means "the first c events are done"; the event just done is c − 1. A step
moves the cursor to the next (or previous) *stop* of the chosen unit:

    fragment   every event (one vertex, triangle, piece or fragment)
    vertex     every vertex; after the vertex segment, every triangle
    triangle   in the vertex segment, the vertices the next triangle needs; then one triangle
               at a time (all of its pieces, all of its fragments)
    draw       one draw call through the current segment

Segment boundaries are stops of every unit, so a step never skips a stage.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rtgp_lab.tui.stages import SEGMENTS

UNITS: tuple[str, ...] = ("vertex", "triangle", "fragment", "draw")


def _group_ends(keys: np.ndarray) -> np.ndarray:
    """Rows r (0-based) where a run of equal ``keys`` ends: the last row of every group."""
    n = len(keys)
    if n == 0:
        return np.zeros(0, dtype=np.int64)
    ends = np.flatnonzero(keys[1:] != keys[:-1])
    return np.append(ends, n - 1).astype(np.int64)


@dataclass(frozen=True)
class Event:
    """The event just done at a cursor: its segment and its row in the segment's table."""

    segment: str
    row: int


class Timeline:
    """Segment bounds and the stops of every unit (see the module docstring)."""

    def __init__(
        self,
        vertex_draw: np.ndarray,
        prim_vertices: np.ndarray,
        prim_draw: np.ndarray,
        piece_prim: np.ndarray,
        frag_prim: np.ndarray,
    ):
        """Build the stops.

        Args:
            vertex_draw: (V,) draw of each vertex.
            prim_vertices: (T, 3) vertex ids of each triangle.
            prim_draw: (T,) draw of each triangle.
            piece_prim: (P,) triangle of each piece, sorted.
            frag_prim: (F,) triangle of each fragment, sorted.
        """
        sizes = [len(vertex_draw), len(prim_draw), len(piece_prim), len(frag_prim)]
        self.sizes = dict(zip(SEGMENTS, sizes, strict=True))
        self.bounds = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)
        self.end = int(self.bounds[-1])
        off = {seg: int(self.bounds[k]) for k, seg in enumerate(SEGMENTS)}
        v_off, t_off, p_off, f_off = (off[s] for s in SEGMENTS)
        n_v, n_t = sizes[0], sizes[1]
        # Stops are positions after an event: offset + row + 1.
        tri_t = t_off + np.arange(n_t) + 1
        tri_p = p_off + _group_ends(piece_prim) + 1
        tri_f = f_off + _group_ends(frag_prim) + 1
        if n_t:
            needed = np.maximum.accumulate(prim_vertices.max(axis=1)) + 1
            tri_v = v_off + np.unique(np.minimum(needed, n_v))
        else:
            tri_v = np.zeros(0, dtype=np.int64)
        draw_v = v_off + _group_ends(vertex_draw) + 1
        draw_t = t_off + _group_ends(prim_draw) + 1
        draw_p = p_off + _group_ends(prim_draw[piece_prim] if len(piece_prim) else piece_prim) + 1
        draw_f = f_off + _group_ends(prim_draw[frag_prim] if len(frag_prim) else frag_prim) + 1
        bounds = self.bounds[1:]
        later = [tri_t, tri_p, tri_f, bounds]
        self._stops: dict[str, np.ndarray] = {
            "vertex": np.unique(np.concatenate([v_off + np.arange(n_v) + 1, *later])),
            "triangle": np.unique(np.concatenate([tri_v, *later])),
            "draw": np.unique(np.concatenate([draw_v, draw_t, draw_p, draw_f, bounds])),
        }
        for unit in self._stops:
            stops = self._stops[unit]
            self._stops[unit] = stops[stops > 0].astype(np.int64)

    # Stepping -----------------------------------------------------------------------------
    def next(self, cursor: int, unit: str) -> int:
        """The first stop of ``unit`` after ``cursor`` (the end stays the end)."""
        if unit == "fragment":
            return min(cursor + 1, self.end)
        stops = self._stops[unit]
        k = int(np.searchsorted(stops, cursor, side="right"))
        return int(stops[k]) if k < len(stops) else self.end

    def prev(self, cursor: int, unit: str) -> int:
        """The last stop of ``unit`` before ``cursor`` (or 0, nothing done)."""
        if unit == "fragment":
            return max(cursor - 1, 0)
        stops = self._stops[unit]
        k = int(np.searchsorted(stops, cursor, side="left"))
        return int(stops[k - 1]) if k > 0 else 0

    def next_stage(self, cursor: int) -> int:
        """The end of the segment the cursor is in (or of the next one, at a boundary)."""
        k = int(np.searchsorted(self.bounds, cursor, side="right"))
        return int(self.bounds[min(k, len(self.bounds) - 1)])

    def prev_stage(self, cursor: int) -> int:
        """The start of the segment the cursor is in (or of the previous one)."""
        k = int(np.searchsorted(self.bounds, cursor, side="left"))
        return int(self.bounds[max(k - 1, 0)])

    # Reading the cursor -------------------------------------------------------------------
    def event(self, cursor: int) -> Event | None:
        """The event just done at ``cursor`` (None at 0)."""
        if cursor <= 0:
            return None
        e = min(cursor, self.end) - 1
        k = int(np.searchsorted(self.bounds, e, side="right")) - 1
        return Event(SEGMENTS[k], e - int(self.bounds[k]))

    def done(self, cursor: int, segment: str) -> int:
        """How many events of ``segment`` are done at ``cursor``."""
        k = SEGMENTS.index(segment)
        lo, hi = int(self.bounds[k]), int(self.bounds[k + 1])
        return min(max(cursor - lo, 0), hi - lo)

    def position(self, segment: str, row: int) -> int:
        """The cursor just after ``row`` of ``segment``."""
        return int(self.bounds[SEGMENTS.index(segment)]) + row + 1
