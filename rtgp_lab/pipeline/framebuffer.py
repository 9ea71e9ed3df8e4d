"""The framebuffer: colour (front and back), depth and stencil buffers, and the swap.

Buffers are stored flat and window y up (row k = window y k), as GL's. ``image`` views turn
them into images with row 0 at the top. A multisampled framebuffer (``samples`` N > 1)
holds N of each per pixel, sample k of pixel p at p·N + k (pipeline/multisample.py).
Shapes: color (H·W, 4) uint8, depth (H·W,) uint32 fixed point, stencil (H·W,) uint8,
prim_image (H·W,) int64, overdraw (H·W,) int32.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numba import njit, prange

from rtgp_lab.pipeline import threads as _threads  # noqa: F401  (the layer, before prange)
from rtgp_lab.pipeline.merge import to_unorm8
from rtgp_lab.scene.model import State


@dataclass
class Framebuffer:
    """Mutable buffers of one frame (the only mutable object of the pipeline)."""

    width: int
    height: int
    depth_bits: int
    back: np.ndarray
    front: np.ndarray
    depth: np.ndarray
    stencil: np.ndarray
    prim_image: np.ndarray
    overdraw: np.ndarray
    swaps: list[str] = field(default_factory=list)
    samples: int = 1

    @classmethod
    def cleared(
        cls, width: int, height: int, state: State, depth_bits: int, samples: int = 1
    ) -> Framebuffer:
        """glClear of every buffer (every sample) with the state's clear values."""
        n = width * height * samples
        clear8 = to_unorm8(np.asarray(state.clear_color, dtype=np.float32)[None, :])[0]
        d = np.uint32(round(min(max(state.clear_depth, 0.0), 1.0) * ((1 << depth_bits) - 1)))
        return cls(
            width=width,
            height=height,
            depth_bits=depth_bits,
            back=np.tile(clear8, (n, 1)),
            front=np.zeros((n, 4), dtype=np.uint8),
            depth=np.full(n, d, dtype=np.uint32),
            stencil=np.full(n, state.clear_stencil & 0xFF, dtype=np.uint8),
            prim_image=np.full(n, -1, dtype=np.int64),
            overdraw=np.zeros(n, dtype=np.int32),
            samples=samples,
        )

    def swap(self) -> None:
        """Present the back buffer: exchange front and back and record the swap."""
        self.front, self.back = self.back, self.front
        self.swaps.append("swap")

    def presented(self, reached: np.ndarray) -> tuple[tuple[np.ndarray, ...], tuple[int, int, int]]:
        """The back buffer's colour and depth images, row 0 at the top (depth as float32
        window depth), and the counts of the pixels written (overdraw > 0), of those
        ``reached`` ((H·W,) nonzero where a fragment arrived) and the largest overdraw: one
        pass over the single-sampled buffers, rows split between threads. (The stencil,
        primitive-id and overdraw images are ``image``'s, made when a frame's are first
        read: copied here too, they took 0.4-0.5 ms of a 640x480 frame of 4 to 7.)"""
        h, w = self.height, self.width
        out = (np.empty((h, w, 4), np.uint8), np.empty((h, w), np.float32))
        counts = np.zeros((h, 3), np.int64)
        # Colours a pixel at a time, as uint32.
        _present(np.ascontiguousarray(self.back).view(np.uint32), self.depth, self.overdraw,
                 reached, np.float64((1 << self.depth_bits) - 1), out[0].view(np.uint32),
                 out[1], counts)  # fmt: skip
        covered, n_reached = (int(v) for v in counts[:, :2].sum(axis=0))
        return out, (covered, n_reached, int(counts[:, 2].max()) if h else 0)


def image(buffer: np.ndarray, width: int, height: int) -> np.ndarray:
    """A single-sampled (H·W,) buffer, window y up, as an (H, W) image, row 0 at the top."""
    return np.ascontiguousarray(buffer.reshape(height, width)[::-1])


@njit(cache=True, parallel=True, error_model="numpy")
def _present(  # pragma: no cover - numba
    color, depth, overdraw, reached, scale, out_color, out_depth, counts
):  # fmt: skip
    """``Framebuffer.presented`` (colours as one uint32 a pixel): image row r is window row
    H − 1 − r; depth d / (2^b − 1) in float64, then float32; counts[r] = (written, reached,
    largest overdraw) of the row."""
    h, w = out_depth.shape
    for r in prange(h):
        # Unsigned indices: a signed one is checked for Python's negative-index wraparound
        # at every access, which kept this loop from running several pixels at a time
        # (a frame's present: 1.9 -> 0.9 ms at 640x480 on two threads).
        ur, row = np.uint64(r), np.uint64((h - 1 - r) * w)
        written = n_reached = most = 0
        for x in range(np.uint64(w)):
            p = row + x
            out_color[ur, x, np.uint64(0)] = color[p, np.uint64(0)]
            out_depth[ur, x] = np.float32(np.float64(depth[p]) / scale)
            o = overdraw[p]
            written += o != 0
            n_reached += reached[p] != 0
            most = max(most, o)
        counts[r, 0], counts[r, 1], counts[r, 2] = written, n_reached, most
