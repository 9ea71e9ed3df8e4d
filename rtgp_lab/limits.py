"""Limits that say so: the memory a frame or a picture needs, checked against what the
machine has before anything large is allocated.

    check_frame_memory(16384, 16384, "off")
    # LimitError: render: 16384x16384 needs about 16.6 GB for its buffers; 9.8 GB is available

What ``frame_bytes`` counts, per pixel:

    framebuffer  colour front and back RGBA8 (8 B), depth uint32 (4), stencil uint8 (1),
                 prim_id int64 (8), overdraw int32 (4): 25 B
    images       the copies the Frame returns, colour 4, depth float32 4, stencil 1,
                 prim_id 8, overdraw 4: 21 B (the present converts the depth pixel by
                 pixel, without float64 arrays on the way)
    trace        an allowance per trace level, for one fragment per pixel (one full-screen
                 layer: a scene with more depth complexity needs proportionally more).
                 off, counters, primitives: 0 (counters are numbers, the primitives tables
                 grow with the triangles, not with the pixels). fragments: the columns the
                 fragments and merge tables store (``trace.schema.TABLES`` without the
                 DERIVED columns but with the colours a lit frame stores, merge's
                 frag_id, x, y shared with fragments: 61 B a fragment); a save writes
                 them a column at a time, without a second copy

The frame's own working memory (the fragments in flight between the stages) is not in it.
``picture_bytes`` counts a 3D snapshot (VTK off-screen): colour and depth buffers, front and
back (16 B a pixel), and the RGB screenshot with the two copies made on the way to the PNG
(9 B a pixel).
"""

from __future__ import annotations

import functools
import os
import time

#: Bytes per pixel of the framebuffer (pipeline/framebuffer.py).
FRAMEBUFFER_BYTES = {"color front": 4, "color back": 4, "depth": 4, "stencil": 1,
                     "prim_id": 8, "overdraw": 4}  # fmt: skip
#: Bytes per pixel of the images a Frame returns.
IMAGE_BYTES = {"color": 4, "depth": 4, "stencil": 1, "prim_id": 8, "overdraw": 4}
#: The trace tables recorded per fragment at each level (module docstring).
TRACE_TABLES = {"off": (), "counters": (), "primitives": (), "fragments": ("fragments", "merge")}
#: Columns two tables share (one array): merge's are the fragments'.
SHARED_COLUMNS = {"merge": ("frag_id", "x", "y")}
#: Bytes per pixel of a 3D snapshot (module docstring).
PICTURE_BYTES = 16 + 9


class LimitError(ValueError):
    """A request this machine cannot serve (not enough memory): says how much it needs."""


#: The last reading of ``memory_available``: (time.monotonic(), bytes).
_last_reading: tuple[float, int | None] = (-float("inf"), None)
#: How long a reading serves a request under half of it, in seconds.
READING_LIFE = 1.0


def memory_available(needed: int = 0) -> int | None:
    """Bytes of memory available to a new allocation without swapping, or None if unknown.

    Linux's estimate (``MemAvailable`` in /proc/meminfo: free memory plus the caches it can
    drop); elsewhere the free physical pages (``os.sysconf``), which leave out the caches.
    A reading younger than ``READING_LIFE`` serves a request of ``needed`` bytes under half
    of it: a loop of frames reads the file once a second, not once a frame (0.17 ms of the
    textured scene's 4 ms frame).
    """
    global _last_reading
    at, last = _last_reading
    if last is not None and time.monotonic() - at < READING_LIFE and needed < last // 2:
        return last
    _last_reading = (time.monotonic(), _read_available())
    return _last_reading[1]


def _read_available() -> int | None:
    """``memory_available`` read afresh."""
    try:
        with open("/proc/meminfo", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024  # the value is in kB
    except (OSError, ValueError, IndexError):
        pass
    try:
        return int(os.sysconf("SC_AVPHYS_PAGES")) * int(os.sysconf("SC_PAGE_SIZE"))
    except (AttributeError, OSError, ValueError):
        return None


def trace_bytes_per_fragment(level: str) -> int:
    """Bytes one fragment adds at trace ``level`` (0 for an unknown level)."""
    return _trace_bytes(level) if isinstance(level, str) else 0


@functools.cache
def _trace_bytes(level: str) -> int:
    """``trace_bytes_per_fragment`` of a level name, counted once (the schema is fixed)."""
    import numpy as np

    from rtgp_lab.trace.schema import COLOURS, DERIVED, ROW_NUMBERS, TABLES

    # Derived columns that the trace of a frame with lit draws stores all the same, which
    # the allowance counts: the fragments' float colours (an unlit frame's trace derives
    # them, pipeline/frame.py's ``_colour_derivable``).
    stored_when_lit = {"fragments": COLOURS}
    return sum(
        np.dtype(dtype).itemsize
        for table in TRACE_TABLES.get(level, ())
        for column, (dtype, _, _) in TABLES[table].items()
        if (column not in DERIVED.get(table, ()) or column in stored_when_lit.get(table, ()))
        and column not in SHARED_COLUMNS.get(table, ())
        and column != ROW_NUMBERS.get(table)  # (an unfiltered trace's: not stored)
    )


def frame_bytes(width: int, height: int, trace: str = "off") -> int:
    """The estimate of the memory a frame of width x height at ``trace`` needs (module
    docstring)."""
    per_pixel = (
        sum(FRAMEBUFFER_BYTES.values())
        + sum(IMAGE_BYTES.values())
        + trace_bytes_per_fragment(trace)
    )
    return width * height * per_pixel


def picture_bytes(width: int, height: int) -> int:
    """The estimate of the memory a 3D snapshot of width x height needs."""
    return width * height * PICTURE_BYTES


def format_bytes(n: float) -> str:
    """``14.2 GB``, ``310.5 MB`` (powers of 1000)."""
    return f"{n / 1e9:.1f} GB" if n >= 1e9 else f"{n / 1e6:.1f} MB"


def require_memory(needed: int, what: str, purpose: str) -> None:
    """Raise LimitError when ``needed`` bytes exceed the memory available.

    Args:
        needed: the estimate, in bytes.
        what: the request, as the message starts, e.g. ``render: 16384x16384``.
        purpose: what the memory is for, e.g. ``its buffers``.
    """
    available = memory_available(needed)
    if available is not None and needed > available:
        raise LimitError(
            f"{what} needs about {format_bytes(needed)} for {purpose}; "
            f"{format_bytes(available)} is available"
        )


def check_frame_memory(width: int, height: int, trace: str = "off") -> None:
    """Refuse a frame whose buffers, images and trace would not fit in memory.

    Raises:
        LimitError: ``render: WxH needs about X GB for its buffers; Y GB is available``.
    """
    purpose = "its buffers" + (f" and its {trace} trace" if trace_bytes_per_fragment(trace) else "")
    require_memory(frame_bytes(width, height, trace), f"render: {width}x{height}", purpose)


def check_picture_memory(width: int, height: int, what: str = "snapshot") -> None:
    """Refuse a 3D snapshot that would not fit in memory (LimitError, as above)."""
    require_memory(picture_bytes(width, height), f"{what}: {width}x{height}", "the picture")
