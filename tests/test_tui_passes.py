"""A multi-pass frame in the debugger: the navigator lists the shadow map's depth pass and
the frame, choosing a pass shows its own stages, tables and overlays (oracle: the pass's
trace), choosing the frame comes back, and a shadowed fragment's formula shows its
lookup."""

from __future__ import annotations

import asyncio

import numpy as np

import rtgp_lab
from rtgp_lab.study.shadow_bias import with_shadow
from rtgp_lab.tui.app import DebuggerApp
from rtgp_lab.tui.data import FrameData
from rtgp_lab.tui.follow import Selection
from rtgp_lab.tui.formulas import explain
from rtgp_lab.tui.model import DebuggerModel
from rtgp_lab.tui.overlays import OVERLAYS
from rtgp_lab.tui.widgets.stage_nav import StageNavigator


def _debugger(trace, title: str) -> tuple[DebuggerModel, DebuggerApp]:
    """The debugger's model of a multi-pass trace (its passes listed) and its app."""
    model = DebuggerModel(FrameData.from_trace(trace, title))
    model.passes = list(trace.passes)
    return model, DebuggerApp(model=model)


def test_navigator_lists_and_shows_every_pass() -> None:
    scene = with_shadow(rtgp_lab.load_scene("shadow_spot"), size=64)
    trace = rtgp_lab.render(scene, 64, 48, trace="fragments").trace
    model, app = _debugger(trace, "shadow_spot")

    async def run() -> None:
        async with app.run_test(size=(100, 30)) as pilot:
            await pilot.pause()
            keys = [line.key for line in app.nav_lines() if line.key]
            assert keys[:2] == ["pass:0", "pass:frame"]
            assert any("depth light 0" in line.text for line in app.nav_lines())
            app.post_message(StageNavigator.Chosen("pass:0"))
            await pilot.pause()
            shown = app.model
            assert shown is not model and shown.data.width == 64
            frags = trace.passes[0].table("fragments")
            assert np.array_equal(shown.data.tables["fragments"]["frag_id"], frags["frag_id"])
            for overlay in OVERLAYS:  # every overlay draws the pass
                shown.overlay = overlay
                assert shown.image().shape == (64, 64, 3)
            assert "shadow pass" in app.title
            app.post_message(StageNavigator.Chosen("pass:frame"))
            await pilot.pause()
            assert app.model is model and app.shown_pass is None
            # a shadowed fragment's formula shows its lookup (oracle: the shadow table)
            s = trace.table("shadow")
            r = int(np.flatnonzero(s["visibility"] == 0)[0])
            model.select(Selection("frag", int(s["frag_id"][r])))
            text = explain(model).plain
            assert f"texel ({int(s['texel_i'][r])}, {int(s['texel_j'][r])})" in text
            assert f"{float(s['compared'][r]):.7f} > D = {float(s['stored'][r]):.7f}" in text
            assert f"(0 of {int(s['taps'][r])} taps lit) → s = 0" in text

    asyncio.run(run())


def test_navigator_lists_declared_passes_in_draw_order() -> None:
    """render_to_texture: the colour pass, the frame, the post pass (oracle: the scene's
    passes and the sections' own traces); every overlay draws each."""
    scene = rtgp_lab.load_scene("render_to_texture")
    trace = rtgp_lab.render(scene, 80, 60, trace="fragments").trace
    model, app = _debugger(trace, "render_to_texture")

    async def run() -> None:
        async with app.run_test(size=(100, 30)) as pilot:
            await pilot.pause()
            lines = [line for line in app.nav_lines() if (line.key or "").startswith("pass:")]
            assert [(line.text, line.key) for line in lines] == [
                ("0 color camera", "pass:0"), ("1 frame", "pass:frame"), ("2 post fog", "pass:1")
            ]  # fmt: skip
            for k, (w, h) in enumerate([(128, 96), (80, 60)]):
                app.post_message(StageNavigator.Chosen(f"pass:{k}"))
                await pilot.pause()
                shown = app.model
                assert shown is not model and (shown.data.width, shown.data.height) == (w, h)
                frags = trace.passes[k].table("fragments")
                assert np.array_equal(shown.data.tables["fragments"]["frag_id"], frags["frag_id"])
                for overlay in OVERLAYS:
                    shown.overlay = overlay
                    assert shown.image().shape == (h, w, 3)
            assert "post pass fog" in app.title
            # a post fragment's formula shows its effect (oracle: the post table)
            post = trace.passes[1].table("post")
            shown.select(Selection("frag", int(post["frag_id"][0])))
            text = explain(shown).plain
            assert f"z = texelFetch(depth, (x, y)).r = {float(post['depth'][0]):.7f}" in text
            assert f"f = exp(−ρ·d) = {float(post['factor'][0]):.6f}" in text
            app.post_message(StageNavigator.Chosen("pass:frame"))
            await pilot.pause()
            assert app.model is model

    asyncio.run(run())


def test_navigator_shows_a_gbuffer_pass_with_its_gbuffer_overlays() -> None:
    """A gbuffer pass's section is a deferred frame's trace: the navigator lists it, and it
    has the four G-buffer overlays, which paint exactly the pixels its draws wrote (oracle:
    the section's merge table)."""
    from test_passes import _gbuffer_scene

    from rtgp_lab.tui.overlays import GBUFFER_OVERLAYS, NO_GBUFFER_RGB

    trace = rtgp_lab.render(_gbuffer_scene("cam.normal"), 64, 48, trace="fragments").trace
    model, app = _debugger(trace, "gbuffer")
    merge = trace.passes[0].table("merge")
    written = np.asarray(merge["written"], bool)
    pixels = np.unique(np.asarray(merge["y"])[written] * 64 + np.asarray(merge["x"])[written])

    async def run() -> None:
        async with app.run_test(size=(100, 30)) as pilot:
            await pilot.pause()
            lines = [line for line in app.nav_lines() if (line.key or "").startswith("pass:")]
            assert [(line.text, line.key) for line in lines] == [
                ("0 gbuffer cam", "pass:0"), ("1 frame", "pass:frame")]  # fmt: skip
            app.post_message(StageNavigator.Chosen("pass:0"))
            await pilot.pause()
            shown = app.model
            assert shown is not model and set(GBUFFER_OVERLAYS) <= set(shown.painter.modes)
            for overlay in GBUFFER_OVERLAYS:
                shown.overlay = overlay
                image = shown.image()
                assert image.shape == (48, 64, 3)
                assert (image != NO_GBUFFER_RGB).any(-1).sum() == len(pixels), overlay

    asyncio.run(run())


def test_an_ssao_fragment_formula_shows_its_occlusion() -> None:
    """An ssao post fragment's formula: f = 1 − AO and colour = f·c (oracle: the post
    table)."""
    from test_passes import BRDF_MESHES, CAMERA, LIGHT, STATE

    from rtgp_lab.scene import scene_from_dict

    passes = [{"name": "g", "kind": "gbuffer", "size": [32, 24]},
              {"name": "ao", "kind": "post", "effect": "ssao", "gbuffer": "g"}]  # fmt: skip
    scene = scene_from_dict({"camera": CAMERA, "mesh": BRDF_MESHES, "light": LIGHT,
                             "state": STATE, "pass": passes})  # fmt: skip
    trace = rtgp_lab.render(scene, 32, 24, trace="fragments").trace
    model = DebuggerModel(FrameData.from_trace(trace.passes[1], "ao"))
    post = trace.passes[1].table("post")
    r = int(np.argmin(post["factor"]))
    model.select(Selection("frag", int(post["frag_id"][r])))
    text = explain(model).plain
    assert "post effect ssao" in text and "colour = f·c (alpha c.a)" in text
    assert f"f = 1 − AO(x, y) = {float(post['factor'][r]):.6f}" in text
