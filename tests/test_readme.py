"""The README's examples work as written."""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

import rtgp_lab

README = Path(__file__).resolve().parent.parent / "README.md"


def test_readme_scene_example_renders():
    """The TOML scene of the README loads and both meshes draw (the glass one blended)."""
    toml = re.search(r"```toml\n(.*?)```", README.read_text(), re.S)
    assert toml is not None
    scene = rtgp_lab.load_scene(tomllib.loads(toml.group(1)))
    frame = rtgp_lab.render(scene, 64, 48)
    assert [m.name for m in scene.meshes] == ["tri", "glass"]
    assert scene.draw_state(1).blend == "alpha"
    assert set(map(int, frame.prim_id[frame.prim_id >= 0].ravel())) == {0, 1}


def test_readme_two_commands_match_ci():
    """The README gives exactly two set-up commands, and .ci/run runs the test one."""
    commands = re.findall(r"```sh\n(python3 -m venv[^\n]*)\n```", README.read_text())
    assert len(commands) == 2
    ci = (README.parent / ".ci" / "run").read_text()
    assert "pip install -q -e '.[test]'" in ci and "python -m pytest" in ci
    assert commands[1].endswith(".venv/bin/python -m pytest")
