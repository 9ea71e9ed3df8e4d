"""Terrain level of detail: a height field cut into square chunks, each drawn at a level
chosen by its distance from the eye, with skirts against cracks (notes: "Polygon Meshes",
terrain LOD).

Heights h[i, j] sit on an (N + 1) x (N + 1) grid of spacing s, at x = j s, z = i s. The
field is cut into C x C chunks of K = N / C cells a side. Level l of a chunk keeps every
2^l-th sample: K / 2^l cells a side, 2 (K / 2^l)² triangles. Its vertices are samples of the
field, so the levels nest and a coarse level is exact at its own vertices.

Level from distance: a level's geometric error grows about as 2^l and its projected error as
error / d, so the level that keeps the projected error about constant doubles its distance
from one level to the next:

    l = clamp(floor(log2(d / d0)) + 1, 0, L)      (0 while d < d0)

with d the eye's distance to the chunk's box and d0 the distance up to which the full
resolution is drawn.

Cracks: where neighbouring chunks differ in level, the finer one's border has samples that
the coarser one's border jumps over (T-junctions), the two border polylines part, and the
background shows between them. A skirt hangs a vertical strip from every chunk's border down
to below the lowest sample of the field on that border (minus a margin of one spacing), on
the sides whose neighbour is at another level: none on the field's own rim, which has no
neighbour to part from, nor where the neighbour has the same level, whose border is the
same samples joined by the same edges, so nothing parts. (A skirt there would only lie
under the neighbour's surface, meeting it along the shared edge in a tie of depths that
two implementations' depth roundings break differently.)
Both polylines on a shared border lie above that lowest sample, so where one is below the
other, the other chunk's skirt fills the gap beneath it; and a skirt shares its chunk's
border vertices, so the two meet edge to edge (no gap of their own). Skirt vertices take
the normal of the border vertex above them, so the skirt is lit like the ground it hangs
from.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rtgp_lab.procedural.fractal import fbm


def height_field(cells: int, spacing: float, amplitude: float, frequency: float) -> np.ndarray:
    """(cells + 1, cells + 1) heights: amplitude · fBm (5 octaves of improved Perlin noise)
    at frequency · (x, z); deterministic."""
    if not isinstance(cells, int | np.integer) or cells < 1:
        raise ValueError(f"height_field: cells must be an integer >= 1, got {cells!r}")
    t = np.arange(cells + 1) * spacing * frequency
    zz, xx = np.meshgrid(t, t, indexing="ij")
    return amplitude * fbm(np.c_[xx.ravel(), zz.ravel()] + 0.37).reshape(cells + 1, cells + 1)


def level_of_distance(distance: np.ndarray, d0: float, levels: int) -> np.ndarray:
    """clamp(floor(log2(d / d0)) + 1, 0, levels) (module docstring)."""
    d = np.asarray(distance, dtype=np.float64)
    with np.errstate(divide="ignore"):
        raw = np.floor(np.log2(np.maximum(d, 0.0) / d0)) + 1.0
    return np.clip(raw, 0, levels).astype(np.int64)


@dataclass(frozen=True)
class Chunk:
    """One chunk at its level.

    Attributes:
        row, col: the chunk's place in the C x C grid (row along z, col along x).
        level: its level; distance: the eye's distance to its box.
        positions, normals: (V, 3) the grid's vertices, then the skirt's bottom vertices.
        indices: (T, 3) the surface's triangles, then the skirt's.
        skirt_triangles: how many of the triangles are the skirt's (the last ones).
    """

    row: int
    col: int
    level: int
    distance: float
    positions: np.ndarray
    normals: np.ndarray
    indices: np.ndarray
    skirt_triangles: int

    @property
    def surface_triangles(self) -> int:
        return len(self.indices) - self.skirt_triangles


def _border(n: int) -> np.ndarray:
    """The border vertices of an n x n grid of (n + 1)² vertices, once round."""
    top = np.arange(n)
    right = n + (n + 1) * np.arange(n)
    bottom = (n + 1) * n + n - np.arange(n)
    left = (n + 1) * (n - np.arange(n))
    return np.r_[top, right, bottom, left]


def chunk_mesh(
    heights: np.ndarray,
    spacing: float,
    normals: np.ndarray,
    row: int,
    col: int,
    cells: int,
    level: int,
    skirt: tuple[bool, bool, bool, bool],
) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """(positions, normals, indices, skirt triangles) of chunk (row, col) of ``cells`` cells
    a side at ``level``; triangles counter-clockwise seen from above (+y); skirts facing out
    of the chunk on the sides ``skirt`` names (low z, high x, high z, low x)."""
    step = 2**level
    n = cells // step
    idx = row * cells + step * np.arange(n + 1)
    jdx = col * cells + step * np.arange(n + 1)
    ii, jj = np.meshgrid(idx, jdx, indexing="ij")
    p = np.stack([jj * spacing, heights[ii, jj], ii * spacing], axis=-1).reshape(-1, 3)
    nrm = normals[ii, jj].reshape(-1, 3)
    r, c = (x.ravel() for x in np.meshgrid(np.arange(n), np.arange(n), indexing="ij"))
    a = r * (n + 1) + c
    b, cc, d = a + 1, a + n + 2, a + n + 1  # (i, j+1), (i+1, j+1), (i+1, j)
    tris = np.r_[np.c_[a, cc, b], np.c_[a, d, cc]]
    if not any(skirt):
        return p, nrm, tris.astype(np.int64), 0
    ring = _border(n)
    block = heights[row * cells : (row + 1) * cells + 1, col * cells : (col + 1) * cells + 1]
    # The lowest full-resolution sample on the border, minus a spacing.
    bottom = min(block[0].min(), block[-1].min(), block[:, 0].min(), block[:, -1].min()) - spacing
    low = p[ring].copy()
    low[:, 1] = bottom
    top_i = ring
    low_i = len(p) + np.arange(len(ring))
    nxt = np.roll(np.arange(len(ring)), -1)
    keep = np.repeat(np.asarray(skirt), n)  # ring edge k lies on side k // n
    sk = np.r_[np.c_[top_i, low_i, low_i[nxt]][keep], np.c_[top_i, low_i[nxt], top_i[nxt]][keep]]
    positions = np.r_[p, low]
    # Face every skirt triangle away from the chunk's centre (outward).
    e1 = positions[sk[:, 1]] - positions[sk[:, 0]]
    e2 = positions[sk[:, 2]] - positions[sk[:, 0]]
    centre = p.mean(axis=0)
    out = (positions[sk].mean(axis=1) - centre) * [1.0, 0.0, 1.0]
    flip = np.einsum("ij,ij->i", np.cross(e1, e2), out) < 0
    sk[flip] = sk[flip][:, ::-1]
    return positions, np.r_[nrm, nrm[ring]], np.r_[tris, sk].astype(np.int64), len(sk)


def field_normals(heights: np.ndarray, spacing: float) -> np.ndarray:
    """Unit normals (−∂h/∂x, 1, −∂h/∂z) of the field by central differences (one-sided at
    the rim)."""
    dz, dx = np.gradient(heights, spacing)
    n = np.stack([-dx, np.ones_like(heights), -dz], axis=-1)
    return n / np.linalg.norm(n, axis=-1, keepdims=True)


def terrain_chunks(
    heights: np.ndarray,
    spacing: float,
    chunk_cells: int,
    eye: np.ndarray,
    d0: float,
    skirts: bool = True,
    full: bool = False,
) -> list[Chunk]:
    """Every chunk of the field at the level its distance from ``eye`` picks (level 0
    everywhere when ``full``), with skirts when ``skirts`` (module docstring)."""
    h = np.asarray(heights, dtype=np.float64)
    cells = h.shape[0] - 1
    if h.ndim != 2 or h.shape[0] != h.shape[1] or cells < 1:
        raise ValueError(f"terrain: heights must be a square (N + 1, N + 1) grid, got {h.shape}")
    if chunk_cells < 1 or chunk_cells & (chunk_cells - 1) or cells % chunk_cells:
        raise ValueError(
            f"terrain: chunk_cells must be a power of two dividing N = {cells}, got {chunk_cells}"
        )
    levels = int(np.log2(chunk_cells))
    normals = field_normals(h, spacing)
    count = cells // chunk_cells
    distance = np.zeros((count, count))
    for row in range(count):
        for col in range(count):
            block = h[row * chunk_cells : (row + 1) * chunk_cells + 1,
                      col * chunk_cells : (col + 1) * chunk_cells + 1]  # fmt: skip
            lo = np.array([col * chunk_cells * spacing, block.min(), row * chunk_cells * spacing])
            hi = lo + np.array([chunk_cells * spacing, np.ptp(block), chunk_cells * spacing])
            distance[row, col] = np.linalg.norm(np.clip(eye, lo, hi) - eye)
    level = np.zeros((count, count), np.int64) if full else level_of_distance(distance, d0, levels)
    # A skirt on each side whose neighbour is at another level (the field's own rim has no
    # neighbour; one at the same level shares the border's samples and edges).
    padded = np.pad(level, 1, constant_values=-1)
    out = []
    for row in range(count):
        for col in range(count):
            here = level[row, col]
            neighbours = (padded[row, col + 1], padded[row + 1, col + 2],
                          padded[row + 2, col + 1], padded[row + 1, col])  # fmt: skip
            low_z, high_x, high_z, low_x = (bool(skirts and x >= 0 and x != here)
                                            for x in neighbours)  # fmt: skip
            p, nrm, tri, skirt = chunk_mesh(h, spacing, normals, row, col, chunk_cells,
                                            int(here), (low_z, high_x, high_z, low_x))  # fmt: skip
            out.append(Chunk(row, col, int(here), float(distance[row, col]), p, nrm, tri, skirt))
    return out
