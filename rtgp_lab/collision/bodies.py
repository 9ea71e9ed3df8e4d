"""Rigid bodies: shapes, mass properties and the collision geometry derived from them.

Shapes (one body; v vertices, f triangles):
    position: (3,) float64 world-space centre of mass, metres.
    orientation: (4,) float64 unit quaternion (w, x, y, z), world_from_body rotation.
    velocity, angular_velocity: (3,) float64 world space, m/s and rad/s.
    vertices: (v, 3) float64 body space (centre of mass at the origin); faces: (f, 3) int64.

A body of infinite mass is static: inverse mass and inverse inertia are zero, impulses do
not move it and gravity does not pull it (the ground of a lesson is a static box).

Inertia tensors about the centre of mass, in body space (standard results):
    solid sphere of radius r:        I = (2/5) m r² · 1
    solid box of full edges w, h, d: I = (m/12) diag(h² + d², w² + d², w² + h²)
    closed mesh: trimesh's volume integrals scaled to the mass (uniform density); an open
    mesh, which has no volume, gets the inertia of its bounding box.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
import trimesh
from numpy.typing import ArrayLike

from rtgp_lab.collision.tolerances import TOLERANCES
from rtgp_lab.geometry import quat_normalize
from rtgp_lab.spatial import obb_pca, sphere_welzl

BodyKind = Literal["sphere", "box", "mesh"]

#: Coulomb friction coefficient of a body unless given: a dry, everyday contact (wood on wood
#: is about 0.25–0.5, rubber on concrete 0.6–0.85; PhysX's default material has 0.5, Box2D's
#: 0.6). A box then stays put on slopes up to atan 0.5 ≈ 26.6° and a sliding body stops
#: within v0² / (2 · 0.5 · g), about 10 cm from 1 m/s.
DEFAULT_FRICTION = 0.5

#: Subdivisions of the icosphere that stands for a sphere against a mesh (320 triangles; the
#: inscribed polyhedron's faces lie within r (1 − cos 10.8°) ≈ 0.018 r of the sphere).
SPHERE_MESH_SUBDIVISIONS = 2


@dataclass(frozen=True, eq=False)
class Body:
    """One rigid body and its initial state (build with sphere_body, box_body, mesh_body).

    Attributes:
        kind: "sphere", "box" or "mesh".
        mass: kilograms; ``math.inf`` for a static body.
        restitution: coefficient of restitution in [0, 1] (a contact uses the smaller of the
            two bodies' values).
        friction: Coulomb friction coefficient μ ≥ 0, static and kinetic alike (a contact
            uses √(μ_a μ_b): ``response`` module docstring).
        radius: sphere radius (metres), 0 for other kinds.
        half_extents: (3,) box half edges along the body axes (metres), zeros for other kinds.
        vertices, faces: the collision mesh in body space: the mesh itself for a mesh body,
            the 12-triangle box, or an icosphere inscribed in the sphere (used only when a
            sphere or a box meets a mesh).
        inertia: (3, 3) body-space inertia tensor about the centre of mass (kg m²).
        position, orientation, velocity, angular_velocity: the initial state.
        name: a label for lessons and traces.
    """

    kind: BodyKind
    mass: float
    restitution: float
    friction: float
    radius: float
    half_extents: np.ndarray
    vertices: np.ndarray
    faces: np.ndarray
    inertia: np.ndarray
    position: np.ndarray
    orientation: np.ndarray
    velocity: np.ndarray
    angular_velocity: np.ndarray
    name: str = ""
    local_sphere: tuple[np.ndarray, float] = field(init=False)
    local_obb: tuple[np.ndarray, np.ndarray, np.ndarray] = field(init=False)

    def __post_init__(self) -> None:
        if not (self.mass > 0.0):
            raise ValueError(
                f"Body {self.name!r}: mass must be > 0 (inf for static), got {self.mass}"
            )
        if not (0.0 <= self.restitution <= 1.0):
            raise ValueError(
                f"Body {self.name!r}: restitution must be in [0, 1], got {self.restitution}"
            )
        if not (0.0 <= self.friction < math.inf):
            raise ValueError(
                f"Body {self.name!r}: friction must be finite and ≥ 0, got {self.friction}"
            )
        # Body-space bounding volumes, computed once (the mid phase moves them each step):
        # exact for spheres and boxes; for a mesh the smallest enclosing sphere (Welzl) and
        # a PCA-aligned OBB (rtgp_lab.spatial.volumes).
        if self.kind == "sphere":
            sphere = (np.zeros(3), self.radius)
            obb = (np.zeros(3), np.eye(3), np.full(3, self.radius))
        elif self.kind == "box":
            sphere = (np.zeros(3), float(np.linalg.norm(self.half_extents)))
            obb = (np.zeros(3), np.eye(3), self.half_extents.copy())
        else:
            welzl = sphere_welzl(self.vertices)
            pca = obb_pca(self.vertices)
            sphere = (np.asarray(welzl.center, dtype=np.float64), float(welzl.radius))
            obb = (pca.center, pca.axes, pca.half)
        object.__setattr__(self, "local_sphere", sphere)
        object.__setattr__(self, "local_obb", obb)

    @property
    def static(self) -> bool:
        """True for infinite mass."""
        return math.isinf(self.mass)

    @property
    def inverse_mass(self) -> float:
        """1/m, 0 for a static body."""
        return 0.0 if self.static else 1.0 / self.mass

    @property
    def inverse_inertia(self) -> np.ndarray:
        """(3, 3) body-space I⁻¹, zero for a static body."""
        return np.zeros((3, 3)) if self.static else np.linalg.inv(self.inertia)

    def describe(self) -> dict[str, object]:
        """JSON-ready description (trace metadata) from which ``from_description`` rebuilds
        the body exactly: its shape (a mesh body's body-space vertices and faces), mass
        properties and initial state. Floats survive JSON exactly (``repr`` round trip)."""
        out: dict[str, object] = {
            "name": self.name,
            "kind": self.kind,
            "mass": None if self.static else self.mass,
            "restitution": self.restitution,
            "friction": self.friction,
            "radius": self.radius,
            "half_extents": self.half_extents.tolist(),
            "inertia": self.inertia.tolist(),
            "position": self.position.tolist(),
            "orientation": self.orientation.tolist(),
            "velocity": self.velocity.tolist(),
            "angular_velocity": self.angular_velocity.tolist(),
        }
        if self.kind == "mesh":
            out["vertices"] = self.vertices.tolist()
            out["faces"] = self.faces.tolist()
        return out

    @classmethod
    def from_description(cls, d: Mapping[str, Any]) -> Body:
        """The body ``describe`` described, bit for bit (no re-centring, no re-normalizing).

        Raises:
            ValueError: naming the key that is missing or malformed.
        """
        try:
            kind = str(d["kind"])
            if kind not in ("sphere", "box", "mesh"):
                raise ValueError(f"kind must be sphere, box or mesh, got {kind!r}")
            mass = math.inf if d["mass"] is None else float(d["mass"])
            radius = float(d["radius"])
            half = _vector(d["half_extents"], (3,), "half_extents")
            if kind == "sphere":
                vertices, faces = _sphere_mesh(radius)
            elif kind == "box":
                vertices, faces = _box_mesh(half)
            else:
                vertices = _vector(d["vertices"], (-1, 3), "vertices")
                faces = np.array(d["faces"], dtype=np.int64).reshape(-1, 3)
                if faces.size == 0 or faces.min() < 0 or faces.max() >= len(vertices):
                    raise ValueError("faces must be non-empty and index the vertices")
            return cls(
                kind,  # type: ignore[arg-type]
                mass,
                float(d["restitution"]),
                float(d["friction"]),
                radius,
                half,
                vertices,
                faces,
                _vector(d["inertia"], (3, 3), "inertia"),
                _vector(d["position"], (3,), "position"),
                _vector(d["orientation"], (4,), "orientation"),
                _vector(d["velocity"], (3,), "velocity"),
                _vector(d["angular_velocity"], (3,), "angular_velocity"),
                name=str(d.get("name", "")),
            )
        except KeyError as exc:
            raise ValueError(f"body description lacks {exc.args[0]!r}") from None
        except (TypeError, ValueError) as exc:
            raise ValueError(f"body description {d.get('name', '')!r}: {exc}") from None


def _vector(value: Any, shape: tuple[int, ...], what: str) -> np.ndarray:
    """``value`` as a float64 array of ``shape`` (−1: any length), or ValueError."""
    arr = np.array(value, dtype=np.float64)
    fits = arr.ndim == len(shape) and all(
        s in (-1, n) for s, n in zip(shape, arr.shape, strict=True)
    )
    if not fits:
        raise ValueError(f"{what} must have shape {shape}, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{what} must be finite")
    return arr


def _sphere_mesh(radius: float) -> tuple[np.ndarray, np.ndarray]:
    """The icosphere a sphere uses against meshes (``SPHERE_MESH_SUBDIVISIONS``)."""
    mesh = trimesh.creation.icosphere(subdivisions=SPHERE_MESH_SUBDIVISIONS, radius=radius)
    return np.asarray(mesh.vertices, dtype=np.float64), np.asarray(mesh.faces, dtype=np.int64)


def _box_mesh(half: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The 12 triangles of a box with half edges ``half``."""
    mesh = trimesh.creation.box(extents=2.0 * half)
    return np.asarray(mesh.vertices, dtype=np.float64), np.asarray(mesh.faces, dtype=np.int64)


def sphere_inertia(mass: float, radius: float) -> np.ndarray:
    """(2/5) m r² · 1 (zeros for a static body)."""
    return np.eye(3) * (0.4 * mass * radius * radius) if math.isfinite(mass) else np.zeros((3, 3))


def box_inertia(mass: float, half_extents: ArrayLike) -> np.ndarray:
    """(m/12) diag(h² + d², w² + d², w² + h²) with (w, h, d) = 2 · half_extents."""
    if not math.isfinite(mass):
        return np.zeros((3, 3))
    w, h, d = 2.0 * np.asarray(half_extents, dtype=np.float64)
    return np.diag([h * h + d * d, w * w + d * d, w * w + h * h]) * (mass / 12.0)


def _state(
    position: ArrayLike,
    orientation: ArrayLike | None,
    velocity: ArrayLike | None,
    angular_velocity: ArrayLike | None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    q = np.array([1.0, 0.0, 0.0, 0.0]) if orientation is None else quat_normalize(orientation)
    zero = np.zeros(3)
    return (
        np.array(position, dtype=np.float64).reshape(3),
        np.asarray(q, dtype=np.float64),
        zero.copy() if velocity is None else np.array(velocity, dtype=np.float64).reshape(3),
        zero.copy()
        if angular_velocity is None
        else np.array(angular_velocity, dtype=np.float64).reshape(3),
    )


def sphere_body(
    radius: float,
    mass: float,
    position: ArrayLike,
    *,
    restitution: float = 0.5,
    friction: float = DEFAULT_FRICTION,
    orientation: ArrayLike | None = None,
    velocity: ArrayLike | None = None,
    angular_velocity: ArrayLike | None = None,
    name: str = "",
) -> Body:
    """A solid sphere (``mass=math.inf`` for a static one)."""
    if not radius > 0.0:
        raise ValueError(f"sphere_body: radius must be > 0, got {radius}")
    vertices, faces = _sphere_mesh(radius)
    return Body(
        "sphere",
        float(mass),
        float(restitution),
        float(friction),
        float(radius),
        np.zeros(3),
        vertices,
        faces,
        sphere_inertia(mass, radius),
        *_state(position, orientation, velocity, angular_velocity),
        name=name,
    )


def box_body(
    half_extents: ArrayLike,
    mass: float,
    position: ArrayLike,
    *,
    restitution: float = 0.5,
    friction: float = DEFAULT_FRICTION,
    orientation: ArrayLike | None = None,
    velocity: ArrayLike | None = None,
    angular_velocity: ArrayLike | None = None,
    name: str = "",
) -> Body:
    """A solid box with the given half edges along its body axes."""
    half = np.array(half_extents, dtype=np.float64).reshape(3)
    if not np.all(half > 0.0):
        raise ValueError(f"box_body: half_extents must be > 0, got {half.tolist()}")
    vertices, faces = _box_mesh(half)
    return Body(
        "box",
        float(mass),
        float(restitution),
        float(friction),
        0.0,
        half,
        vertices,
        faces,
        box_inertia(mass, half),
        *_state(position, orientation, velocity, angular_velocity),
        name=name,
    )


def mesh_body(
    vertices: ArrayLike,
    faces: ArrayLike,
    mass: float,
    position: ArrayLike,
    *,
    restitution: float = 0.5,
    friction: float = DEFAULT_FRICTION,
    orientation: ArrayLike | None = None,
    velocity: ArrayLike | None = None,
    angular_velocity: ArrayLike | None = None,
    name: str = "",
) -> Body:
    """A triangle-mesh body. The vertices are moved so that the centre of mass is the origin
    (closed mesh: of the solid; open mesh: of the bounding box); ``position`` places it."""
    v = np.array(vertices, dtype=np.float64).reshape(-1, 3)
    f = np.array(faces, dtype=np.int64).reshape(-1, 3)
    if f.size == 0 or f.min() < 0 or f.max() >= len(v):
        raise ValueError("mesh_body: faces must be non-empty and index the vertices")
    tm = trimesh.Trimesh(v, f, process=False)
    if tm.is_watertight and tm.volume > 0.0:
        centre = np.asarray(tm.center_mass, dtype=np.float64)
        inertia = (
            np.asarray(tm.moment_inertia, dtype=np.float64) * (mass / tm.mass)
            if math.isfinite(mass)
            else np.zeros((3, 3))
        )
    else:
        lo, hi = v.min(axis=0), v.max(axis=0)
        centre = 0.5 * (lo + hi)
        inertia = box_inertia(mass, np.maximum(0.5 * (hi - lo), TOLERANCES.flat_half_extent))
    return Body(
        "mesh",
        float(mass),
        float(restitution),
        float(friction),
        0.0,
        np.zeros(3),
        v - centre,
        f,
        inertia,
        *_state(position, orientation, velocity, angular_velocity),
        name=name,
    )
