"""Why each pair was kept or dropped: the reasons agree with the volumes and the tables.

Oracles: the AABB intervals are read back from the recorded volumes table and compared with
the stated axis and gap; OBB separations are checked by projecting the eight corners of both
boxes (built here from the poses and the bodies' local OBBs) onto the stated axis; the fate
counts of a step are recounted from the trace's own tables.
"""

from __future__ import annotations

import numpy as np
import pytest

from rtgp_lab.collision import MID_OUTCOMES, WorldSettings
from rtgp_lab.collision.fates import (
    FATE_APART,
    FATE_BROAD,
    FATE_CONTACT,
    FATE_OBBS,
    FATE_SPHERES,
    FATE_STATIC,
    FATES,
    contact_changes,
    step_pairs,
    volumes_at,
)
from rtgp_lab.collision.reasons import box_corners, obb_separation, projection_interval
from rtgp_lab.collision.worlds import WORLDS, make_world
from rtgp_lab.geometry import quat_from_axis_angle, quat_to_matrix
from rtgp_lab.geometry.intersect import obb_obb


@pytest.fixture(scope="module")
def chain():
    world = make_world("chain")
    for _ in range(30):
        world.step(WORLDS["chain"].dt)
    return world.trace


@pytest.fixture(scope="module")
def pile():
    world = make_world("pile", WorldSettings(broad_phase="grid"))
    for _ in range(40):
        world.step(WORLDS["pile"].dt)
    return world.trace


def test_chain_shows_every_fate_at_step_0(chain):
    """The built-in chain: every outcome of broad → mid → narrow → response at step 0."""
    p = step_pairs(chain, 0)
    assert p.listing == "all" and len(p) == 11 * 10 // 2
    assert set(np.unique(p.fate).tolist()) == set(FATES)
    names = [b.name for b in chain.bodies()]

    def fate(a: str, b: str) -> int:
        row = p.find(names.index(a), names.index(b))
        assert row is not None
        return int(p.fate[row])

    assert fate("ball-a", "ball-b") == FATE_SPHERES
    assert fate("plank-b", "plank-a") == FATE_OBBS
    assert fate("ground", "post") == FATE_STATIC
    assert fate("beam", "ball-c") == FATE_APART
    assert fate("crate", "ball") == FATE_CONTACT
    assert fate("ball", "rock") == FATE_BROAD


@pytest.mark.parametrize("world", ["chain", "pile"])
def test_broad_reasons_match_the_recorded_intervals(world, request):
    """A dropped pair's axis really separates the recorded AABB intervals by the stated gap,
    g = max(lo_b − hi_a, lo_a − hi_b) > 0, and no axis separates them by more; a pair the
    broad phase kept overlaps on all three axes (closed intervals)."""
    trace = request.getfixturevalue(world)
    for s in (0, trace.n_steps // 2, trace.n_steps - 1):
        p = step_pairs(trace, s)
        v = volumes_at(trace, s)
        lo, hi = v["aabb_lo"], v["aabb_hi"]
        for k in range(len(p)):
            a, b = p.body_a[k], p.body_b[k]
            if p.fate[k] == FATE_BROAD:
                axis, gap = int(p.broad_axis[k]), float(p.broad_gap[k])
                assert axis in (0, 1, 2) and gap > 0
                assert gap in (lo[b, axis] - hi[a, axis], lo[a, axis] - hi[b, axis])
                assert hi[a, axis] < lo[b, axis] or hi[b, axis] < lo[a, axis]
                others = np.maximum(lo[b] - hi[a], lo[a] - hi[b])
                assert others.max() == gap
                assert p.pair[k] == -1
            else:
                assert p.broad_axis[k] == -1 and p.pair[k] >= 0
                assert np.all(lo[a] <= hi[b]) and np.all(lo[b] <= hi[a])


@pytest.mark.parametrize("world", ["chain", "pile"])
def test_mid_reasons_match_the_volumes(world, request):
    """Spheres: a dropped pair has |c_a − c_b| > r_a + r_b from the recorded spheres. OBBs:
    the stated axis separates the boxes' corner projections by the stated gap, and
    obb_obb agrees the boxes are apart."""
    trace = request.getfixturevalue(world)
    bodies = trace.bodies()
    for s in range(trace.n_steps):
        p = step_pairs(trace, s)
        v = volumes_at(trace, s)
        for k in np.flatnonzero(p.fate == FATE_SPHERES):
            a, b = p.body_a[k], p.body_b[k]
            d = np.linalg.norm(v["sphere"][a] - v["sphere"][b])
            assert d == pytest.approx(p.centre_distance[k], abs=1e-12)
            assert d > v["radius"][a] + v["radius"][b]
        x, q = trace.poses(s)
        for k in np.flatnonzero(p.fate == FATE_OBBS):
            boxes = []
            for body in (p.body_a[k], p.body_b[k]):
                rot = quat_to_matrix(q[body])
                c, u, h = bodies[body].local_obb
                boxes.append((x[body] + rot @ c, rot @ u, h))
            assert not obb_obb(*boxes[0], *boxes[1])
            lo_a, hi_a = projection_interval(box_corners(*boxes[0]), p.obb_direction[k])
            lo_b, hi_b = projection_interval(box_corners(*boxes[1]), p.obb_direction[k])
            assert max(lo_b - hi_a, lo_a - hi_b) == pytest.approx(p.obb_gap[k], abs=1e-9)
            assert p.obb_gap[k] > 0


def test_obb_separation_agrees_with_obb_obb():
    """Random box pairs: separated (axis ≥ 0) exactly when obb_obb says apart; the axis's
    corner projections are apart by the gap."""
    rng = np.random.default_rng(11)
    k = 400

    def rotations():
        return np.array(
            [
                quat_to_matrix(quat_from_axis_angle(rng.normal(size=3), rng.uniform(0, 3)))
                for _ in range(k)
            ]
        )

    ca, cb = rng.uniform(-1, 1, (k, 3)), rng.uniform(-1, 1, (k, 3))
    aa, ab = rotations(), rotations()
    ha, hb = rng.uniform(0.05, 0.6, (k, 3)), rng.uniform(0.05, 0.6, (k, 3))
    axis, gap, direction = obb_separation(ca, aa, ha, cb, ab, hb)
    np.testing.assert_array_equal(axis < 0, obb_obb(ca, aa, ha, cb, ab, hb))
    assert 50 < (axis >= 0).sum() < k and (axis >= 6).any()  # edge axes occur too
    for n in np.flatnonzero(axis >= 0):
        lo_a, hi_a = projection_interval(box_corners(ca[n], aa[n], ha[n]), direction[n])
        lo_b, hi_b = projection_interval(box_corners(cb[n], ab[n], hb[n]), direction[n])
        assert max(lo_b - hi_a, lo_a - hi_b) == pytest.approx(gap[n], abs=1e-9)


@pytest.mark.parametrize("world", ["chain", "pile"])
def test_fate_counts_equal_the_tables(world, request):
    """Per step: broad-dropped = n(n−1)/2 − broad pairs; each mid fate = its outcome count in
    mid_phase; in contact = the distinct pairs of the contacts table; contact points add up."""
    trace = request.getfixturevalue(world)
    n = len(trace.bodies())
    steps = trace.table("steps")
    for s in range(trace.n_steps):
        p = step_pairs(trace, s)
        counts = np.bincount(p.fate, minlength=len(FATES))
        assert counts[FATE_BROAD] == n * (n - 1) // 2 - steps["broad_pairs"][s]
        mid = trace.step_table("mid_phase", s)["outcome"]
        for fate, outcome in ((FATE_SPHERES, 1), (FATE_OBBS, 2), (FATE_STATIC, 3)):
            assert counts[fate] == (mid == outcome).sum(), MID_OUTCOMES[outcome]
        contacts = trace.step_table("contacts", s)
        assert counts[FATE_CONTACT] == len(np.unique(contacts["pair"]))
        assert counts[FATE_APART] + counts[FATE_CONTACT] == steps["mid_kept"][s]
        assert p.contacts.sum() == steps["contacts"][s]
        np.testing.assert_allclose(
            p.impulse.sum(), trace.step_table("impulses", s)["impulse"].sum()
        )


def test_large_worlds_list_only_the_broad_pairs(pile):
    p = step_pairs(pile, 20, limit=10)
    assert p.listing == "broad"
    assert len(p) == pile.table("steps")["broad_pairs"][20]
    assert np.all(p.pair == np.arange(len(p))) and not (p.fate == FATE_BROAD).any()


def test_contact_changes_count_pairs_that_begin_and_end(chain):
    began, ended = contact_changes(chain)
    c = chain.table("contacts")
    touching = [
        {
            (int(a), int(b))
            for st, a, b in zip(c["step"], c["body_a"], c["body_b"], strict=True)
            if st == s
        }
        for s in range(chain.n_steps)
    ]
    assert began[0] == len(touching[0]) == 4 and ended[0] == 0
    for s in range(1, chain.n_steps):
        assert began[s] == len(touching[s] - touching[s - 1])
        assert ended[s] == len(touching[s - 1] - touching[s])
