"""The rtgp command: outputs, queries, and bad input as one clear line with exit status 2."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

from rtgp_lab.cli import main


def test_version(capsys):
    import rtgp_lab

    with pytest.raises(SystemExit) as exit_:
        main(["--version"])
    assert exit_.value.code == 0
    assert capsys.readouterr().out.strip() == f"rtgp {rtgp_lab.__version__}"


def test_render_writes_color_depth_and_trace(tmp_path, capsys):
    out = tmp_path / "out"
    assert (
        main(["render", "triangles", "--size", "64x48", "--out", str(out), "--trace", "fragments"])
        == 0
    )
    color = np.asarray(Image.open(out / "color.png"))
    depth = np.load(out / "depth.npy")
    assert color.shape == (48, 64, 4) and color.dtype == np.uint8
    assert depth.shape == (48, 64) and depth.dtype == np.float32
    assert (depth < 1).any() and (color[..., :3] > 0).any()
    assert (out / "trace.npz").is_file()
    assert "wrote" in capsys.readouterr().out


def test_trace_queries_print_json(tmp_path, capsys):
    out = tmp_path / "out"
    main(["render", "triangles", "--size", "64x48", "--out", str(out), "--trace", "counters"])
    capsys.readouterr()
    assert main(["trace", str(out / "trace.npz"), "--summary", "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["width"] == 64 and summary["counters"]["triangles"] == 2
    assert main(["trace", str(out / "trace.npz"), "--pixel", "32,24", "--json"]) == 0
    history = json.loads(capsys.readouterr().out)
    assert history and all("depth_pass" in e for e in history)
    assert main(["trace", str(out / "trace.npz"), "--prim", "0"]) == 0
    assert "status" in capsys.readouterr().out
    assert main(["trace", str(out / "trace.npz"), "--vertex", "0", "--json"]) == 0
    assert len(json.loads(capsys.readouterr().out)["clip"]) == 4


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["render", "nosuchscene"], "nosuchscene"),
        (["render", "triangles", "--size", "64by48"], "expected WIDTHxHEIGHT"),
        (["render", "triangles", "--size", "0x48"], "at least 1"),
        (["render", "triangles", "--size", "99999x10"], "between 1 and 16384"),
        (["render", "triangles", "--roi", "1,2,3"], "expected 4"),
        (["render", "triangles", "--size", "64x48", "--roi", "10,10,5,5"], "roi"),
        (["render", "triangles", "--rules", "bogus"], "expected one of"),
        (["trace", "missing.npz", "--summary"], "no such trace file"),
    ],
)
def test_bad_input_is_one_clear_line(tmp_path, capsys, monkeypatch, args, message):
    monkeypatch.chdir(tmp_path)
    assert main([*args, "--out", "o"] if args[0] == "render" else args) == 2
    err = capsys.readouterr().err
    assert message in err
    assert "Traceback" not in err
    assert len(err.strip().splitlines()) == 1
    assert not (tmp_path / "o").exists() or not any((tmp_path / "o").iterdir())


def test_bad_scene_file_names_file_and_line(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text('[camera]\neye = [0, 0, 5]\n[[mesh]]\nname = "x"\npositions = [[0, 0, 0],\n')
    out = tmp_path / "o"
    assert main(["render", str(bad), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "bad.toml" in err and "line" in err
    assert not out.exists()


def test_corrupt_trace_is_a_clear_error(tmp_path, capsys):
    bad = tmp_path / "t.npz"
    bad.write_bytes(b"not a zip")
    assert main(["trace", str(bad), "--summary"]) == 2
    err = capsys.readouterr().err
    assert "t.npz" in err and "Traceback" not in err


def test_console_entry_point_runs():
    """`python -m rtgp_lab.cli scenes` lists the built-in scenes (the `rtgp` script's target)."""
    done = subprocess.run(
        [sys.executable, "-m", "rtgp_lab.cli", "scenes"], capture_output=True, text=True, check=True
    )
    assert {"default", "triangles"} <= set(done.stdout.split())


@pytest.mark.parametrize(
    ("out", "message"),
    [
        ("file", "exists and is not a folder"),
        ("file/sub", "is a file, not a folder"),
        ("locked/sub", "cannot write there (its parent"),
    ],
)
def test_compare_checks_out_before_it_renders(tmp_path, capsys, monkeypatch, out, message):
    """A bad --out is refused before anything is drawn (drawing would fail the test)."""

    def must_not_draw(*args, **kwargs):
        raise AssertionError("compare rendered before checking --out")

    monkeypatch.setattr("rtgp_lab.commands.compare_cmd.compare", must_not_draw)
    monkeypatch.setattr("rtgp_lab.commands.compare_cmd.resolve_scene", must_not_draw)
    (tmp_path / "file").write_text("x")
    (tmp_path / "locked").mkdir()
    real_access = os.access
    monkeypatch.setattr(  # as root, chmod does not stop writes: say the folder is locked
        "rtgp_lab.commands.args.os.access",
        lambda p, mode: p != tmp_path / "locked" and real_access(p, mode),
    )
    assert main(["compare", "default", "--size", "64x48", "--out", str(tmp_path / out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and message in err and str(tmp_path / out) in err
