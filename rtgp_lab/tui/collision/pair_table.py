"""The pair table: one line per listed pair, one column per phase (model → RowTable cells).

    fixed:   pair (its index in the broad-phase list, — when the broad phase dropped it),
             a, b (the bodies' names)
    broad    kept, or the axis and gap that separate the AABBs: "x gap 0.312 m"
    mid      kept, "d 0.707 > r 0.600" (bounding spheres apart), "OBB a2 gap 0.150"
             (a separating axis), "both static"; empty when the broad phase dropped it
    narrow   "4 pts 20.0 mm" (the deepest point's depth; + "tri 6/49": triangle pairs hit /
             tested for meshes), "no contact: gap" (meshes: "no contact, tri 0/14")
    response "j 0.163 −0.08→+0.00" (Σ j of the pair's points; v_n of its fastest-approaching
             point before and after the impulses), then friction "jt 0.041 slide" (Σ |j_t|
             of its points; all slide, all stick, or "1/4 slide": how many slide)

Cells are formatted only for the rows on screen. ● marks pairs in contact, ▶ the followed
pair.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from rtgp_lab.collision.fates import (
    FATE_APART,
    FATE_BROAD,
    FATE_CONTACT,
    FATE_OBBS,
    FATE_SPHERES,
    FATE_STATIC,
    StepPairs,
)
from rtgp_lab.collision.reasons import AXES, OBB_AXIS_NAMES
from rtgp_lab.tui.collision.model import CollisionModel


@dataclass(frozen=True)
class PairColumn:
    """A column of the pair table (RowTable's ColumnLike)."""

    key: str
    header: str
    width: int
    group: str = ""
    help: str = ""


FIXED: tuple[PairColumn, ...] = (
    PairColumn("pair", "pair", 4, help="index in the step's broad-phase list (— : not in it)"),
    PairColumn("a", "a", 10, help="body_a, the lower body index"),
    PairColumn("b", "b", 10, help="body_b"),
)
COLUMNS: tuple[PairColumn, ...] = (
    PairColumn(
        "broad",
        "AABBs",
        13,
        "broad",
        "AABB intervals per axis: kept if they overlap on x, y and z; else the axis "
        "and gap g = max(lo_b − hi_a, lo_a − hi_b) that separate them",
    ),
    PairColumn(
        "mid",
        "spheres, OBBs",
        18,
        "mid",
        "bounding spheres |c_a − c_b| ≤ r_a + r_b, then OBBs by 15 separating axes",
    ),
    PairColumn(
        "narrow",
        "exact test",
        22,
        "narrow",
        "contact points and the deepest depth; meshes: triangle pairs hit/tested",
    ),
    PairColumn(
        "response",
        "impulse",
        20,
        "response",
        "Σ j (N s) over the pair's points; v_n before → after of its fastest point",
    ),
    PairColumn(
        "friction",
        "friction",
        18,
        "response",
        "Σ |j_t| (N s) over the pair's points, |j_t| ≤ μ j; slide: at the cone's edge, "
        "stick: inside it (v_t → 0)",
    ),
)


def _fmt(value: float, digits: int = 3) -> str:
    return f"{value:.{digits}f}"


def _fit(text: str, width: int) -> str:
    """``text``, or its start and an ellipsis when it is wider than the column."""
    return text if len(text) <= width else text[: width - 1] + "…"


def broad_cell(p: StepPairs, k: int) -> str:
    if p.fate[k] != FATE_BROAD:
        return "kept"
    return f"{AXES[p.broad_axis[k]]} gap {_fmt(p.broad_gap[k])} m"


def mid_cell(p: StepPairs, k: int) -> str:
    fate = p.fate[k]
    if fate == FATE_BROAD:
        return ""
    if fate == FATE_SPHERES:
        return f"d {_fmt(p.centre_distance[k])} > r {_fmt(p.radius_sum[k])}"
    if fate == FATE_OBBS:
        return f"OBB {OBB_AXIS_NAMES[p.obb_axis[k]]} gap {p.obb_gap[k]:.2f}"
    if fate == FATE_STATIC:
        return "both static"
    return "kept"


def narrow_cell(p: StepPairs, k: int) -> str:
    fate = p.fate[k]
    tri = f" tri {p.tri_hit[k]}/{p.tri_tested[k]}" if p.tri_tested[k] else ""
    if fate == FATE_APART:
        return "no contact," + tri if tri else "no contact: gap"
    if fate != FATE_CONTACT:
        return ""
    return f"{p.contacts[k]} pt{'s' * int(p.contacts[k] > 1)} {p.depth[k] * 1e3:.1f} mm" + tri


def response_cell(p: StepPairs, k: int) -> str:
    if p.fate[k] != FATE_CONTACT:
        return ""
    before, after = (round(float(v), 2) + 0.0 for v in (p.vn_before[k], p.vn_after[k]))
    return f"j {p.impulse[k]:.3f} {before:+.2f}→{after:+.2f}"


def friction_cell(p: StepPairs, k: int) -> str:
    if p.fate[k] != FATE_CONTACT:
        return ""
    n, sliding = int(p.contacts[k]), int(p.sliding[k])
    state = "slide" if sliding == n else "stick" if sliding == 0 else f"{sliding}/{n} slide"
    return f"jt {p.tangent_impulse[k]:.3f} {state}"


CELLS: dict[str, Callable[[StepPairs, int], str]] = {
    "broad": broad_cell,
    "mid": mid_cell,
    "narrow": narrow_cell,
    "response": response_cell,
    "friction": friction_cell,
}


class PairSource:
    """Adapts the model for RowTable (its RowSource protocol)."""

    def __init__(self, model: CollisionModel) -> None:
        self.model = model

    @property
    def fixed(self) -> Sequence[PairColumn]:
        return FIXED

    @property
    def columns(self) -> Sequence[PairColumn]:
        return COLUMNS

    @property
    def n_rows(self) -> int:
        return len(self.model.rows)

    @property
    def cursor(self) -> int:
        return self.model.row

    @property
    def column(self) -> int:
        """The column cursor, over the phase columns only (the model counts from 0)."""
        return len(FIXED) + self.model.column

    def cells(self, column: object, rows: np.ndarray) -> list[str]:
        assert isinstance(column, PairColumn)
        m = self.model
        p = m.pairs
        ks = m.rows[rows]
        if column.key == "pair":
            return [str(p.pair[k]) if p.pair[k] >= 0 else "—" for k in ks]
        if column.key in ("a", "b"):
            bodies = p.body_a if column.key == "a" else p.body_b
            return [m.names[bodies[k]] for k in ks]
        cell = CELLS[column.key]
        return [_fit(cell(p, int(k)), column.width) for k in ks]

    def marks(self, rows: np.ndarray) -> tuple[np.ndarray, int | None, int | None]:
        """(in contact, the followed pair's row, None: no row is dimmed)."""
        m = self.model
        p = m.pairs
        in_contact = p.fate[m.rows[rows]] == FATE_CONTACT
        followed = None
        if m.followed is not None:
            k = p.find(*m.followed)
            if k is not None:
                at = int(np.searchsorted(m.rows, k))
                followed = at if at < len(m.rows) and m.rows[at] == k else None
        return in_contact, followed, None

    def title(self) -> str:
        """``pairs · step 12 · all pairs 595 (n = 35 ≤ 64) · row 3/595``."""
        m = self.model
        p = m.pairs
        n = len(m.names)
        listing = (
            f"n = {n}: all n(n − 1)/2 = {len(p)}"
            if p.listing == "all"
            else f"n = {n} > 64: only the broad phase's {len(p)}"
        )
        rows = len(m.rows)
        where = f"row {m.row + 1}/{rows}" if rows else "none listed"
        return f"pairs · {m.filter}: {rows} of {listing} · {where}"

    def column_help(self) -> str:
        c = COLUMNS[min(self.model.column, len(COLUMNS) - 1)]
        return f"{c.group} · {c.help}"
