"""A world of rigid bodies stepped through broad → mid → narrow phase → response.

    world = World([box_body(...), sphere_body(...)], WorldSettings(broad_phase="sap"))
    for _ in range(240):
        world.step(1 / 240)
    world.trace.table("contacts")           # every contact point of every step

State shapes (n bodies): position, velocity, omega (n, 3); orientation (n, 4) (w, x, y, z).

One step of length dt (the stages compute, ``step`` times them and records their output):

    1. update      the bodies' world-space bounding volumes (all bodies the first step,
                   then the dynamic ones: n_u of them)
    2. broad       AABB pairs by brute force, sweep-and-prune (kept between steps) or grid
    3. mid         bounding spheres, then OBBs, per pair
    4. narrow      contacts: exact for spheres and boxes, BVH + tri_tri for meshes
    5. response    gravity v ← v + g dt; impulses with restitution and Coulomb friction
                   at the contacts (a pair's e = min(e_a, e_b), μ = √(μ_a μ_b));
                   positional correction; semi-implicit Euler x ← x + v dt, with
                   q ← normalize(q + ½ dt [0, ω] q) and ω = I_w⁻¹ L re-evaluated for the new
                   orientation (angular momentum L = I_w ω is kept between collisions).

The cost model of the notes ("Collision Detection : Cost function"),

    t = n_v c_v + n_p c_p + n_u c_u,

is recorded per step as its counts (n_v bounding-volume tests: broad, mid and BVH; n_p
primitive tests: triangle pairs and analytic pairs; n_u volume updates; table ``steps``) and
the measured wall time of each term's stage (time_v: broad and mid phases; time_p: narrow
phase, which includes its BVH traversal; time_u: the update; table ``timings``), so
c = time / n can be estimated.

``World.from_trace(trace)`` rebuilds a recorded world at its initial state (bodies and
settings from the trace's metadata); ``replay(trace)`` steps it through the recorded dt.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import asdict, replace

import numpy as np

from rtgp_lab import __version__
from rtgp_lab.collision.bodies import Body
from rtgp_lab.collision.boxes import BroadPhaseResult
from rtgp_lab.collision.broad import broad_phase
from rtgp_lab.collision.mid import MidPhaseResult, WorldVolumes, mid_phase, world_volumes
from rtgp_lab.collision.narrow import NarrowPhaseResult, narrow_phase
from rtgp_lab.collision.record import WorldTrace
from rtgp_lab.collision.response import ImpulseResult, positional_correction, resolve_contacts
from rtgp_lab.collision.sap import SweepAndPrune
from rtgp_lab.collision.settings import WorldSettings as WorldSettings
from rtgp_lab.geometry import quat_mul, quat_to_matrix
from rtgp_lab.spatial import BVH


class World:
    """Rigid bodies, their state and the collision pipeline (module docstring).

    Args:
        bodies: the bodies, at their initial state.
        settings: how the world steps (default ``WorldSettings()``).
        name: a label kept in the trace (the built-in worlds' names).
    """

    def __init__(
        self, bodies: Sequence[Body], settings: WorldSettings | None = None, name: str = ""
    ) -> None:
        self.bodies: tuple[Body, ...] = tuple(bodies)
        self.name = name
        self.settings = WorldSettings() if settings is None else settings
        self.position = np.array([b.position for b in self.bodies], dtype=np.float64).reshape(-1, 3)
        self.orientation = np.array([b.orientation for b in self.bodies]).reshape(-1, 4)
        self.velocity = np.array([b.velocity for b in self.bodies], dtype=np.float64).reshape(-1, 3)
        self.omega = np.array([b.angular_velocity for b in self.bodies]).reshape(-1, 3)
        self.static = np.array([b.static for b in self.bodies], dtype=bool)
        self.velocity[self.static] = 0.0
        self.omega[self.static] = 0.0
        self.inv_mass = np.array([b.inverse_mass for b in self.bodies])
        self.mass = np.array([0.0 if b.static else b.mass for b in self.bodies])
        self.restitution = np.array([b.restitution for b in self.bodies])
        self.friction = np.array([b.friction for b in self.bodies])
        self._inv_inertia_body = np.array([b.inverse_inertia for b in self.bodies]).reshape(
            -1, 3, 3
        )
        self._inertia_body = np.array([b.inertia for b in self.bodies]).reshape(-1, 3, 3)
        self._rotations = np.zeros((len(self.bodies), 3, 3))
        self._rotations_of: np.ndarray | None = None
        self.step_index = 0
        self.time = 0.0
        self._volumes: WorldVolumes | None = None
        self._bvhs: dict[int, BVH] = {}
        self._sap = SweepAndPrune(self.settings.sap_axis)
        self.trace = WorldTrace(
            {
                "package_version": __version__,
                "name": name,
                "bodies": [b.describe() for b in self.bodies],
                "settings": asdict(self.settings),
            },
            self.bodies,
        )

    @classmethod
    def from_trace(cls, trace: WorldTrace) -> World:
        """The world ``trace`` recorded, rebuilt at its initial state (nothing stepped)."""
        return cls(trace.bodies(), trace.settings(), str(trace.meta.get("name", "")))

    # Derived quantities ---------------------------------------------------------------------
    def rotations(self) -> np.ndarray:
        """(n, 3, 3) world_from_body rotation matrices of the current orientations."""
        if self._rotations_of is None or not np.array_equal(self._rotations_of, self.orientation):
            self._rotations = np.array([quat_to_matrix(q) for q in self.orientation]).reshape(
                -1, 3, 3
            )
            self._rotations_of = self.orientation.copy()
        return self._rotations

    def inverse_inertia_world(self) -> np.ndarray:
        """(n, 3, 3) I_w⁻¹ = R I_body⁻¹ Rᵀ (zeros for static bodies)."""
        r = self.rotations()
        return np.einsum("nij,njk,nlk->nil", r, self._inv_inertia_body, r)

    def inertia_world(self) -> np.ndarray:
        """(n, 3, 3) I_w = R I_body Rᵀ."""
        r = self.rotations()
        return np.einsum("nij,njk,nlk->nil", r, self._inertia_body, r)

    def kinetic_energy(self) -> float:
        """Σ ½ m |v|² + ½ ω·I_w ω over the dynamic bodies (J)."""
        lin = 0.5 * float(np.sum(self.mass * np.sum(self.velocity**2, axis=1)))
        ang = 0.5 * float(np.einsum("ni,nij,nj->", self.omega, self.inertia_world(), self.omega))
        return lin + ang

    def potential_energy(self) -> float:
        """Σ −m g·x over the dynamic bodies (J)."""
        return -float(np.sum(self.mass * (self.position @ np.asarray(self.settings.gravity))))

    # The step -------------------------------------------------------------------------------
    def _broad(self, lo: np.ndarray, hi: np.ndarray) -> BroadPhaseResult:
        if self.settings.broad_phase == "sap":
            return self._sap.update(lo, hi)
        return broad_phase(lo, hi, self.settings.broad_phase, self.settings.cell_size)

    def step(self, dt: float) -> dict[str, dict[str, np.ndarray]]:
        """Advance by ``dt`` seconds; returns this step's tables (also recorded in ``trace``)."""
        if not dt > 0.0:
            raise ValueError(f"World.step: dt must be > 0, got {dt}")
        s = self.step_index
        bodies = self.bodies
        t0 = time.perf_counter()
        # 1. Bounding volumes at the current poses.
        update = None if self._volumes is None else np.flatnonzero(~self.static)
        n_u = len(bodies) if update is None else len(update)
        updated = np.ones(len(bodies), bool) if update is None else ~self.static
        volumes = world_volumes(bodies, self.position, self.rotations(), self._volumes, update)
        self._volumes = volumes
        t1 = time.perf_counter()
        # 2–3. Broad and mid phase.
        broad = self._broad(volumes.aabb_lo, volumes.aabb_hi)
        mid = mid_phase(volumes, broad.pairs, self.static)
        t2 = time.perf_counter()
        # 4. Narrow phase on the kept pairs.
        kept_ids = np.flatnonzero(mid.outcome == 0)
        narrow = narrow_phase(
            bodies, self.position, self.orientation, mid.kept, kept_ids, self._bvhs
        )
        t3 = time.perf_counter()
        # 5. Response.
        c = narrow.contacts
        gravity = np.asarray(self.settings.gravity, dtype=np.float64)
        dynamic = ~self.static
        self.velocity[dynamic] += gravity * dt
        restitution = np.minimum(self.restitution[c["body_a"]], self.restitution[c["body_b"]])
        # The pair's friction: the geometric mean (0 if either surface is frictionless).
        friction = np.sqrt(self.friction[c["body_a"]] * self.friction[c["body_b"]])
        # Below twice the |g| dt gravity just gave, a contact rests (no bounce).
        response = self.settings.response
        threshold = self.settings.restitution_threshold(dt)
        if threshold > response.restitution_threshold:
            response = replace(response, restitution_threshold=threshold)
        impulses = resolve_contacts(
            self.position, self.velocity, self.omega, self.inv_mass,
            self.inverse_inertia_world(), c["body_a"], c["body_b"], c["point"], c["normal"],
            restitution, response, friction=friction,
        )  # fmt: skip
        self.velocity, self.omega = impulses.velocity, impulses.omega
        corr = _manifolds(c)
        self.position, distance = positional_correction(
            self.position, self.inv_mass, corr["body_a"], corr["body_b"], corr["normal"],
            corr["depth"], self.settings.response,
        )  # fmt: skip
        self._integrate(dt)
        t4 = time.perf_counter()

        timings = {
            "time_u": t1 - t0,
            "time_v": t2 - t1,
            "time_p": t3 - t2,
            "time_response": t4 - t3,
        }
        tables = self._tables(
            s, dt, n_u, timings, volumes, updated, broad, mid, narrow, impulses, restitution,
            friction, corr, distance,
        )  # fmt: skip
        if self.settings.record:
            for name, batch in tables.items():
                self.trace.record(name, batch)
        self.step_index += 1
        self.time += dt
        return tables

    def _integrate(self, dt: float) -> None:
        """Semi-implicit Euler for the dynamic bodies (module docstring, step 5)."""
        dynamic = np.flatnonzero(~self.static)
        if not len(dynamic):
            return
        momentum = np.einsum("nij,nj->ni", self.inertia_world()[dynamic], self.omega[dynamic])
        self.position[dynamic] += self.velocity[dynamic] * dt
        spin = np.concatenate([np.zeros((len(dynamic), 1)), self.omega[dynamic]], axis=1)
        q = self.orientation[dynamic] + 0.5 * dt * quat_mul(spin, self.orientation[dynamic])
        self.orientation[dynamic] = q / np.linalg.norm(q, axis=1, keepdims=True)
        self.omega[dynamic] = np.einsum(
            "nij,nj->ni", self.inverse_inertia_world()[dynamic], momentum
        )

    def _tables(
        self,
        s: int,
        dt: float,
        n_u: int,
        timings: dict[str, float],
        volumes: WorldVolumes,
        updated: np.ndarray,
        broad: BroadPhaseResult,
        mid: MidPhaseResult,
        narrow: NarrowPhaseResult,
        impulses: ImpulseResult,
        restitution: np.ndarray,
        friction: np.ndarray,
        corr: dict[str, np.ndarray],
        distance: np.ndarray,
    ) -> dict[str, dict[str, np.ndarray]]:
        """The step's batches, one per trace table (record.TABLES)."""
        k = len(broad.pairs)
        n = len(self.bodies)
        c = narrow.contacts
        nc = len(c["pair"])
        tri = narrow.triangle_pairs

        def steps(n: int) -> np.ndarray:
            return np.full(n, s, np.int64)

        return {
            "steps": {
                "step": np.array([s]),
                "time": np.array([self.time]),
                "dt": np.array([dt]),
                "broad_tests": np.array([broad.tests]),
                "swaps": np.array([broad.swaps]),
                "broad_pairs": np.array([k]),
                "mid_tests": np.array([mid.tests]),
                "mid_kept": np.array([int((mid.outcome == 0).sum())]),
                "bvh_tests": np.array([narrow.bv_tests]),
                "contacts": np.array([nc]),
                "n_v": np.array([broad.tests + mid.tests + narrow.bv_tests]),
                "n_p": np.array([narrow.primitive_tests]),
                "n_u": np.array([n_u]),
                "kinetic_energy": np.array([self.kinetic_energy()]),
                "potential_energy": np.array([self.potential_energy()]),
            },
            "timings": {
                "step": np.array([s]),
                **{name: np.array([seconds]) for name, seconds in timings.items()},
            },
            "volumes": {
                "step": steps(n),
                "body": np.arange(n),
                "updated": updated,
                **{f"aabb_lo_{a}": volumes.aabb_lo[:, i] for i, a in enumerate("xyz")},
                **{f"aabb_hi_{a}": volumes.aabb_hi[:, i] for i, a in enumerate("xyz")},
                **{f"sphere_{a}": volumes.sphere_centre[:, i] for i, a in enumerate("xyz")},
                "sphere_radius": volumes.sphere_radius,
            },
            "broad_pairs": {
                "step": steps(k),
                "pair": np.arange(k),
                "body_a": broad.pairs[:, 0],
                "body_b": broad.pairs[:, 1],
            },
            "mid_phase": {
                "step": steps(k),
                "pair": np.arange(k),
                "body_a": mid.body_a,
                "body_b": mid.body_b,
                "centre_distance": mid.centre_distance,
                "radius_sum": mid.radius_sum,
                "obb_tested": mid.obb_tested,
                "outcome": mid.outcome,
            },
            "triangle_pairs": {"step": steps(len(tri["pair"])), **tri},
            "contacts": {
                "step": steps(nc),
                "pair": c["pair"],
                "body_a": c["body_a"],
                "body_b": c["body_b"],
                "contact": c["contact"],
                "kind": c["kind"],
                **{f"point_{a}": c["point"][:, i] for i, a in enumerate("xyz")},
                **{f"normal_{a}": c["normal"][:, i] for i, a in enumerate("xyz")},
                "depth": c["depth"],
            },
            "impulses": {
                "step": steps(nc),
                "pair": c["pair"],
                "body_a": c["body_a"],
                "body_b": c["body_b"],
                "contact": c["contact"],
                "restitution": restitution,
                "vn_before": impulses.vn_before,
                "vn_after": impulses.vn_after,
                "impulse": impulses.impulse,
                "friction": friction,
                "vt_before": impulses.vt_before,
                "vt_after": impulses.vt_after,
                **{f"jt_{a}": impulses.tangent_impulse[:, i] for i, a in enumerate("xyz")},
                "jt": np.linalg.norm(impulses.tangent_impulse, axis=1),
                "sliding": impulses.sliding,
            },
            "corrections": {
                "step": steps(len(corr["pair"])),
                "pair": corr["pair"],
                "body_a": corr["body_a"],
                "body_b": corr["body_b"],
                "depth": corr["depth"],
                "distance": distance,
            },
            "bodies": {
                "step": steps(n),
                "body": np.arange(n),
                **{f"position_{a}": self.position[:, i] for i, a in enumerate("xyz")},
                **{f"orientation_{a}": self.orientation[:, i] for i, a in enumerate("wxyz")},
                **{f"velocity_{a}": self.velocity[:, i] for i, a in enumerate("xyz")},
                **{f"omega_{a}": self.omega[:, i] for i, a in enumerate("xyz")},
            },
        }


def _manifolds(contacts: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """One row per pair with contacts: its bodies, normal and deepest depth."""
    pair = contacts["pair"]
    ids, first = np.unique(pair, return_index=True)
    depth = np.zeros(len(ids))
    np.maximum.at(depth, np.searchsorted(ids, pair), contacts["depth"])
    return {
        "pair": ids,
        "body_a": contacts["body_a"][first],
        "body_b": contacts["body_b"][first],
        "normal": contacts["normal"][first].reshape(-1, 3),
        "depth": depth,
    }


def replay(trace: WorldTrace, steps: int | None = None) -> WorldTrace:
    """Re-run the first ``steps`` steps of ``trace`` (default all) from its initial state
    with their recorded dt; deterministic, so the tables equal the trace's (timings aside).
    """
    world = World.from_trace(trace)
    dts = trace.table("steps")["dt"]
    for dt in dts[: len(dts) if steps is None else steps]:
        world.step(float(dt))
    return world.trace
