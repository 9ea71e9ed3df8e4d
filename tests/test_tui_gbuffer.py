"""The debugger's deferred-shading views: each G-buffer attachment as an overlay (oracle:
the frame's own ``deferred.GBuffer``), and the BRDF lobe of the shading lines (oracle:
Lambert's closed form ρ/π·cos θ, GGX's mirror peak, the plot's mirror symmetry; the plot
sized to the formula panel, its lines as the panel draws them)."""

from __future__ import annotations

import asyncio
import math

import numpy as np

import rtgp_lab
from rtgp_lab.shading import brdf
from rtgp_lab.tui.app import DebuggerApp
from rtgp_lab.tui.data import FrameData
from rtgp_lab.tui.follow import Selection
from rtgp_lab.tui.formulas import explain
from rtgp_lab.tui.lobe import lobe, polar_plot
from rtgp_lab.tui.model import DebuggerModel
from rtgp_lab.tui.overlays import GBUFFER_OVERLAYS, NO_GBUFFER_RGB, OVERLAYS, prim_palette
from rtgp_lab.tui.widgets.formula_panel import FormulaPanel

W, H = 64, 48


def test_gbuffer_overlays_show_the_frames_attachments():
    frame = rtgp_lab.render(rtgp_lab.load_scene("wall"), W, H, trace="fragments",
                            deferred=True)  # fmt: skip
    g = frame.gbuffer
    app = DebuggerApp(model=DebuggerModel(FrameData.from_trace(frame.trace, "wall")))
    shown: dict[str, np.ndarray] = {}

    async def run() -> None:
        async with app.run_test(size=(100, 30)) as pilot:
            for _ in range(600):
                await pilot.pause()
                if app.model is not None:
                    break
            assert app.model is not None
            app.model.goto(app.model.timeline.end)
            app.model.set_overlay(OVERLAYS[-1])  # the G-buffer's come after the others
            await pilot.press("o")
            titles.append(str(app.query_one("#fb-box").border_title))
            for mode in GBUFFER_OVERLAYS:
                app.model.set_overlay(mode)
                shown[mode] = app.model.image().copy()
            await pilot.press("q")

    titles: list[str] = []
    asyncio.run(run())
    assert titles == ["frame · g albedo"]
    rows, cols = H - 1 - g.y, g.x
    np.testing.assert_array_equal(
        shown["g albedo"][rows, cols], np.rint(np.clip(g.albedo[:, :3], 0, 1) * 255)
    )
    n = g.normal / np.linalg.norm(g.normal, axis=1, keepdims=True)
    np.testing.assert_allclose(shown["g normal"][rows, cols], (n + 1.0) * 127.5, atol=0.5 + 1e-9)
    np.testing.assert_array_equal(shown["g material"][rows, cols], prim_palette(g.draw_id))
    depth = shown["g depth"][rows, cols, 0].astype(int)
    order = np.argsort(g.depth, kind="stable")
    assert np.all(np.diff(depth[order]) <= 0)  # nearer is brighter
    outside = np.ones((H, W), dtype=bool)
    outside[rows, cols] = False
    assert np.all(shown["g albedo"][outside] == NO_GBUFFER_RGB)


def test_forward_traces_have_no_gbuffer_overlays():
    frame = rtgp_lab.render(rtgp_lab.load_scene("wall"), 32, 24, trace="fragments")
    model = DebuggerModel(FrameData.from_trace(frame.trace, "wall"))
    assert model.painter.modes == OVERLAYS


def test_lambert_lobe_is_the_cosine_and_ggx_peaks_at_the_mirror():
    rho = np.array([0.8, 0.6, 0.4])
    ell = np.array([math.sin(0.6), 0.0, math.cos(0.6)])
    theta, r = lobe(brdf("lambert", albedo=1.0), ell, rho)
    np.testing.assert_allclose(r, rho.mean() / math.pi * np.cos(theta), rtol=1e-12, atol=1e-15)
    theta, r = lobe(brdf("ggx", alpha=0.05, f0=0.04), ell, rho)
    assert abs(theta[np.argmax(r)] + 0.6) <= math.radians(1.0)


def _dots(lines: list[str]) -> np.ndarray:
    """The braille plot back as a dot image (2 × 4 dots per character)."""
    bits = ((0x01, 0x02, 0x04, 0x40), (0x08, 0x10, 0x20, 0x80))
    img = np.zeros((4 * len(lines), 2 * len(lines[0])), dtype=bool)
    for row, line in enumerate(lines):
        for col, ch in enumerate(line):
            code = ord(ch) - 0x2800 if 0x2800 <= ord(ch) <= 0x28FF else 0
            for dx in range(2):
                for dy in range(4):
                    img[4 * row + dy, 2 * col + dx] = bool(code & bits[dx][dy])
    return img


def test_the_plot_of_a_symmetric_lobe_is_symmetric():
    theta = np.linspace(-math.pi / 2, math.pi / 2, 181)
    dots = _dots(polar_plot(theta, np.cos(theta), 0.0))
    assert dots.sum() > 60
    used = dots[:, :-1]  # the last dot column is left blank (the axis is the middle one)
    assert not dots[:, -1].any()
    np.testing.assert_array_equal(used[4:], used[4:, ::-1])  # (row 0 holds the label n)
    # r = cos θ is the circle x² + (y − ½)² = ¼ in units of max r: its top is the n axis's
    assert dots[:8, used.shape[1] // 2].any()


def test_the_shading_lines_draw_the_lobe():
    frame = rtgp_lab.render(rtgp_lab.load_scene("wall"), W, H, trace="fragments")
    model = DebuggerModel(FrameData.from_trace(frame.trace, "wall"))
    t = frame.trace.table("lighting")
    r = int(np.argmax(t["specular_r"]))
    model.select(Selection("frag", int(t["frag_id"][r])))
    text = explain(model).plain
    assert "BRDF lobe f·cos θ for l of light" in text
    assert any(0x2800 < ord(c) <= 0x28FF for c in text)


def _is_plot(line: str) -> bool:
    return any(0x2800 <= ord(c) <= 0x28FF for c in line)


def test_the_lobe_plot_fits_the_formula_panel_at_every_size():
    """At a terminal where the panel's width bounds the plot and one where its height does,
    and after resizing from one to the other: the plot is min(W, 4·(H − 1)) columns by
    max(round(columns / 4), 5) rows of a W × H panel (a line left for "… more lines"),
    every line whole on one panel line (the n axis straight down its middle column), all
    on screen at once; below 12 columns a one-line note."""
    trace = rtgp_lab.render(rtgp_lab.load_scene("spheres"), W, H, trace="fragments").trace
    t = trace.table("lighting")
    frag = int(t["frag_id"][int(np.argmax(t["specular_r"]))])
    app = DebuggerApp(model=DebuggerModel(FrameData.from_trace(trace, "spheres")))
    seen: list[tuple[int, int, list[str], list[str]]] = []

    async def run() -> None:
        async with app.run_test(size=(70, 30)) as pilot:
            await pilot.pause()
            assert app.model is not None  # a given model is installed on mount
            app.model.select(Selection("frag", frag))
            app.refresh_views()
            for size in ((70, 30), (200, 50)):
                await pilot.resize_terminal(*size)
                await pilot.pause()
                await pilot.pause()
                panel = app.query_one(FormulaPanel)
                for _ in range(400):  # scroll to the plot's first line (its label n)
                    if panel.render_line(0).text.strip() == "n":
                        break
                    panel.action_scroll_text(1)
                shown = [panel.render_line(y).text for y in range(panel.size.height)]
                seen.append((panel.size.width, panel.size.height, panel.plain.splitlines(),
                             shown))  # fmt: skip
            await pilot.press("q")

    asyncio.run(run())
    bound = [width < 4 * (height - 1) for width, height, _, _ in seen]
    assert bound == [True, False]  # the width bounds the plot, then the height
    for width, height, text, shown in seen:
        cols = min(width, 4 * (height - 1))
        rows = max(round(cols / 4), 5)
        head = max(i for i, line in enumerate(text) if line.startswith("BRDF lobe"))
        plot = text[head + 1 : head + 1 + rows]
        assert all(len(line) == cols for line in plot) and not _is_plot(text[head + 1 + rows])
        # on screen, line for line (a wrapped line would break the rows in two)
        assert [line.rstrip() for line in shown[:rows]] == [line.rstrip() for line in plot]
        middle = (cols - 1) // 2  # the n axis's dot column, 2·middle (+1)
        assert plot[0][middle] == "n" and all(line[middle] != " " for line in plot)
    narrow = DebuggerModel(FrameData.from_trace(trace, "spheres"))
    narrow.select(Selection("frag", frag))
    lines = explain(narrow, 11, 20).plain.splitlines()
    head = max(i for i, line in enumerate(lines) if line.startswith("BRDF lobe"))
    assert lines[head + 1] == "(too narrow to plot)" and not any(map(_is_plot, lines))
