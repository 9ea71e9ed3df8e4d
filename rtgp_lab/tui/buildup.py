"""The framebuffer as built up to a fragment: reconstructed from the merge table.

After k merged fragments, pixel p holds the colour *after* the last fragment at p with
frag_id < k (the clear colour if there is none). Moving k forward over the fragments
[k0, k1) sets each touched pixel to the "after" values of its *last* fragment in the range;
moving back sets it to the "before" values of its *first* fragment in the range (the merge
table records both). With each fragment's previous and next fragment at the same pixel
precomputed, either direction costs O(k1 − k0) and stepping back is as fast as forward.

State, flat over image pixels p = row·W + x (row 0 at the top):
    color (H·W, 4) uint8, depth (H·W,) float64 window depth, frag and prim (H·W,) int64 the
    last fragment written and its triangle (−1 none), overdraw (H·W,) int32 colour writes,
    fails (H·W,) int32 depth-test failures.
"""

from __future__ import annotations

import numpy as np

from rtgp_lab.tui.data import FrameData


def _last_written(order: np.ndarray, pix_sorted: np.ndarray, mask_sorted: np.ndarray) -> np.ndarray:
    """For fragments in ``order`` (sorted by pixel, then id): index (into the sorted order) of
    the last fragment at the same pixel, up to and including this one, with ``mask``; −1 none.
    """
    n = len(order)
    pos = np.where(mask_sorted, np.arange(n), -1)
    last = np.maximum.accumulate(pos) if n else pos
    group_start = np.zeros(n, dtype=np.int64)
    if n:
        starts = np.flatnonzero(np.concatenate([[True], pix_sorted[1:] != pix_sorted[:-1]]))
        group_start = np.repeat(starts, np.diff(np.append(starts, n)))
    return np.where(last >= group_start, last, -1)


class FrameBuildup:
    """The framebuffer after the first ``k`` fragments, for any k, moved incrementally."""

    def __init__(self, data: FrameData):
        m, f = data.tables["merge"], data.tables["fragments"]
        w, h = data.width, data.height
        self.width, self.height = w, h
        self.n = n = len(m["frag_id"])
        self.pix = ((h - 1 - m["y"].astype(np.int64)) * w + m["x"]).astype(np.int64)
        self.before = np.stack([m[f"before_{c}"] for c in "rgba"], axis=1)
        self.after = np.stack([m[f"after_{c}"] for c in "rgba"], axis=1)
        self.written = m["written"].astype(bool)
        self.failed = ~m["depth_pass"].astype(bool)
        scale = data.depth_scale
        depth_before = m["depth_before"].astype(np.float64) / scale
        writes_depth = data.depth_writes()[f["draw_id"]] & self.written
        depth_after = np.where(writes_depth, m["depth"].astype(np.float64) / scale, depth_before)
        self.depth_before, self.depth_after = depth_before, depth_after
        prim = f["prim_id"].astype(np.int64)
        # Neighbours at the same pixel, and the triangle shown after each fragment.
        order = np.argsort(self.pix, kind="stable")
        ps = self.pix[order]
        same_next = np.zeros(n, dtype=bool)
        if n > 1:
            same_next[:-1] = ps[1:] == ps[:-1]
        self.next_same = np.full(n, n, dtype=np.int64)
        self.prev_same = np.full(n, -1, dtype=np.int64)
        self.next_same[order[:-1][same_next[:-1]]] = order[1:][same_next[:-1]]
        self.prev_same[order[1:][same_next[:-1]]] = order[:-1][same_next[:-1]]
        lw = _last_written(order, ps, self.written[order])
        self.frag_after = np.empty(n, dtype=np.int64)
        self.frag_after[order] = np.where(lw >= 0, order[np.maximum(lw, 0)], -1)
        self.prim_after = np.where(self.frag_after >= 0, prim[np.maximum(self.frag_after, 0)], -1)
        self.clear_color = np.array(data.clear_rgba8, dtype=np.uint8)
        self.clear_depth = data.clear_depth
        self.k = 0
        self.color = np.tile(self.clear_color, (w * h, 1))
        self.depth = np.full(w * h, self.clear_depth)
        self.frag = np.full(w * h, -1, dtype=np.int64)
        self.prim = np.full(w * h, -1, dtype=np.int64)
        self.overdraw = np.zeros(w * h, dtype=np.int32)
        self.fails = np.zeros(w * h, dtype=np.int32)

    def seek(self, k: int) -> None:
        """Make the state that after the first ``k`` fragments (0 <= k <= n)."""
        k = min(max(int(k), 0), self.n)
        if k > self.k:
            lo, hi = self.k, k
            idx = np.arange(lo, hi)
            last = idx[self.next_same[lo:hi] >= hi]
            p = self.pix[last]
            self.color[p] = self.after[last]
            self.depth[p] = self.depth_after[last]
            self.frag[p] = self.frag_after[last]
            self.prim[p] = self.prim_after[last]
            sign = 1
        elif k < self.k:
            lo, hi = k, self.k
            idx = np.arange(lo, hi)
            first = idx[self.prev_same[lo:hi] < lo]
            p = self.pix[first]
            self.color[p] = self.before[first]
            self.depth[p] = self.depth_before[first]
            prev = np.maximum(self.prev_same[first], 0)
            before = self.prev_same[first] >= 0
            self.frag[p] = np.where(before, self.frag_after[prev], -1)
            self.prim[p] = np.where(before, self.prim_after[prev], -1)
            sign = -1
        else:
            return
        span = slice(lo, hi)
        self._count(self.overdraw, self.pix[span][self.written[span]], sign)
        self._count(self.fails, self.pix[span][self.failed[span]], sign)
        self.k = k

    def _count(self, counts: np.ndarray, pixels: np.ndarray, sign: int) -> None:
        # np.add.at handles repeated pixels; bincount is faster for long jumps.
        if len(pixels) > 4096:
            counts += sign * np.bincount(pixels, minlength=len(counts)).astype(np.int32)
        else:
            np.add.at(counts, pixels, sign)

    def image(self) -> np.ndarray:
        """(H, W, 4) uint8 colour, row 0 at the top."""
        return self.color.reshape(self.height, self.width, 4)
