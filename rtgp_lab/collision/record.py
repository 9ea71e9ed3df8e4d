"""The collision trace: what every step of a ``World`` did, table by table.

A ``WorldTrace`` collects one batch per table per step (plain dicts of numpy columns) and
concatenates them on demand. Rows carry their provenance: ``step`` (the step index),
``pair`` (the index of the body pair in that step's broad-phase list, so a pair can be
followed from broad to mid to narrow phase to its impulses), ``body``, ``body_a``, ``body_b``.
Every table is recorded in step order, so the rows of one step are one contiguous run.

What a trace holds is enough to show and re-run it without the script that made it:

    meta["bodies"]   every body's ``Body.describe()``: shape (mesh vertices and faces),
                     mass properties, initial state; ``bodies()`` rebuilds them exactly
    meta["settings"] the ``WorldSettings`` (``world.replay(trace)`` rebuilds the world from
                     both)
    volumes          the world-space AABB and bounding sphere of every body at every step,
                     as the broad and mid phases used them; the OBB is the body's pose
                     (``poses(step)``) applied to its body-space OBB (``Body.local_obb``)
    steps.dt         the time step of every step

Replay is exact: the world is deterministic, so re-running the recorded steps gives equal
tables. Wall times are not: they live in the ``timings`` table, which ``save`` leaves out
unless asked (``timings=True``). A trace file is then a function of the world and its steps
alone, and the same world saved twice gives the same bytes.

Files use the frame traces' container (``rtgp_lab.trace.store``: a deterministic zip of
``meta.json`` and ``TABLE/COLUMN.npy``) with their own format name and schema, so a frame
trace is not mistaken for a collision trace or the other way round.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import Any

import numpy as np

from rtgp_lab.collision.bodies import Body
from rtgp_lab.collision.settings import WorldSettings
from rtgp_lab.trace.steps import StepTables
from rtgp_lab.trace.store import TraceError, read_trace, write_trace

FORMAT = "rtgp-collision-trace"
#: 2: the ``volumes`` table, mesh shapes and inertia in ``meta["bodies"]``, wall times moved
#: from ``steps`` to the optional ``timings`` table. 3: Coulomb friction: ``friction`` in
#: ``meta["bodies"]``; ``friction``, ``vt_before``, ``vt_after``, ``jt_*``, ``jt``,
#: ``sliding`` in ``impulses``.
SCHEMA_VERSION = 3


def _xyz(prefix: str, space: str, what: str, comps: str = "xyz") -> dict[str, tuple[str, str, str]]:
    return {f"{prefix}_{c}": ("float64", space, f"{what}, {c}") for c in comps}


_PAIR = {
    "step": ("int64", "id", "simulation step"),
    "pair": ("int64", "id", "index of the pair in the step's broad-phase list"),
    "body_a": ("int64", "id", "first body of the pair (the lower index)"),
    "body_b": ("int64", "id", "second body of the pair"),
}

#: table -> column -> (dtype, space / unit, meaning)
TABLES: dict[str, dict[str, tuple[str, str, str]]] = {
    "steps": {
        "step": ("int64", "id", "simulation step"),
        "time": ("float64", "s", "simulated time at the start of the step"),
        "dt": ("float64", "s", "time step"),
        "broad_tests": ("int64", "count", "box tests made by the broad phase"),
        "swaps": ("int64", "count", "sweep-and-prune insertion-sort swaps (0 otherwise)"),
        "broad_pairs": ("int64", "count", "pairs the broad phase reported"),
        "mid_tests": ("int64", "count", "bounding-volume tests of the mid phase"),
        "mid_kept": ("int64", "count", "pairs kept by the mid phase"),
        "bvh_tests": ("int64", "count", "BVH node and triangle-box tests of mesh pairs"),
        "contacts": ("int64", "count", "contact points found"),
        "n_v": ("int64", "count", "bounding-volume tests: broad + mid + BVH"),
        "n_p": ("int64", "count", "primitive tests: triangle pairs + analytic pairs"),
        "n_u": ("int64", "count", "bodies whose bounding volumes were updated"),
        "kinetic_energy": ("float64", "J", "Σ ½ m v² + ½ ω·I ω after the step"),
        "potential_energy": ("float64", "J", "Σ −m g·x after the step"),
    },
    "timings": {
        "step": ("int64", "id", "simulation step"),
        "time_v": ("float64", "s", "wall time of the broad and mid phases (n_v's term)"),
        "time_p": ("float64", "s", "wall time of the narrow phase (n_p's term, incl. BVH)"),
        "time_u": ("float64", "s", "wall time of the bounding-volume update (n_u's term)"),
        "time_response": ("float64", "s", "wall time of impulses, correction, integration"),
    },
    "volumes": {
        "step": ("int64", "id", "simulation step"),
        "body": ("int64", "id", "body index"),
        "updated": ("bool", "", "recomputed this step (one of the n_u updates)"),
        **_xyz("aabb_lo", "world", "AABB minimum corner (m)"),
        **_xyz("aabb_hi", "world", "AABB maximum corner (m)"),
        **_xyz("sphere", "world", "bounding-sphere centre (m)"),
        "sphere_radius": ("float64", "m", "bounding-sphere radius"),
    },
    "broad_pairs": dict(_PAIR),
    "mid_phase": {
        **_PAIR,
        "centre_distance": ("float64", "m", "distance of the bounding-sphere centres"),
        "radius_sum": ("float64", "m", "sum of the bounding-sphere radii"),
        "obb_tested": ("bool", "", "the OBB test ran (the spheres overlapped)"),
        "outcome": (
            "int8",
            "enum",
            "0 kept, 1 dropped by the spheres, 2 dropped by the OBBs, "
            "3 dropped: both bodies static",
        ),
    },
    "triangle_pairs": {
        "step": ("int64", "id", "simulation step"),
        "pair": ("int64", "id", "index of the body pair in the step's broad-phase list"),
        "tri_a": ("int64", "id", "triangle of body_a's collision mesh"),
        "tri_b": ("int64", "id", "triangle of body_b's collision mesh"),
        "hit": ("bool", "", "tri_tri: the two triangles intersect"),
    },
    "contacts": {
        **_PAIR,
        "contact": ("int64", "id", "contact point index inside the pair"),
        "kind": ("int8", "enum", "0 sphere–sphere, 1 sphere–box, 2 box–box, 3 mesh"),
        **_xyz("point", "world", "contact point"),
        **_xyz("normal", "world", "unit contact normal from body_a to body_b"),
        "depth": ("float64", "m", "penetration depth along the normal"),
    },
    "impulses": {
        **_PAIR,
        "contact": ("int64", "id", "contact point index inside the pair"),
        "restitution": ("float64", "", "e = min(e_a, e_b)"),
        "vn_before": ("float64", "m/s", "relative normal velocity before (< 0 approaching)"),
        "vn_after": ("float64", "m/s", "relative normal velocity after the impulses"),
        "impulse": ("float64", "N s", "accumulated impulse j: +j n on body_b, −j n on body_a"),
        "friction": ("float64", "", "μ = √(μ_a μ_b)"),
        "vt_before": ("float64", "m/s", "slip speed |v_t| = |v_rel − v_n n| before"),
        "vt_after": ("float64", "m/s", "slip speed |v_t| after the impulses"),
        **_xyz("jt", "world", "friction impulse j_t ⊥ n (N s): +j_t on body_b, −j_t on body_a"),
        "jt": ("float64", "N s", "|j_t| ≤ μ j (the friction cone)"),
        "sliding": (
            "bool",
            "",
            "slides: |j_t| = μ j (the cone's edge) and it still slips; else sticks",
        ),
    },
    "corrections": {
        **_PAIR,
        "depth": ("float64", "m", "deepest penetration of the pair's contact"),
        "distance": ("float64", "m", "positional correction applied along the normal"),
    },
    "bodies": {
        "step": ("int64", "id", "simulation step (state at its end)"),
        "body": ("int64", "id", "body index"),
        **_xyz("position", "world", "centre of mass (m)"),
        **_xyz("orientation", "", "unit quaternion world_from_body", "wxyz"),
        **_xyz("velocity", "world", "linear velocity (m/s)"),
        **_xyz("omega", "world", "angular velocity (rad/s)"),
    },
}


#: Tables a file may leave out: wall times differ from run to run (module docstring).
OPTIONAL_TABLES: tuple[str, ...] = ("timings",)


class WorldTrace(StepTables):
    """Per-step batches of the collision tables, and their metadata.

    Args:
        meta: JSON-ready description of the world (``bodies``: ``Body.describe()`` of each,
            ``settings``); format and schema version are added.
        bodies: the bodies themselves when the caller has them (a World does), so that
            ``bodies()`` need not rebuild them from ``meta``.
    """

    TABLES = TABLES
    KIND = "collision"

    def __init__(self, meta: dict[str, Any], bodies: Sequence[Body] | None = None) -> None:
        super().__init__({**meta, "format": FORMAT, "schema_version": SCHEMA_VERSION})
        self._bodies: tuple[Body, ...] | None = None if bodies is None else tuple(bodies)

    @property
    def has_timings(self) -> bool:
        """Whether the wall times of the steps are here (not in a file saved without them)."""
        return len(self.table("timings")["step"]) == self.n_steps > 0

    def bodies(self) -> tuple[Body, ...]:
        """The bodies, rebuilt from ``meta["bodies"]`` (once) when the trace was loaded.

        Raises:
            ValueError: a description is malformed.
        """
        if self._bodies is None:
            self._bodies = tuple(Body.from_description(d) for d in self.meta["bodies"])
        return self._bodies

    def poses(self, step: int) -> tuple[np.ndarray, np.ndarray]:
        """(positions (n, 3), orientations (n, 4)) at the start of ``step``: the poses its
        volumes, mid and narrow phase used (the initial state, then the previous step's end)."""
        if step == 0:
            bodies = self.bodies()
            return (
                np.array([b.position for b in bodies]).reshape(-1, 3),
                np.array([b.orientation for b in bodies]).reshape(-1, 4),
            )
        b = self.step_table("bodies", step - 1)
        return (
            np.stack([b[f"position_{c}"] for c in "xyz"], axis=1),
            np.stack([b[f"orientation_{c}"] for c in "wxyz"], axis=1),
        )

    def settings(self) -> WorldSettings:
        """The world's settings, rebuilt from ``meta["settings"]``."""
        return WorldSettings.from_dict(self.meta["settings"])

    # Files ------------------------------------------------------------------------------
    def save(self, path: str | os.PathLike[str], timings: bool = False) -> None:
        """Write the trace (deterministic bytes, atomic) with ``trace.store.write_trace``.

        Args:
            path: the file (``.npz`` by convention).
            timings: also store the wall times (the bytes then differ from run to run).
        """
        tables = self.tables
        if not timings:
            tables = {k: v for k, v in tables.items() if k not in OPTIONAL_TABLES}
        write_trace(path, self.meta, tables)

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> WorldTrace:
        """Read a collision trace; a foreign, truncated, unknown-version or inconsistent
        file is a ``TraceError`` naming the file and the problem."""
        meta, tables = read_trace(
            path,
            file_format=FORMAT,
            schema_version=SCHEMA_VERSION,
            schema=TABLES,
            required_meta=("bodies", "settings"),
        )
        missing = [t for t in TABLES if t not in tables and t not in OPTIONAL_TABLES]
        if missing:
            raise TraceError(f"{path}: lacks the tables {', '.join(missing)}")
        trace = cls({k: v for k, v in meta.items() if k not in ("format", "schema_version")})
        for name in TABLES:
            if name in tables:
                trace._set_table(name, tables[name])
        try:
            trace.bodies()
            trace.settings()
        except (ValueError, TypeError, KeyError) as exc:
            raise TraceError(f"{path}: meta.json: {exc}") from None
        steps = trace.table("steps")["step"]
        if not np.array_equal(steps, np.arange(len(steps))):
            raise TraceError(f"{path}: table 'steps' is not one row per step 0..n−1")
        n = len(trace.bodies())
        if len(trace.table("volumes")["step"]) != n * len(steps):
            raise TraceError(f"{path}: table 'volumes' does not hold {n} bodies per step")
        return trace
