"""Bounding volumes of a point set (notes: "Bounding Volume Hierarchies": sphere, AABB,
OBB, k-DOP, convex hull), from the loosest and cheapest to the tightest.

    sphere_ritter(points)   two passes: a guess from extreme points, grown to fit (~5-20% big)
    sphere_welzl(points)    the smallest enclosing sphere (Welzl 1991, move-to-front)
    aabb(points)            min and max per axis
    obb_pca(points)         axes from the covariance of the hull's surface (PCA), then extents
    kdop(points, k)         k/2 slabs along fixed directions: k = 6 (the AABB), 14, 18, 26
    convex_hull(points)     scipy.spatial.ConvexHull (Qhull): the tightest convex volume

Shapes: points (n, 3) float64. Each volume has ``volume()`` and ``contains(points, tol)``.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import linprog
from scipy.spatial import ConvexHull, HalfspaceIntersection, QhullError

from rtgp_lab.spatial.tolerances import SPATIAL


def _points(points: ArrayLike, func: str) -> np.ndarray:
    p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    if len(p) == 0 or not np.all(np.isfinite(p)):
        raise ValueError(f"{func}: points must be a non-empty finite (n, 3) array")
    return p


@dataclass(frozen=True, eq=False)
class Sphere:
    center: np.ndarray
    radius: float

    def volume(self) -> float:
        return 4.0 / 3.0 * np.pi * self.radius**3

    def contains(self, points: ArrayLike, tol: float = 1e-9) -> np.ndarray:
        d = np.linalg.norm(np.asarray(points, dtype=np.float64) - self.center, axis=-1)
        return d <= self.radius + tol


@dataclass(frozen=True, eq=False)
class AABB:
    lo: np.ndarray
    hi: np.ndarray

    def volume(self) -> float:
        return float(np.prod(self.hi - self.lo))

    def contains(self, points: ArrayLike, tol: float = 1e-9) -> np.ndarray:
        p = np.asarray(points, dtype=np.float64)
        return np.all((p >= self.lo - tol) & (p <= self.hi + tol), axis=-1)


@dataclass(frozen=True, eq=False)
class OBB:
    """center (3,), axes (3, 3) orthonormal axes as columns, half (3,) half-extents."""

    center: np.ndarray
    axes: np.ndarray
    half: np.ndarray

    def volume(self) -> float:
        return float(8.0 * np.prod(self.half))

    def contains(self, points: ArrayLike, tol: float = 1e-9) -> np.ndarray:
        local = (np.asarray(points, dtype=np.float64) - self.center) @ self.axes
        return np.all(np.abs(local) <= self.half + tol, axis=-1)


@dataclass(frozen=True, eq=False)
class KDOP:
    """normals (k/2, 3) slab directions (not unit), d_min, d_max (k/2,): d_min ≤ n·x ≤ d_max."""

    normals: np.ndarray
    d_min: np.ndarray
    d_max: np.ndarray

    @property
    def k(self) -> int:
        return 2 * len(self.normals)

    def volume(self) -> float:
        """Volume of the polytope, the intersection of the k half-spaces (Qhull)."""
        unit = self.normals / np.linalg.norm(self.normals, axis=1, keepdims=True)
        scale = np.linalg.norm(self.normals, axis=1)
        lo, hi = self.d_min / scale, self.d_max / scale
        if np.any(hi - lo <= 0):
            return 0.0
        # Half-spaces A x + b <= 0: n·x − d_max <= 0 and −n·x + d_min <= 0.
        halfspaces = np.r_[np.c_[unit, -hi], np.c_[-unit, lo]]
        inside = _chebyshev_center(halfspaces)
        hull = ConvexHull(HalfspaceIntersection(halfspaces, inside).intersections)
        return float(hull.volume)

    def contains(self, points: ArrayLike, tol: float = 1e-9) -> np.ndarray:
        proj = np.asarray(points, dtype=np.float64) @ self.normals.T
        return np.all((proj >= self.d_min - tol) & (proj <= self.d_max + tol), axis=-1)


def _chebyshev_center(halfspaces: np.ndarray) -> np.ndarray:
    """The centre of the largest ball inside {x : A x + b ≤ 0} (unit rows of A), by the
    linear program max y s.t. A x + y ≤ −b: a point strictly inside for Qhull."""
    a, b = halfspaces[:, :3], halfspaces[:, 3]
    res = linprog(
        np.r_[0.0, 0.0, 0.0, -1.0],
        A_ub=np.c_[a, np.ones(len(a))],
        b_ub=-b,
        bounds=[(None, None)] * 3 + [(0, None)],
    )
    return np.asarray(res.x[:3])


@dataclass(frozen=True, eq=False)
class Hull:
    """The convex hull: ``points`` (m, 3) its vertices, ``equations`` (f, 4) n·x + d ≤ 0."""

    points: np.ndarray
    equations: np.ndarray
    hull_volume: float

    def volume(self) -> float:
        return self.hull_volume

    def contains(self, points: ArrayLike, tol: float = 1e-9) -> np.ndarray:
        p = np.asarray(points, dtype=np.float64)
        return np.all(p @ self.equations[:, :3].T + self.equations[:, 3] <= tol, axis=-1)


def sphere_ritter(points: ArrayLike) -> Sphere:
    """Ritter (1990): the two points farthest apart along x, y or z span a first sphere; every
    point outside grows it just enough (the new sphere touches the old one's far side and the
    point). One pass each; typically 5-20% larger than the smallest sphere."""
    p = _points(points, "sphere_ritter")
    spans = [(p[np.argmin(p[:, a])], p[np.argmax(p[:, a])]) for a in range(3)]
    a, b = max(spans, key=lambda s: float(np.sum((s[1] - s[0]) ** 2)))
    center, radius = (a + b) / 2, float(np.linalg.norm(b - a)) / 2
    for q in p:
        d = float(np.linalg.norm(q - center))
        if d > radius:
            new_radius = (radius + d) / 2
            center = center + (d - new_radius) / d * (q - center)
            radius = new_radius
    return Sphere(center, radius)


def _circumsphere(support: list[np.ndarray]) -> tuple[np.ndarray, float]:
    """The smallest sphere with all of 1-4 support points on its surface: centre in their
    affine hull, equidistant from all (a small linear system, least squares for the
    degenerate cases)."""
    if len(support) == 1:
        return support[0].copy(), 0.0
    p0 = support[0]
    e = np.array([q - p0 for q in support[1:]])  # (m, 3)
    # c = p0 + Eᵀ λ with |c − q_i|² = |c − p0|²  ⇔  2 (E Eᵀ) λ = |e_i|².
    gram = e @ e.T
    rhs = 0.5 * np.sum(e * e, axis=1)
    lam, *_ = np.linalg.lstsq(gram, rhs, rcond=None)
    center = p0 + lam @ e
    return center, float(max(np.linalg.norm(q - center) for q in support))


def sphere_welzl(points: ArrayLike, seed: int = 0) -> Sphere:
    """The minimal enclosing sphere by Welzl's algorithm in its move-to-front form (Gärtner
    1999): expected linear time after a random shuffle. A point outside the current sphere
    must lie on the boundary of the smallest sphere of the points seen so far, so it joins
    the support set (at most 4 points, so the recursion is at most 4 deep)."""
    p = _points(points, "sphere_welzl")
    p = p[np.random.default_rng(seed).permutation(len(p))]
    tol = SPATIAL.welzl_contain
    pts = [row for row in p]

    def outside(q: np.ndarray, c: np.ndarray, r: float) -> bool:
        return float(np.linalg.norm(q - c)) > r * (1 + tol) + tol

    def mtf(n: int, support: list[np.ndarray]) -> tuple[np.ndarray, float]:
        if support:
            c, r = _circumsphere(support)
        else:
            c, r = pts[0].copy(), -1.0
        if len(support) == 4:
            return c, r
        for i in range(n):
            if r < 0 or outside(pts[i], c, r):
                c, r = mtf(i, [*support, pts[i]])
                # Move to front: points that forced a change are tried first next time.
                pts.insert(0, pts.pop(i))
        return c, r

    center, radius = mtf(len(pts), [])
    return Sphere(center, max(radius, 0.0))


def aabb(points: ArrayLike) -> AABB:
    """min and max of every coordinate."""
    p = _points(points, "aabb")
    return AABB(p.min(axis=0), p.max(axis=0))


def obb_pca(points: ArrayLike) -> OBB:
    """An OBB from principal component analysis: the axes are the eigenvectors of the
    covariance of the convex hull's surface (uniform over its area, so that dense patches
    of vertices do not tilt the box; Gottschalk 1996), the extents the min and max of the
    points projected on them. Not the minimal OBB, but close for elongated shapes."""
    p = _points(points, "obb_pca")
    try:
        hull = ConvexHull(p)
        tri = p[hull.simplices]  # (f, 3, 3)
        area = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
        centroid = tri.mean(axis=1)
        mean = (area[:, None] * centroid).sum(0) / area.sum()
        # Second moments of each triangle: (Σ v_i v_iᵀ + 9 m mᵀ)/12 (uniform density).
        outer = np.einsum("fvi,fvj->fij", tri, tri) + 9 * np.einsum(
            "fi,fj->fij", centroid, centroid
        )
        cov = (area[:, None, None] * outer / 12).sum(0) / area.sum() - np.outer(mean, mean)
    except (QhullError, ValueError):  # flat or degenerate point sets: the vertices' covariance
        cov = np.cov(p.T) if len(p) > 1 else np.eye(3)
    _, axes = np.linalg.eigh(cov)
    if np.linalg.det(axes) < 0:
        axes[:, 0] = -axes[:, 0]  # a rotation, not a reflection
    local = p @ axes
    lo, hi = local.min(axis=0), local.max(axis=0)
    return OBB(axes @ ((lo + hi) / 2), axes, (hi - lo) / 2)


def kdop_normals(k: int) -> np.ndarray:
    """The k/2 fixed slab directions: 6 the axes; 14 + the 4 cube diagonals (±1, ±1, 1); 18
    the axes + the 6 edge diagonals (1, ±1, 0), ...; 26 all of them."""
    axes = np.eye(3)
    corners = np.array([[1, 1, 1], [1, 1, -1], [1, -1, 1], [-1, 1, 1]], dtype=np.float64)
    edges = np.array(
        [
            v
            for i, j in itertools.combinations(range(3), 2)
            for v in (axes[i] + axes[j], axes[i] - axes[j])
        ]
    )
    sets = {6: [axes], 14: [axes, corners], 18: [axes, edges], 26: [axes, corners, edges]}
    if k not in sets:
        raise ValueError(f"kdop_normals: k must be one of {sorted(sets)}, got {k}")
    return np.concatenate(sets[k])


def kdop(points: ArrayLike, k: int = 14) -> KDOP:
    """The k-DOP: for every fixed direction n, the slab [min n·p, max n·p]."""
    p = _points(points, "kdop")
    normals = kdop_normals(k)
    proj = p @ normals.T
    return KDOP(normals, proj.min(axis=0), proj.max(axis=0))


def convex_hull(points: ArrayLike) -> Hull:
    """The convex hull by Qhull; its vertices are points of the input (the notes)."""
    p = _points(points, "convex_hull")
    hull = ConvexHull(p)
    return Hull(p[hull.vertices], hull.equations, float(hull.volume))
