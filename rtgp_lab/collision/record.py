"""The collision trace: what every step of a ``World`` did, table by table.

A ``WorldTrace`` collects one batch per table per step (plain dicts of numpy columns) and
concatenates them on demand. Rows carry their provenance: ``step`` (the step index),
``pair`` (the index of the body pair in that step's broad-phase list, so a pair can be
followed from broad to mid to narrow phase to its impulses), ``body``, ``body_a``, ``body_b``.

Files use the frame traces' container (``rtgp_lab.trace.store``: a deterministic zip of
``meta.json`` and ``TABLE/COLUMN.npy``) with their own format name and schema, so a frame
trace is not mistaken for a collision trace or the other way round.
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np

from rtgp_lab.trace.store import read_trace, write_trace

FORMAT = "rtgp-collision-trace"
SCHEMA_VERSION = 1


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
        "time_v": ("float64", "s", "wall time of the broad and mid phases (n_v's term)"),
        "time_p": ("float64", "s", "wall time of the narrow phase (n_p's term, incl. BVH)"),
        "time_u": ("float64", "s", "wall time of the bounding-volume update (n_u's term)"),
        "time_response": ("float64", "s", "wall time of impulses, correction, integration"),
        "kinetic_energy": ("float64", "J", "Σ ½ m v² + ½ ω·I ω after the step"),
        "potential_energy": ("float64", "J", "Σ −m g·x after the step"),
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


def _empty(table: str) -> dict[str, np.ndarray]:
    return {col: np.zeros(0, dtype=spec[0]) for col, spec in TABLES[table].items()}


class WorldTrace:
    """Per-step batches of the collision tables, and their metadata.

    Args:
        meta: JSON-ready description of the world (bodies, settings); format and schema
            version are added.
    """

    def __init__(self, meta: dict[str, Any]) -> None:
        self.meta: dict[str, Any] = {**meta, "format": FORMAT, "schema_version": SCHEMA_VERSION}
        self._batches: dict[str, list[dict[str, np.ndarray]]] = {t: [] for t in TABLES}
        self._cache: dict[str, dict[str, np.ndarray]] = {}

    def record(self, table: str, batch: dict[str, np.ndarray]) -> None:
        """Append one batch (equal-length columns named as in TABLES[table])."""
        expected = set(TABLES[table])
        if set(batch) != expected:
            raise ValueError(
                f"WorldTrace.record({table!r}): columns {sorted(set(batch) ^ expected)} "
                "missing or unknown"
            )
        self._batches[table].append(
            {c: np.asarray(v, dtype=TABLES[table][c][0]) for c, v in batch.items()}
        )
        self._cache.pop(table, None)

    def table(self, name: str) -> dict[str, np.ndarray]:
        """All rows of one table, concatenated over the steps."""
        if name not in TABLES:
            raise KeyError(f"no collision trace table {name!r}; tables are {', '.join(TABLES)}")
        if name not in self._cache:
            parts = self._batches[name]
            self._cache[name] = (
                {c: np.concatenate([p[c] for p in parts]) for c in TABLES[name]}
                if parts
                else _empty(name)
            )
        return self._cache[name]

    @property
    def tables(self) -> dict[str, dict[str, np.ndarray]]:
        """Every table by name."""
        return {name: self.table(name) for name in TABLES}

    def save(self, path: str | os.PathLike[str]) -> None:
        """Write the trace (deterministic bytes, atomic) with ``trace.store.write_trace``."""
        write_trace(path, self.meta, self.tables)

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> WorldTrace:
        """Read a collision trace; a foreign, truncated or unknown-version file is a
        ``TraceError``."""
        meta, tables = read_trace(
            path,
            file_format=FORMAT,
            schema_version=SCHEMA_VERSION,
            schema=TABLES,
            required_meta=("bodies", "settings"),
        )
        trace = cls({k: v for k, v in meta.items() if k not in ("format", "schema_version")})
        for name in TABLES:
            trace._batches[name] = [tables[name]] if name in tables else []
        return trace
