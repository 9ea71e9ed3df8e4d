"""A BRDF's lobe for one incident direction, drawn in the terminal (the shading lines of
``tui/formulas.py``): a polar plot in the plane of incidence.

    plane    spanned by n = +z and p = normalize(l_x, l_y, 0) (x̂ at normal incidence),
             l = sin θ_l·p + cos θ_l·n
    lobe     r(θ) = f(l, v(θ))·cos θ,  v(θ) = sin θ·p + cos θ·n,  θ ∈ [−90°, 90°]
             (f averaged over r, g, b; the mirror direction is θ = −θ_l)
    plot     braille dots (2 × 4 per character cell), x = r·sin θ, y = r·cos θ scaled by
             max r, n the dotted vertical axis, l a dotted ray on its side
    size     in a panel of W × H cells: width = min(W, 4·H), rows = max(round(width / 4), 5),
             so it fits the panel; a dot is about square (a cell is twice as tall as wide),
             so x ∈ [−1, 1] over 2·width dots and y ∈ [0, 1] over 4·rows dots keep one
             scale; no plot below ``PLOT_MIN_WIDTH`` columns

Shapes: S sample angles; directions in the BRDF's tangent frame (n = +z).
"""

from __future__ import annotations

import math

import numpy as np

#: The narrowest plot drawn (columns); a narrower panel gets a one-line note instead.
PLOT_MIN_WIDTH = 12

#: Braille dot bits by (column, row) inside a cell (Unicode's numbering of the 8 dots).
_DOTS = ((0x01, 0x02, 0x04, 0x40), (0x08, 0x10, 0x20, 0x80))


def incidence_plane(l_local: np.ndarray) -> tuple[np.ndarray, float]:
    """(p (3,), θ_l in radians) of the module docstring at a unit l (3,) with l_z > 0."""
    xy = np.array([l_local[0], l_local[1], 0.0])
    s = float(np.linalg.norm(xy))
    p = xy / s if s > 1e-12 else np.array([1.0, 0.0, 0.0])
    return p, math.atan2(s, float(l_local[2]))


def lobe(brdf, l_local: np.ndarray, rho: np.ndarray, samples: int = 181):
    """(θ (S,), r (S,)) of the module docstring for a BRDF object of ``rtgp_lab.shading``
    (its ``terms(l, v, rho)``) and the base colour ρ (3,)."""
    p, theta_l = incidence_plane(np.asarray(l_local, dtype=np.float64))
    n = np.array([0.0, 0.0, 1.0])
    theta = np.linspace(-0.5 * math.pi, 0.5 * math.pi, samples)
    v = np.sin(theta)[:, None] * p + np.cos(theta)[:, None] * n
    ell = np.broadcast_to(math.sin(theta_l) * p + math.cos(theta_l) * n, v.shape)
    terms = brdf.terms(np.ascontiguousarray(ell), v, np.broadcast_to(rho, v.shape).copy())
    f = np.mean(terms["diffuse"] + terms["specular"], axis=1)
    return theta, np.maximum(f, 0.0) * np.cos(theta)


def plot_size(width: int, height: int) -> tuple[int, int] | None:
    """(width, rows) of the plot in a panel of ``width`` × ``height`` cells (``size`` of
    the module docstring); None when it would be narrower than ``PLOT_MIN_WIDTH`` (or its
    five rows taller than the panel)."""
    cols = min(width, 4 * height)
    rows = max(round(cols / 4), 5)
    return (cols, rows) if cols >= PLOT_MIN_WIDTH and rows <= height else None


def polar_plot(theta: np.ndarray, r: np.ndarray, theta_l: float, width: int = 41,
               height: int = 11) -> list[str]:  # fmt: skip
    """The plot of the module docstring, ``height`` lines of ``width`` characters."""
    cols, rows = 2 * width, 4 * height
    dots = np.zeros((rows, cols), dtype=bool)
    top = float(np.max(r)) if len(r) and np.max(r) > 0 else 1.0
    cx = half = (cols - 2) / 2.0  # dot columns 0 … cols − 2, the axis on the middle one

    def put(x: np.ndarray, y: np.ndarray) -> None:  # x, y in units of top
        i = np.rint(cx + x * half).astype(np.int64)
        j = np.rint((rows - 1) * (1.0 - y)).astype(np.int64)
        ok = (i >= 0) & (i < cols) & (j >= 0) & (j < rows)
        dots[j[ok], i[ok]] = True

    axis = np.linspace(0.0, 1.0, rows)[::3]
    put(np.zeros_like(axis), axis)  # n, dotted
    ray = np.linspace(0.0, 1.0, 2 * rows)[::3]
    put(ray * math.sin(theta_l), ray * math.cos(theta_l))  # l, dotted
    fine = np.linspace(theta[0], theta[-1], 8 * cols)
    rf = np.interp(fine, theta, r) / top
    put(rf * np.sin(fine), rf * np.cos(fine))
    lines = []
    for row in range(height):
        chars = []
        for col in range(width):
            bits = 0
            for dx in range(2):
                for dy in range(4):
                    if dots[4 * row + dy, 2 * col + dx]:
                        bits |= _DOTS[dx][dy]
            chars.append(chr(0x2800 + bits) if bits else " ")
        lines.append("".join(chars))
    for label, x, y in (("n", 0.0, 1.0), ("l", math.sin(theta_l), math.cos(theta_l))):
        col = min(max(round(cx + x * half) // 2, 0), width - 1)
        row = min(max(round((rows - 1) * (1.0 - y)) // 4, 0), height - 1)
        lines[row] = lines[row][:col] + label + lines[row][col + 1 :]
    return lines
