"""The physics snapshot (pyvista, off-screen): the picture is drawn, the selected body shows
in its colour, and ``rtgp physics --snapshot`` writes it (bad values: one line, exit 2)."""

from __future__ import annotations

import numpy as np
from PIL import Image

from rtgp_lab.cli import main
from rtgp_lab.physics.worlds import WORLDS, make_world, simulate
from rtgp_lab.snapshot.physics import SELECTED, physics_picture


def test_picture_shows_the_selected_body():
    world = simulate(make_world("pendulum"), 5, WORLDS["pendulum"].dt)
    plain = physics_picture(world.trace, 4, None, (320, 240))
    chosen = physics_picture(world.trace, 4, 1, (320, 240))
    assert plain.shape == (240, 320, 3) and plain.dtype == np.uint8
    yellow = np.all(np.abs(chosen.astype(int) - np.array(SELECTED) * 255) < 60, axis=2)
    assert yellow.sum() > 50 and not np.array_equal(plain, chosen)


def test_command_writes_the_picture(tmp_path, capsys):
    out = tmp_path / "o"
    argv = ["physics", "chain", "--steps", "5", "--out", str(out), "--snapshot", "4"]
    assert main([*argv, "--body", "bead 3"]) == 0
    with Image.open(out / "frame_4.png") as image:
        assert image.size == (960, 720)
    assert main([*argv[:-1], "9", "--out", str(tmp_path / "p")]) == 2
    assert "--snapshot 9: the world has frames 0..4" in capsys.readouterr().err
    assert main([*argv, "--body", "nobody"]) == 2
    assert "--body 'nobody': not a body" in capsys.readouterr().err
