"""The 3D picture of a collision step (pyvista off-screen): the contact points land where
the camera projects them, the selected pair's volumes are drawn in the colour of the phase
that decided it, and ``rtgp collide --snapshot`` writes the PNG.

Oracle for the pixels: the picture's own camera matrix (VTK's composite projection) maps
each recorded contact point to a pixel; the contacts are drawn over everything in a flat
colour, so the pixel there must be that colour.
"""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from rtgp_lab.cli import main
from rtgp_lab.collision.fates import FATE_BROAD, FATE_OBBS, FATE_SPHERES, step_pairs
from rtgp_lab.collision.worlds import WORLDS, make_world, simulate
from rtgp_lab.snapshot.collision import CONTACT, FATE_COLOURS, collision_picture

pytest.importorskip("pyvista")

SIZE = (480, 360)


@pytest.fixture(scope="module")
def chain():
    world = make_world("chain")
    simulate(world, 3, WORLDS["chain"].dt)
    return world.trace


def _count(image: np.ndarray, rgb: tuple[float, float, float], tol: int = 12) -> int:
    target = np.round(np.array(rgb) * 255)
    return int((np.abs(image.astype(int) - target).max(axis=2) <= tol).sum())


def test_contact_points_land_on_their_projected_pixels(chain):
    """Every contact point inside the frame is drawn (red) on the pixel its projection
    gives; the picture is not flat."""
    pic = collision_picture(chain, 0, size=SIZE)
    assert pic.image.shape == (SIZE[1], SIZE[0], 3) and pic.image.dtype == np.uint8
    assert len(np.unique(pic.image.reshape(-1, 3), axis=0)) > 50
    c = chain.step_table("contacts", 0)
    points = np.stack([c[f"point_{a}"] for a in "xyz"], axis=1)
    pixels = pic.pixels(points)
    inside = (
        (pixels[:, 0] > 2)
        & (pixels[:, 0] < SIZE[0] - 2)
        & (pixels[:, 1] > 2)
        & (pixels[:, 1] < SIZE[1] - 2)
    )
    assert inside.sum() >= 10
    red = np.round(np.array(CONTACT) * 255)
    for x, row in pixels[inside].astype(int):
        patch = pic.image[row - 1 : row + 2, x - 1 : x + 2].reshape(-1, 3).astype(int)
        assert (np.abs(patch - red).max(axis=1) <= 30).any(), (x, row)


@pytest.mark.parametrize(
    ("pair", "fate"),
    [
        (("ball", "rock"), FATE_BROAD),
        (("ball-a", "ball-b"), FATE_SPHERES),
        (("plank-a", "plank-b"), FATE_OBBS),
    ],
)
def test_the_pair_is_drawn_in_its_fate_colour(chain, pair, fate):
    """The pair's AABBs (and the volume that dropped it) in FATE_COLOURS[fate]; the other
    fates' colours are absent (nothing else is drawn in them)."""
    names = [b.name for b in chain.bodies()]
    ids = (names.index(pair[0]), names.index(pair[1]))
    p = step_pairs(chain, 0)
    assert p.fate[p.find(*ids)] == fate
    for view in ("world", "pair"):
        image = collision_picture(chain, 0, ids, view, SIZE).image
        assert _count(image, FATE_COLOURS[fate]) > 200, view
        for other, colour in FATE_COLOURS.items():
            if other != fate and colour != (0.75, 0.75, 0.75):
                assert _count(image, colour, tol=6) < 20, (view, other)
    plain = collision_picture(chain, 0, size=SIZE).image
    assert _count(plain, FATE_COLOURS[fate]) < 20  # no pair chosen: no highlight


def test_bad_arguments(chain):
    with pytest.raises(ValueError, match=r"steps 0\.\.2"):
        collision_picture(chain, 3)
    with pytest.raises(ValueError, match="two different bodies"):
        collision_picture(chain, 0, (1, 1))
    with pytest.raises(ValueError, match="expected one of world, pair"):
        collision_picture(chain, 0, view="top")


def test_cli_snapshot_writes_the_png(tmp_path, capsys):
    out = tmp_path / "snap"
    args = [
        "collide",
        "chain",
        "--steps",
        "2",
        "--out",
        str(out),
        "--snapshot",
        "1",
        "--pair",
        "plank-a,plank-b",
        "--view",
        "pair",
        "--size",
        "320x240",
    ]
    assert main(args) == 0
    assert "step_1.png" in capsys.readouterr().out
    with Image.open(out / "step_1.png") as im:
        assert im.size == (320, 240)
        assert _count(np.asarray(im.convert("RGB")), FATE_COLOURS[FATE_OBBS]) > 100
    assert (out / "world.npz").is_file()
