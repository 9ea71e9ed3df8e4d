"""Procedural materials in the debugger: the fragment's formula panel shows the pattern's
recorded numbers, and the filter width overlay colours each pixel by the width of the
fragment written last (oracle: the merge and procedural_samples tables)."""

from __future__ import annotations

import numpy as np
import pytest

import rtgp_lab
from rtgp_lab.tui.data import FrameData
from rtgp_lab.tui.follow import Selection
from rtgp_lab.tui.formulas import explain
from rtgp_lab.tui.model import DebuggerModel
from rtgp_lab.tui.overlays import WIDTH_EDGES, WIDTH_RGB

W, H = 160, 120


@pytest.fixture(scope="module")
def procedural() -> tuple[FrameData, dict[str, np.ndarray]]:
    trace = rtgp_lab.render(rtgp_lab.load_scene("procedural"), W, H, trace="fragments").trace
    return FrameData.from_trace(trace, "procedural"), dict(trace.table("procedural_samples"))


def test_formula_panel_shows_the_pattern(procedural) -> None:
    data, table = procedural
    model = DebuggerModel(data)
    marble = next(i for i, m in enumerate(data.scene.meshes) if m.name == "marble")
    r = int(np.flatnonzero(table["draw_id"] == marble)[10])
    model.select(Selection("frag", int(table["frag_id"][r])))
    text = explain(model).plain
    assert "pattern marble in object space" in text
    assert f"{table['width'][r]:.5f}" in text
    assert f"{table['mask'][r]:.4f}" in text
    assert "octaves" in text and "colour = lambert(N, X, base · pattern)" in text


def test_filter_width_overlay(procedural) -> None:
    data, table = procedural
    model = DebuggerModel(data)
    model.goto(model.timeline.position("fragments", data.n_rows("fragments") - 1))
    model.set_overlay("filter width")
    img = model.image()
    merge, f = data.tables["merge"], data.tables["fragments"]
    last = np.full(W * H, -1)
    written = merge["frag_id"][merge["written"]]
    last[(H - 1 - f["y"][written]) * W + f["x"][written]] = written
    width = np.full(len(f["frag_id"]), np.nan)
    width[table["frag_id"]] = table["width"]
    pix = np.flatnonzero(last >= 0)
    w = width[last[pix]]
    expected = WIDTH_RGB[np.searchsorted(WIDTH_EDGES, w, side="right")]
    got = img.reshape(-1, 3)[pix]
    assert np.array_equal(got, expected)
    assert len(np.unique(np.searchsorted(WIDTH_EDGES, w, side="right"))) >= 3
    assert model.painter.legend("filter width")
