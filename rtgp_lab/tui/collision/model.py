"""CollisionModel: all the state of the collision screen, without a screen.

    model = CollisionModel(trace)        # a recorded world (WorldTrace)
    model.step_by(1); model.next_event(1); model.cycle_filter()
    model.pairs                          # StepPairs of the current step (collision.fates)
    model.rows                           # (r,) rows of ``pairs`` the filter lists, in order
    model.current                        # the row of ``pairs`` under the cursor (or None)

State: the step cursor (0 .. n_steps − 1), the filter (FILTERS), the table cursor (row and
column) and the followed pair. The followed pair is the one the learner last put the cursor
on; stepping keeps the cursor on it wherever it is listed, and where the filter does not
list it the cursor rests on the nearest row without forgetting it.

Per-step series for the timeline (S steps): STRIP_METRICS name columns of the trace's
``steps`` table; ``events`` are the steps where some pair starts touching after at least
EVENT_WINDOW steps apart (``fates.new_contacts``: landings and impacts, not resting
contacts flickering on and off).
"""

from __future__ import annotations

import numpy as np

from rtgp_lab.collision.fates import (
    FATE_CONTACT,
    StepPairs,
    contact_changes,
    new_contacts,
    step_pairs,
)
from rtgp_lab.collision.mid import KEPT
from rtgp_lab.collision.record import WorldTrace

#: Filter key -> what it lists.
FILTERS: dict[str, str] = {
    "all": "all pairs",
    "broad": "broad-phase pairs",
    "narrow": "pairs that reached the narrow phase",
    "contact": "pairs in contact",
}
#: Timeline metric -> (steps column, what the bars count).
STRIP_METRICS: dict[str, tuple[str, str]] = {
    "contacts": ("contacts", "contact points"),
    "broad": ("broad_pairs", "broad-phase pairs"),
    "narrow": ("mid_kept", "pairs kept by the mid phase"),
    "n_p": ("n_p", "primitive tests n_p"),
}
#: A pair starting to touch is an event when it touched in none of this many steps before.
EVENT_WINDOW = 10
#: Steps whose StepPairs are kept (stepping back and forth over a few steps is free).
CACHE_STEPS = 16


class CollisionModel:
    """The collision screen's state (module docstring).

    Args:
        trace: the recorded world.
        title: what the title bar calls it (default: the trace's world name).
    """

    def __init__(self, trace: WorldTrace, title: str | None = None) -> None:
        if trace.n_steps == 0:
            raise ValueError("the collision trace has no steps to show")
        self.trace = trace
        self.title = title or str(trace.meta.get("name") or "world")
        self.names = [b.name or f"body {i}" for i, b in enumerate(trace.bodies())]
        self.n_steps = trace.n_steps
        self.step = 0
        self.filter = "all"
        self.metric = "contacts"
        self.row = 0
        self.column = 0
        self.followed: tuple[int, int] | None = None
        self.message = ""
        self.began, self.ended = contact_changes(trace)
        self.new = new_contacts(trace, EVENT_WINDOW)
        self.events = np.flatnonzero(self.new > 0).astype(np.int64)
        self._cache: dict[int, StepPairs] = {}
        self._rows: dict[tuple[int, str], np.ndarray] = {}
        self._land()

    # What the step shows ----------------------------------------------------------------
    def pairs_at(self, step: int) -> StepPairs:
        """The StepPairs of ``step`` (cached for the last CACHE_STEPS steps)."""
        pairs = self._cache.get(step)
        if pairs is None:
            if len(self._cache) >= CACHE_STEPS:
                self._cache.pop(next(iter(self._cache)))
            pairs = step_pairs(self.trace, step)
            self._cache[step] = pairs
        return pairs

    @property
    def pairs(self) -> StepPairs:
        return self.pairs_at(self.step)

    def filter_mask(self, pairs: StepPairs, name: str) -> np.ndarray:
        """(k,) bool: the pairs filter ``name`` lists."""
        if name == "all":
            return np.ones(len(pairs), bool)
        if name == "broad":
            return pairs.pair >= 0
        if name == "narrow":
            return pairs.mid_outcome == KEPT
        return pairs.fate == FATE_CONTACT

    @property
    def rows(self) -> np.ndarray:
        """(r,) the rows of ``pairs`` the current filter lists."""
        key = (self.step, self.filter)
        rows = self._rows.get(key)
        if rows is None:
            if len(self._rows) >= 4 * CACHE_STEPS:
                self._rows.pop(next(iter(self._rows)))
            rows = np.flatnonzero(self.filter_mask(self.pairs, self.filter))
            self._rows[key] = rows
        return rows

    def filter_counts(self) -> dict[str, int]:
        """How many pairs each filter lists at the current step."""
        return {name: int(self.filter_mask(self.pairs, name).sum()) for name in FILTERS}

    @property
    def current(self) -> int | None:
        """The row of ``pairs`` under the cursor (None when the filter lists nothing)."""
        rows = self.rows
        return int(rows[self.row]) if len(rows) else None

    @property
    def time(self) -> float:
        """Simulated time at the start of the current step (s)."""
        return float(self.trace.table("steps")["time"][self.step])

    def series(self) -> np.ndarray:
        """(S,) the timeline metric per step."""
        return np.asarray(self.trace.table("steps")[STRIP_METRICS[self.metric][0]])

    def pair_name(self, row: int) -> str:
        p = self.pairs
        return f"{self.names[p.body_a[row]]} · {self.names[p.body_b[row]]}"

    # Moving in time -----------------------------------------------------------------------
    def step_to(self, step: int) -> None:
        """Show ``step`` (clamped to the trace), keeping the cursor on the followed pair."""
        self.step = min(max(int(step), 0), self.n_steps - 1)
        self._land()

    def step_by(self, delta: int) -> None:
        """Forward (delta > 0) or back; at either end say so and stay."""
        target = self.step + delta
        if not 0 <= target < self.n_steps:
            self.message = "at the last step" if delta > 0 else "at the first step"
            return
        self.message = ""
        self.step_to(target)

    def goto(self, end: bool) -> None:
        self.message = ""
        self.step_to(self.n_steps - 1 if end else 0)

    def next_event(self, direction: int) -> None:
        """The next (direction > 0) or previous event step (module docstring)."""
        ev = self.events
        if direction > 0:
            later = ev[ev > self.step]
            target = int(later[0]) if len(later) else None
        else:
            earlier = ev[ev < self.step]
            target = int(earlier[-1]) if len(earlier) else None
        if target is None:
            self.message = f"no {'later' if direction > 0 else 'earlier'} contact event"
            return
        self.step_to(target)
        self.message = self.event_text(target)

    def event_text(self, step: int) -> str:
        """``2 pairs start touching (1 new), 1 pair stops`` for a step; new: after
        EVENT_WINDOW or more steps apart."""
        began, ended, new = (int(x[step]) for x in (self.began, self.ended, self.new))
        parts = []
        if began:
            verb = "starts" if began == 1 else "start"
            parts.append(f"{began} pair{'s' * (began > 1)} {verb} touching ({new} new)")
        if ended:
            parts.append(f"{ended} pair{'s' * (ended > 1)} {'stops' if ended == 1 else 'stop'}")
        return ", ".join(parts) or "no contact begins or ends"

    # Moving in the table -------------------------------------------------------------------
    def move_row(self, delta: int = 0, to: int | None = None) -> None:
        """Move the table cursor; the pair under it becomes the followed pair."""
        n = len(self.rows)
        if n == 0:
            return
        self.row = min(max(self.row + delta if to is None else to, 0), n - 1)
        self.message = ""
        row = self.current
        if row is not None:
            p = self.pairs
            self.followed = (int(p.body_a[row]), int(p.body_b[row]))

    def move_column(self, delta: int, n_columns: int) -> None:
        self.column = min(max(self.column + delta, 0), n_columns - 1)

    def cycle_filter(self) -> None:
        names = list(FILTERS)
        self.set_filter(names[(names.index(self.filter) + 1) % len(names)])

    def set_filter(self, name: str) -> None:
        if name not in FILTERS:
            raise KeyError(f"no filter {name!r}; filters are {', '.join(FILTERS)}")
        self.filter = name
        self.message = ""
        self._land()

    def cycle_metric(self) -> None:
        names = list(STRIP_METRICS)
        self.metric = names[(names.index(self.metric) + 1) % len(names)]
        self.message = f"timeline bars: {STRIP_METRICS[self.metric][1]} per step"

    def _land(self) -> None:
        """Put the cursor on the followed pair if listed, else keep it in range."""
        rows = self.rows
        if self.followed is not None and len(rows):
            row = self.pairs.find(*self.followed)
            if row is not None:
                at = int(np.searchsorted(rows, row))
                if at < len(rows) and rows[at] == row:
                    self.row = at
                    return
                self.row = min(at, len(rows) - 1)
                a, b = self.followed
                self.message = (
                    f"{self.names[a]} · {self.names[b]} is not among the {FILTERS[self.filter]}"
                    " here: the cursor is on the next row"
                )
                return
        self.row = min(self.row, max(len(rows) - 1, 0))
