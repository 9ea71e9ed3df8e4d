"""Portal culling through cells and portals (notes: "Culling", portal culling; Luebke and
Georges 1995, screen-space rectangles).

A scene's cells are world boxes (rooms, walls included) and its portals the openings
between them (``Scene.cells``, ``Scene.portals``). The walk starts in the eye's cell (the
first whose box holds the eye) with the whole screen, R = [−1, 1]² in normalized device
coordinates, and crosses every portal of a reached cell into its neighbour, narrowing:

    R(neighbour) ⊇ R(cell) ∩ rect(portal)

rect(P) being the bounding rectangle of P's corners projected to NDC, widened by MARGIN (the
whole screen when a corner lies within EYE_W of the eye's plane or behind it while another
is in front; nothing when all are behind). A cell reached along several paths keeps the
bounding rectangle of its arrivals (conservative), and a cell whose rectangle grew is
walked on again; rectangles only grow, among finitely many bounds, so the walk ends. Each
arrival that changes a rectangle is a row of the trace's ``portals`` table.

A draw the frustum kept is culled by the portals when no reached cell its world box meets
has a rectangle meeting rect(box) (its eight corners); a draw in no cell is never culled.
This is conservative when the cells are closed but for their portals (the scene's walls,
floors and ceilings): a visible point is seen along a ray from the eye that enters every
next cell through a portal, so its pixel lies in every rectangle along the way and in its
draw's own rectangle.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rtgp_lab.scene.model import Cell, Portal

#: NDC widening of every rectangle: the vertex stage projects in float32.
MARGIN = 1e-5
#: Clip w below which a corner counts as at the eye's plane (the rectangle is the screen).
EYE_W = 1e-9
_SCREEN = np.array([-1.0, 1.0, -1.0, 1.0])
_EMPTY = np.array([np.inf, -np.inf, np.inf, -np.inf])
_COLUMNS = ("cell", "from_cell", "portal", "depth", "x0", "x1", "y0", "y1")


def ndc_rects(points: np.ndarray, clip_from_world: np.ndarray) -> np.ndarray:
    """(k, 4) x0, x1, y0, y1: the NDC bounding rectangles of k sets of world points
    (k, m, 3), widened by MARGIN and cut to the screen (module docstring for corners at or
    behind the eye)."""
    p = np.asarray(points, dtype=np.float64)
    clip = p @ clip_from_world[:3, :3].T + clip_from_world[:3, 3]
    w = p @ clip_from_world[3, :3] + clip_from_world[3, 3]
    with np.errstate(divide="ignore", invalid="ignore"):
        xy = clip[..., :2] / w[..., None]
    lo, hi = xy.min(axis=1) - MARGIN, xy.max(axis=1) + MARGIN  # (k, 2): x, y
    lo, hi = np.maximum(lo, -1.0), np.minimum(hi, 1.0)
    r = np.c_[lo[:, 0], hi[:, 0], lo[:, 1], hi[:, 1]]
    r[np.any(w <= EYE_W, axis=1)] = _SCREEN
    r[np.all(w <= 0, axis=1)] = _EMPTY
    return r


def intersect(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.array([max(a[0], b[0]), min(a[1], b[1]), max(a[2], b[2]), min(a[3], b[3])])


def is_empty(r: np.ndarray) -> bool:
    return bool(r[0] > r[1] or r[2] > r[3])


@dataclass(frozen=True)
class PortalWalk:
    """The walk from the eye's cell.

    Attributes:
        eye_cell: the cell holding the eye, −1 for none (nothing is culled).
        rect: (C, 4) each cell's rectangle x0, x1, y0, y1 (NDC); empty (x0 > x1) when not
            reached.
        rows: the ``portals`` table: per arrival that changed a rectangle, its step, cell,
            the cell and portal it came through (−1 for the eye's cell), its depth (portals
            crossed) and the new rectangle.
    """

    eye_cell: int
    rect: np.ndarray
    rows: dict[str, np.ndarray]


def eye_cell(cells: tuple[Cell, ...], eye: np.ndarray) -> int:
    """The first cell whose box holds ``eye``, −1 for none."""
    for c, cell in enumerate(cells):
        if np.all(cell.lo <= eye) and np.all(eye <= cell.hi):
            return c
    return -1


def walk_portals(
    cells: tuple[Cell, ...], portals: tuple[Portal, ...], clip_from_world: np.ndarray,
    eye: np.ndarray,
) -> PortalWalk:  # fmt: skip
    """Walk the cells from the eye's through the portals (module docstring)."""
    n = len(cells)
    rect = np.tile(_EMPTY, (n, 1))
    rows: dict[str, list[float]] = {k: [] for k in _COLUMNS}
    start = eye_cell(cells, eye)
    if start < 0:
        return PortalWalk(-1, rect, _table(rows))
    portal_rect = [ndc_rects(p.corners[None], clip_from_world)[0] for p in portals]
    depth = np.full(n, -1, dtype=np.int64)

    def arrive(cell: int, r: np.ndarray, came_from: int, portal: int, d: int) -> bool:
        old = rect[cell]
        new = r if is_empty(old) else np.array([min(old[0], r[0]), max(old[1], r[1]),
                                                min(old[2], r[2]), max(old[3], r[3])])  # fmt: skip
        if np.array_equal(new, old):
            return False
        rect[cell] = new
        if depth[cell] < 0:
            depth[cell] = d
        for key, value in zip(_COLUMNS, (cell, came_from, portal, d, *new), strict=True):
            rows[key].append(float(value))
        return True

    arrive(start, _SCREEN.copy(), -1, -1, 0)
    queue = [start]
    while queue:
        cell = queue.pop(0)
        for k, p in enumerate(portals):
            if cell not in p.cells:
                continue
            other = p.cells[1] if p.cells[0] == cell else p.cells[0]
            r = intersect(rect[cell], portal_rect[k])
            if not is_empty(r) and arrive(other, r, cell, k, int(depth[cell]) + 1):
                queue.append(other)
    return PortalWalk(start, rect, _table(rows))


def _table(rows: dict[str, list[float]]) -> dict[str, np.ndarray]:
    out = {"step": np.arange(len(rows["cell"]), dtype=np.int32)}
    for key in ("cell", "from_cell", "portal", "depth"):
        out[key] = np.array(rows[key], dtype=np.int32)
    for key in ("x0", "x1", "y0", "y1"):
        out[key] = np.array(rows[key], dtype=np.float64)
    return out


def portal_culled(
    lo: np.ndarray, hi: np.ndarray, candidates: np.ndarray, cells: tuple[Cell, ...],
    walk: PortalWalk, clip_from_world: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """(culled (D,), cell (D,)): per draw whether the portals cull it, and the cell that
    decided: the reached cell whose rectangle admitted it, or for a culled draw the first
    cell its box meets (−1: in no cell, or not a candidate)."""
    d = len(lo)
    culled = np.zeros(d, dtype=bool)
    which = np.full(d, -1, dtype=np.int64)
    idx = np.flatnonzero(candidates)
    if walk.eye_cell < 0 or not len(idx) or not cells:
        return culled, which
    clo = np.array([c.lo for c in cells])
    chi = np.array([c.hi for c in cells])
    blo, bhi = lo[idx], hi[idx]
    meets = np.all(blo[:, None] <= chi[None], axis=2) & np.all(clo[None] <= bhi[:, None], axis=2)
    bits = (np.arange(8)[:, None] >> np.arange(3)) & 1  # the eight corners of each box
    corners = np.where(bits[None] == 1, bhi[:, None], blo[:, None])
    box = ndc_rects(corners, clip_from_world)
    r = walk.rect
    admitted = meets & (
        np.maximum(box[:, None, 0], r[None, :, 0]) <= np.minimum(box[:, None, 1], r[None, :, 1])
    )
    admitted &= np.maximum(box[:, None, 2], r[None, :, 2]) <= np.minimum(box[:, None, 3],
                                                                         r[None, :, 3])  # fmt: skip
    culled[idx] = meets.any(axis=1) & ~admitted.any(axis=1)
    which[idx] = np.where(admitted.any(axis=1), admitted.argmax(axis=1),
                          np.where(meets.any(axis=1), meets.argmax(axis=1), -1))  # fmt: skip
    return culled, which
