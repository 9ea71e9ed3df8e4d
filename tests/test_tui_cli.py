"""``rtgp tui`` and bare ``rtgp``, and what the debugger opens: scenes, built-ins, traces."""

from __future__ import annotations

import pytest

import rtgp_lab
from rtgp_lab.cli import main
from rtgp_lab.tui.source import is_trace, load_model


def test_without_a_terminal_rtgp_prints_help_and_tui_refuses(capsys):
    assert main([]) == 0
    assert "usage: rtgp" in capsys.readouterr().out
    assert main(["tui"]) == 2
    assert "needs a terminal" in capsys.readouterr().err
    assert main(["tui", "default", "--size", "big"]) == 2


def test_bare_rtgp_in_a_terminal_opens_the_debugger_on_default(monkeypatch):
    import rtgp_lab.commands.args as cli_args
    import rtgp_lab.tui as tui

    opened = []
    monkeypatch.setattr(cli_args, "interactive", lambda: True)
    monkeypatch.setattr(tui, "run", lambda *args: opened.append(args) or 0)
    assert main([]) == 0
    assert main(["tui", "triangles", "--size", "320x240", "--stage", "clipping"]) == 0
    assert main(["tui", "rooms", "--cull", "portals", "--stage", "culling"]) == 0
    assert opened == [("default", (640, 480), None, "none"),
                      ("triangles", (320, 240), "clipping", "none"),
                      ("rooms", (640, 480), "culling", "portals")]  # fmt: skip


def test_load_a_scene_and_a_saved_trace(tmp_path):
    steps = []
    model = load_model("triangles", (64, 48), lambda *a: steps.append(a))
    assert steps[-1][1] == steps[-1][2]  # the progress reached its total
    assert model.data.width == 64 and model.timeline.end > 0
    scene = rtgp_lab.load_scene("default")
    full = rtgp_lab.render(scene, 80, 60, trace="fragments").trace
    path = tmp_path / "full.npz"
    full.save(path)
    assert is_trace(str(path)) and not is_trace("default")
    loaded = load_model(str(path))
    assert loaded.data.n_rows("fragments") == len(full.table("fragments")["frag_id"])
    # A trace of a region at level primitives is replayed once at full detail.
    light = rtgp_lab.render(scene, 80, 60, trace="primitives", roi=(0, 0, 10, 10)).trace
    light_path = tmp_path / "light.npz"
    light.save(light_path)
    replayed = load_model(str(light_path))
    assert replayed.data.n_rows("fragments") == loaded.data.n_rows("fragments")


def test_load_errors_name_the_problem(tmp_path):
    from rtgp_lab.scene import SceneError
    from rtgp_lab.trace.store import TraceError

    with pytest.raises(SceneError):
        load_model("no_such_scene")
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"not a zip")
    with pytest.raises(TraceError, match=r"bad\.npz"):
        load_model(str(bad))
