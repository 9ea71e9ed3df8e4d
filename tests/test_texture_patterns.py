"""Textures made in code (texture/patterns.py): what their docstrings promise."""

from __future__ import annotations

import numpy as np
import pytest

from rtgp_lab.texture.image import Texture
from rtgp_lab.texture.patterns import LEVEL_RGB, checker, glyph_tile, level_rgb, tinted_levels


def test_checker_squares() -> None:
    img = checker(16, 4, light=(200, 200, 200), dark=(10, 20, 30))
    assert img.shape == (16, 16, 4) and img.dtype == np.uint8
    assert (img[0:4, 0:4, :3] == 200).all() and (img[0:4, 4:8, :3] == (10, 20, 30)).all()
    assert (img[4:8, 4:8, :3] == 200).all() and (img[..., 3] == 255).all()


def test_glyph_tile_is_asymmetric() -> None:
    """No flip or rotation maps the tile onto itself (it shows which way u and v run)."""
    img = glyph_tile(16)
    assert img.shape == (16, 16, 4)
    for other in (img[::-1], img[:, ::-1], np.rot90(img), np.rot90(img, 2), np.rot90(img, 3)):
        assert not np.array_equal(other, img)
    # Row 0 is v = 0, the bottom of the picture: the F's top bar is near the last rows.
    ink = (img[..., 0] == 90).sum(axis=1)
    assert ink[-4:].sum() > ink[:4].sum()
    with pytest.raises(ValueError, match="multiple of 8"):
        glyph_tile(12)


def test_tinted_levels_blend_towards_the_level_colour() -> None:
    base = Texture.from_array(checker(8, 2))
    tinted = tinted_levels(base, 1.0)
    assert tinted.n_levels == base.n_levels
    for k, level in enumerate(tinted.levels):
        assert (level[..., :3] == level_rgb(k)).all()
    half = tinted_levels(base, 0.5).levels[0][0, 0, :3].astype(int)
    expected = np.rint((base.levels[0][0, 0, :3] + LEVEL_RGB[0].astype(float)) / 2)
    assert (half == expected).all()
    assert level_rgb(len(LEVEL_RGB)) == level_rgb(0)
    with pytest.raises(ValueError, match="rgba8"):
        tinted_levels(Texture.from_array(np.zeros((4, 4), dtype=np.float32)))
