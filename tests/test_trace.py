"""Traces: determinism, save/load, queries and exact replay; corrupt files are clear errors."""

from __future__ import annotations

import json
import zipfile

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import rtgp_lab
from rtgp_lab.pipeline.rules import GL
from rtgp_lab.trace import Trace, TraceError
from rtgp_lab.trace.schema import DERIVED
from rtgp_lab.trace.store import read_trace, write_trace

W, H = 160, 120


@pytest.fixture(scope="module")
def default_scene():
    return rtgp_lab.load_scene("default")


@pytest.fixture(scope="module")
def full(default_scene):
    return rtgp_lab.render(default_scene, W, H, trace="fragments").trace


@pytest.fixture(scope="module")
def counters_only(default_scene):
    return rtgp_lab.render(default_scene, W, H, trace="counters").trace


def test_two_renders_save_byte_identical_traces(default_scene, tmp_path):
    """bytes(save(render(s))) = bytes(save(render(s))) at every level."""
    for level in ("counters", "primitives", "fragments"):
        a, b = tmp_path / f"a_{level}.npz", tmp_path / f"b_{level}.npz"
        rtgp_lab.render(default_scene, W, H, trace=level).trace.save(a)
        rtgp_lab.render(default_scene, W, H, trace=level).trace.save(b)
        assert a.read_bytes() == b.read_bytes()


def _assert_same(a, b, where="meta"):
    """Nested dicts/lists equal, numpy arrays bit-identical with the same dtype and shape."""
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        assert isinstance(a, np.ndarray) and isinstance(b, np.ndarray), where
        assert a.dtype == b.dtype and a.shape == b.shape, where
        np.testing.assert_array_equal(a, b, err_msg=where)
    elif isinstance(a, dict):
        assert isinstance(b, dict) and a.keys() == b.keys(), where
        for k in a:
            _assert_same(a[k], b[k], f"{where}.{k}")
    elif isinstance(a, list | tuple):
        assert isinstance(b, list | tuple) and len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            _assert_same(x, y, f"{where}[{i}]")
    else:
        assert a == b, where


def test_save_load_round_trip(full, tmp_path):
    """load(save(t)) has the same metadata (mesh arrays bit-identical, stored as .npy
    members rather than JSON text) and bit-identical columns, the derived ones (not in the
    file) recomputed from the scene equal to those of the rendered frame."""
    path = tmp_path / "t.npz"
    full.save(path)
    back = rtgp_lab.load_trace(path)
    _assert_same(back.meta, full.meta)
    positions = full.meta["scene"]["mesh"][0]["positions"]
    assert isinstance(positions, np.ndarray) and positions.dtype == np.float64
    with zipfile.ZipFile(path) as zf:
        assert "meta/scene/mesh/0/positions.npy" in zf.namelist()
        assert json.loads(zf.read("meta.json"))["scene"]["mesh"][0]["positions"] == {
            "$npy": "meta/scene/mesh/0/positions.npy"
        }
        stored = {n.removeprefix("fragments/") for n in zf.namelist()}
    # (the colours of a lit frame are stored: test_an_unlit_frame_trace_derives_its_colours)
    derived = {f"{c}.npy" for c in DERIVED["fragments"] if not c.startswith("color_")}
    assert not derived & stored and {"z.npy", "color_r.npy"} <= stored
    for name in full.table_names:
        assert list(back.table(name)) == list(full.table(name))
        for col, values in full.table(name).items():
            back_values = back.table(name)[col]
            assert back_values.dtype == values.dtype, (name, col)
            np.testing.assert_array_equal(back_values, values)


def test_derived_columns_need_the_pipeline_and_check_the_file(full, tmp_path):
    """Trace.load alone cannot compute the derived columns and says how to get them; a
    file whose fragments are not the scene's (a changed depth) is reported as corrupt."""
    path = tmp_path / "t.npz"
    full.save(path)
    alone = Trace.load(path)
    assert len(alone.table("fragments")["z"]) == len(full.table("fragments")["z"])
    for column in ("lam0", "x"):
        with pytest.raises(TraceError, match=r"rtgp_lab\.load_trace"):
            alone.table("fragments")[column]
    meta, tables = read_trace(path)
    tables["fragments"]["z"] = tables["fragments"]["z"] + np.float32(1e-3)
    write_trace(tmp_path / "bad.npz", meta, tables)
    with pytest.raises(TraceError, match="corrupt"):
        rtgp_lab.load_trace(tmp_path / "bad.npz").table("fragments")["p0"]
    # A fragment fewer than the scene rasterizes to: its rows cannot be placed.
    meta, tables = read_trace(path)
    for name in ("fragments", "merge"):
        tables[name] = {c: v[:-1] for c, v in tables[name].items()}
    write_trace(tmp_path / "short.npz", meta, tables)
    with pytest.raises(TraceError, match=r"holds \d+ fragments and its scene rasterizes to "
                                         r"\d+; the trace is corrupt"):  # fmt: skip
        rtgp_lab.load_trace(tmp_path / "short.npz").table("merge")["y"]


def test_an_unfiltered_trace_leaves_positions_to_rasterization(default_scene, full, tmp_path):
    """An unfiltered trace's file has no piece_id, x, y members: its rows are every fragment
    in primitive order, and rasterization says which piece and pixel each is, rendered or
    loaded. They equal what a trace filtered by an ROI of the whole frame stores (the
    recording driver's own fragments, row for row), and merge's x, y are the fragments'."""
    path = tmp_path / "t.npz"
    full.save(path)
    with zipfile.ZipFile(path) as zf:
        names = set(zf.namelist())
    assert not {"fragments/piece_id.npy", "fragments/x.npy", "fragments/y.npy",
                "merge/x.npy", "merge/y.npy"} & names  # fmt: skip
    whole = rtgp_lab.render(default_scene, W, H, trace="fragments", roi=(0, 0, W, H)).trace
    whole.save(tmp_path / "whole.npz")
    with zipfile.ZipFile(tmp_path / "whole.npz") as zf:
        assert {"fragments/piece_id.npy", "fragments/x.npy", "merge/y.npy"} <= set(zf.namelist())
    stored = whole.table("fragments")
    for trace in (full, rtgp_lab.load_trace(path)):
        f, m = trace.table("fragments"), trace.table("merge")
        assert m["x"] is f["x"] and m["y"] is f["y"]
        for column in ("piece_id", "x", "y", "z", "row", "p0", "p2"):
            assert f[column].dtype == stored[column].dtype, column
            np.testing.assert_array_equal(f[column], stored[column], err_msg=column)


def test_row_numbers_are_stored_only_by_a_filtered_trace(default_scene, full, tmp_path):
    """An unfiltered trace's rows are its fragments in order: its file has no frag_id
    member, and its fragments and merge tables read frag_id as 0..n−1 (int64), rendered
    or loaded. A filtered trace's rows are some of the fragments: it stores their ids,
    which name the same fragments (pixel, depth, piece) in the unfiltered trace."""
    path = tmp_path / "t.npz"
    full.save(path)
    with zipfile.ZipFile(path) as zf:
        assert not {"fragments/frag_id.npy", "merge/frag_id.npy"} & set(zf.namelist())
    n = len(full.table("fragments")["x"])
    for trace in (full, Trace.load(path)):
        for name in ("fragments", "merge"):
            assert "frag_id" in list(trace.table(name))
            ids = trace.table(name)["frag_id"]
            assert ids.dtype == np.int64
            np.testing.assert_array_equal(ids, np.arange(n))
    part = rtgp_lab.render(default_scene, W, H, trace="fragments", roi=(40, 30, 60, 50)).trace
    part.save(tmp_path / "roi.npz")
    with zipfile.ZipFile(tmp_path / "roi.npz") as zf:
        assert {"fragments/frag_id.npy", "merge/frag_id.npy"} <= set(zf.namelist())
    ids = part.table("fragments")["frag_id"]
    assert 0 < len(ids) < n and ids[-1] >= len(ids)  # some fragments: not the row numbers
    np.testing.assert_array_equal(part.table("merge")["frag_id"], ids)
    for column in ("x", "y", "z", "piece_id"):
        np.testing.assert_array_equal(part.table("fragments")[column],
                                      full.table("fragments")[column][ids])  # fmt: skip


@settings(max_examples=25)
@given(st.integers(0, W - 1), st.integers(0, H - 1))
def test_replayed_pixel_history_equals_full_trace_history(full, counters_only, x, y):
    """history_replayed(x, y) from a counters trace = history from the full fragments trace."""
    assert counters_only.pixel_history(x, y) == full.pixel_history(x, y)


def test_pixel_history_explains_the_final_colour(default_scene, full):
    """The last written fragment's colour_after is the pixel's colour; a depth-failed fragment
    leaves the colour unchanged; the stored depth only decreases under depth test less."""
    frame = rtgp_lab.render(default_scene, W, H)
    overlaps = np.argwhere(frame.overdraw >= 2)
    assert len(overlaps) > 0
    checked = 0
    for row, col in overlaps[:: max(1, len(overlaps) // 50)]:
        history = full.pixel_history(int(col), int(row))
        written = [e for e in history if e.written]
        assert written, "an overdrawn pixel has written fragments"
        assert written[-1].color_after == tuple(int(v) for v in frame.color[row, col])
        for e in history:
            if not e.depth_pass:
                assert e.color_after == e.color_before
            else:
                assert e.depth < e.depth_before
        checked += 1
    assert checked > 0


def test_roi_limits_what_is_stored_not_what_is_drawn(default_scene):
    """The ROI trace stores only fragments inside it; the image is the same as untraced."""
    roi = (40, 30, 60, 50)
    frame = rtgp_lab.render(default_scene, W, H, trace="fragments", roi=roi)
    plain = rtgp_lab.render(default_scene, W, H)
    np.testing.assert_array_equal(frame.color, plain.color)
    f = frame.trace.table("fragments")
    assert len(f["x"]) > 0
    assert ((f["x"] >= 40) & (f["x"] < 60) & (f["row"] >= 30) & (f["row"] < 50)).all()
    # Outside the ROI the history is replayed, and still right.
    full = rtgp_lab.render(default_scene, W, H, trace="fragments").trace
    assert frame.trace.pixel_history(80, 70) == full.pixel_history(80, 70)


def test_prim_filter_limits_tables(default_scene, full):
    frame = rtgp_lab.render(default_scene, W, H, trace="fragments", prims=(3, 5))
    for name in ("primitives", "setup", "fragments"):
        assert set(np.unique(frame.trace.table(name)["prim_id"])) <= {3, 5}


def test_vertex_journey_follows_the_spaces(full):
    """window = viewport(ndc), ndc = clip.xyz / clip.w for a vertex in front of the camera."""
    v = full.table("vertices")
    k = int(np.flatnonzero(v["clip_w"] > 0)[0])
    j = full.vertex_journey(int(v["vertex_id"][k]))
    clip = np.array(j["clip"])
    ndc = clip[:3] / clip[3]
    np.testing.assert_allclose(j["ndc"], ndc, rtol=1e-6)
    np.testing.assert_allclose(j["window"][0], (ndc[0] + 1) * W / 2, rtol=1e-6)
    assert j["triangles"]


def test_triangle_journey_of_a_clipped_triangle(full):
    p = full.table("primitives")
    clipped = int(p["prim_id"][p["status"] == 1][0])
    j = full.triangle_journey(clipped)
    assert j["status"] == "clipped"
    assert any(v["vertex_id"] == -1 for v in j["clip_vertices"])
    assert len(j["pieces"]) >= 1


@pytest.mark.parametrize(
    ("content", "message"),
    [
        (b"", "not a trace file or truncated"),
        (b"PK\x03\x04garbage", "not a trace file or truncated"),
        (b"hello world", "not a trace file or truncated"),
    ],
)
def test_corrupt_files_are_clear_errors(tmp_path, content, message):
    path = tmp_path / "bad.npz"
    path.write_bytes(content)
    with pytest.raises(TraceError, match=message) as info:
        Trace.load(path)
    assert str(path) in str(info.value)


def test_truncated_trace_is_a_clear_error(full, tmp_path):
    path = tmp_path / "t.npz"
    full.save(path)
    data = path.read_bytes()
    cut = tmp_path / "cut.npz"
    cut.write_bytes(data[: len(data) // 2])
    with pytest.raises(TraceError, match=r"cut\.npz"):
        Trace.load(cut)


def _rewrite(src, dst, drop=(), replace=None):
    """Copy the trace zip ``src`` to ``dst`` without the members ``drop``, with the members
    of ``replace`` (name -> bytes) swapped in."""
    replace = replace or {}
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w") as zout:
        for name in zin.namelist():
            if name not in drop:
                zout.writestr(name, replace.get(name, zin.read(name)))


def test_missing_or_corrupt_metadata_arrays_are_clear_errors(counters_only, tmp_path):
    path = tmp_path / "t.npz"
    counters_only.save(path)
    member = "meta/scene/mesh/0/positions.npy"
    gone = tmp_path / "gone.npz"
    _rewrite(path, gone, drop=(member,))
    with pytest.raises(
        TraceError, match=f"gone.npz: meta.json refers to a missing member '{member}'"
    ):
        Trace.load(gone)
    bad = tmp_path / "bad.npz"
    _rewrite(path, bad, replace={member: b"not an npy file"})
    with pytest.raises(TraceError, match=f"bad.npz: member '{member}' is not a valid array"):
        Trace.load(bad)


def test_foreign_and_future_files_are_refused(tmp_path):
    foreign = tmp_path / "foreign.npz"
    np.savez(foreign, a=np.arange(3))
    with pytest.raises(TraceError, match=r"no meta\.json"):
        Trace.load(foreign)
    future = tmp_path / "future.npz"
    with zipfile.ZipFile(future, "w") as zf:
        zf.writestr("meta.json", json.dumps({"format": "rtgp-trace", "schema_version": 999}))
    with pytest.raises(TraceError, match="version 999 is not supported"):
        Trace.load(future)
    with pytest.raises(TraceError, match="no such trace file"):
        Trace.load(tmp_path / "missing.npz")


def test_loaded_trace_replays_from_its_own_metadata(counters_only, full, tmp_path):
    """A saved counters trace, loaded in isolation, rebuilds its scene from the file and
    replays pixel histories equal to the full trace's."""
    path = tmp_path / "c.npz"
    counters_only.save(path)
    loaded = rtgp_lab.load_trace(path)
    for x, y in ((80, 60), (40, 90), (120, 30)):
        assert loaded.pixel_history(x, y) == full.pixel_history(x, y)
    # Trace.load alone does not know the pipeline: a replay says how to get one.
    with pytest.raises(TraceError, match=r"rtgp_lab\.load_trace"):
        Trace.load(path).pixel_history(80, 60)


@pytest.mark.parametrize("name", ["textured", "procedural", "default"])
def test_runs_of_pieces_record_the_same_trace(name, monkeypatch):
    """The recording driver takes the pieces a run at a time and joins the runs' columns:
    cut into runs of a few pixels, a trace (fragment ids, merge records, texture and
    procedural samples) is the same bits as one run of every piece."""
    import rtgp_lab.pipeline.frame as frame_module

    scene = rtgp_lab.load_scene(name)
    whole = rtgp_lab.render(scene, 96, 72, trace="fragments").trace
    monkeypatch.setattr(frame_module, "RUN_PIXELS", 64)
    geometry = frame_module._geometry(scene, 96, 72, GL, None, {})
    assert len(frame_module._runs(geometry.st, 64)) > 3
    cut = rtgp_lab.render(scene, 96, 72, trace="fragments").trace
    assert cut.table_names == whole.table_names
    for table in whole.table_names:
        for column, values in whole.table(table).items():
            np.testing.assert_array_equal(cut.table(table)[column], values, f"{table}.{column}")


def test_a_filtered_trace_keeps_the_texture_samples_of_its_rows(monkeypatch):
    """With the ROI (or prims) filter, the texture_samples rows are those of the kept
    fragments, also in a run that starts after other fragments (ids not from 0)."""
    import rtgp_lab.pipeline.frame as frame_module

    monkeypatch.setattr(frame_module, "RUN_PIXELS", 64)  # many runs
    scene = rtgp_lab.load_scene("textured")
    roi = (20, 30, 70, 60)
    cut = rtgp_lab.render(scene, 96, 72, trace="fragments", roi=roi).trace
    full = rtgp_lab.render(scene, 96, 72, trace="fragments").trace
    f, s = cut.table("fragments"), cut.table("texture_samples")
    assert len(s["frag_id"]) > 0 and np.array_equal(np.sort(s["frag_id"]), np.sort(f["frag_id"]))
    whole = full.table("texture_samples")
    rows = np.searchsorted(whole["frag_id"], s["frag_id"])
    for column, values in s.items():
        np.testing.assert_array_equal(values, whole[column][rows], column)


def test_an_unlit_frame_trace_derives_its_colours(full, tmp_path):
    """The trace of a frame without lit or mapped draws (the 20 blended layers) leaves its
    float colours out: each is its vertex colour at its weights. Derived, rendered or
    loaded, they equal what the recording driver stores for a trace filtered by an ROI of
    the whole frame, bit for bit. A lit frame's trace (``default``) stores them, and a file
    of it without them is corrupt."""
    layers = rtgp_lab.load_scene("layers")
    w, h = 64, 48
    trace = rtgp_lab.render(layers, w, h, trace="fragments").trace
    path = tmp_path / "layers.npz"
    trace.save(path)
    with zipfile.ZipFile(path) as zf:
        assert not any(n.startswith("fragments/color_") for n in zf.namelist())
    whole = rtgp_lab.render(layers, w, h, trace="fragments", roi=(0, 0, w, h)).trace
    stored = whole.table("fragments")
    assert "color_r" in whole._tables["fragments"]
    for t in (trace, rtgp_lab.load_trace(path)):
        for c in "rgba":
            column = t.table("fragments")[f"color_{c}"]
            assert column.dtype == np.float64
            np.testing.assert_array_equal(column, stored[f"color_{c}"])
    lit = tmp_path / "default.npz"
    full.save(lit)
    meta, tables = read_trace(lit)
    assert "color_r" in tables["fragments"]
    tables["fragments"] = {k: v for k, v in tables["fragments"].items()
                           if not k.startswith("color_")}  # fmt: skip
    write_trace(tmp_path / "no_colours.npz", meta, tables)
    with pytest.raises(TraceError, match="lacks columns color_r"):
        rtgp_lab.load_trace(tmp_path / "no_colours.npz").table("fragments")["color_g"]
