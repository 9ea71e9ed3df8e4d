"""A line on the terminal while numba compiles kernels, which only a first run does.

numba compiles every kernel the first time it runs and caches the machine code beside the
sources (``__pycache__/*.nbi``, ``*.nbc``); later runs load it in well under a second. A
cold cache costs tens of seconds, which without a word looks like a hang:

    with compile_notice():
        frame = render(scene, 640, 480)
    # stderr: "compiling numba kernels (first run only)…" when the first one starts,
    #         "done in 24.1 s (cached for later runs)" at the end of the block

The notice listens to numba's ``numba:compile`` event, which numba sends only when it
compiles (not when it loads a kernel from the cache), so a warm run prints nothing.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any, TextIO

NOTICE = "compiling numba kernels (first run only)…"


class _Compiles:
    """Announces the first compile and adds up the time of the outermost ones."""

    def __init__(self, stream: TextIO) -> None:
        self.stream = stream
        self.depth = 0
        self.started = 0.0
        self.seconds = 0.0
        self.announced = False

    def start(self) -> None:
        if self.depth == 0:
            self.started = time.perf_counter()
            if not self.announced:
                print(NOTICE, file=self.stream, flush=True)
                self.announced = True
        self.depth += 1

    def end(self) -> None:
        self.depth -= 1
        if self.depth == 0:
            self.seconds += time.perf_counter() - self.started


@contextmanager
def compile_notice(stream: TextIO | None = None) -> Iterator[None]:
    """Within the block, say when numba starts compiling and, at its end, how long it took.

    Args:
        stream: where to write. Default: standard error when it is a terminal, else nothing
            is written and numba is not even imported (the line is for a person waiting,
            not for logs or tests that read standard error).
    """
    if stream is None and sys.stderr.isatty():
        stream = sys.stderr
    if stream is None:
        yield
        return
    from numba.core import event

    compiles = _Compiles(stream)

    class _Listener(event.Listener):
        def on_start(self, ev: Any) -> None:
            compiles.start()

        def on_end(self, ev: Any) -> None:
            compiles.end()

    with event.install_listener("numba:compile", _Listener()):
        yield
    if compiles.announced:
        print(f"done in {compiles.seconds:.1f} s (cached for later runs)", file=stream, flush=True)
