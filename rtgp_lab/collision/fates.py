"""The fate of every body pair at one step of a recorded world: where the chain broad → mid
→ narrow → response kept or dropped it, and why (notes: "Collision Detection").

    pairs = step_pairs(trace, step)     # StepPairs, one row per pair
    pairs.fate                          # FATE_* codes; FATES[code] says what it means

The broad phase reports only the pairs whose AABBs overlap. To say why the others were
dropped, a world of at most ``ALL_PAIRS_LIMIT`` bodies lists all n(n − 1)/2 pairs, each
with its AABB gaps from the recorded ``volumes`` table (``reasons.aabb_gaps``); a larger
world lists only the broad-phase pairs (``StepPairs.listing`` says which).

Shapes (k listed pairs, in lexicographic (body_a, body_b) order, body_a < body_b):
    body_a, body_b, pair (k,) int64 (pair: the index in the step's broad-phase list, −1
        when the broad phase dropped it); fate (k,) int8;
    broad_gaps (k, 3), broad_axis (k,) int8 (−1: overlapping), broad_gap (k,) metres;
    mid_outcome (k,) int8 (``mid.MID_OUTCOMES``, −1: not reached); centre_distance,
        radius_sum (k,) (NaN: not reached); obb_axis (k,) int8 (``reasons.OBB_AXIS_NAMES``,
        −1: none), obb_gap (k,) metres, obb_direction (k, 3);
    contacts, kind (k,) (kind −1: no contact), depth (k,) the deepest point's;
        tri_tested, tri_hit (k,) triangle pairs of mesh pairs;
    impulse (k,) Σ j over the pair's points, vn_before (k,) the fastest approach,
        vn_after (k,) at that point, restitution (k,), correction (k,) metres;
    friction (k,) the pair's μ, tangent_impulse (k,) Σ |j_t| over its points, vt_before,
        vt_after (k,) the fastest slip before and after, sliding (k,) int64 points that
        slide (the others stick).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rtgp_lab.collision.mid import DROPPED_OBB, DROPPED_SPHERE, DROPPED_STATIC, KEPT
from rtgp_lab.collision.reasons import aabb_gaps, aabb_reason, obb_separation
from rtgp_lab.collision.record import WorldTrace
from rtgp_lab.geometry import quat_to_matrix

#: Worlds up to this many bodies list every pair with its broad-phase reason.
ALL_PAIRS_LIMIT = 64

FATE_BROAD, FATE_SPHERES, FATE_OBBS, FATE_STATIC, FATE_APART, FATE_CONTACT = range(6)
#: Fate code -> what became of the pair.
FATES: dict[int, str] = {
    FATE_BROAD: "dropped by the broad phase: the AABBs are apart",
    FATE_SPHERES: "dropped by the mid phase: the bounding spheres are apart",
    FATE_OBBS: "dropped by the mid phase: the OBBs are apart",
    FATE_STATIC: "dropped by the mid phase: both bodies are static",
    FATE_APART: "no contact: the narrow phase found a gap",
    FATE_CONTACT: "in contact: impulses push the bodies apart",
}
#: Fate code -> the phase that decided it.
FATE_PHASE: dict[int, str] = {
    FATE_BROAD: "broad",
    FATE_SPHERES: "mid",
    FATE_OBBS: "mid",
    FATE_STATIC: "mid",
    FATE_APART: "narrow",
    FATE_CONTACT: "response",
}
_FATE_OF_MID = {DROPPED_SPHERE: FATE_SPHERES, DROPPED_OBB: FATE_OBBS, DROPPED_STATIC: FATE_STATIC}


@dataclass(frozen=True)
class StepPairs:
    """Every listed pair of one step and what each phase made of it (module docstring)."""

    step: int
    n_bodies: int
    listing: str  # "all" (every pair) or "broad" (only the broad-phase pairs)
    body_a: np.ndarray
    body_b: np.ndarray
    pair: np.ndarray
    fate: np.ndarray
    broad_gaps: np.ndarray
    broad_axis: np.ndarray
    broad_gap: np.ndarray
    mid_outcome: np.ndarray
    centre_distance: np.ndarray
    radius_sum: np.ndarray
    obb_axis: np.ndarray
    obb_gap: np.ndarray
    obb_direction: np.ndarray
    contacts: np.ndarray
    kind: np.ndarray
    depth: np.ndarray
    tri_tested: np.ndarray
    tri_hit: np.ndarray
    impulse: np.ndarray
    vn_before: np.ndarray
    vn_after: np.ndarray
    restitution: np.ndarray
    correction: np.ndarray
    friction: np.ndarray
    tangent_impulse: np.ndarray
    vt_before: np.ndarray
    vt_after: np.ndarray
    sliding: np.ndarray

    def __len__(self) -> int:
        return len(self.body_a)

    def find(self, body_a: int, body_b: int) -> int | None:
        """The row of pair (body_a, body_b) (either order), None when it is not listed."""
        a, b = min(body_a, body_b), max(body_a, body_b)
        key = self.body_a * self.n_bodies + self.body_b
        k = int(np.searchsorted(key, a * self.n_bodies + b))
        return k if k < len(key) and key[k] == a * self.n_bodies + b else None


def volumes_at(trace: WorldTrace, step: int) -> dict[str, np.ndarray]:
    """The step's recorded volumes as arrays: aabb_lo, aabb_hi, sphere (n, 3), radius (n,)."""
    v = trace.step_table("volumes", step)
    return {
        "aabb_lo": np.stack([v[f"aabb_lo_{c}"] for c in "xyz"], axis=1),
        "aabb_hi": np.stack([v[f"aabb_hi_{c}"] for c in "xyz"], axis=1),
        "sphere": np.stack([v[f"sphere_{c}"] for c in "xyz"], axis=1),
        "radius": np.asarray(v["sphere_radius"]),
    }


def world_obbs(trace: WorldTrace, step: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(centre (n, 3), axes (n, 3, 3), half (n, 3)): every body's OBB at the step's poses,
    c_w = x + R c, axes = R U (``mid.world_volumes``)."""
    bodies = trace.bodies()
    x, q = trace.poses(step)
    rot = np.array([quat_to_matrix(qq) for qq in q]).reshape(-1, 3, 3)
    local_c = np.array([b.local_obb[0] for b in bodies]).reshape(-1, 3)
    local_u = np.array([b.local_obb[1] for b in bodies]).reshape(-1, 3, 3)
    half = np.array([b.local_obb[2] for b in bodies]).reshape(-1, 3)
    return x + np.einsum("nij,nj->ni", rot, local_c), rot @ local_u, half


def _per_pair(index: np.ndarray, k: int, values: np.ndarray, how: str, fill: float):
    """Reduce per-row ``values`` onto k pairs by ``index`` (rows with index −1 are ignored)."""
    out = np.full(k, fill, dtype=np.float64)
    ok = index >= 0
    if how == "sum":
        np.add.at(out, index[ok], values[ok])
    elif how == "max":
        np.maximum.at(out, index[ok], values[ok])
    return out


def step_pairs(trace: WorldTrace, step: int, limit: int = ALL_PAIRS_LIMIT) -> StepPairs:
    """The fate of every pair at ``step`` (every pair when n ≤ ``limit``, else the
    broad-phase pairs), joined from the trace's tables by ``pair`` (module docstring)."""
    n = len(trace.bodies())
    broad = trace.step_table("mid_phase", step)  # one row per broad-phase pair
    if n <= limit:
        a, b = np.triu_indices(n, k=1)
        a, b = a.astype(np.int64), b.astype(np.int64)
        listing = "all"
    else:
        a, b = broad["body_a"].astype(np.int64), broad["body_b"].astype(np.int64)
        listing = "broad"
    k = len(a)
    # Row of each listed pair in the broad-phase list (both lists are lexicographic).
    key, broad_key = a * n + b, broad["body_a"] * n + broad["body_b"]
    where = np.searchsorted(broad_key, key)
    where = np.minimum(where, max(len(broad_key) - 1, 0))
    found = (len(broad_key) > 0) & (broad_key[where] == key if len(broad_key) else False)
    pair = np.where(found, where, -1).astype(np.int64)
    # row_of[p]: the listed row of broad-phase pair p.
    row_of = np.full(len(broad_key), -1, np.int64)
    row_of[pair[pair >= 0]] = np.flatnonzero(pair >= 0)

    # Broad phase: the recorded AABBs' gaps.
    vol = volumes_at(trace, step)
    gaps = aabb_gaps(vol["aabb_lo"][a], vol["aabb_hi"][a], vol["aabb_lo"][b], vol["aabb_hi"][b])
    broad_axis, broad_gap = aabb_reason(gaps)

    # Mid phase: the recorded outcome and sphere numbers; the OBB axis recomputed.
    mid_outcome = np.full(k, -1, np.int8)
    centre_distance = np.full(k, np.nan)
    radius_sum = np.full(k, np.nan)
    listed = pair >= 0
    mid_outcome[listed] = broad["outcome"][pair[listed]]
    centre_distance[listed] = broad["centre_distance"][pair[listed]]
    radius_sum[listed] = broad["radius_sum"][pair[listed]]
    obb_axis = np.full(k, -1, np.int8)
    obb_gap = np.full(k, np.nan)
    obb_direction = np.full((k, 3), np.nan)
    by_obb = np.flatnonzero(mid_outcome == DROPPED_OBB)
    if len(by_obb):
        centre, axes, half = world_obbs(trace, step)
        ia, ib = a[by_obb], b[by_obb]
        axis, gap, direction = obb_separation(
            centre[ia], axes[ia], half[ia], centre[ib], axes[ib], half[ib]
        )
        obb_axis[by_obb], obb_gap[by_obb], obb_direction[by_obb] = axis, gap, direction

    # Narrow phase and response: contact points, triangle pairs, impulses, corrections.
    c = trace.step_table("contacts", step)
    c_row = row_of[c["pair"]] if len(row_of) else np.zeros(0, np.int64)
    contacts = _per_pair(c_row, k, np.ones(len(c_row)), "sum", 0.0).astype(np.int64)
    depth = _per_pair(c_row, k, c["depth"], "max", -np.inf)
    depth[contacts == 0] = np.nan
    kind = np.full(k, -1, np.int8)
    kind[c_row[c_row >= 0]] = c["kind"][c_row >= 0]
    tri = trace.step_table("triangle_pairs", step)
    t_row = row_of[tri["pair"]] if len(row_of) else np.zeros(0, np.int64)
    tri_tested = _per_pair(t_row, k, np.ones(len(t_row)), "sum", 0.0).astype(np.int64)
    tri_hit = _per_pair(t_row, k, tri["hit"].astype(np.float64), "sum", 0.0).astype(np.int64)
    imp = trace.step_table("impulses", step)
    impulse = _per_pair(c_row, k, imp["impulse"], "sum", 0.0)
    vn_before, vn_after, restitution = np.full(k, np.nan), np.full(k, np.nan), np.full(k, np.nan)
    # The fastest-approaching point of each pair stands for it (the smallest vn_before).
    order = np.lexsort((imp["vn_before"], c_row))[::-1]
    rows = c_row[order]
    keep = rows >= 0
    vn_before[rows[keep]] = imp["vn_before"][order][keep]
    vn_after[rows[keep]] = imp["vn_after"][order][keep]
    restitution[rows[keep]] = imp["restitution"][order][keep]
    # Friction: the cone's μ, Σ |j_t|, the fastest slip, the points that slide.
    tangent_impulse = _per_pair(c_row, k, imp["jt"], "sum", 0.0)
    sliding = _per_pair(c_row, k, imp["sliding"].astype(np.float64), "sum", 0.0).astype(np.int64)
    friction, vt_before, vt_after = np.full(k, np.nan), np.full(k, np.nan), np.full(k, np.nan)
    friction[c_row[c_row >= 0]] = imp["friction"][c_row >= 0]
    order = np.lexsort((imp["vt_before"], c_row))
    rows = c_row[order]
    keep = rows >= 0
    vt_before[rows[keep]] = imp["vt_before"][order][keep]
    vt_after[rows[keep]] = imp["vt_after"][order][keep]
    corr = trace.step_table("corrections", step)
    r_row = row_of[corr["pair"]] if len(row_of) else np.zeros(0, np.int64)
    correction = _per_pair(r_row, k, corr["distance"], "sum", 0.0)

    fate = np.full(k, FATE_BROAD, np.int8)
    for outcome, code in _FATE_OF_MID.items():
        fate[mid_outcome == outcome] = code
    fate[mid_outcome == KEPT] = FATE_APART
    fate[(mid_outcome == KEPT) & (contacts > 0)] = FATE_CONTACT
    return StepPairs(
        step, n, listing, a, b, pair, fate, gaps, broad_axis, broad_gap, mid_outcome,
        centre_distance, radius_sum, obb_axis, obb_gap, obb_direction, contacts, kind, depth,
        tri_tested, tri_hit, impulse, vn_before, vn_after, restitution, correction, friction,
        tangent_impulse, vt_before, vt_after, sliding,
    )  # fmt: skip


def contact_changes(trace: WorldTrace) -> tuple[np.ndarray, np.ndarray]:
    """(began (S,), ended (S,)) int64: per step, the body pairs that touch now but did not at
    the step before, and those that touched then but not now (step 0 compares with none)."""
    c = trace.table("contacts")
    n = max(len(trace.meta["bodies"]), 1)
    steps = trace.n_steps
    began, ended = np.zeros(steps, np.int64), np.zeros(steps, np.int64)
    key = np.unique(c["step"].astype(np.int64) * n * n + c["body_a"] * n + c["body_b"])
    step_of, pair_of = key // (n * n), key % (n * n)
    previous: set[int] = set()
    starts = np.searchsorted(step_of, np.arange(steps + 1))
    for s in range(steps):
        now = set(pair_of[starts[s] : starts[s + 1]].tolist())
        began[s], ended[s] = len(now - previous), len(previous - now)
        previous = now
    return began, ended


def new_contacts(trace: WorldTrace, window: int = 10) -> np.ndarray:
    """(S,) int64: per step, the body pairs touching now that touched in none of the
    ``window`` steps before (a landing or an impact, not a resting contact flickering on
    and off by round-off and the correction's slop)."""
    c = trace.table("contacts")
    n = max(len(trace.meta["bodies"]), 1)
    steps = trace.n_steps
    out = np.zeros(steps, np.int64)
    key = np.unique(c["step"].astype(np.int64) * n * n + c["body_a"] * n + c["body_b"])
    step_of, pair_of = key // (n * n), key % (n * n)
    last_seen: dict[int, int] = {}
    for s, p in zip(step_of.tolist(), pair_of.tolist(), strict=True):
        if s - last_seen.get(p, -window - 1) > window:
            out[s] += 1
        last_seen[p] = s
    return out
