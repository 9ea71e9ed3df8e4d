"""Golden pictures of the debugger's main screens at 80x24, 120x40 and 160x48.

Each screen is exported as plain text (``.txt``, the characters) and as styled text
(``.ansi``, characters with their colours: ``cat`` it in a terminal to see the screen),
through the same compositor render that ``App.export_screenshot`` uses, and compared with the
files in tests/snapshots/.

    RTGP_GOLDENS=update pytest tests/test_tui_snapshots.py   rewrite the goldens
    RTGP_GOLDENS=actual pytest tests/test_tui_snapshots.py   write *.actual.* beside them

With ``actual``, an SVG screenshot (``.actual.svg``, open it in a browser) is written too.
"""

from __future__ import annotations

import asyncio
import io
import os
from pathlib import Path

import pytest
from rich.console import Console

import rtgp_lab
from rtgp_lab.tui.app import DebuggerApp
from rtgp_lab.tui.data import FrameData
from rtgp_lab.tui.model import DebuggerModel

GOLDENS = Path(__file__).parent / "snapshots"
MODE = os.environ.get("RTGP_GOLDENS", "")

BOTH = ((80, 24), (160, 48))
THREE = ((80, 24), (120, 40), (160, 48))
#: name -> (keys pressed after the frame is shown, terminal sizes, scene)
SCREENS: dict[str, tuple[tuple[str, ...], tuple[tuple[int, int], ...], str]] = {
    "start": ((), THREE, "default"),
    "fragment": (("n", *("right_curly_bracket",) * 3, "n", "n"), BOTH, "default"),
    "setup": (("6", "down", "down", "right", "right"), THREE, "default"),
    # The clipping stage's key columns, a find and its match count.
    "clipping": (("4", "slash", *"plane == left", "enter"), THREE, "default"),
    # Go to an overlapped pixel: its fragments in the merging table, its history.
    "goto": (("colon", *"pixel 120,60", "enter"), THREE, "default"),
    "pixel": (("tab", *("shift+right",) * 4, "enter", "o", "o"), ((160, 48),), "default"),
    "help": (("question_mark",), ((80, 24),), "default"),
    # The texturing stage with a sample selected, under the λ level overlay.
    "texturing": (("8", "down", *("o",) * 7), BOTH, "textured"),
    # The texture view of the fragment at the pixel cursor (77, 66): levels 3 and 4.
    "texture": (("tab", *("left",) * 3, *("down",) * 6, "t"), BOTH, "textured"),
}
CASES = [(name, size) for name, (_, sizes, _) in SCREENS.items() for size in sizes]


@pytest.fixture(scope="module")
def frames():
    """FrameData by scene name, each rendered once at 160x120."""
    cache: dict[str, FrameData] = {}

    def get(name: str) -> FrameData:
        if name not in cache:
            scene = rtgp_lab.load_scene(name)
            trace = rtgp_lab.render(scene, 160, 120, trace="fragments").trace
            cache[name] = FrameData.from_trace(trace, name)
        return cache[name]

    return get


def _export(app: DebuggerApp) -> tuple[str, str]:
    """(plain text, styled ANSI text) of the current screen."""
    w, h = app.size
    console = Console(
        width=w,
        height=h,
        file=io.StringIO(),
        force_terminal=True,
        color_system="truecolor",
        record=True,
        legacy_windows=False,
        safe_box=False,
    )
    console.print(
        app.screen._compositor.render_update(full=True, screen_stack=app._background_screens)
    )
    styled = console.export_text(styles=True, clear=False)
    return console.export_text(styles=False), styled


def _capture(data: FrameData, keys: tuple[str, ...], size: tuple[int, int]):
    app = DebuggerApp(model=DebuggerModel(data))
    out: dict[str, str] = {}

    async def run() -> None:
        async with app.run_test(size=size) as pilot:
            await pilot.pause()
            for key in keys:
                await pilot.press(key)
            await pilot.pause()
            out["txt"], out["ansi"] = _export(app)
            out["svg"] = app.export_screenshot(title="rtgp")

    asyncio.run(run())
    return out


@pytest.mark.parametrize(("name", "size"), CASES, ids=[f"{n}-{w}x{h}" for n, (w, h) in CASES])
def test_screen_matches_golden(frames, name, size):
    keys, _, scene = SCREENS[name]
    shot = _capture(frames(scene), keys, size)
    stem = GOLDENS / f"tui_{name}_{size[0]}x{size[1]}"
    if MODE == "update":
        GOLDENS.mkdir(exist_ok=True)
        for ext, text in shot.items():
            if ext == "svg":
                continue
            stem.with_suffix(f".{ext}").write_text(text, encoding="utf-8")
        pytest.skip("goldens rewritten")
    if MODE == "actual":
        for ext, text in shot.items():
            stem.with_suffix(f".actual.{ext}").write_text(text, encoding="utf-8")
    for ext in ("txt", "ansi"):
        golden = stem.with_suffix(f".{ext}")
        assert golden.exists(), f"{golden.name} missing: run with RTGP_GOLDENS=update"
        expected = golden.read_text(encoding="utf-8")
        assert shot[ext] == expected, (
            f"{name} at {size[0]}x{size[1]} differs from {golden.name} "
            f"(RTGP_GOLDENS=actual writes the new screen beside it)"
        )
