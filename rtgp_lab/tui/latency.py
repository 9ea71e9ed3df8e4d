"""How long a key press takes to answer: ``python -m rtgp_lab.tui.latency [SCENE] [--size WxH]``.

Runs the debugger headless (App.run_test) in a 160x48 terminal on a rendered frame and, for
each key, measures from the moment the app receives the key event to the moment the
compositor hands the terminal the updated screen (the update is also encoded into the escape
sequences a real terminal would receive): the handler, the model, every panel's redraw,
Textual's layout and compositing. Textual paces screen updates at up to 60 per second, so a
terminal shows the update within one more frame (≤ 17 ms). Prints the median and the worst
of the repeats per key, in milliseconds, and the pilot's own round trip for reference.
"""

from __future__ import annotations

import argparse
import asyncio
import statistics
import time
from typing import Any

from textual import events

from rtgp_lab.tui.app import DebuggerApp

#: (label, keys pressed before timing, the key timed)
KEYS: tuple[tuple[str, tuple[str, ...], str], ...] = (
    ("n (step a triangle, fragments)", ("n", "]", "]", "]"), "n"),
    ("N (step back)", (), "N"),
    ("] (jump a stage)", ("g",), "right_square_bracket"),
    ("[ (jump back)", ("G",), "left_square_bracket"),
    ("down (table row, selects)", ("9",), "down"),
    ("f (follow products)", ("3", "down"), "f"),
    ("o (next overlay)", (), "o"),
    ("u (next unit)", (), "u"),
    ("z (unbound: Textual alone)", (), "z"),
)


class TimedApp(DebuggerApp):
    """The debugger, noting when a key arrives and when the next screen update is ready."""

    key_time: float | None = None
    answers: list[float]

    async def on_event(self, event: events.Event) -> None:
        if isinstance(event, events.Key) and not event.is_forwarded:
            self.key_time = time.perf_counter()
        await super().on_event(event)

    def _display(self, screen: Any, renderable: Any) -> None:
        if self.key_time is not None and renderable is not None:
            if hasattr(renderable, "render_segments"):
                renderable.render_segments(self.console)  # what a terminal would be sent
            self.answers.append((time.perf_counter() - self.key_time) * 1000)
            self.key_time = None
        super()._display(screen, renderable)


async def _measure(
    source: str, size: tuple[int, int], repeats: int
) -> dict[str, tuple[list[float], list[float]]]:
    from rtgp_lab.tui.source import load_model

    app = TimedApp(model=load_model(source, size))
    app.answers = []
    out: dict[str, tuple[list[float], list[float]]] = {}
    async with app.run_test(size=(160, 48)) as pilot:
        await pilot.pause()
        for label, setup, key in KEYS:
            for k in setup:
                await pilot.press(k)
            await pilot.pause()
            answers, trips = [], []
            for _ in range(repeats):
                app.answers.clear()
                app.key_time = None
                start = time.perf_counter()
                await pilot.press(key)
                await pilot.pause()
                trips.append((time.perf_counter() - start) * 1000)
                answers.extend(app.answers[:1] or [float("nan")])
            out[label] = (answers, trips)
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m rtgp_lab.tui.latency")
    parser.add_argument("scene", nargs="?", default="default")
    parser.add_argument("--size", default="640x480")
    parser.add_argument("--repeats", type=int, default=20)
    args = parser.parse_args(argv)
    w, h = (int(v) for v in args.size.lower().split("x"))
    results = asyncio.run(_measure(args.scene, (w, h), args.repeats))
    print(f"key press -> screen update ready, {args.scene} at {w}x{h}, terminal 160x48 (ms)")
    print(f"{'key':<32} {'median':>7} {'max':>7}   {'pilot round trip':>16}")
    for label, (answers, trips) in results.items():
        print(
            f"{label:<32} {statistics.median(answers):7.1f} {max(answers):7.1f}   "
            f"{statistics.median(trips):16.1f}"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
