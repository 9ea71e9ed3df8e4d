"""The physics trace: what every frame of a ``PhysicsWorld`` did, table by table.

Same container, rules and provenance as the collision trace (``collision.record``): one
batch per table per frame, rows tagged with ``step`` (the frame), ``substep``, ``stage``
(the method's force evaluation, named by ``rigid.STAGE_NAMES``), ``body``, ``term`` (an
index into ``meta["term_names"]``), ``joint``, ``iteration``, ``body_a``/``body_b`` (a
contact's boxes). Rows of one frame are one contiguous run. ``meta`` holds the bodies,
force terms, joints and settings, enough to rebuild the world
(``world.PhysicsWorld.from_trace``) and replay it exactly. There are no wall times: a trace
is a function of the world and its frames alone, and the same world saved twice gives the
same bytes.
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np

from rtgp_lab.trace.steps import StepTables
from rtgp_lab.trace.store import TraceError, read_trace, write_trace

FORMAT = "rtgp-physics-trace"
SCHEMA_VERSION = 1


def _xyz(prefix: str, space: str, what: str, comps: str = "xyz") -> dict[str, tuple[str, str, str]]:
    return {f"{prefix}_{c}": ("float64", space, f"{what}, {c}") for c in comps}


_ID = ("int64", "id")

#: table -> column -> (dtype, space / unit, meaning)
TABLES: dict[str, dict[str, tuple[str, str, str]]] = {
    "steps": {
        "step": (*_ID, "frame"),
        "time": ("float64", "s", "simulated time at the start of the frame"),
        "dt": ("float64", "s", "frame length (substeps × h)"),
        "evaluations": ("int64", "count", "force-sum evaluations in the frame"),
        "kinetic_linear": ("float64", "J", "Σ ½ m |v|² after the frame"),
        "kinetic_angular": ("float64", "J", "Σ ½ ω·I_w ω after the frame"),
        "potential_gravity": ("float64", "J", "Σ −m g·x after the frame"),
        "potential_spring": ("float64", "J", "Σ ½ k (|d| − L)² after the frame"),
        "energy": ("float64", "J", "kinetic + potential after the frame"),
        **_xyz("momentum", "world", "Σ m v (kg m/s)"),
        **_xyz("angular_momentum", "world", "Σ x × m v + I_w ω about the origin (kg m²/s)"),
        "worst_position_error": ("float64", "m|rad", "largest joint |C| after the frame"),
        "worst_velocity_error": ("float64", "m/s|rad/s", "largest |J u + b| after the solve"),
        "worst_joint": (*_ID, "the joint with the largest |C| (−1: no joints)"),
        "contacts": ("int64", "count", "contact points of the last step of the frame"),
        "worst_penetration": ("float64", "m", "deepest contact of the last step"),
    },
    "bodies": {
        "step": (*_ID, "frame"),
        "body": (*_ID, "body index"),
        **_xyz("x0", "world", "position before (m)"),
        **_xyz("q0", "", "orientation before", "wxyz"),
        **_xyz("v0", "world", "velocity before (m/s)"),
        **_xyz("w0", "world", "angular velocity before (rad/s)"),
        **_xyz("x1", "world", "position after (m)"),
        **_xyz("q1", "", "orientation after", "wxyz"),
        **_xyz("v1", "world", "velocity after (m/s)"),
        **_xyz("w1", "world", "angular velocity after (rad/s)"),
        **_xyz("dv", "world", "velocity change the joints gave (m/s)"),
        **_xyz("dw", "world", "angular velocity change the joints gave (rad/s)"),
        "norm_q": ("float64", "", "|q| after the last step, before renormalizing"),
    },
    "stages": {
        "step": (*_ID, "frame"),
        "substep": (*_ID, "step of the frame"),
        "stage": (*_ID, "force evaluation of the method (rigid.STAGE_NAMES)"),
        "body": (*_ID, "body index"),
        **_xyz("x", "world", "position evaluated at (m)"),
        **_xyz("q", "", "orientation evaluated at", "wxyz"),
        **_xyz("v", "world", "velocity evaluated at (m/s)"),
        **_xyz("w", "world", "angular velocity evaluated at (rad/s)"),
        **_xyz("a", "world", "acceleration ΣF/m (m/s²)"),
        **_xyz("alpha", "world", "angular acceleration I_w⁻¹(Στ − ω × I_w ω) (rad/s²)"),
    },
    "forces": {
        "step": (*_ID, "frame"),
        "substep": (*_ID, "step of the frame"),
        "stage": (*_ID, "force evaluation of the method"),
        "body": (*_ID, "body index"),
        "term": (*_ID, "force term (meta term_names)"),
        **_xyz("force", "world", "the term's force on the body (N)"),
        **_xyz("torque", "world", "the term's torque about the centre of mass (N m)"),
    },
    "iterations": {
        "step": (*_ID, "frame"),
        "substep": (*_ID, "step of the frame"),
        "joint": (*_ID, "joint index"),
        "iteration": (*_ID, "solver sweep"),
        "position_error": (
            "float64",
            "m|rad",
            "|C| left if the solve stopped before this update: C + h J u (impulses) or C "
            "at the current positions (relax)",
        ),
        "velocity_error": ("float64", "m/s|rad/s", "|J u + b| before this update (relax: 0)"),
        "impulse": ("float64", "N s", "|Δλ| of this update (relax: m_eff |Δx| / h)"),
        "accumulated": ("float64", "N s", "|λ| accumulated this step, warm start included"),
    },
    "contacts": {
        "step": (*_ID, "frame"),
        "substep": (*_ID, "step of the frame"),
        "body_a": (*_ID, "first body (the lower index)"),
        "body_b": (*_ID, "second body"),
        **_xyz("point", "world", "contact point (m)"),
        **_xyz("normal", "world", "unit normal from body_a to body_b"),
        "depth": ("float64", "m", "penetration at the start of the step"),
        "impulse": ("float64", "N s", "accumulated normal impulse λ_n ≥ 0 (on b along n)"),
        "friction_impulse": ("float64", "N s", "|(λ_t1, λ_t2)|, each ≤ μ λ_n"),
    },
    "joints": {
        "step": (*_ID, "frame"),
        "joint": (*_ID, "joint index"),
        "position_error": ("float64", "m|rad", "|C| after the frame (a limit: max(C, 0))"),
    },
}


class PhysicsTrace(StepTables):
    """Per-frame batches of the physics tables (trace/steps.py), and their metadata."""

    TABLES = TABLES
    KIND = "physics"

    def __init__(self, meta: dict[str, Any]) -> None:
        super().__init__({**meta, "format": FORMAT, "schema_version": SCHEMA_VERSION})

    def save(self, path: str | os.PathLike[str]) -> None:
        """Write the trace (deterministic bytes, atomic)."""
        write_trace(path, self.meta, self.tables)

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> PhysicsTrace:
        """Read a physics trace; a foreign, truncated, unknown-version or inconsistent file is
        a ``TraceError`` naming the file and the problem."""
        meta, tables = read_trace(
            path,
            file_format=FORMAT,
            schema_version=SCHEMA_VERSION,
            schema=TABLES,
            required_meta=("bodies", "terms", "term_names", "joints", "settings"),
        )
        missing = [t for t in TABLES if t not in tables]
        if missing:
            raise TraceError(f"{path}: lacks the tables {', '.join(missing)}")
        trace = cls({k: v for k, v in meta.items() if k not in ("format", "schema_version")})
        for name in TABLES:
            trace._set_table(name, tables[name])
        steps = trace.table("steps")["step"]
        if not np.array_equal(steps, np.arange(len(steps))):
            raise TraceError(f"{path}: table 'steps' is not one row per step 0..n−1")
        n = len(meta["bodies"])
        if len(trace.table("bodies")["step"]) != n * len(steps):
            raise TraceError(f"{path}: table 'bodies' does not hold {n} bodies per step")
        return trace
