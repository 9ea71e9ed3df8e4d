"""The streaming driver against the recording driver, and its determinism.

Untraced and ``counters`` frames run ``pipeline/stream.py`` (per band, straight into the
framebuffer); ``fragments`` frames run the recording driver over columnar batches. Both
call the same scalar equations, so

    render(scene, trace="off") == render(scene, trace="fragments")

holds bit for bit for every buffer and counter, on random scenes that exercise every
shading mode, depth function, blend, cull mode, stencil operation and clip plane.
"""

from __future__ import annotations

import json
import os
import platform
import subprocess
import sys
from dataclasses import replace
from unittest import mock

import numba
import numpy as np
import pytest
from hypothesis import given, note
from hypothesis import strategies as st

import rtgp_lab
from rtgp_lab.pipeline import merge, raster, stream
from rtgp_lab.pipeline.rules import RULES
from rtgp_lab.pipeline.threads import SMALL, for_size
from rtgp_lab.scene.model import (
    Camera,
    Light,
    Material,
    Mesh,
    Scene,
    State,
    StencilState,
)
from rtgp_lab.texture.sampler import MAG_FILTERS, MIN_FILTERS, WRAP_MODES, Sampler

BUFFERS = ("color", "depth", "stencil", "prim_id", "overdraw")
W, H = 37, 23  # odd sizes: a partial last band, pixels at both borders

# Clip coordinates within ±3 in x, y, z and w in [-1, 3]: triangles cross every clip plane,
# the eye plane (w <= 0) included; small enough that float32 keeps them exact-ish.
coords = st.floats(-3.0, 3.0, allow_nan=False, width=32)
w_coords = st.floats(-1.0, 3.0, allow_nan=False, width=32)
unit = st.floats(0.0, 1.0, allow_nan=False)
compare = st.sampled_from(["never", "less", "equal", "lequal", "greater", "notequal",
                           "gequal", "always"])  # fmt: skip
stencil_op = st.sampled_from(["keep", "zero", "replace", "incr", "incr_wrap", "decr",
                              "decr_wrap", "invert"])  # fmt: skip


@st.composite
def states(draw: st.DrawFn) -> State:
    stencil = StencilState(
        enabled=draw(st.booleans()),
        func=draw(compare),
        ref=draw(st.integers(0, 3)),
        mask=draw(st.sampled_from([0xFF, 0x03])),
        fail=draw(stencil_op),
        depth_fail=draw(stencil_op),
        depth_pass=draw(stencil_op),
        write_mask=draw(st.sampled_from([0xFF, 0x01])),
    )
    return State(
        cull=draw(st.sampled_from(["none", "back", "front"])),
        depth_test=draw(st.sampled_from(["less", "lequal", "greater", "always", "false"])),
        depth_write=draw(st.booleans()),
        blend=draw(st.sampled_from(["none", "alpha", "additive"])),
        stencil=stencil,
        # (The frame's state clears: untraced, the bands clear their own rows; traced and
        # batched, one pass over the buffers does.)
        clear_color=(0.1, 0.2, 0.3, 1.0),
        clear_depth=draw(st.sampled_from([1.0, 0.5, 0.0])),
        clear_stencil=draw(st.integers(0, 3)),
    )


@st.composite
def meshes(draw: st.DrawFn, index: int) -> Mesh:
    n = draw(st.integers(1, 4))
    corners = np.array(
        [[draw(coords), draw(coords), draw(coords), draw(w_coords)] for _ in range(3 * n)]
    )
    constant = draw(st.booleans())
    if constant:  # the stream's constant-colour shortcut applies to unlit draws
        colors = np.tile([draw(unit), draw(unit), draw(unit), draw(unit)], (3 * n, 1))
    else:
        colors = np.array([[draw(unit) for _ in range(4)] for _ in range(3 * n)])
    shading = draw(st.sampled_from(["unlit", "flat", "gouraud", "lambert", "blinn_phong"]))
    normals = np.array([[draw(coords) for _ in range(3)] for _ in range(3 * n)])
    return Mesh(
        name=f"m{index}",
        positions=corners,
        indices=np.arange(3 * n).reshape(n, 3),
        colors=colors,
        normals=normals,
        material=Material(shading=shading, shininess=draw(st.sampled_from([1.0, 8.0, 32.5]))),
        state=draw(states()),
    )


@st.composite
def scenes(draw: st.DrawFn) -> Scene:
    count = draw(st.integers(1, 4))
    lights = (
        Light("directional", (-1.0, -0.5, -1.0)),
        Light("point", (0.5, 1.0, 2.0), (1.0, 0.8, 0.6), 2.0),
    )[: draw(st.integers(0, 2))]
    # The identity camera: positions are clip coordinates, w included.
    return Scene(
        name="random",
        camera=Camera(np.eye(4), np.eye(4)),
        meshes=tuple(draw(meshes(i)) for i in range(count)),
        lights=lights,
        state=draw(states()),
    )


def _assert_same(a: rtgp_lab.Frame, b: rtgp_lab.Frame) -> None:
    for name in BUFFERS:
        x, y = getattr(a, name), getattr(b, name)
        assert np.array_equal(x, y), f"{name}: {(x != y).sum()} pixels differ"
    assert a.counters == b.counters


@given(scene=scenes(), rules=st.sampled_from(sorted(RULES)))
def test_streamed_frame_equals_the_recorded_frame(scene, rules):
    """render(trace=off) == render(trace=fragments), every buffer and counter, bit for bit."""
    note(f"rules {rules}")
    streamed = rtgp_lab.render(scene, W, H, trace="off", rules=RULES[rules])
    recorded = rtgp_lab.render(scene, W, H, trace="fragments", rules=RULES[rules])
    _assert_same(streamed, recorded)
    fragments = recorded.trace.table("fragments")
    assert streamed.counters["fragments"] == len(fragments["frag_id"])


@given(scene=scenes(), x=st.integers(0, W - 1), y=st.integers(0, H - 1))
def test_pixel_replay_of_random_scenes_equals_the_full_history(scene, x, y):
    """A counters trace replays one pixel scissored, clipping and setting up only the
    triangles whose window box comes within two pixels of it (assemble.outside_scissor);
    the history equals the full fragments trace's, on scenes with every clip plane and
    w < 0 corner."""
    full = rtgp_lab.render(scene, W, H, trace="fragments").trace
    light = rtgp_lab.render(scene, W, H, trace="counters").trace
    assert light.pixel_history(x, y) == full.pixel_history(x, y)


@given(
    wrap=st.sampled_from(WRAP_MODES),
    mag=st.sampled_from(MAG_FILTERS),
    minf=st.sampled_from(MIN_FILTERS),
    bias=st.floats(-3.0, 3.0),
    aniso=st.sampled_from([1.0, 4.0]),
    precision=st.sampled_from(["llvmpipe", "float"]),
    lod=st.sampled_from(["llvmpipe", "exact"]),
    shading=st.sampled_from(["unlit", "flat", "gouraud", "lambert", "blinn_phong"]),
)
def test_streamed_textures_equal_the_recorded_ones(
    wrap, mag, minf, bias, aniso, precision, lod, shading
):
    """The streaming kernel samples textures in-kernel (texture/kernel.py) exactly as the
    recording driver's batches: every wrap mode, filter, bias, probes, both precisions,
    under every shading mode, on a floor that runs from magnified to far minified. Its
    trace (the texture_samples the kernel records: uv, derivatives, helpers, λ, levels,
    taps, values) is the batches' trace, table for table and byte for byte."""
    note(f"{wrap} {mag} {minf} bias {bias} aniso {aniso} {precision} {lod} {shading}")
    sampler = Sampler(wrap_s=wrap, wrap_t="repeat" if wrap == "clamp_to_border" else wrap,
                      mag_filter=mag, min_filter=minf, lod_bias=bias, max_anisotropy=aniso,
                      aniso_filter="probes", precision=precision, lod=lod,
                      border_color=(0.2, 0.4, 0.6, 0.8))  # fmt: skip
    base = rtgp_lab.load_scene("textured")
    meshes = tuple(
        replace(m, material=replace(m.material, shading=shading, texture=replace(
            m.material.texture, sampler=sampler)))
        for m in base.meshes
    )  # fmt: skip
    scene = replace(base, meshes=meshes, lights=(Light("directional", (-1.0, -1.0, -1.0)),))
    _assert_streamed_textures_are_batched(scene, 64, 48)


@pytest.mark.parametrize(
    ("minf", "wrap"),
    [("linear_mipmap_linear", "repeat"), ("nearest_mipmap_linear", "clamp_to_edge"),
     ("linear", "repeat")],
)  # fmt: skip
def test_long_textured_spans_equal_the_batches(minf, wrap):
    """At 160x120 the textured floor's rows are long spans, which the kernel textures a
    span at a time (stream._span_quads, _span_texture; traced, _record_span_samples): the
    frame and its trace are the recording driver's batches', byte for byte."""
    sampler = Sampler(min_filter=minf, wrap_s=wrap, wrap_t=wrap)
    base = rtgp_lab.load_scene("textured")
    meshes = tuple(
        replace(m, material=replace(m.material, texture=replace(m.material.texture,
                                                                sampler=sampler)))
        for m in base.meshes
    )  # fmt: skip
    _assert_streamed_textures_are_batched(replace(base, meshes=meshes), 160, 120)


def _assert_streamed_textures_are_batched(scene, width: int, height: int) -> None:
    """The kernel's untraced and traced frames of a textured scene equal each other, and
    the traced one (the kernel records every draw) equals a trace of the recording
    driver's batches, table by table and byte for byte."""
    from rtgp_lab.pipeline import frame as frame_module

    streamed = rtgp_lab.render(scene, width, height, trace="off")
    with mock.patch.object(frame_module, "_staged_fragments",
                           wraps=frame_module._staged_fragments) as batches:  # fmt: skip
        recorded = rtgp_lab.render(scene, width, height, trace="fragments")
    assert batches.call_count == 0  # (the kernel recorded every draw)
    _assert_same(streamed, recorded)
    assert streamed.counters["texture_samples"] == len(recorded.trace.table("fragments")["frag_id"])
    with mock.patch.object(frame_module._DrawTables, "of",
                           _batched_tables(frame_module._DrawTables.of)):  # fmt: skip
        batched = rtgp_lab.render(scene, width, height, trace="fragments")
    _assert_same(recorded, batched)
    _assert_same_tables(recorded.trace, batched.trace)


def _assert_same_tables(a, b) -> None:
    """Two traces' tables: the same names, columns, dtypes and bytes."""
    assert list(a._tables) == list(b._tables)
    for name in a._tables:
        x, y = a._tables[name], b._tables[name]
        assert list(x) == list(y), name
        for column in x:
            u, v = np.asarray(x[column]), np.asarray(y[column])
            assert u.dtype == v.dtype and u.shape == v.shape, (name, column)
            assert u.tobytes() == v.tobytes(), f"{name}.{column}: {(u != v).sum()} rows differ"


def test_builtin_scenes_stream_as_they_record():
    """The built-in scenes at a size with a partial band (``textured_levels``' EWA-filtered
    draw takes the recording driver's batches inside a streamed frame)."""
    for name in ("default", "icosphere", "near_plane", "layers", "textured", "textured_levels",
                 "triangles"):  # fmt: skip
        scene = rtgp_lab.load_scene(name)
        _assert_same(
            rtgp_lab.render(scene, 101, 75, trace="counters"),
            rtgp_lab.render(scene, 101, 75, trace="fragments"),
        )


def test_a_frame_that_streams_whole_is_cleared_and_presented_by_its_bands():
    """A frame whose pieces all stream, untraced or into an unfiltered trace, has the bands
    clear their rows before they draw and present them after: neither whole-frame pass
    runs. A trace filtered by an ROI (the recording driver's), and a frame with a draw for
    the recording driver (``textured_levels``' EWA floor), run both. The images, counters
    and trace columns are the same bits either way: the random scenes' tests above, whose
    states clear to random values, and here the traces of both kinds at the same pixels."""
    from rtgp_lab.pipeline import framebuffer

    roi = (20, 10, 44, 34)
    traces = {}
    for name, level, kw, by_bands in (
        ("textured", "off", {}, True),
        ("textured", "counters", {}, True),
        ("textured", "fragments", {}, True),
        ("textured", "fragments", {"roi": roi}, False),
        ("textured_levels", "off", {}, False),
    ):
        scene = rtgp_lab.load_scene(name)
        with (mock.patch.object(framebuffer, "_clear", wraps=framebuffer._clear) as clear,
              mock.patch.object(framebuffer, "_present",
                                wraps=framebuffer._present) as present):  # fmt: skip
            frame = rtgp_lab.render(scene, 64, 44, trace=level, **kw)
        assert (clear.call_count, present.call_count) == ((0, 0) if by_bands else (1, 1)), name
        assert frame.counters["pixels_covered"] == int((frame.overdraw > 0).sum())
        if level == "fragments":
            traces[by_bands] = frame
    whole, in_roi = traces[True], traces[False]
    np.testing.assert_array_equal(whole.color, in_roi.color)
    np.testing.assert_array_equal(whole.depth, in_roi.depth)
    x0, y0, x1, y1 = roi
    for table in ("fragments", "merge"):
        a, b = whole.trace.table(table), in_roi.trace.table(table)
        row = 44 - 1 - np.asarray(a["y"])  # (window y up: image rows from the top)
        inside = (a["x"] >= x0) & (a["x"] < x1) & (row >= y0) & (row < y1)
        assert inside.sum() == len(b["frag_id"]) > 0
        for column in a:
            np.testing.assert_array_equal(np.asarray(a[column])[inside], b[column],
                                          err_msg=f"{table}.{column}")  # fmt: skip


@given(
    r=st.tuples(*[st.integers(-(10**9), 10**9)] * 3),
    a=st.tuples(*[st.integers(-(10**6), 10**6)] * 3),
    x0=st.integers(-50, 50),
    width=st.integers(0, 300),
)
def test_row_span_is_exactly_the_covered_pixels(r, a, x0, width):
    """xs..xe = {x in [x0, x1] : r_e + a_e·(x − x0) ≥ 0 for every edge} (brute force)."""
    x1 = x0 + width
    xs, xe = raster.row_span(r[0], r[1], r[2], a[0], a[1], a[2], x0, x1)
    d = np.arange(width + 1)
    inside = np.all([ri + ai * d >= 0 for ri, ai in zip(r, a, strict=True)], axis=0)
    expected = np.flatnonzero(inside) + x0
    assert list(range(xs, xe + 1)) == expected.tolist()


def _unorm8_edge() -> tuple[float, float]:
    """Two neighbouring float32 values whose unorm8 values differ (a ×255 rounding edge)."""
    for k in range(255):
        f = np.float32((k + 0.5) / 255)
        for a, b in ((np.nextafter(f, np.float32(0)), f), (f, np.nextafter(f, np.float32(1)))):
            a8, b8 = merge.to_unorm8(np.array([[a] * 4, [b] * 4]))[:, 0]
            if a8 != b8:
                return float(a), float(b)
    raise AssertionError("no unorm8 rounding edge among float32 values")


def test_constant_colour_shortcut_is_exact_and_refuses_a_unorm8_rounding_edge():
    """Where the shortcut applies, every colour within c·(1 ± 1e-9) (the interpolated one
    is) converts to its unorm8 value; where c sits between two float32 values of different
    unorm8 values it is refused. A float32 rounding midpoint whose two neighbours share a
    unorm8 value is accepted."""
    f = np.float32(0.2)  # 0.2·255 = 51, far from a rounding edge
    midpoint = (float(f) + float(np.nextafter(f, np.float32(1.0)))) / 2
    a, b = _unorm8_edge()
    for c in ([0.25, 0.5, 0.75, 1.0], [midpoint, 0.5, 0.5, 1.0], [0.1, 0.2, 0.3, 0.25]):
        v = stream.constant_colour(np.tile(c, (3, 1)))
        assert v is not None
        eps = np.linspace(-1e-9, 1e-9, 41)
        assert (merge.to_unorm8(np.array(c)[None, :] * (1 + eps[:, None])) == v).all()
    assert stream.constant_colour(np.tile([(a + b) / 2, 0.5, 0.5, 1.0], (3, 1))) is None
    assert stream.constant_colour(np.array([[0.1, 0.2, 0.3, 1.0], [0.1, 0.2, 0.3, 0.9]])) is None
    assert stream.constant_colour(np.tile([np.nan, 0.5, 0.5, 1.0], (2, 1))) is None


_THREADS_SCRIPT = """
import hashlib, json, sys, tempfile, pathlib
import rtgp_lab
out = {}
folder = pathlib.Path(tempfile.mkdtemp())
for name in ("default", "layers", "near_plane", "textured"):
    for level in ("off", "counters", "primitives", "fragments"):
        f = rtgp_lab.render(rtgp_lab.load_scene(name), 96, 64, trace=level)
        got = {k: hashlib.sha256(getattr(f, k).tobytes()).hexdigest()
               for k in ("color", "depth", "stencil", "prim_id", "overdraw")}
        got["counters"] = sorted(f.counters.items())
        if f.trace is not None:
            path = folder / f"{name}-{level}.npz"
            f.trace.save(path)
            got["file"] = hashlib.sha256(path.read_bytes()).hexdigest()
        out[f"{name}/{level}"] = got
print(json.dumps(out))
"""


def test_output_is_the_same_with_one_and_two_threads():
    """Bands never share a pixel, so the thread count changes nothing: the same buffers and
    counters, and trace files of the same bytes at every level (run to run as well)."""
    results = []
    for threads in ("1", "2", "2"):
        env = dict(os.environ, NUMBA_NUM_THREADS=threads)
        done = subprocess.run([sys.executable, "-c", _THREADS_SCRIPT], env=env,
                              capture_output=True, text=True, check=True)  # fmt: skip
        results.append(json.loads(done.stdout.strip().splitlines()[-1]))
    assert results[0] == results[1] == results[2]


def test_a_stage_over_few_items_runs_on_the_calling_thread_alone():
    """``threads.for_size``: below SMALL items the kernels inside see one thread (waking the
    other costs more than the work), at SMALL all of them; the count is put back after, an
    exception too."""
    before = numba.get_num_threads()
    with for_size(SMALL - 1):
        assert numba.get_num_threads() == 1
    assert numba.get_num_threads() == before
    with for_size(SMALL):
        assert numba.get_num_threads() == before
    with pytest.raises(KeyError), for_size(0):
        raise KeyError("inside")
    assert numba.get_num_threads() == before


def test_band_order_deals_every_band_once_and_any_order_gives_the_same_frame():
    """``band_order`` deals the bands out like cards (thread t's contiguous share of the
    order is bands t, t + T, ...), each band once; and since bands share no pixel, running
    them reversed or shuffled gives the same frame, counters and recorded rows."""
    for n in range(12):
        for t in range(1, 5):
            order = stream.band_order(n, t)
            assert sorted(order.tolist()) == list(range(n))
            share = -(-n // t) if n else 0
            assert order[:share].tolist() == list(range(0, n, t))
    scene = rtgp_lab.load_scene("textured")
    expected = rtgp_lab.render(scene, 101, 75, trace="counters")
    rng = np.random.default_rng(7)
    for order in (lambda n, t: np.arange(n)[::-1].copy(), lambda n, t: rng.permutation(n)):
        with mock.patch.object(stream, "band_order", order):
            _assert_same(expected, rtgp_lab.render(scene, 101, 75, trace="counters"))


@given(
    st.lists(st.tuples(st.integers(0, 3), st.integers(0, 60), st.integers(0, 30)),
             max_size=40),
    st.integers(0, 45),
    st.integers(1, 6),
)  # fmt: skip
def test_bin_pieces_runs_give_the_bands_of_one_pass_in_order(pieces, start, runs):
    """Counted and placed by ``runs`` runs of pieces in parallel, each band holds exactly the
    rasterized pieces (status 0) from start on whose rows reach it, in primitive order:
    what a brute-force scan of each band finds."""
    n_bands = 12
    status = np.array([p[0] for p in pieces], dtype=np.int8).reshape(-1)
    bbox = np.array([(0, y0, 5, min(y0 + h, n_bands * stream.BAND_ROWS - 1))
                     for _, y0, h in pieces], dtype=np.int64).reshape(-1, 4)  # fmt: skip
    start = min(start, len(pieces))
    band_start, entries = stream.bin_pieces(status, bbox, start, len(pieces), n_bands, runs)
    for b in range(n_bands):
        rows = range(b * stream.BAND_ROWS, (b + 1) * stream.BAND_ROWS)
        expected = [k for k in range(start, len(pieces)) if status[k] == 0
                    and bbox[k, 1] <= rows[-1] and bbox[k, 3] >= rows[0]]  # fmt: skip
        assert entries[band_start[b] : band_start[b + 1]].tolist() == expected
    assert band_start[0] == 0 and band_start[-1] == len(entries)


def _third_frame_faults(env: dict[str, str], scene: str = "near_plane") -> tuple[str, int]:
    script = (
        "import resource, rtgp_lab\n"
        "from rtgp_lab.pipeline.allocator import keep_freed_pages\n"
        f"scene = rtgp_lab.load_scene({scene!r})\n"
        "for _ in range(2): rtgp_lab.render(scene, 160, 120)\n"
        "f0 = resource.getrusage(resource.RUSAGE_SELF).ru_minflt\n"
        "rtgp_lab.render(scene, 160, 120)\n"
        "print(keep_freed_pages(), resource.getrusage(resource.RUSAGE_SELF).ru_minflt - f0)\n"
    )
    done = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True,
                          text=True, check=True)  # fmt: skip
    took, faults = done.stdout.split()
    return took, int(faults)


@pytest.mark.skipif(platform.libc_ver()[0] != "glibc", reason="tunes glibc's malloc only")
def test_a_frame_reuses_the_pages_of_the_frame_before():
    """With glibc tuned (pipeline/allocator.py) a warm frame touches no new page; with a
    user's own malloc setting (here glibc's default trim threshold) it touches hundreds."""
    env = {k: v for k, v in os.environ.items() if not k.startswith("MALLOC_")}
    took, faults = _third_frame_faults(env)
    assert took == "True" and faults < 50
    took, faults = _third_frame_faults({**env, "MALLOC_TRIM_THRESHOLD_": "131072"})
    assert took == "False" and faults > 200


@pytest.mark.skipif(platform.libc_ver()[0] != "glibc", reason="tunes glibc's malloc only")
def test_a_million_pieces_reuse_their_pages_too():
    """Arrays above glibc's largest mmap threshold (a million pieces' barycentrics are 72 MB)
    come from the heap too, so a warm frame of ``small_triangles`` touches no new page
    either; glibc's own mapping of them (a user's MALLOC_MMAP_MAX_) faults them in again."""
    env = {k: v for k, v in os.environ.items() if not k.startswith("MALLOC_")}
    took, faults = _third_frame_faults(env, "small_triangles")
    assert took == "True" and faults < 50
    took, faults = _third_frame_faults({**env, "MALLOC_MMAP_MAX_": "65536"}, "small_triangles")
    assert took == "False" and faults > 200


@given(scene=scenes(), rules=st.sampled_from(sorted(RULES)))
def test_fragment_counts_are_what_the_traversal_emits(scene, rules):
    """The recording driver sizes a trace's columns by ``fragment_counts`` (a row span at a
    time); it equals the pixel-by-pixel traversal's fragments per piece."""
    from rtgp_lab.pipeline.frame import _geometry

    r = RULES[rules]
    st_ = _geometry(scene, W, H, r, None, {}).st
    piece, _, _ = raster.rasterize(st_, r.subpixel_bits)
    expected = np.bincount(piece, minlength=len(st_.piece_id))
    np.testing.assert_array_equal(raster.fragment_counts(st_, r.subpixel_bits), expected)


def test_comparison_codes_are_the_sets_of_outcomes_that_pass():
    """merge._compare (branch-free: the codes as bits less 1, equal 2, greater 4) against
    Python's comparisons, every GL function on every order of a and b."""
    table = {"never": lambda a, b: False, "less": lambda a, b: a < b,
             "equal": lambda a, b: a == b, "lequal": lambda a, b: a <= b,
             "greater": lambda a, b: a > b, "notequal": lambda a, b: a != b,
             "gequal": lambda a, b: a >= b, "always": lambda a, b: True}  # fmt: skip
    assert set(table) == set(merge.COMPARE)
    for name, code in merge.COMPARE.items():
        for a, b in ((1, 2), (2, 2), (3, 2), (0, 2**32 - 1), (2**32 - 1, 0)):
            got = merge._compare(code, np.uint32(a), np.uint32(b))
            assert bool(got) == table[name](a, b), (name, a, b)


def test_blended_layers_equal_the_closed_form():
    """The 20 layers (alpha 0.25, back to front, each a constant colour over the whole frame:
    the row-span merge) equal the blend equation applied layer by layer in Python:
    min(255, mul8(S, A) + mul8(D, 255 - A)), mul8(a, b) = (t + (t >> 8) + 0x80) >> 8."""

    def mul8(a: int, b: int) -> int:
        t = a * b
        return (t + (t >> 8) + 0x80) >> 8

    scene = rtgp_lab.load_scene("layers")
    frame = rtgp_lab.render(scene, 64, 48)
    dst = [0, 0, 0, 255]  # the clear colour
    for mesh in scene.meshes:
        src = merge.to_unorm8(np.asarray(mesh.colors[0], dtype=np.float32)[None, :])[0]
        a = int(src[3])
        dst = [min(255, mul8(int(s), a) + mul8(d, 255 - a)) for s, d in zip(src, dst, strict=True)]
    assert (frame.color.reshape(-1, 4) == dst).all()
    assert (frame.overdraw == len(scene.meshes)).all()
    last = 2 * len(scene.meshes) - 2  # the last layer's two triangles
    assert set(np.unique(frame.prim_id)) == {last, last + 1}


def _batched_tables(original):
    """``_DrawTables.of`` with every draw sent to the recording driver's batches."""

    def of(*args, **kwargs):
        tables = original(*args, **kwargs)
        tables.batched[:] = True
        return tables

    return of


@given(scene=scenes(), rules=st.sampled_from(sorted(RULES)))
def test_streamed_frame_equals_the_recording_drivers_batches(scene, rules):
    """The streaming kernel (its pixel loops and its span loops) against the recording
    driver's columnar batches (frame._staged_fragments), another implementation of the
    same stages, on an untraced frame: every buffer and counter, bit for bit."""
    from rtgp_lab.pipeline import frame as frame_module

    note(f"rules {rules}")
    streamed = rtgp_lab.render(scene, W, H, trace="off", rules=RULES[rules])
    with mock.patch.object(frame_module._DrawTables, "of",
                           _batched_tables(frame_module._DrawTables.of)):  # fmt: skip
        batched = rtgp_lab.render(scene, W, H, trace="off", rules=RULES[rules])
    _assert_same(streamed, batched)


def test_a_frame_s_sampler_rows_and_clear_values_are_made_once_and_handed_out_as_copies():
    """The draw tables' sampler rows and the framebuffer's clear values are remembered per
    sampler and texture format, and per state: what each call returns equals what a fresh
    construction makes, a row handed out can be changed without changing the next one (the
    cube maps' row is), and a field that cannot be hashed (a list) still gets its row."""
    from rtgp_lab.pipeline import framebuffer
    from rtgp_lab.texture import kernel as tk
    from rtgp_lab.texture.image import Texture

    rgba8 = Texture.from_array(np.zeros((4, 4, 4), np.uint8))
    floats = Texture.from_array(np.zeros((4, 4, 4), np.float32))
    for sampler in (Sampler(), Sampler(min_filter="linear", wrap_s="clamp_to_border",
                                       border_color=(0.2, 0.4, 0.6, 1.0)),
                    Sampler(max_anisotropy=8.0, lod_bias=0.3)):  # fmt: skip
        for texture in (None, rgba8, floats):
            fmt = None if texture is None else texture.format
            fresh = tk._sampler_row.__wrapped__(sampler, fmt)
            row = tk.sampler_row(sampler, texture)
            np.testing.assert_array_equal(row, fresh)
            row[:] = -7.0  # a caller's copy
            np.testing.assert_array_equal(tk.sampler_row(sampler, texture), fresh)
    assert tk.sampler_row(Sampler(), rgba8)[tk.P_EIGHT_BIT] == 1.0
    assert tk.sampler_row(Sampler(), floats)[tk.P_EIGHT_BIT] == 0.0
    listed = Sampler(wrap_s="clamp_to_border", border_color=[0.0, 1.0, 0.0, 1.0])  # type: ignore[arg-type]
    np.testing.assert_array_equal(
        tk.sampler_row(listed, rgba8),
        tk.sampler_row(Sampler(wrap_s="clamp_to_border", border_color=(0.0, 1.0, 0.0, 1.0)), rgba8),
    )
    for state in (State(), State(clear_color=(0.55, 0.7, 0.9, 1.0), clear_depth=0.25,
                                 clear_stencil=3)):  # fmt: skip
        assert framebuffer.clear_values(state, 24) == framebuffer._clear_values.__wrapped__(
            state, 24
        )
    listed_state = State(clear_color=[0.5, 0.25, 1.0, 1.0])  # type: ignore[arg-type]
    c, d, s = framebuffer.clear_values(listed_state, 16)
    assert (c, d, s) == framebuffer.clear_values(State(clear_color=(0.5, 0.25, 1.0, 1.0)), 16)
    assert np.array([c], np.uint32).view(np.uint8).tolist() == [128, 64, 255, 255]
    assert d == 65535 and s == 0
