"""Terrain level of detail (mesh/terrain.py, the built-in scene terrain): no crack lets the
background through where the full-resolution terrain covers the frame (the brute-force
render is the oracle; without skirts there are cracks, so the check can fail), levels and
triangle counts follow the distance rule, and the coarse levels are samples of the field."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.ndimage import binary_erosion

from rtgp_lab.mesh.terrain import height_field, terrain_chunks
from rtgp_lab.pipeline.frame import render
from rtgp_lab.scene.builtin import (
    TERRAIN_CELLS,
    TERRAIN_CHUNK,
    TERRAIN_D0,
    TERRAIN_EYE,
    terrain_scene,
)

W, H = 160, 120
#: A second view, low over the field and looking along it (grazing: cracks show widest).
_LOW = ((130.0, 12.0, 70.0), (20.0, -4.0, 40.0))


def _background(scene_kwargs: dict) -> np.ndarray:
    frame = render(terrain_scene(**scene_kwargs), W, H)
    return frame.depth == 1.0


def _cracks(background: np.ndarray, inside: np.ndarray) -> np.ndarray:
    """Background pixels inside the full-resolution mask with terrain above and below them
    in their column: holes in the surface, not a silhouette that moved (a coarse level's
    horizon may sit lower, a height field has no overhang)."""
    terrain = ~background
    above = np.maximum.accumulate(terrain, axis=0)
    below = np.maximum.accumulate(terrain[::-1], axis=0)[::-1]
    return background & inside & above & below


@pytest.mark.parametrize("view", ["builtin", "low"])
def test_skirts_leave_no_crack(view: str) -> None:
    """Where the full-resolution field covers a pixel (its mask shrunk by two pixels), the
    LOD terrain with skirts shows no background between terrain pixels; without skirts it
    does (the cracks), so the check can fail; the skirts change no pixel's colour where
    both frames are terrain only through the levels (the same pixels are covered)."""
    camera = {} if view == "builtin" else {"eye": _LOW[0], "target": _LOW[1]}
    full = ~_background({"full": True, "skirts": False, **camera})
    inside = binary_erosion(full, iterations=2)
    assert inside.sum() > 0.4 * W * H
    open_ = _background({"skirts": False, **camera})
    assert _cracks(open_, inside).sum() > 0
    skirted = _background(camera)
    assert not _cracks(skirted, inside).any()
    assert np.array_equal(skirted, open_ & skirted)  # skirts only ever cover


def test_levels_and_triangles_fall_with_distance() -> None:
    """Each chunk's level is clamp(floor(log2(d / d0)) + 1, 0, 4) of its distance, so the
    levels rise and the triangles (2 (16 / 2^l)² on the surface, 2 · 16 / 2^l a side in
    the skirts, on the sides whose neighbour has another level: none on the rim or
    between chunks of one level) fall with distance; the scene uses every level from 0 to
    3 and draws a small part of the full resolution's triangles; coarse vertices are
    samples of the field."""
    heights = height_field(TERRAIN_CELLS, 1.0, 14.0, 1 / 24)
    eye = np.array(TERRAIN_EYE)
    chunks = terrain_chunks(heights, 1.0, TERRAIN_CHUNK, eye, TERRAIN_D0)
    d = np.array([c.distance for c in chunks])
    level = np.array([c.level for c in chunks])
    order = np.argsort(d)
    assert np.all(np.diff(level[order]) >= 0)
    grid = {(c.row, c.col): c.level for c in chunks}
    same = 0
    for c in chunks:
        lo, hi = (0.0, TERRAIN_D0) if c.level == 0 else (TERRAIN_D0 * 2.0 ** (c.level - 1),
                                                           TERRAIN_D0 * 2.0**c.level)  # fmt: skip
        assert lo <= c.distance < hi or c.level == 4
        n = TERRAIN_CHUNK // 2**c.level
        around = [grid.get(k) for k in ((c.row - 1, c.col), (c.row, c.col + 1),
                                        (c.row + 1, c.col), (c.row, c.col - 1))]  # fmt: skip
        sides = sum(x is not None and x != c.level for x in around)
        same += sum(x == c.level for x in around)
        assert c.surface_triangles == 2 * n * n and c.skirt_triangles == 2 * n * sides
        top = c.positions[: (n + 1) ** 2]
        i, j = np.rint(top[:, 2]).astype(int), np.rint(top[:, 0]).astype(int)
        assert np.array_equal(top[:, 1], heights[i, j])
    triangles = np.array([c.surface_triangles for c in chunks])
    assert np.all(np.diff(triangles[order]) <= 0)
    assert {0, 1, 2, 3} <= set(level.tolist())
    assert same > 0 and 0 < sum(c.skirt_triangles for c in chunks)
    assert triangles.sum() < 0.2 * 2 * TERRAIN_CELLS**2


def test_skirts_hang_below_the_border_and_face_out() -> None:
    """Every skirt's bottom is below the lowest full-resolution sample of its chunk's
    border, and its triangles face away from the chunk (outward normals); none hangs from
    the field's rim."""
    heights = height_field(64, 1.0, 14.0, 1 / 24)
    chunks = terrain_chunks(heights, 1.0, 16, np.array([-5.0, 20.0, -5.0]), 16.0)
    assert sum(c.skirt_triangles > 0 for c in chunks) >= 4
    for c in chunks:
        if c.skirt_triangles == 0:  # every neighbour at its level
            continue
        block = heights[16 * c.row : 16 * c.row + 17, 16 * c.col : 16 * c.col + 17]
        border = np.r_[block[0], block[-1], block[:, 0], block[:, -1]]
        sk = c.indices[-c.skirt_triangles :]
        p = c.positions
        assert p[sk].reshape(-1, 3)[:, 1].min() < border.min()
        normal = np.cross(p[sk[:, 1]] - p[sk[:, 0]], p[sk[:, 2]] - p[sk[:, 0]])
        centre = np.array([16 * c.col + 8, 0.0, 16 * c.row + 8])
        out = (p[sk].mean(axis=1) - centre) * [1.0, 0.0, 1.0]
        assert np.all(np.einsum("ij,ij->i", normal, out) > 0)
        for axis in (0, 2):  # a skirt triangle stands on one line x = k or z = k, k inside
            xs = p[sk][:, :, axis]
            on_line = np.all(xs == xs[:, :1], axis=1)
            assert not np.any(on_line & np.isin(xs[:, 0], [0.0, 64.0]))


def test_bad_chunking() -> None:
    heights = height_field(32, 1.0, 1.0, 0.1)
    with pytest.raises(ValueError, match="chunk_cells must be a power of two dividing N = 32"):
        terrain_chunks(heights, 1.0, 12, np.zeros(3), 10.0)
    with pytest.raises(ValueError, match=r"heights must be a square \(N \+ 1, N \+ 1\) grid"):
        terrain_chunks(heights[:, :-1], 1.0, 16, np.zeros(3), 10.0)
    with pytest.raises(ValueError, match="cells must be an integer >= 1"):
        height_field(0, 1.0, 1.0, 0.1)
