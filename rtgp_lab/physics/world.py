"""A world of rigid bodies, force terms and joints, stepped and traced (notes: "Physics
simulation", "Constraints").

    world = PhysicsWorld(bodies, terms, joints, PhysicsSettings(method="rk4"))
    for _ in range(240):
        world.step(1 / 60)
    world.trace.table("iterations")        # every joint's error at every solver iteration

State (n bodies): ``x``, ``v``, ``w`` (n, 3), ``q`` (n, 4), as in ``rigid``.

One frame of length dt is ``substeps`` steps of h = dt / substeps; one step:

    1. forces    the chosen method advances every body under the force terms alone:
                 (x, q, v, ω)₀ → (x̃, q̃, ṽ, ω̃) (``rigid.rigid_step``; its stages recorded)
    2. joints    "impulses": sequential impulses (Catto 2005). The joints' rows J, errors
                 C and effective masses K = J M⁻¹ Jᵀ are taken at the start pose. With
                 ``warm_start`` the last step's accumulated impulses λ are applied first.
                 Then ``iterations`` sweeps; in each, joint after joint, the velocity
                 residual r = J u + b (b = β C / h, Baumgarte's bias: a fraction β of the
                 position error is removed per step) is cancelled by Δλ = −K⁻¹ r, all of
                 a joint's equality rows at once (a small block solve); a limit row keeps
                 its accumulated λ ≤ 0 (it only pushes back) and while inside its limit
                 (C < 0) lets the bodies approach by at most C per step (b = C / h).
                 The impulses change the velocities by (Δv, Δω) = M⁻¹ Jᵀ Δλ, and the
                 positions move with them: x₁ = x̃ + h Δv, q₁ = q̃ + ½ h [0, Δω] ⊗ q̃ (for
                 Euler-Cromer this is the classic v ← v + h a, solve, x ← x + h v).
                 With ``correction="split"`` the joints' rows carry no bias; a second solve
                 of pseudo-velocities (u_p, from zero every step, never warm-started)
                 removes β C and moves the positions by h u_p, leaving v alone. With
                 ``contacts`` the boxes' contact points (``contacts``) join every sweep
                 after the joints: a normal row (λ_n ≥ 0) and two friction rows.
                 "relax": Jakobsen's position relaxation. x̃ is projected ``iterations``
                 times onto every distance and point joint (each joint's two ends moved
                 along its error in proportion to their inverse masses); the velocity
                 follows the projection, v₁ = ṽ + (x₁ − x̃)/h, so that with Euler-Cromer
                 v₁ = (x₁ − x₀)/h: exactly Störmer-Verlet's implicit velocity. Particles
                 only: the joints' anchors move the bodies' centres.
    3.           q is renormalized (``renormalize``) after its norm is recorded.

The trace (``record.PhysicsTrace``) holds, per frame, every body's state before and after
and the impulse the joints gave it; per step, the force of every term on every body at every
stage of the method (RK4's k1..k4), with the state it was evaluated at; per joint and solver
iteration, its errors and impulses; per frame, energies, momenta and the worst joint error.
The world is deterministic (no wall time, no randomness, fixed summation order), so
``replay(trace)`` gives equal tables and the same world saves the same bytes.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, fields
from typing import Any, Literal

import numpy as np

from rtgp_lab import __version__
from rtgp_lab.physics.contacts import FRICTION, SLOP, Contact, find_contacts, warm_impulses
from rtgp_lab.physics.integrators import METHODS, Method
from rtgp_lab.physics.joints import Joint, Rows, joint_rows, relative_rest
from rtgp_lab.physics.record import PhysicsTrace
from rtgp_lab.physics.rigid import (
    STAGE_NAMES,
    BodyForce,
    Dynamics,
    RigidBody,
    Springs,
    force_from_description,
    quat_rate,
    rigid_step,
    rotation_matrices,
)

Solver = Literal["impulses", "relax"]
SOLVERS: tuple[str, ...] = ("impulses", "relax")
Correction = Literal["baumgarte", "split"]
CORRECTIONS: tuple[str, ...] = ("baumgarte", "split")


@dataclass(frozen=True)
class PhysicsSettings:
    """How a physics world steps (module docstring).

    Attributes:
        method: the integrator of the force terms (``integrators.METHODS``).
        solver: "impulses" (sequential impulses) or "relax" (Jakobsen's projection).
        iterations: solver sweeps per step (≥ 1).
        warm_start: start each step from the last step's accumulated impulses.
        baumgarte: β ∈ [0, 1], the fraction of a joint's position error removed per step.
        correction: how that fraction is removed: "baumgarte" (a bias β C / h in the
            velocity rows: the correcting impulse is real, it adds momentum and energy, and
            warm starting carries it into the next step) or "split" (split impulses: the
            velocity rows have no bias, and a second solve of pseudo-velocities, started from
            zero every step, moves the positions by h u_p without touching v).
        substeps: steps per frame (≥ 1), each with its own solve.
        renormalize: divide q by |q| after every step.
        contacts: boxes push each other apart (``contacts``: normal and friction rows in the
            impulse solver, warm-started like the joints, with a Baumgarte bias on the
            penetration beyond a slop in either correction mode); the relax solver ignores it.
        record: keep the trace.
    """

    method: Method = "euler_cromer"
    solver: Solver = "impulses"
    iterations: int = 10
    warm_start: bool = True
    baumgarte: float = 0.2
    correction: Correction = "baumgarte"
    substeps: int = 1
    renormalize: bool = True
    contacts: bool = False
    record: bool = True

    def __post_init__(self) -> None:
        if self.method not in METHODS:
            raise ValueError(f"method {self.method!r}: expected one of {', '.join(METHODS)}")
        if self.solver not in SOLVERS:
            raise ValueError(f"solver {self.solver!r}: expected one of {', '.join(SOLVERS)}")
        for name in ("iterations", "substeps"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ValueError(f"{name} {value!r}: expected a whole number >= 1")
        if self.correction not in CORRECTIONS:
            raise ValueError(
                f"correction {self.correction!r}: expected one of {', '.join(CORRECTIONS)}"
            )
        if not (math.isfinite(self.baumgarte) and 0.0 <= self.baumgarte <= 1.0):
            raise ValueError(f"baumgarte {self.baumgarte}: expected a number in [0, 1]")

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> PhysicsSettings:
        known = {f.name for f in fields(cls)}
        unknown = set(d) - known
        if unknown:
            raise ValueError(f"settings: unknown keys {sorted(unknown)}")
        return cls(**d)


@dataclass(frozen=True, eq=False)
class SolveRecord:
    """One step's solver iterations, one row per (joint, iteration)."""

    joint: np.ndarray
    iteration: np.ndarray
    position_error: np.ndarray
    velocity_error: np.ndarray
    impulse: np.ndarray
    accumulated: np.ndarray


class PhysicsWorld:
    """Bodies, force terms and joints (module docstring).

    Raises:
        ValueError (one line): a term or joint that names a missing body, a body name used
        twice, a joint the relaxation solver cannot handle.
    """

    def __init__(self, bodies: Sequence[RigidBody], terms: Sequence[BodyForce] = (),
                 joints: Sequence[Joint] = (), settings: PhysicsSettings | None = None,
                 name: str = "") -> None:  # fmt: skip
        self.bodies = tuple(bodies)
        self.terms = tuple(terms)
        self.settings = PhysicsSettings() if settings is None else settings
        self.name = name
        names = [b.name for b in self.bodies]
        if len(set(names)) != len(names):
            dup = next(n for n in names if names.count(n) > 1)
            raise ValueError(f"bodies: the name {dup!r} is used twice")
        for term in self.terms:
            term.check(names)
        n = len(self.bodies)
        self.x = np.array([b.position for b in self.bodies], dtype=np.float64).reshape(n, 3)
        self.q = np.array([b.orientation for b in self.bodies], dtype=np.float64).reshape(n, 4)
        self.v = np.array([b.velocity for b in self.bodies], dtype=np.float64).reshape(n, 3)
        self.w = np.array([b.omega for b in self.bodies], dtype=np.float64).reshape(n, 3)
        static = np.array([b.static for b in self.bodies], dtype=bool)
        self.v[static] = 0.0
        self.w[static] = 0.0
        mass = np.array([b.mass for b in self.bodies], dtype=np.float64)
        inertia = np.array([b.inertia for b in self.bodies], dtype=np.float64).reshape(n, 3)
        inv_mass = np.where(static, 0.0, 1.0 / mass)
        self.dyn = Dynamics(
            np.where(static, 0.0, mass), inv_mass, np.where(static[:, None], 0.0, inertia),
            np.where(static[:, None], 0.0, 1.0 / inertia), self.terms,
        )  # fmt: skip
        fixed = []
        for j in joints:
            j.check(n)
            if j.kind == "slider":
                qa = self.q[j.a] if j.a >= 0 else np.array([1.0, 0, 0, 0])
                qb = self.q[j.b] if j.b >= 0 else np.array([1.0, 0, 0, 0])
                j = Joint(**{**asdict(j), "rest": relative_rest(qa, qb)})
            if self.settings.solver == "relax" and j.kind not in ("distance", "point"):
                raise ValueError(
                    f"joint {j.name or j.kind!r}: the relax solver projects distance and "
                    f"point joints only (particles), got a {j.kind} joint"
                )
            fixed.append(j)
        self.joints = tuple(fixed)
        self._accumulated: list[np.ndarray | None] = [None] * len(self.joints)
        self._shapes = [b.shape for b in self.bodies]
        self._sizes = np.array([b.size for b in self.bodies], dtype=np.float64).reshape(n, 3)
        self._contact_cache: dict[tuple[int, int], list[tuple[np.ndarray, np.ndarray]]] = {}
        self._last_contacts: list[tuple[Contact, np.ndarray]] = []
        self.step_index = 0
        self.time = 0.0
        self.trace = PhysicsTrace(
            {
                "package_version": __version__,
                "name": name,
                "bodies": [b.describe() for b in self.bodies],
                "terms": [t.describe() for t in self.terms],
                "term_names": [t.name for t in self.terms],
                "joints": [j.describe() for j in self.joints],
                "settings": asdict(self.settings),
            }
        )

    @classmethod
    def from_trace(cls, trace: PhysicsTrace) -> PhysicsWorld:
        """The world ``trace`` recorded, rebuilt at its initial state."""
        return cls.from_description(trace.meta)

    @classmethod
    def from_description(cls, meta: Mapping[str, Any]) -> PhysicsWorld:
        """A world from ``{"bodies": [...], "terms": [...], "joints": [...], "settings":
        {...}, "name": ...}``, the shape of a trace's metadata (and of a world file given to
        ``rtgp physics``): bodies as ``RigidBody`` fields, terms as their ``describe()``,
        joints as ``Joint`` fields. Missing terms, joints or settings: none, defaults.

        Raises:
            ValueError (one line) naming the body, term, joint or setting at fault.
        """
        if not isinstance(meta, Mapping) or not isinstance(meta.get("bodies"), list):
            raise ValueError("world: expected an object with a list 'bodies'")
        bodies = []
        for i, d in enumerate(meta["bodies"]):
            if not isinstance(d, Mapping):
                raise ValueError(f"body {i}: expected an object of RigidBody fields")
            values: dict[str, Any] = {k: tuple(v) if isinstance(v, list) else v
                                      for k, v in d.items()}  # fmt: skip
            values.setdefault("name", f"body {i}")
            fields = [f.name for f in dataclasses.fields(RigidBody)]
            unknown = sorted(set(values) - set(fields))
            if unknown:
                raise ValueError(f"body {i}: unknown field {unknown[0]!r} (expected "
                                 f"{', '.join(fields)})")  # fmt: skip
            missing = [f for f in ("mass", "inertia") if f not in values]
            if missing:
                raise ValueError(f"body {i}: the field {missing[0]!r} is required")
            bodies.append(RigidBody(**values))
        terms = []
        for i, d in enumerate(meta.get("terms", [])):
            if not isinstance(d, Mapping):
                raise ValueError(f"term {i}: expected an object with a 'kind'")
            terms.append(force_from_description(dict(d)))
        joints = []
        for i, d in enumerate(meta.get("joints", [])):
            if not isinstance(d, Mapping):
                raise ValueError(f"joint {i}: expected an object of Joint fields")
            joints.append(Joint.from_description(dict(d)))
        try:
            settings = PhysicsSettings.from_dict(meta.get("settings", {}))
        except TypeError as exc:
            raise ValueError(f"settings: {exc}") from None
        return cls(bodies, terms, joints, settings, str(meta.get("name", "")))

    # Quantities ---------------------------------------------------------------------------
    @property
    def n(self) -> int:
        return len(self.bodies)

    def energies(self) -> dict[str, float]:
        """Kinetic (linear, angular), potential (gravity, springs) and their sum (J)."""
        d = self.dyn
        s = d.state(self.x, self.q, self.v, self.w)
        lin = 0.5 * float(np.sum(d.mass * np.sum(self.v * self.v, axis=1)))
        ang = 0.5 * float(np.einsum("ni,nij,nj->", self.w, d.inertia_world(self.q), self.w))
        springs = sum(t.potential(s) for t in self.terms if isinstance(t, Springs))
        gravity = sum(t.potential(s) for t in self.terms if not isinstance(t, Springs))
        return {
            "kinetic_linear": lin,
            "kinetic_angular": ang,
            "potential_gravity": float(gravity),
            "potential_spring": float(springs),
            "energy": lin + ang + float(gravity) + float(springs),
        }

    def momentum(self) -> np.ndarray:
        """(3,) Σ m v over the dynamic bodies (kg m/s)."""
        return np.sum(self.dyn.mass[:, None] * self.v, axis=0)

    def angular_momentum(self) -> np.ndarray:
        """(3,) Σ x × m v + I_w ω about the origin (kg m²/s)."""
        spin = np.einsum("nij,nj->ni", self.dyn.inertia_world(self.q), self.w)
        return np.sum(np.cross(self.x, self.dyn.mass[:, None] * self.v) + spin, axis=0)

    def joint_errors(self) -> np.ndarray:
        """(joints,) |C| at the current pose (a limit: only its violation, max(C, 0))."""
        rot = rotation_matrices(self.q) if self.n else np.zeros((0, 3, 3))
        out = np.zeros(len(self.joints))
        for i, j in enumerate(self.joints):
            c = joint_rows(j, self.x, self.q, rot).c
            out[i] = max(float(c[0]), 0.0) if j.limit else float(np.linalg.norm(c))
        return out

    # The step -----------------------------------------------------------------------------
    def step(self, dt: float) -> None:
        """Advance one frame of ``dt`` seconds (``substeps`` steps), recording it."""
        if not (math.isfinite(dt) and dt > 0.0):
            raise ValueError(f"dt: must be finite and > 0, got {dt}")
        s = self.settings
        h = dt / s.substeps
        before = (self.x.copy(), self.q.copy(), self.v.copy(), self.w.copy())
        kick_v, kick_w = np.zeros_like(self.v), np.zeros_like(self.w)
        evaluations0 = self.dyn.evaluations
        stage_batches: list[dict[str, np.ndarray]] = []
        force_batches: list[dict[str, np.ndarray]] = []
        solve_batches: list[dict[str, np.ndarray]] = []
        contact_batches: list[dict[str, np.ndarray]] = []
        norm_q = np.linalg.norm(self.q, axis=1)
        velocity_error = 0.0
        for sub in range(s.substeps):
            self.dyn.record = [] if s.record else None
            t = self.time + sub * h
            x0, q0 = self.x, self.q
            xt, qt, vt, wt = rigid_step(s.method, self.dyn, self.x, self.q, self.v, self.w, t, h)
            static = self.dyn.inv_mass == 0
            xt[static], qt[static], vt[static], wt[static] = x0[static], q0[static], 0.0, 0.0
            if s.solver == "impulses":
                v1, w1, rec, velocity_error, vp, wp = self._impulses(
                    x0, q0, vt.copy(), wt.copy(), h
                )
                dv, dw = v1 - vt, w1 - wt
                x1 = xt + h * (dv + vp)
                q1 = qt + h * quat_rate(qt, dw + wp)
            else:
                x1, rec = self._relax(xt, qt, h)
                dv, dw = (x1 - xt) / h, np.zeros_like(wt)
                q1, v1, w1 = qt, vt + dv, wt
                velocity_error = 0.0
            kick_v += dv
            kick_w += dw
            norm_q = np.linalg.norm(q1, axis=1)
            if s.renormalize:
                q1 = q1 / norm_q[:, None]
            self.x, self.q, self.v, self.w = x1, q1, v1, w1
            if s.record:
                contact_batches.append(self._contact_table(sub))
                stage_batches.append(self._stage_table(sub))
                force_batches.append(self._force_table(sub))
                solve_batches.append(
                    {
                        "step": np.full(len(rec.joint), self.step_index),
                        "substep": np.full(len(rec.joint), sub),
                        **asdict(rec),
                    }
                )
            self.dyn.record = None
        if not (np.isfinite(self.x).all() and np.isfinite(self.v).all()
                and np.isfinite(self.w).all() and np.isfinite(self.q).all()):  # fmt: skip
            raise ValueError(
                f"method {s.method!r} diverged at step {self.step_index} (t = "
                f"{self.time:.6g} s): the state overflowed; try a smaller dt or more substeps"
            )
        if s.record:
            self._record(dt, before, kick_v, kick_w, norm_q, velocity_error,
                         self.dyn.evaluations - evaluations0, stage_batches, force_batches,
                         solve_batches, contact_batches)  # fmt: skip
        self.step_index += 1
        self.time += dt

    # Sequential impulses ------------------------------------------------------------------
    def _impulses(self, x0: np.ndarray, q0: np.ndarray, v: np.ndarray, w: np.ndarray,
                  h: float) -> tuple[np.ndarray, np.ndarray, SolveRecord, float, np.ndarray,
                                     np.ndarray]:  # fmt: skip
        """The velocity solve (module docstring, step 2): (v, ω, record, worst residual,
        and the split correction's pseudo-velocities (v_p, ω_p), zero for "baumgarte")."""
        s = self.settings
        rot = rotation_matrices(q0) if self.n else np.zeros((0, 3, 3))
        inv_i = self.dyn.inv_inertia_world(q0) if self.n else np.zeros((0, 3, 3))
        inv_m = self.dyn.inv_mass
        prepared = []
        for k, j in enumerate(self.joints):
            rows = joint_rows(j, x0, q0, rot)
            m_a = _inverse_mass(inv_m, inv_i, j.a)
            m_b = _inverse_mass(inv_m, inv_i, j.b)
            minv_jt = np.concatenate([m_a @ rows.jac[:, :6].T, m_b @ rows.jac[:, 6:].T])  # (12, r)
            kmat = rows.jac @ minv_jt
            beta = s.baumgarte if s.correction == "baumgarte" else 0.0
            if j.limit:
                gap = float(rows.c[0])
                bias = np.array([beta * gap / h if gap > 0 else gap / h])
            else:
                bias = beta * rows.c / h
            lam = self._accumulated[k]
            if lam is None or len(lam) != len(rows.c) or not s.warm_start:
                lam = np.zeros(len(rows.c))
            prepared.append((j, rows, minv_jt, kmat, bias, lam.copy()))
            if s.warm_start:
                _apply(v, w, j, minv_jt @ lam)
        touching: list[tuple[Contact, np.ndarray, np.ndarray, float, np.ndarray]] = []
        if s.contacts:
            found = find_contacts(self._shapes, self._sizes, inv_m == 0, x0, rot)
            starts = warm_impulses(found, self._contact_cache if s.warm_start else {})
            for c, lam in zip(found, starts, strict=True):
                m_a = _inverse_mass(inv_m, inv_i, c.a)
                m_b = _inverse_mass(inv_m, inv_i, c.b)
                minv_jt = np.concatenate([m_a @ c.jac[:, :6].T, m_b @ c.jac[:, 6:].T])
                kdiag = np.einsum("ri,ir->r", c.jac, minv_jt)
                target = s.baumgarte * max(c.depth - SLOP, 0.0) / h
                touching.append((c, minv_jt, kdiag, target, lam))
                _apply(v, w, c, minv_jt @ lam)
        n_rows = len(self.joints) * s.iterations
        out = {name: np.zeros(n_rows) for name in
               ("position_error", "velocity_error", "impulse", "accumulated")}  # fmt: skip
        joint_col = np.zeros(n_rows, np.int64)
        iter_col = np.zeros(n_rows, np.int64)
        row = 0
        for it in range(s.iterations):
            for k, (j, rows, minv_jt, kmat, bias, lam) in enumerate(prepared):
                u = _velocities(v, w, j)
                ju = rows.jac @ u
                residual = ju + bias
                if j.limit:
                    kk = float(kmat[0, 0])
                    new = min(float(lam[0]) - float(residual[0]) / kk, 0.0) if kk > 0 else 0.0
                    delta = np.array([new - lam[0]])
                    err = abs(float(residual[0])) if lam[0] < 0 else max(float(residual[0]), 0.0)
                    pos = max(float(rows.c[0] + h * ju[0]), 0.0)
                else:
                    delta = _block_solve(kmat, -residual)
                    err = float(np.linalg.norm(residual))
                    pos = float(np.linalg.norm(rows.c + h * ju))
                lam += delta
                _apply(v, w, j, minv_jt @ delta)
                joint_col[row], iter_col[row] = k, it
                out["position_error"][row] = pos
                out["velocity_error"][row] = err
                out["impulse"][row] = float(np.linalg.norm(delta))
                out["accumulated"][row] = float(np.linalg.norm(lam))
                row += 1
            for c, minv_jt, kdiag, target, lam in touching:
                _contact_update(v, w, c, minv_jt, kdiag, target, lam)
        self._contact_cache = {}
        for c, _, _, _, lam in touching:
            self._contact_cache.setdefault((c.a, c.b), []).append((c.local, lam))
        self._last_contacts = [(c, lam) for c, _, _, _, lam in touching]
        worst = 0.0
        for k, (j, rows, _, _, bias, lam) in enumerate(prepared):
            self._accumulated[k] = lam
            r = float((rows.jac @ _velocities(v, w, j) + bias)[0]) if j.limit else 0.0
            if j.limit:
                worst = max(worst, abs(r) if lam[0] < 0 else max(r, 0.0))
            else:
                worst = max(worst, float(np.linalg.norm(rows.jac @ _velocities(v, w, j) + bias)))
        vp, wp = np.zeros_like(v), np.zeros_like(w)
        if s.correction == "split" and s.baumgarte > 0:
            for _ in range(s.iterations):
                for j, rows, minv_jt, kmat, _, _ in prepared:
                    u = _velocities(vp, wp, j)
                    if j.limit:
                        gap = float(rows.c[0])
                        kk = float(kmat[0, 0])
                        if gap <= 0 or kk <= 0:
                            continue
                        # Pushes only: the pseudo-velocity never pulls a limit closed.
                        want = -(float(rows.jac[0] @ u) + s.baumgarte * gap / h) / kk
                        delta = np.array([min(want, 0.0)])
                    else:
                        delta = _block_solve(kmat, -(rows.jac @ u + s.baumgarte * rows.c / h))
                    _apply(vp, wp, j, minv_jt @ delta)
        return v, w, SolveRecord(joint_col, iter_col, **out), worst, vp, wp

    # Position relaxation ------------------------------------------------------------------
    def _relax(self, x: np.ndarray, q: np.ndarray, h: float) -> tuple[np.ndarray, SolveRecord]:
        """Jakobsen's projection of the predicted positions (module docstring, step 2)."""
        x = x.copy()
        rot = rotation_matrices(q) if self.n else np.zeros((0, 3, 3))
        inv_m = self.dyn.inv_mass
        n_rows = len(self.joints) * self.settings.iterations
        out = {name: np.zeros(n_rows) for name in
               ("position_error", "velocity_error", "impulse", "accumulated")}  # fmt: skip
        joint_col = np.zeros(n_rows, np.int64)
        iter_col = np.zeros(n_rows, np.int64)
        total = np.zeros(len(self.joints))
        row = 0
        for it in range(self.settings.iterations):
            for k, j in enumerate(self.joints):
                rows: Rows = joint_rows(j, x, q, rot)
                wa = inv_m[j.a]
                wb = inv_m[j.b] if j.b >= 0 else 0.0
                if j.kind == "distance":
                    d = rows.jac[0, 6:9]  # the unit direction from a's end to b's
                    shift = float(rows.c[0]) * d
                else:
                    shift = rows.c.copy()
                err = float(np.linalg.norm(rows.c))
                if wa + wb > 0:
                    x[j.a] += wa / (wa + wb) * shift
                    if j.b >= 0:
                        x[j.b] -= wb / (wa + wb) * shift
                    moved = float(np.linalg.norm(shift)) / (wa + wb) / h
                else:
                    moved = 0.0
                total[k] += moved
                joint_col[row], iter_col[row] = k, it
                out["position_error"][row] = err
                out["impulse"][row] = moved
                out["accumulated"][row] = total[k]
                row += 1
        return x, SolveRecord(joint_col, iter_col, **out)

    # Recording ----------------------------------------------------------------------------
    def _contact_table(self, sub: int) -> dict[str, np.ndarray]:
        found = self._last_contacts
        k = len(found)
        point = np.array([c.point for c, _ in found]).reshape(k, 3)
        normal = np.array([c.normal for c, _ in found]).reshape(k, 3)
        lam = np.array([lam for _, lam in found]).reshape(k, 3)
        return {
            "step": np.full(k, self.step_index),
            "substep": np.full(k, sub),
            "body_a": np.array([c.a for c, _ in found], dtype=np.int64),
            "body_b": np.array([c.b for c, _ in found], dtype=np.int64),
            **{f"point_{c}": point[:, i] for i, c in enumerate("xyz")},
            **{f"normal_{c}": normal[:, i] for i, c in enumerate("xyz")},
            "depth": np.array([c.depth for c, _ in found]),
            "impulse": lam[:, 0],
            "friction_impulse": np.linalg.norm(lam[:, 1:], axis=1),
        }

    def _stage_table(self, sub: int) -> dict[str, np.ndarray]:
        rec = self.dyn.record or []
        n = self.n
        cols: dict[str, list[np.ndarray]] = {}

        def add(name: str, value: np.ndarray) -> None:
            cols.setdefault(name, []).append(value)

        for k, (st, _, a, alpha) in enumerate(rec):
            add("stage", np.full(n, k))
            add("body", np.arange(n))
            for i, c in enumerate("xyz"):
                add(f"x_{c}", st.x[:, i])
                add(f"v_{c}", st.v[:, i])
                add(f"w_{c}", st.w[:, i])
                add(f"a_{c}", a[:, i])
                add(f"alpha_{c}", alpha[:, i])
            for i, c in enumerate("wxyz"):
                add(f"q_{c}", st.q[:, i])
        table = {name: np.concatenate(parts) for name, parts in cols.items()}
        rows = len(rec) * n
        return {"step": np.full(rows, self.step_index), "substep": np.full(rows, sub), **table}

    def _force_table(self, sub: int) -> dict[str, np.ndarray]:
        rec = self.dyn.record or []
        n, m = self.n, len(self.terms)
        stage, body, term, f, tau = [], [], [], [], []
        for k, (_, parts, _, _) in enumerate(rec):
            for i, (force, torque) in enumerate(parts):
                stage.append(np.full(n, k))
                body.append(np.arange(n))
                term.append(np.full(n, i))
                f.append(force)
                tau.append(torque)
        rows = len(rec) * n * m
        fa = np.concatenate(f) if f else np.zeros((0, 3))
        ta = np.concatenate(tau) if tau else np.zeros((0, 3))
        return {
            "step": np.full(rows, self.step_index),
            "substep": np.full(rows, sub),
            "stage": np.concatenate(stage) if stage else np.zeros(0, np.int64),
            "body": np.concatenate(body) if body else np.zeros(0, np.int64),
            "term": np.concatenate(term) if term else np.zeros(0, np.int64),
            **{f"force_{c}": fa[:, i] for i, c in enumerate("xyz")},
            **{f"torque_{c}": ta[:, i] for i, c in enumerate("xyz")},
        }

    def _record(self, dt: float, before: tuple[np.ndarray, ...], kick_v: np.ndarray,
                kick_w: np.ndarray, norm_q: np.ndarray, velocity_error: float,
                evaluations: int, stages: list[dict[str, np.ndarray]],
                forces: list[dict[str, np.ndarray]], solves: list[dict[str, np.ndarray]],
                contacts: list[dict[str, np.ndarray]]) -> None:  # fmt: skip
        n, step = self.n, self.step_index
        x0, q0, v0, w0 = before
        bodies: dict[str, np.ndarray] = {"step": np.full(n, step), "body": np.arange(n)}
        for label, arr, comps in (("x0", x0, "xyz"), ("q0", q0, "wxyz"), ("v0", v0, "xyz"),
                                  ("w0", w0, "xyz"), ("x1", self.x, "xyz"),
                                  ("q1", self.q, "wxyz"), ("v1", self.v, "xyz"),
                                  ("w1", self.w, "xyz"), ("dv", kick_v, "xyz"),
                                  ("dw", kick_w, "xyz")):  # fmt: skip
            for i, c in enumerate(comps):
                bodies[f"{label}_{c}"] = arr[:, i]
        bodies["norm_q"] = norm_q
        e = self.energies()
        p, ell = self.momentum(), self.angular_momentum()
        errors = self.joint_errors()
        steps = {
            "step": np.array([step]),
            "time": np.array([self.time]),
            "dt": np.array([dt]),
            "evaluations": np.array([evaluations]),
            **{k: np.array([val]) for k, val in e.items()},
            **{f"momentum_{c}": np.array([p[i]]) for i, c in enumerate("xyz")},
            **{f"angular_momentum_{c}": np.array([ell[i]]) for i, c in enumerate("xyz")},
            "worst_position_error": np.array([float(errors.max()) if len(errors) else 0.0]),
            "worst_velocity_error": np.array([velocity_error]),
            "worst_joint": np.array([int(errors.argmax()) if len(errors) else -1]),
            "contacts": np.array([len(self._last_contacts)]),
            "worst_penetration": np.array(
                [max((c.depth for c, _ in self._last_contacts), default=0.0)]
            ),
        }
        self.trace.record("steps", steps)
        self.trace.record("bodies", bodies)
        for batch in stages:
            self.trace.record("stages", batch)
        for batch in forces:
            self.trace.record("forces", batch)
        for batch in solves:
            self.trace.record("iterations", batch)
        for batch in contacts:
            self.trace.record("contacts", batch)
        self.trace.record(
            "joints",
            {
                "step": np.full(len(errors), step),
                "joint": np.arange(len(errors)),
                "position_error": errors,
            },
        )


def _contact_update(v: np.ndarray, w: np.ndarray, c: Contact, minv_jt: np.ndarray,
                    kdiag: np.ndarray, target: float, lam: np.ndarray) -> None:  # fmt: skip
    """One sweep's update of a contact (``contacts`` docstring): the normal row towards the
    target separating speed with λ_n ≥ 0, then each friction row with |λ_t| ≤ μ λ_n."""
    if kdiag[0] > 0:
        vn = float(c.jac[0] @ _velocities(v, w, c))
        new = max(float(lam[0]) + (target - vn) / float(kdiag[0]), 0.0)
        _apply(v, w, c, minv_jt[:, 0] * (new - lam[0]))
        lam[0] = new
    bound = FRICTION * float(lam[0])
    for r in (1, 2):
        if kdiag[r] > 0:
            vt = float(c.jac[r] @ _velocities(v, w, c))
            new = min(max(float(lam[r]) - vt / float(kdiag[r]), -bound), bound)
            _apply(v, w, c, minv_jt[:, r] * (new - lam[r]))
            lam[r] = new


def _inverse_mass(inv_m: np.ndarray, inv_i: np.ndarray, body: int) -> np.ndarray:
    """(6, 6) block diag(m⁻¹ 1, I_w⁻¹) of a body (zeros for the fixed world)."""
    out = np.zeros((6, 6))
    if body >= 0:
        out[:3, :3] = inv_m[body] * np.eye(3)
        out[3:, 3:] = inv_i[body]
    return out


def _velocities(v: np.ndarray, w: np.ndarray, j: Joint | Contact) -> np.ndarray:
    """(12,) u = (v_a, ω_a, v_b, ω_b) (zeros for the fixed world)."""
    z = np.zeros(3)
    return np.concatenate([
        v[j.a] if j.a >= 0 else z, w[j.a] if j.a >= 0 else z,
        v[j.b] if j.b >= 0 else z, w[j.b] if j.b >= 0 else z,
    ])  # fmt: skip


def _apply(v: np.ndarray, w: np.ndarray, j: Joint | Contact, du: np.ndarray) -> None:
    """u += du, in place, on the joint's two bodies."""
    if j.a >= 0:
        v[j.a] += du[0:3]
        w[j.a] += du[3:6]
    if j.b >= 0:
        v[j.b] += du[6:9]
        w[j.b] += du[9:12]


def _block_solve(k: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """K Δλ = rhs; a singular K (a row no body can answer) by least squares."""
    try:
        return np.linalg.solve(k, rhs)
    except np.linalg.LinAlgError:
        return np.linalg.lstsq(k, rhs, rcond=None)[0]


def replay(trace: PhysicsTrace, steps: int | None = None) -> PhysicsTrace:
    """Re-run the first ``steps`` frames of ``trace`` (default all) from its initial state
    with their recorded dt; the tables equal the trace's."""
    world = PhysicsWorld.from_trace(trace)
    dts = trace.table("steps")["dt"]
    for dt in dts[: len(dts) if steps is None else steps]:
        world.step(float(dt))
    return world.trace


__all__ = [
    "CORRECTIONS",
    "SOLVERS",
    "STAGE_NAMES",
    "PhysicsSettings",
    "PhysicsWorld",
    "Solver",
    "replay",
]
