"""Textures made in code: a checkerboard, a glyph tile, mip levels tinted by level.

Images follow ``image.py``: (h, w, 4) uint8, **row j is texel row j along v** (row 0 at
v = 0, the bottom of the picture).

    checker(64, 8)            8 × 8-texel squares of two colours (square (0, 0) light)
    glyph_tile(16)            a bordered tile with an upright "F": asymmetric under every
                              flip and rotation, so the picture shows which way u and v run
    tinted_levels(t, 0.6)     every level k blended towards LEVEL_RGB[k]: the colour on
                              screen names the level that was read
    brick_heights(128)        a height map of running-bond bricks, grooved joints

LEVEL_RGB is also the λ overlay's palette (``tui/overlays.py``), so a tinted texture and
the overlay agree: the overlay shows λ', the tint shows the level actually read.
"""

from __future__ import annotations

import numpy as np

from rtgp_lab.texture.image import Texture

#: One colour per mip level (level k uses row k mod 10): red, orange, yellow, green, teal,
#: blue, violet, magenta, brown, grey.
LEVEL_RGB: np.ndarray = np.array(
    [[230, 40, 40], [245, 140, 30], [235, 215, 40], [70, 190, 70], [40, 190, 180],
     [50, 110, 230], [140, 70, 220], [220, 60, 190], [150, 100, 60], [150, 150, 150]],
    dtype=np.uint8,
)  # fmt: skip
LEVEL_RGB.setflags(write=False)

# The "F" of the glyph tile, top row first (as it reads on screen), 8 × 8.
_GLYPH = (
    "........",
    ".######.",
    ".##.....",
    ".#####..",
    ".##.....",
    ".##.....",
    ".##.....",
    "........",
)


def level_rgb(k: int) -> tuple[int, int, int]:
    """The colour of mip level ``k`` (LEVEL_RGB, cycling)."""
    r, g, b = (int(c) for c in LEVEL_RGB[k % len(LEVEL_RGB)])
    return r, g, b


def checker(
    size: int = 64,
    cell: int = 8,
    light: tuple[int, int, int] = (235, 225, 200),
    dark: tuple[int, int, int] = (40, 60, 110),
) -> np.ndarray:
    """(size, size, 4) uint8: squares of ``cell`` texels, light where (i // cell + j // cell)
    is even (so the square at texel (0, 0) is light)."""
    i, j = np.meshgrid(np.arange(size), np.arange(size))
    even = ((i // cell + j // cell) % 2 == 0)[..., None]
    rgb = np.where(even, np.array(light), np.array(dark))
    return np.concatenate([rgb, np.full((size, size, 1), 255)], axis=2).astype(np.uint8)


def glyph_tile(size: int = 16) -> np.ndarray:
    """(size, size, 4) uint8: an orange tile, a dark one-texel border and an upright "F"
    (the glyph scaled to fill the tile, ``size`` a multiple of 8)."""
    if size % 8:
        raise ValueError(f"glyph_tile size must be a multiple of 8, got {size}")
    k = size // 8
    ink = np.array([[c == "#" for c in row] for row in _GLYPH]).repeat(k, 0).repeat(k, 1)
    img = np.empty((size, size, 4), dtype=np.uint8)
    img[...] = (240, 160, 60, 255)
    img[ink] = (90, 40, 20, 255)
    img[[0, -1], :] = img[:, [0, -1]] = (60, 30, 15, 255)
    return np.ascontiguousarray(img[::-1])  # top row first -> row 0 at v = 0


def tinted_levels(texture: Texture, amount: float = 0.6) -> Texture:
    """``texture`` with level k blended towards LEVEL_RGB[k] by ``amount`` (RGB; alpha kept).

    Args:
        texture: an ``rgba8`` texture (its levels are used as they are).
        amount: 0 keeps the texels, 1 replaces them by the level's colour.
    """
    if texture.format != "rgba8":
        raise ValueError(f"tinted_levels needs an rgba8 texture, got {texture.format}")
    levels = []
    for k, lv in enumerate(texture.levels):
        out = lv.copy()
        tint = np.array(level_rgb(k), dtype=np.float64)
        out[..., :3] = np.rint(lv[..., :3] * (1.0 - amount) + tint * amount).astype(np.uint8)
        levels.append(out)
    return Texture.from_levels(levels, name=f"{texture.name}, tinted by level")


def brick_heights(
    size: int = 128, rows: int = 8, columns: int = 4, mortar: float = 3.0
) -> np.ndarray:
    """A height map of running-bond bricks, (size, size) float64 in [0, 1], row 0 at v = 0.

    ``rows`` courses of ``columns`` bricks, every other course shifted by half a brick;
    h = smoothstep(0, mortar, d) with d the distance in texels to the nearest joint, so
    the joints are grooves (h = 0) and the faces flat (h = 1), tileable (REPEAT).
    """
    j, i = np.mgrid[0:size, 0:size].astype(np.float64) + 0.5
    course_h, brick_w = size / rows, size / columns
    course = np.floor(j / course_h)
    x = (i + 0.5 * brick_w * (course % 2)) % brick_w
    y = j % course_h
    d = np.minimum(np.minimum(x, brick_w - x), np.minimum(y, course_h - y))
    t = np.clip(d / mortar, 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)
