"""The framebuffer: colour (front and back), depth and stencil buffers, and the swap.

Buffers are stored flat and window y up (row k = window y k), as GL's. ``image`` views turn
them into images with row 0 at the top. A multisampled framebuffer (``samples`` N > 1)
holds N of each per pixel, sample k of pixel p at p·N + k (pipeline/multisample.py).
Shapes: color (H·W, 4) uint8, depth (H·W,) uint32 fixed point, stencil (H·W,) uint8,
prim_image (H·W,) int64, overdraw (H·W,) int32.
"""

from __future__ import annotations

import functools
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
    #: The clear values (``clear_values``) that the streaming kernel's bands apply to their
    #: own rows before they draw (``cleared(by_bands=True)``); None once applied.
    pending_clear: tuple[np.uint32, np.uint32, np.uint8] | None = None
    #: The images and counts the bands presented as they finished (``band_ends``), which
    #: ``presented`` hands out.
    band_presented: tuple[tuple[np.ndarray, np.ndarray], np.ndarray] | None = None

    @classmethod
    def cleared(
        cls,
        width: int,
        height: int,
        state: State,
        depth_bits: int,
        samples: int = 1,
        by_bands: bool = False,
    ) -> Framebuffer:
        """glClear of every buffer (every sample) with the state's clear values. With
        ``by_bands`` (a frame whose one pass over the framebuffer is the streaming
        kernel's) the buffers are cleared by that pass's bands, each its own rows just
        before it draws them, as llvmpipe clears a tile: the same values, written by the
        core that is about to read them, instead of in a pass of their own over the 6.4 MB
        of a 640x480 frame's buffers (docs/design.md has the figures)."""
        n = width * height * samples
        fb = cls(
            width=width,
            height=height,
            depth_bits=depth_bits,
            back=np.empty((n, 4), dtype=np.uint8),
            front=np.zeros((n, 4), dtype=np.uint8),
            depth=np.empty(n, dtype=np.uint32),
            stencil=np.empty(n, dtype=np.uint8),
            prim_image=np.empty(n, dtype=np.int64),
            overdraw=np.empty(n, dtype=np.int32),
            samples=samples,
        )
        values = clear_values(state, depth_bits)
        if by_bands:
            fb.pending_clear = values
        else:
            _clear(fb.back.view(np.uint32), fb.depth, fb.stencil, fb.prim_image, fb.overdraw,
                   *values)  # fmt: skip
        return fb

    def band_ends(self) -> tuple:
        """What the streaming kernel's bands do before and after drawing their rows: (clear
        them: the pending clear values, or none; present them: the images and counts
        ``presented`` makes, or none, and the depth scale). A frame whose clear is pending
        has the bands present it too: their pass is its only one."""
        on = self.pending_clear is not None
        h, w = (self.height, self.width) if on else (0, 0)
        out = (np.empty((h, w, 4), np.uint8), np.empty((h, w), np.float32))
        counts = np.zeros((h, 3), np.int64)
        if on:
            self.band_presented = (out, counts)
        clear = self.pending_clear or (np.uint32(0), np.uint32(0), np.uint8(0))
        self.pending_clear = None
        return (on, *clear, out[0].view(np.uint32), out[1], counts,
                np.float64((1 << self.depth_bits) - 1))  # fmt: skip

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
        if self.band_presented is not None:  # (the streaming kernel's bands made them)
            out, counts = self.band_presented
        else:
            out = (np.empty((h, w, 4), np.uint8), np.empty((h, w), np.float32))
            counts = np.zeros((h, 3), np.int64)
            # Colours a pixel at a time, as uint32.
            _present(np.ascontiguousarray(self.back).view(np.uint32), self.depth,
                     self.overdraw, reached, np.float64((1 << self.depth_bits) - 1),
                     out[0].view(np.uint32), out[1], counts)  # fmt: skip
        covered, n_reached = (int(v) for v in counts[:, :2].sum(axis=0))
        return out, (covered, n_reached, int(counts[:, 2].max()) if h else 0)


def image(buffer: np.ndarray, width: int, height: int) -> np.ndarray:
    """A single-sampled (H·W,) buffer, window y up, as an (H, W) image, row 0 at the top."""
    return np.ascontiguousarray(buffer.reshape(height, width)[::-1])


def clear_values(state: State, depth_bits: int) -> tuple[np.uint32, np.uint32, np.uint8]:
    """The state's clear colour (its unorm8 RGBA as one little-endian uint32), depth (fixed
    point) and stencil, as the buffers store them; made once for a state (a frame's
    conversion took 20-40 µs)."""
    try:
        return _clear_values(state, depth_bits)
    except TypeError:  # (a field that cannot be hashed: a list of a clear colour)
        return _clear_values.__wrapped__(state, depth_bits)


@functools.lru_cache(maxsize=256)
def _clear_values(state: State, depth_bits: int) -> tuple[np.uint32, np.uint32, np.uint8]:
    """``clear_values``, remembered."""
    clear8 = to_unorm8(np.asarray(state.clear_color, dtype=np.float32)[None, :])[0]
    d = np.uint32(round(min(max(state.clear_depth, 0.0), 1.0) * ((1 << depth_bits) - 1)))
    return clear8.view(np.uint32)[0], d, np.uint8(state.clear_stencil & 0xFF)


@njit(cache=True, error_model="numpy", inline="always")
def clear_rows(  # pragma: no cover - numba
    lo, hi, color32, depth, stencil, prim_image, overdraw, c, d, s
):  # fmt: skip
    """glClear of the entries lo..hi − 1 of the flat buffers (colour as one uint32 each;
    no primitive, no overdraw). A loop per buffer, each of which runs several entries at a
    time."""
    for p in range(np.uint64(lo), np.uint64(hi)):  # (unsigned: no wraparound check)
        color32[p, np.uint64(0)] = c
    for p in range(np.uint64(lo), np.uint64(hi)):
        depth[p], stencil[p] = d, s
    for p in range(np.uint64(lo), np.uint64(hi)):
        prim_image[p], overdraw[p] = -1, 0


@njit(cache=True, parallel=True, error_model="numpy")
def _clear(color32, depth, stencil, prim_image, overdraw, c, d, s):  # pragma: no cover - numba
    """``clear_rows`` of every entry, in chunks split between the threads."""
    n = depth.shape[0]
    chunk = 1 << 16
    for k in prange((n + chunk - 1) // chunk):
        clear_rows(k * chunk, min(n, (k + 1) * chunk), color32, depth, stencil, prim_image,
                   overdraw, c, d, s)  # fmt: skip


@njit(cache=True, error_model="numpy", inline="always")
def present_row(  # pragma: no cover - numba
    r, color, depth, overdraw, reached, scale, out_color, out_depth, counts
):  # fmt: skip
    """Image row r of ``Framebuffer.presented`` (colours as one uint32 a pixel): window row
    H − 1 − r; depth d / (2^b − 1) in float64, then float32; counts[r] = (written, reached,
    largest overdraw) of the row."""
    h, w = out_depth.shape
    # Unsigned indices: a signed one is checked for Python's negative-index wraparound at
    # every access, which kept this loop from running several pixels at a time (a frame's
    # present: 1.9 -> 0.9 ms at 640x480 on two threads).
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


@njit(cache=True, parallel=True, error_model="numpy")
def _present(  # pragma: no cover - numba
    color, depth, overdraw, reached, scale, out_color, out_depth, counts
):  # fmt: skip
    """``Framebuffer.presented``: ``present_row`` of every row, rows split between the
    threads."""
    for r in prange(out_depth.shape[0]):
        present_row(r, color, depth, overdraw, reached, scale, out_color, out_depth, counts)
