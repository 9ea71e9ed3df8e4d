"""Golden pictures of the collision screen at 80x24 and 160x48 (as test_tui_snapshots.py:
plain ``.txt`` and styled ``.ansi`` exports compared with tests/snapshots/).

    RTGP_GOLDENS=update pytest tests/test_tui_collision_snapshots.py   rewrite the goldens
    RTGP_GOLDENS=actual pytest tests/test_tui_collision_snapshots.py   write *.actual.* too

The world is the built-in chain stepped 30 times and saved: the file holds no wall times, so
the screen (whose counters would show them) is the same on every run.
"""

from __future__ import annotations

import asyncio

import pytest
from test_tui_snapshots import GOLDENS, MODE, _export

from rtgp_lab.collision import WorldTrace
from rtgp_lab.collision.worlds import WORLDS, make_world, simulate
from rtgp_lab.tui.collision.app import CollisionApp
from rtgp_lab.tui.collision.model import CollisionModel

#: name -> (keys pressed after the screen is shown, terminal sizes)
SCREENS: dict[str, tuple[tuple[str, ...], tuple[tuple[int, int], ...]]] = {
    "start": ((), ((80, 24), (160, 48))),
    # plank-a · plank-b at step 0: dropped by the OBBs.
    "obb": (("slash", *("down",) * 6), ((80, 24), (160, 48))),
    # The second contact event, the contact filter, the counters panel.
    "contact": (
        ("right_square_bracket", "right_square_bracket", "slash", "slash", "slash", "i"),
        ((80, 24), (160, 48)),
    ),
    # Step 16: ball-c has knocked the beam, which slides on the ground: the friction column
    # (l: four phase columns to the right) and the pair's friction lines (Tab, page down).
    "friction": (
        ("n",) * 16
        + ("slash", "slash", "slash", "down", "l", "l", "l", "l", "tab", *("pagedown",) * 3),
        ((160, 48),),
    ),
}
CASES = [(name, size) for name, (_, sizes) in SCREENS.items() for size in sizes]


@pytest.fixture(scope="module")
def trace(tmp_path_factory) -> WorldTrace:
    world = make_world("chain")
    simulate(world, 30, WORLDS["chain"].dt)
    path = tmp_path_factory.mktemp("collide") / "chain.npz"
    world.trace.save(path)
    return WorldTrace.load(path)


def _capture(trace: WorldTrace, keys: tuple[str, ...], size: tuple[int, int]) -> dict[str, str]:
    app = CollisionApp(CollisionModel(trace, "chain"))
    out: dict[str, str] = {}

    async def run() -> None:
        async with app.run_test(size=size) as pilot:
            await pilot.pause()
            for key in keys:
                await pilot.press(key)
            await pilot.pause()
            out["txt"], out["ansi"] = _export(app)
            out["svg"] = app.export_screenshot(title="rtgp collide")

    asyncio.run(run())
    return out


@pytest.mark.parametrize(("name", "size"), CASES, ids=[f"{n}-{w}x{h}" for n, (w, h) in CASES])
def test_collision_screen_matches_golden(trace, name, size):
    shot = _capture(trace, SCREENS[name][0], size)
    stem = GOLDENS / f"collide_{name}_{size[0]}x{size[1]}"
    if MODE == "update":
        GOLDENS.mkdir(exist_ok=True)
        for ext in ("txt", "ansi"):
            stem.with_suffix(f".{ext}").write_text(shot[ext], encoding="utf-8")
        pytest.skip("goldens rewritten")
    if MODE == "actual":
        for ext, text in shot.items():
            stem.with_suffix(f".actual.{ext}").write_text(text, encoding="utf-8")
    for ext in ("txt", "ansi"):
        golden = stem.with_suffix(f".{ext}")
        assert golden.exists(), f"{golden.name} missing: run with RTGP_GOLDENS=update"
        assert shot[ext] == golden.read_text(encoding="utf-8"), (
            f"{name} at {size[0]}x{size[1]} differs from {golden.name} "
            "(RTGP_GOLDENS=actual writes the new screen beside it)"
        )
