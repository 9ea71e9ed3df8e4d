"""``rtgp collide``: the headless twin writes a trace and a per-phase summary whose numbers
are the trace's; bad input is one line naming the value, exit 2, and nothing is written."""

from __future__ import annotations

import re

import numpy as np
import pytest

from rtgp_lab.cli import main
from rtgp_lab.collision import WorldTrace
from rtgp_lab.collision.worlds import WORLDS


def _row(out: str, phase: str) -> list[int]:
    """The three counts of a summary row: pairs in, kept, dropped."""
    line = next(line for line in out.splitlines() if line.startswith(phase + " "))
    return [int(v) for v in line.split()[1:4]]


def test_out_writes_the_trace_and_a_summary_of_its_tables(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["collide", "chain", "--steps", "12", "--broad", "grid", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    trace = WorldTrace.load(out / "world.npz")
    assert trace.n_steps == 12 and trace.settings().broad_phase == "grid"
    assert not trace.has_timings and "same world gives the same bytes" in text
    s = trace.table("steps")
    n = len(trace.bodies())
    mid = trace.table("mid_phase")["outcome"]
    c = trace.table("contacts")
    touching = len({(a, b) for a, b in zip(c["step"].tolist(), c["pair"].tolist(), strict=True)})
    assert _row(text, "broad") == [
        12 * n * (n - 1) // 2,
        s["broad_pairs"].sum(),
        12 * n * (n - 1) // 2 - s["broad_pairs"].sum(),
    ]
    assert _row(text, "mid") == [s["broad_pairs"].sum(), (mid == 0).sum(), (mid != 0).sum()]
    assert _row(text, "narrow") == [(mid == 0).sum(), touching, (mid == 0).sum() - touching]
    assert f"{len(c['pair'])} contact points" in text
    imp = trace.table("impulses")
    assert (
        f"Σ |j_t| = {imp['jt'].sum():.3f} N s, {imp['sliding'].sum()} of {len(imp['jt'])} "
        "points sliding" in text
    )
    assert f"{(mid == 1).sum()} spheres apart, {(mid == 2).sum()} OBBs apart" in text
    assert re.search(r"time +update [0-9.]+ ms", text)  # measured, printed, not saved
    # The same command again: the same bytes.
    again = tmp_path / "again"
    assert main(["collide", "chain", "--steps", "12", "--broad", "grid", "--out", str(again)]) == 0
    assert (again / "world.npz").read_bytes() == (out / "world.npz").read_bytes()


def test_timings_and_a_saved_trace(tmp_path, capsys):
    out = tmp_path / "t"
    assert (
        main(["collide", "bounce", "--steps", "5", "--dt", "0.01", "--timings", "--out", str(out)])
        == 0
    )
    text = capsys.readouterr().out
    assert re.search(r"time +update [0-9.]+ ms", text)
    trace = WorldTrace.load(out / "world.npz")
    assert trace.has_timings and np.all(trace.table("steps")["dt"] == 0.01)
    # A saved trace is summarized as it is (and rewritten without its wall times).
    copy = tmp_path / "copy"
    assert main(["collide", str(out / "world.npz"), "--out", str(copy)]) == 0
    assert "bounce: 2 bodies (1 static), 5 steps of 10.00 ms" in capsys.readouterr().out
    assert not WorldTrace.load(copy / "world.npz").has_timings


def test_list_and_defaults(capsys):
    assert main(["collide", "--list"]) == 0
    text = capsys.readouterr().out
    for name, w in WORLDS.items():
        assert text.count(name) >= 1 and f"{w.steps} steps" in text


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["nope"], "world 'nope': expected a built-in world (chain, pile, bounce)"),
        (["chain", "--steps", "x"], "--steps 'x': expected a whole number"),
        (["chain", "--steps", "0"], "--steps '0': expected a whole number from 1"),
        (["chain", "--dt", "-1"], "--dt '-1': expected seconds in (0, 1]"),
        (["chain", "--dt", "nan"], "--dt 'nan': expected seconds in (0, 1]"),
        (["chain", "--broad", "octree"], "--broad 'octree': expected one of brute, sap, grid"),
        (["chain", "--snapshot", "3"], "--snapshot: needs --out DIR"),
        (["chain", "--view", "top"], "--view 'top': expected one of world, pair"),
    ],
)
def test_bad_values_are_one_line(args, message, tmp_path, capsys):
    out = tmp_path / "never"
    assert (
        main(
            ["collide", *args, "--out", str(out)]
            if "--snapshot" not in args
            else ["collide", *args]
        )
        == 2
    )
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err, err
    assert not out.exists()


def test_bad_files_and_snapshot_arguments(tmp_path, capsys):
    out = tmp_path / "never"
    corrupt = tmp_path / "corrupt.npz"
    corrupt.write_bytes(b"PK\x03\x04 not really a zip")
    assert main(["collide", str(corrupt), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "corrupt.npz" in err
    saved = tmp_path / "saved"
    assert main(["collide", "bounce", "--steps", "3", "--out", str(saved)]) == 0
    capsys.readouterr()
    assert main(["collide", str(saved / "world.npz"), "--steps", "9", "--out", str(out)]) == 2
    assert "keeps its own steps" in capsys.readouterr().err
    for args, message in (
        (["--snapshot", "50"], "--snapshot 50: the world has steps 0..11"),
        (["--snapshot", "2", "--pair", "ball,moon"], "'moon' is not a body"),
        (["--snapshot", "2", "--pair", "ball,ball"], "two different bodies"),
        (["--snapshot", "2", "--view", "pair"], "--view pair: needs --pair A,B"),
    ):
        assert main(["collide", "chain", "--steps", "12", "--out", str(out), *args]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and message in err, err
        assert not out.exists()
    (tmp_path / "file").write_text("x")
    assert main(["collide", "chain", "--out", str(tmp_path / "file")]) == 2
    assert "is not a folder" in capsys.readouterr().err


def test_the_screen_needs_a_terminal(monkeypatch, capsys):
    assert main(["collide"]) == 2
    assert "needs a terminal; --out DIR" in capsys.readouterr().err
    import rtgp_lab.commands.args as cli_args
    import rtgp_lab.tui.collision as screen

    opened = []
    monkeypatch.setattr(cli_args, "interactive", lambda: True)
    monkeypatch.setattr(screen, "run", lambda loader, name: opened.append((loader, name)) or 0)
    assert main(["collide", "bounce", "--steps", "4"]) == 0
    loader, name = opened[0]
    assert name == "bounce"
    trace = loader(lambda *a: None)  # what the screen's worker would run
    assert trace.n_steps == 4 and trace.meta["name"] == "bounce"
