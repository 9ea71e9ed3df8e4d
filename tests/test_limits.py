"""Limits that say so (rtgp_lab/limits.py): a frame or picture too large for the memory is
refused before anything large is allocated, with one line naming the size, the estimate and
the memory available; snapshot sizes have render's cap. The available memory is
monkeypatched to a small value: no test allocates more than a few megabytes."""

from __future__ import annotations

import re

import numpy as np
import pytest

import rtgp_lab
from rtgp_lab import limits
from rtgp_lab.cli import main
from rtgp_lab.limits import LimitError, frame_bytes, picture_bytes
from rtgp_lab.pipeline.frame import MAX_SIZE
from rtgp_lab.pipeline.framebuffer import Framebuffer
from rtgp_lab.scene.model import State
from rtgp_lab.trace.schema import TABLES

TWO_MB = 2_000_000


@pytest.fixture
def little_memory(monkeypatch):
    """The machine has 2 MB available."""
    monkeypatch.setattr(limits, "memory_available", lambda needed=0: TWO_MB)


def one_error_line(capsys) -> str:
    err = capsys.readouterr().err.strip()
    assert "Traceback" not in err and len(err.splitlines()) == 1, err
    return err


def test_memory_available_is_a_positive_number_of_bytes() -> None:
    available = limits.memory_available()
    assert available is not None and available > 0


def test_a_recent_reading_serves_only_requests_well_under_it(monkeypatch) -> None:
    """Within READING_LIFE a reading serves requests under half of it; a larger request,
    or a later one, reads again."""
    readings = iter([8_000_000, 3_000_000, 5_000_000])
    monkeypatch.setattr(limits, "_read_available", lambda: next(readings))
    monkeypatch.setattr(limits, "_last_reading", (-float("inf"), None))
    assert limits.memory_available(1_000_000) == 8_000_000  # (read)
    assert limits.memory_available(3_999_999) == 8_000_000  # (the reading serves)
    assert limits.memory_available(4_000_000) == 3_000_000  # (half of it: read again)
    monkeypatch.setattr(limits, "READING_LIFE", 0.0)
    assert limits.memory_available(10) == 5_000_000  # (too old: read again)


def test_the_estimate_counts_the_framebuffer_and_the_images() -> None:
    """frame_bytes("off") is the framebuffer's and the returned images' bytes: checked
    against the real arrays."""
    w, h = 16, 8
    fb = Framebuffer.cleared(w, h, State(), 24)
    buffers = sum(a.nbytes for a in (fb.front, fb.back, fb.depth, fb.stencil, fb.prim_image,
                                     fb.overdraw))  # fmt: skip
    frame = rtgp_lab.render(rtgp_lab.load_scene("triangles"), w, h)
    images = sum(a.nbytes for a in (frame.color, frame.depth, frame.stencil, frame.prim_id,
                                    frame.overdraw))  # fmt: skip
    assert frame_bytes(w, h, "off") == buffers + images
    assert frame_bytes(w, h, "counters") == frame_bytes(w, h, "primitives") == frame_bytes(w, h)


def test_the_fragments_allowance_is_what_the_trace_stores() -> None:
    """At level fragments, one full-screen layer stores fragments + merge columns (each
    array once: merge shares the fragments' frag_id, x, y; the derived columns are not
    stored) whose bytes, with the float colours a lit frame's trace stores, are the
    allowance per pixel."""
    w, h = 32, 16
    quad = {"mesh": [{"positions": [[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]],
                      "indices": [[0, 1, 2], [0, 2, 3]]}]}  # fmt: skip
    trace = rtgp_lab.render(rtgp_lab.load_scene(quad), w, h, trace="fragments").trace
    stored = {id(column): column for table in ("fragments", "merge")
              for column in trace._tables[table].values()}  # fmt: skip
    recorded = sum(np.asarray(column).nbytes for column in stored.values())
    assert len(trace.table("fragments")["frag_id"]) == w * h  # one layer
    per_pixel = (frame_bytes(w, h, "fragments") - frame_bytes(w, h)) / (w * h)
    # (an unlit frame's trace derives its float colours; a lit one's stores them, and the
    # allowance counts them)
    assert "color_r" not in trace._tables["fragments"]
    assert per_pixel == recorded / (w * h) + 4 * 8
    assert set(limits.TRACE_TABLES["fragments"]) <= set(TABLES)


def test_render_refuses_a_frame_larger_than_the_memory(little_memory) -> None:
    scene = rtgp_lab.load_scene("triangles")
    with pytest.raises(LimitError) as caught:
        rtgp_lab.render(scene, 8000, 6000)
    message = str(caught.value)
    assert message.startswith("render: 8000x6000 needs about ")
    assert f"{frame_bytes(8000, 6000) / 1e9:.1f} GB for its buffers;" in message
    assert message.endswith("2.0 MB is available")
    rtgp_lab.render(scene, 64, 48)  # 141 kB fits


def test_the_trace_level_is_in_the_estimate_and_the_message(little_memory) -> None:
    scene = rtgp_lab.load_scene("triangles")
    rtgp_lab.render(scene, 160, 120)  # 0.9 MB: fits without a trace
    with pytest.raises(LimitError, match=r"for its buffers and its fragments trace; 2\.0 MB"):
        rtgp_lab.render(scene, 160, 120, trace="fragments")  # 2.5 MB with the trace


def test_cli_render_refusal_is_one_line_and_writes_nothing(tmp_path, capsys, little_memory):
    out = tmp_path / "o"
    assert main(["render", "triangles", "--size", "16384x16384", "--out", str(out)]) == 2
    err = one_error_line(capsys)
    assert re.search(r"16384x16384 needs about \d+\.\d GB for its buffers; 2\.0 MB is", err)
    assert not out.exists()


@pytest.mark.parametrize(
    "args",
    [
        ["snapshot", "triangles", "--size", "20000x600"],
        ["collide", "bounce", "--snapshot", "0", "--size", "640x16385"],
    ],
)
def test_snapshot_sizes_have_renders_cap(tmp_path, capsys, args) -> None:
    """Beyond the cap VTK aborts the process; the command refuses first, naming --size and
    the maximum, and writes nothing."""
    out = tmp_path / ("pic.png" if args[0] == "snapshot" else "o")
    assert main([*args, "--out", str(out)]) == 2
    err = one_error_line(capsys)
    assert f"--size {args[-1]!r}" in err and f"at most {MAX_SIZE} pixels" in err
    assert not out.exists() and list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    ("args", "what"),
    [
        (["snapshot", "triangles", "--size", "800x600"], "snapshot: 800x600"),
        (["collide", "bounce", "--snapshot", "0", "--size", "800x600"],
         "collide --snapshot: 800x600"),
    ],
)  # fmt: skip
def test_snapshot_refuses_a_picture_larger_than_the_memory(
    tmp_path, capsys, little_memory, args, what
) -> None:
    out = tmp_path / ("pic.png" if args[0] == "snapshot" else "o")
    assert main([*args, "--out", str(out)]) == 2
    err = one_error_line(capsys)
    expected = f"{what} needs about {picture_bytes(800, 600) / 1e6:.1f} MB for the picture"
    assert expected in err and "2.0 MB is available" in err
    assert list(tmp_path.iterdir()) == []
