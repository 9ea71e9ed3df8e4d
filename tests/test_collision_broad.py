"""Broad phase: every method returns exactly the brute-force pairs; SAP stays sorted.

The oracle of brute force is an independent numpy broadcast of the closed-interval test
(lo_i ≤ hi_j ∧ lo_j ≤ hi_i on every axis, over all i < j); sweep-and-prune and the grid are
checked against brute force on uniform, clustered and exactly touching boxes.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import example, given, note
from hypothesis import strategies as st

from rtgp_lab.collision import SweepAndPrune, broad_phase, brute_force, hashed_grid
from rtgp_lab.collision.broad import BroadPhaseMethod
from rtgp_lab.collision.sap import largest_variance_axis

METHODS: tuple[BroadPhaseMethod, ...] = ("brute", "sap", "grid")


def oracle_pairs(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """All i < j with closed overlap on every axis, by broadcasting (k, 2) lexicographic."""
    overlap = np.all((lo[:, None, :] <= hi[None, :, :]) & (lo[None, :, :] <= hi[:, None, :]), -1)
    i, j = np.nonzero(np.triu(overlap, k=1))
    return np.stack([i, j], axis=1).astype(np.int64)


# Box strategies. Coordinates are small integers or dyadic fractions so that equal values
# (exact touching) are common, or floats in a 10 m world: a few dozen boxes, so every
# example runs brute force in microseconds.
def _boxes_from(
    centres: st.SearchStrategy[float], halves: st.SearchStrategy[float], max_n: int = 40
) -> st.SearchStrategy[tuple[np.ndarray, np.ndarray]]:
    def build(rows: list[tuple[float, ...]]) -> tuple[np.ndarray, np.ndarray]:
        a = np.array(rows, dtype=np.float64).reshape(-1, 6)
        c, h = a[:, :3], a[:, 3:]
        return c - h, c + h

    row = st.tuples(centres, centres, centres, halves, halves, halves)
    return st.lists(row, min_size=0, max_size=max_n).map(build)


# Uniform: centres anywhere in a 10 m cube, half edges up to 1.5 m (a few overlaps each).
uniform_boxes = _boxes_from(st.floats(0.0, 10.0), st.floats(0.0, 1.5))
# Clustered: every centre within 0.5 m of the origin, so almost every pair overlaps.
clustered_boxes = _boxes_from(st.floats(-0.5, 0.5), st.floats(0.0, 1.0))
# Touching: integer corners 0..4 and integer half edges: faces, edges and corners of many
# boxes coincide exactly, and zero-size boxes (points) occur.
touching_boxes = _boxes_from(
    st.integers(0, 4).map(float), st.integers(0, 1).map(lambda k: 0.5 * k), max_n=30
)


def _check_all_methods(lo: np.ndarray, hi: np.ndarray) -> None:
    expected = oracle_pairs(lo, hi)
    note(f"{len(lo)} boxes, {len(expected)} overlapping pairs")
    for method in METHODS:
        result = broad_phase(lo, hi, method)
        assert result.pairs.dtype == np.int64 and result.pairs.shape[1:] == (2,)
        np.testing.assert_array_equal(result.pairs, expected, err_msg=method)
    for cell in (0.3, 1.0, 7.0):  # the grid's answer does not depend on the cell size
        np.testing.assert_array_equal(hashed_grid(lo, hi, cell).pairs, expected)
    for axis in (0, 1, 2, None):
        np.testing.assert_array_equal(SweepAndPrune(axis).update(lo, hi).pairs, expected)


@given(uniform_boxes)
def test_methods_equal_brute_force_uniform(boxes: tuple[np.ndarray, np.ndarray]) -> None:
    """pairs_method(lo, hi) = {i < j : boxes i and j overlap} for uniform boxes."""
    _check_all_methods(*boxes)


@given(clustered_boxes)
def test_methods_equal_brute_force_clustered(boxes: tuple[np.ndarray, np.ndarray]) -> None:
    """The same equation when nearly every pair overlaps."""
    _check_all_methods(*boxes)


@given(touching_boxes)
@example((np.array([[0.0, 0, 0], [1, 0, 0]]), np.array([[1.0, 1, 1], [2, 1, 1]])))
def test_methods_equal_brute_force_touching(boxes: tuple[np.ndarray, np.ndarray]) -> None:
    """The same equation with exactly touching faces, edges, corners (closed intervals)."""
    _check_all_methods(*boxes)


def test_fixed_touching_cases() -> None:
    """Face, edge and corner contact all count; a gap of one ulp does not."""
    unit = np.array([1.0, 1.0, 1.0])
    lo = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [1, 1, 1], [np.nextafter(2.0, 3), 0, 0]])
    hi = lo + unit
    expected = [[0, 1], [0, 2], [0, 3], [1, 2], [1, 3], [2, 3]]
    for method in METHODS:
        assert broad_phase(lo, hi, method).pairs.tolist() == expected, method


def test_brute_force_counts_every_pair() -> None:
    """tests = n(n − 1)/2 (the notes' count for n moving objects)."""
    rng = np.random.default_rng(1)
    lo = rng.uniform(0, 10, (57, 3))
    assert brute_force(lo, lo + 1).tests == 57 * 56 // 2


def test_sap_sweep_tests_are_the_sweep_axis_overlaps() -> None:
    """SAP's box tests k₁ = pairs overlapping on the sweep axis (its O(n + k₁) term)."""
    rng = np.random.default_rng(2)
    lo = rng.uniform(0, 20, (200, 3))
    hi = lo + rng.uniform(0, 1, (200, 3))
    for axis in range(3):
        overlap_1d = (lo[:, None, axis] <= hi[None, :, axis]) & (
            lo[None, :, axis] <= hi[:, None, axis]
        )
        k1 = int(np.triu(overlap_1d, k=1).sum())
        assert SweepAndPrune(axis).update(lo, hi).tests == k1


@st.composite
def moving_boxes(draw: st.DrawFn) -> tuple[np.ndarray, np.ndarray, list[np.ndarray]]:
    """A set of boxes and 1–5 frames of motion, from small jitters to teleports."""
    n = draw(st.integers(0, 30))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    centres = rng.uniform(0, 10, (n, 3))
    half = rng.uniform(0, 1.5, (n, 3))
    frames = []
    for _ in range(draw(st.integers(1, 5))):
        scale = draw(st.sampled_from([0.0, 0.01, 0.3, 10.0]))
        centres = centres + rng.normal(0, scale, (n, 3))
        frames.append(centres.copy())
    return centres, half, frames


@given(moving_boxes())
def test_sap_incremental_equals_fresh_sort(
    motion: tuple[np.ndarray, np.ndarray, list[np.ndarray]],
) -> None:
    """After any motions, the insertion-sorted lists = a fresh sort by (value, code), and
    the pairs = brute force."""
    _, half, frames = motion
    sap = SweepAndPrune(axis=None)
    sap.update(frames[0] - half, frames[0] + half)
    for centres in frames[1:]:
        lo, hi = centres - half, centres + half
        result = sap.update(lo, hi)
        fresh = SweepAndPrune(axis=None)
        fresh.update(lo, hi)
        for a in range(3):
            np.testing.assert_array_equal(sap.codes[a], fresh.codes[a])
            np.testing.assert_array_equal(sap.values[a], fresh.values[a])
            assert np.all(np.diff(sap.values[a]) >= 0)
        np.testing.assert_array_equal(result.pairs, oracle_pairs(lo, hi))


def test_sap_swaps_coherent_versus_teleport() -> None:
    """Slow motion costs few swaps; a teleport about as many as a random permutation has
    inversions, m(m − 1)/4 for the m = 2n endpoints of the sweep axis."""
    rng = np.random.default_rng(3)
    n = 400
    centres = rng.uniform(0, 40, (n, 3))
    half = np.full((n, 3), 0.4)
    sap = SweepAndPrune(axis=0)
    sap.update(centres - half, centres + half)
    slow = sap.update(centres + 0.01 - half, centres + 0.01 + half).swaps  # all move together
    jitter = centres + rng.normal(0, 0.01, (n, 3))
    coherent = sap.update(jitter - half, jitter + half).swaps
    jumped = rng.uniform(0, 40, (n, 3))
    teleport = sap.update(jumped - half, jumped + half).swaps
    assert slow == 0
    assert coherent < 2 * n
    random_inversions = (2 * n) * (2 * n - 1) / 4
    assert 0.8 * random_inversions < teleport < 1.2 * random_inversions


def test_sap_keeps_only_the_lists_it_sweeps() -> None:
    lo = np.random.default_rng(4).uniform(0, 5, (20, 3))
    fixed, auto = SweepAndPrune(axis=2), SweepAndPrune(axis=None)
    fixed.update(lo, lo + 1)
    auto.update(lo, lo + 1)
    assert sorted(fixed.codes) == [2] and sorted(auto.codes) == [0, 1, 2]


def test_sap_state_resets_when_the_count_changes() -> None:
    sap = SweepAndPrune(0)
    lo = np.zeros((3, 3))
    assert sap.update(lo, lo + 1).pairs.tolist() == [[0, 1], [0, 2], [1, 2]]
    assert sap.update(lo[:2], lo[:2] + 1).pairs.tolist() == [[0, 1]]
    assert sap.n == 2


def test_largest_variance_axis() -> None:
    lo = np.array([[0.0, 0, 0], [0.1, 5, 0.2], [0.2, 10, 0.1]])
    assert largest_variance_axis(lo, lo + 1) == 1


def test_grid_default_cell_size_is_the_largest_edge() -> None:
    lo = np.array([[0.0, 0, 0], [5, 5, 5]])
    hi = lo + np.array([[1.0, 2.0, 0.5], [0.2, 0.2, 3.0]])
    assert hashed_grid(lo, hi).cell_size == 3.0


@pytest.mark.parametrize(
    ("lo", "hi", "message"),
    [
        (np.zeros((2, 2)), np.ones((2, 2)), "shape"),
        (np.zeros((2, 3)), np.ones((3, 3)), "shape"),
        (np.ones((1, 3)), np.zeros((1, 3)), "lo > hi"),
        (np.full((1, 3), np.nan), np.ones((1, 3)), "finite"),
    ],
)
def test_bad_boxes_are_rejected(lo: np.ndarray, hi: np.ndarray, message: str) -> None:
    for method in METHODS:
        with pytest.raises(ValueError, match=message):
            broad_phase(lo, hi, method)


def test_bad_method_and_cell_size() -> None:
    lo = np.zeros((2, 3))
    with pytest.raises(ValueError, match="method"):
        broad_phase(lo, lo + 1, "octree")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="cell_size"):
        hashed_grid(lo, lo + 1, 0.0)
    with pytest.raises(ValueError, match="axis"):
        SweepAndPrune(3)
