"""Texturing in the debugger: the texturing stage, following a fragment to its sample, the
λ level overlay, the texture view's footprint geometry and the texture screen (pilot).

Oracles are computed here from the trace tables (texture_samples, merge, fragments) and the
texture's level sizes, not from the debugger's own derived columns:
    footprint corners = (u·w_k, v·h_k) − wrap shift ± ½·(∂u/∂x·w_k, ∂v/∂x·h_k)
                        ± ½·(∂u/∂y·w_k, ∂v/∂y·h_k)
    overlay colour at p = level colour of the last written fragment at p (merge table),
                        blended between its recorded level_a and level_b by its weight
"""

from __future__ import annotations

import asyncio
from collections.abc import Awaitable, Callable

import numpy as np
import pytest
from textual.pilot import Pilot

import rtgp_lab
from rtgp_lab.texture.patterns import LEVEL_RGB
from rtgp_lab.texture.sampler import wrap
from rtgp_lab.tui.app import DebuggerApp
from rtgp_lab.tui.data import FrameData
from rtgp_lab.tui.follow import Selection
from rtgp_lab.tui.formulas import explain
from rtgp_lab.tui.model import DebuggerModel
from rtgp_lab.tui.overlays import MAGNIFIED_RGB, OVERLAYS
from rtgp_lab.tui.screens.help_screen import HelpScreen
from rtgp_lab.tui.screens.texture_screen import TextureScreen
from rtgp_lab.tui.table_source import ViewSource
from rtgp_lab.tui.texture_view import TextureView
from rtgp_lab.tui.widgets.formula_panel import FormulaPanel
from rtgp_lab.tui.widgets.framebuffer_view import FramebufferView
from rtgp_lab.tui.widgets.level_view import LevelView
from rtgp_lab.tui.widgets.mip_chain import MipChain

W, H = 160, 120
Body = Callable[[Pilot, DebuggerApp], Awaitable[None]]


def frame_data(name: str) -> tuple[FrameData, dict[str, np.ndarray]]:
    trace = rtgp_lab.render(rtgp_lab.load_scene(name), W, H, trace="fragments").trace
    return FrameData.from_trace(trace, name), dict(trace.table("texture_samples"))


@pytest.fixture(scope="module")
def textured():
    return frame_data("textured")


@pytest.fixture(scope="module")
def levels():
    return frame_data("textured_levels")


@pytest.fixture(scope="module")
def untextured():
    return FrameData.from_trace(
        rtgp_lab.render(rtgp_lab.load_scene("default"), W, H, trace="fragments").trace, "default"
    )


def drive(app: DebuggerApp, body: Body, size: tuple[int, int] = (80, 24)) -> None:
    async def run() -> None:
        async with app.run_test(size=size) as pilot:
            await pilot.pause()
            await body(pilot, app)

    asyncio.run(run())


# The texturing stage ---------------------------------------------------------------------
def test_texturing_rows_are_the_texture_samples_table(textured):
    data, table = textured
    model = DebuggerModel(data)
    model.set_stage("texturing")
    assert model.view.table == "texture_samples"
    assert model.n_rows() == len(table["frag_id"]) > 0
    rows = np.array([0, 1, 57, len(table["frag_id"]) - 1])
    for col in model.view.all_columns:
        assert col.name in table, col.name
        np.testing.assert_array_equal(data.tables["texture_samples"][col.name], table[col.name])
        cells = model.formatter.cells(model.view, col, rows)
        assert all(len(c) == col.width for c in cells), col.name
    frag = model.formatter.cells(model.view, model.view.fixed[0], rows)
    assert [int(c) for c in frag] == [int(table["frag_id"][r]) for r in rows]


def test_an_untextured_frame_has_an_empty_texturing_stage(untextured):
    model = DebuggerModel(untextured)
    model.set_stage("texturing")
    assert model.n_rows() == 0
    assert "no textured draws" in ViewSource(model).title()
    model.move_row(1)  # nothing to select, nothing breaks
    assert model.selection is None
    row, why = model.texture_sample()
    assert row is None and "no textured draws" in why
    model.set_overlay("λ level")
    img = model.image()
    dim = (model.buildup.color[:, :3] // 5).reshape(H, W, 3)
    assert np.array_equal(img, dim)  # nothing textured: every pixel dimmed
    assert "untextured" in model.pixel_lod() or "no fragment" in model.pixel_lod()


def test_following_a_fragment_to_its_sample_and_back(textured):
    data, table = textured
    model = DebuggerModel(data)
    frag = int(table["frag_id"][1234])
    model.set_stage("traversal")
    model.move_row(to=frag)
    assert model.follow(1) and model.stage_key == "texturing"
    assert int(table["frag_id"][model.row]) == frag
    rows = np.arange(len(table["frag_id"]))
    assert list(np.flatnonzero(model.related_mask(rows))) == [model.row]  # one ● row
    model.move_row(0)  # select the sample itself
    assert model.selection == Selection("sample", model.row)
    assert "texture sample" in explain(model).plain
    assert model.follow(-1) and model.stage_key == "traversal" and model.row == frag
    model.set_stage("texturing")
    assert model.follow(1) and model.stage_key == "shading" and model.row == frag
    # Stepping: the texturing table marks the sample of the fragment just done.
    model.goto(model.timeline.position("fragments", frag))
    model.set_stage("texturing")
    assert model.step_row(model.view) == 1234
    assert model.rows_done(model.view) == 1235
    model.move_row(to=2000)
    assert model.step_to_row()
    assert model.timeline.done(model.cursor, "fragments") == int(table["frag_id"][2000]) + 1


def test_sample_formula_shows_the_recorded_numbers(textured, levels):
    data, table = textured
    model = DebuggerModel(data)
    minified = int(
        np.flatnonzero((table["draw_id"] == 0) & (table["level_b"] > table["level_a"]))[0]
    )
    model.select(Selection("sample", minified))
    text = explain(model).plain
    assert f"= {table['rho'][minified]:.4f} texels/px" in text
    assert f"= {table['lam'][minified]:.4f} → minified" in text
    assert f"w = {table['weight'][minified]:.4f}" in text
    assert f"i0 {table['i0_a'][minified]}, i1 {table['i1_a'][minified]}" in text
    assert f"level {table['level_b'][minified]} (" in text and "(1 − w)·c_a + w·c_b" in text
    lt = levels[1]  # its right half: llvmpipe's EWA filter (8x anisotropy)
    aniso = int(np.flatnonzero(lt["ewa_texels"] > 8)[0])
    model = DebuggerModel(levels[0])
    model.select(Selection("sample", aniso))
    text = explain(model).plain
    assert "λ = ½·fastlog2(P_min²)" in text and "EWA, elliptical weighted average" in text
    for c in "abcf":
        assert f"= {lt[f'ewa_{c}'][aniso]:.3f}" in text
    assert f"{lt['ewa_texels'][aniso]} texels weighted" in text
    assert f"Σ w = {lt['ewa_sum_w'][aniso]:.4f}" in text
    assert f"wrapped i {lt['i0_a'][aniso]}..{lt['i1_a'][aniso]}" in text
    model = DebuggerModel(data)
    model.select(Selection("frag", int(table["frag_id"][5])))
    assert "texel = sample(texture, uv, ∂uv)" in explain(model).plain


# The λ level overlay ---------------------------------------------------------------------
def expected_lod_image(data: FrameData, table: dict[str, np.ndarray], done: int) -> np.ndarray:
    """The overlay computed from the merge table and the recorded levels (module docstring),
    after ``done`` fragments; pixels of the floor half without mipmaps are left black."""
    m = data.tables["merge"]
    written = np.flatnonzero(m["written"][:done])
    pix = (H - 1 - m["y"][written].astype(np.int64)) * W + m["x"][written]
    last = np.full(W * H, -1)
    np.maximum.at(last, pix, written)  # frag ids grow in merge order: the max is the last
    out = np.zeros((W * H, 3))
    sample = np.full(W * H, -1)
    has = last >= 0
    sample[has] = np.searchsorted(table["frag_id"], last[has])
    ok = has & (sample < len(table["frag_id"]))
    ok[ok] &= table["frag_id"][sample[ok]] == last[ok]
    s = sample[ok]
    a, b, w = table["level_a"][s], table["level_b"][s], table["weight"][s][:, None]
    rgb = LEVEL_RGB[a] * (1 - w) + LEVEL_RGB[b] * w
    rgb[table["magnified"][s]] = MAGNIFIED_RGB
    rgb[table["draw_id"][s] == 1] = 0  # no mipmaps: λ' is not the level read
    out[ok] = rgb
    return np.rint(out).reshape(H, W, 3)


@pytest.mark.parametrize("fraction", [1.0, 0.4])
def test_lod_overlay_colours_the_level_written_last(textured, fraction):
    data, table = textured
    model = DebuggerModel(data)
    done = int(fraction * data.n_rows("fragments"))
    model.goto(model.timeline.position("fragments", done - 1))
    model.set_overlay("λ level")
    img = model.image().astype(np.int64)
    expected = expected_lod_image(data, table, done)
    check = expected.sum(axis=2) > 0
    assert check.sum() > 1000
    diff = np.abs(img - expected).max(axis=2)
    assert diff[check].max() <= 1  # rounding of the blend
    # Everything else: untextured pixels are the colour dimmed to a fifth.
    untextured = model.buildup.prim.reshape(H, W) < 0
    colour = model.buildup.color[:, :3].reshape(H, W, 3)
    assert np.array_equal(img[untextured], colour[untextured] // 5)
    assert "λ'" in model.pixel_value() or "untextured" in model.pixel_value()
    legend = model.painter.legend("λ level")
    assert [label for label, _ in legend[1:9]] == ["mag", *map(str, range(7))]
    assert [rgb for _, rgb in legend[2:9]] == [tuple(c) for c in LEVEL_RGB[:7].tolist()]
    assert all(model.painter.legend(mode) for mode in OVERLAYS)


def test_pixel_lod_names_the_level_at_the_pixel_cursor(textured):
    data, table = textured
    model = DebuggerModel(data)
    k = int(np.flatnonzero((table["draw_id"] == 0) & (table["level_b"] > table["level_a"]))[-1])
    frag = int(table["frag_id"][k])
    f = data.tables["fragments"]
    model.set_pixel(int(f["x"][frag]), int(f["row"][frag]))
    if model.buildup.frag[int(f["row"][frag]) * W + int(f["x"][frag])] == frag:
        text = model.pixel_lod()
        assert f"λ' {table['lam'][k]:.2f}" in text
        assert f"levels {table['level_a'][k]}, {table['level_b'][k]}" in text
    model.set_pixel(0, 0)  # the sky: no fragment
    assert model.pixel_lod() == "no fragment written"


# The texture view's geometry ---------------------------------------------------------------
def oracle_corners(
    table: dict[str, np.ndarray], i: int, w: int, h: int, repeat: bool
) -> tuple[np.ndarray, np.ndarray]:
    """(centre, corners (4, 2)) on a w × h level, computed from the recorded columns."""
    u, v = table["u"][i] * w, table["v"][i] * h
    if repeat:
        u, v = u % w, v % h
    a = np.array([table["dudx"][i] * w, table["dvdx"][i] * h])
    b = np.array([table["dudy"][i] * w, table["dvdy"][i] * h])
    c = np.array([u, v])
    return c, np.array([c + sa * a / 2 + sb * b / 2 for sa in (-1, 1) for sb in (-1, 1)])


def same_points(p: np.ndarray, q: np.ndarray) -> bool:
    return all(np.abs(q - x).max(axis=1).min() < 1e-9 for x in p) and len(p) == len(q)


def test_footprint_corners_equal_the_recorded_derivatives(textured, levels):
    for data, table in (textured, levels):
        rng = np.random.default_rng(3)
        picks = rng.choice(len(table["frag_id"]), 30, replace=False)
        picks = np.append(picks, np.flatnonzero(table["n_probes"] > 1)[:5])
        picks = np.append(picks, np.flatnonzero(table["ewa_texels"] > 0)[:5])
        for i in picks:
            view = TextureView(data, int(i))
            tex, s = view.texture, view.sampler
            for k in {0, int(table["level_a"][i]), int(table["level_b"][i]), tex.n_levels - 1}:
                lh, lw = tex.levels[k].shape[:2]
                fp = view.footprint(k)
                assert fp.size == (lw, lh)
                centre, corners = oracle_corners(table, int(i), lw, lh, s.wrap_s == "repeat")
                np.testing.assert_allclose(fp.centre, centre, atol=1e-9)
                assert same_points(fp.corners, corners), (i, k)
                if fp.read:  # the taps drawn are the ones the sampler recorded
                    name = fp.read
                    assert fp.wrapped == tuple(
                        int(table[f"{c}_{name}"][i]) for c in ("i0", "j0", "i1", "j1")
                    )
                    wi, wj = (
                        wrap(np.array([fp.cell[0]]), lw, s.wrap_s),
                        wrap(np.array([fp.cell[1]]), lh, s.wrap_t),
                    )
                    assert (int(wi[0]), int(wj[0])) == (
                        int(table[f"i0_{name}"][i]),
                        int(table[f"j0_{name}"][i]),
                    )
                if fp.read and table["ewa_texels"][i] > 0:  # the EWA ellipse: pᵀ·M·p = F
                    a, b, c, f = (table[f"ewa_{n}"][i] for n in "abcf")
                    p = fp.ellipse - fp.centre
                    q = a * p[:, 0] ** 2 + b * p[:, 0] * p[:, 1] + c * p[:, 1] ** 2
                    np.testing.assert_allclose(q, f, rtol=1e-9)
                    assert fp.span[0] >= 2 and fp.span[1] >= 2
                n = int(table["n_probes"][i])
                assert len(fp.probes) == n
                if n > 1:  # evenly spaced, centred on uv, (N − 1)/N of the major axis long
                    np.testing.assert_allclose(fp.probes.mean(axis=0), fp.centre, atol=1e-9)
                    length = np.linalg.norm(fp.probes[-1] - fp.probes[0])
                    major = max(np.linalg.norm(fp.axes[0]), np.linalg.norm(fp.axes[1]))
                    longest = length * n / (n - 1)
                    assert longest == pytest.approx(major, rel=1e-6)


def test_texture_view_pictures_and_chain(textured):
    data, table = textured
    i = int(np.flatnonzero((table["draw_id"] == 0) & (table["level_a"] == 2))[0])
    view = TextureView(data, i)
    assert view.level == 2 and view.levels_read() == {2: "a", 3: "b"}
    pic = view.picture(40, 40)
    assert pic.shape == (40, 40, 3) and pic.dtype == np.uint8
    assert (pic == (255, 60, 200)).all(axis=2).any()  # the taps are outlined
    assert (pic == (40, 230, 250)).all(axis=2).any()  # the footprint
    assert view.zoomed(40, 40)  # 16 texels in 40 pixels: zoomed in
    view.toggle_zoom(40, 40)
    assert not view.zoomed(40, 40)
    view.step_level(1)
    assert view.level == 3 and view.footprint().read == "b"
    view.step_level(10)
    assert view.level == view.texture.n_levels - 1 and not view.footprint().read
    view.reset_level()
    assert view.level == 2
    chain = view.chain(16, 20)
    assert [k for k, _ in chain] == list(range(7))
    assert sum(p.shape[0] // 2 for _, p in chain) <= 20
    assert chain[0][1].shape[1] == 2 * chain[1][1].shape[1]  # relative sizes
    lines = view.memory_lines()
    assert lines[0] == "64×64 16.0 KiB" and lines[-1] == "Σ 21.3 KiB = 1.333× level 0"
    view.step_sample(1)
    assert view.row == i + 1


# The texture screen (pilot) --------------------------------------------------------------
def test_texture_screen_keys(textured):
    data, table = textured
    model = DebuggerModel(data)
    app = DebuggerApp(model=model)
    i = int(np.flatnonzero((table["draw_id"] == 0) & (table["level_a"] == 2))[0])

    async def body(pilot: Pilot, app: DebuggerApp) -> None:
        await pilot.press("8")
        model.move_row(to=i)
        await pilot.press("down", "up")  # select sample i through the table
        assert model.selection == Selection("sample", i)
        await pilot.press("t")
        screen = app.screen
        assert isinstance(screen, TextureScreen)
        await pilot.pause()
        level = screen.query_one(LevelView)
        assert str(level.border_title).startswith("level 2 16×16 · read a · zoomed")
        chain = screen.query_one(MipChain)
        text = "\n".join(chain.render_line(y).text for y in range(chain.size.height))
        assert "▶2 16×16 1.0 KiB" in text and "read b, w " in text
        assert "Σ 21.3 KiB = 1.333× level 0" in text
        await pilot.press("right")
        assert screen.view.level == 3 and "read b" in str(level.border_title)
        await pilot.press("right", "right", "right", "right")
        assert screen.view.level == 6 and "not read" in str(level.border_title)
        await pilot.press("r", "z")
        assert screen.view.level == 2 and "whole" in str(level.border_title)
        await pilot.press("n")
        assert screen.view.row == i + 1 and model.selection == Selection("sample", i + 1)
        await pilot.press("t")  # already in the texture view: nothing stacks
        assert app.screen is screen
        await pilot.press("escape")
        assert not isinstance(app.screen, TextureScreen)
        await pilot.pause()
        assert f"texture sample {i + 1}" in app.query_one(FormulaPanel).plain
        assert model.row == i + 1

    drive(app, body, (160, 48))


def test_texture_key_without_a_sample_says_how(untextured, textured):
    app = DebuggerApp(model=DebuggerModel(untextured))

    async def body(pilot: Pilot, app: DebuggerApp) -> None:
        await pilot.press("t")
        assert not isinstance(app.screen, TextureScreen)
        assert "no textured draws" in app.status_line

    drive(app, body)
    model = DebuggerModel(textured[0])
    model.set_pixel(0, 0)  # the sky
    app = DebuggerApp(model=model)

    async def sky(pilot: Pilot, app: DebuggerApp) -> None:
        await pilot.press("t")
        assert not isinstance(app.screen, TextureScreen)
        assert "texturing stage" in (model.message or "")
        model.set_pixel(80, 110)  # the floor near the camera
        await pilot.press("t")  # picks the fragment at the pixel cursor
        assert isinstance(app.screen, TextureScreen)
        frag = int(model.buildup.frag[110 * W + 80])
        assert app.screen.view.frag == frag
        await pilot.press("escape")
        assert not isinstance(app.screen, TextureScreen)
        # With a sample selected, the framebuffer's t still takes the pixel cursor's.
        model.select_sample(0)  # moves the pixel cursor to sample 0's pixel
        app.query_one(FramebufferView).focus()
        await pilot.press("up", "up")
        x, row = model.pixel
        await pilot.press("t")
        assert isinstance(app.screen, TextureScreen)
        assert app.screen.view.frag == int(model.buildup.frag[row * W + x])
        assert app.screen.view.row != 0

    drive(app, sky)


def test_help_and_palette_know_the_texture_view(textured):
    app = DebuggerApp(model=DebuggerModel(textured[0]))

    async def body(pilot: Pilot, app: DebuggerApp) -> None:
        await pilot.press("question_mark")
        assert isinstance(app.screen, HelpScreen)
        rows = {(where, what) for where, _, what in app.screen.rows}
        what = (
            "texture view: the mip chain and the selected sample's footprint "
            "(in the framebuffer: the pixel cursor's)"
        )
        assert ("everywhere", what) in rows
        assert ("texture view", "the level zoomed around the footprint, or the whole level") in rows
        await pilot.press("escape")
        app.model.set_pixel(80, 110)
        await pilot.press("ctrl+p")
        await pilot.pause()
        await pilot.press(*"texture view")
        await pilot.pause(0.3)
        await pilot.press("enter")
        await pilot.pause()
        assert isinstance(app.screen, TextureScreen)

    drive(app, body)
