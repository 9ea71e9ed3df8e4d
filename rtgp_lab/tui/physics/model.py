"""PhysicsModel: the physics screen's state and every text it shows, with no screen.

    m = PhysicsModel(trace, "ragdoll")
    m.step_by(1); m.body_by(1); m.joint_by(1); m.cycle_metric()
    m.series()        the timeline's bars (energy above its minimum, |Σ m v|, worst |C|)
    m.body_table()    one line per body at the step, the selected one marked
    m.body_text()     the selected body's step as formulas with its numbers
    m.joint_text()    the selected joint's solver iterations at the step

Events on the timeline: the frames where the total energy rose (a method or a solver added
energy; with damping and no driving torque that is the integrator's or the bias's doing).
"""

from __future__ import annotations

import math

import numpy as np
from rich.text import Text

from rtgp_lab.physics.record import PhysicsTrace
from rtgp_lab.physics.rigid import STAGE_NAMES

#: metric -> (steps column or computed, label)
METRICS: dict[str, str] = {
    "energy": "total energy above its minimum (J)",
    "momentum": "|Σ m v| (kg m/s)",
    "error": "worst joint error |C|",
}

VELOCITY_FORMULA: dict[str, tuple[str, tuple[float, ...]]] = {
    "euler": ("v₁ = v₀ + h·a₀", (1.0,)),
    "euler_cromer": ("v₁ = v₀ + h·a₀", (1.0,)),
    "euler_richardson": ("v₁ = v₀ + h·a½", (0.0, 1.0)),
    "rk4": ("v₁ = v₀ + h·(k1 + 2 k2 + 2 k3 + k4)/6", (1 / 6, 2 / 6, 2 / 6, 1 / 6)),
    "verlet": ("v₁ = v₀ + h·(a₀ + a₁)/2", (0.5, 0.5)),
    "stormer": ("v₁ = v₀ + h·a½", (1.0,)),
}


def vec(v: np.ndarray) -> str:
    return "(" + ", ".join(f"{float(c):+.4g}" for c in v) + ")"


class PhysicsModel:
    """All the physics screen's state: the frame, the selected body and joint, the metric."""

    def __init__(self, trace: PhysicsTrace, title: str = "world") -> None:
        if trace.n_steps == 0:
            raise ValueError("the trace has no frames")
        self.trace = trace
        self.title = str(trace.meta.get("name") or title)
        self.step = 0
        self.body = 0
        self.joint = 0
        self.metric = "energy"
        self.message = ""
        self.names = [b["name"] for b in trace.meta["bodies"]]
        self.joint_names = [j.get("name") or j["kind"] for j in trace.meta["joints"]]
        self.settings = trace.meta["settings"]
        e = trace.table("steps")["energy"]
        rose = np.flatnonzero(np.diff(e) > 1e-12 * (1.0 + np.abs(e[:-1]))) + 1
        self.events = rose.astype(np.int64)

    @property
    def n_steps(self) -> int:
        return self.trace.n_steps

    @property
    def time(self) -> float:
        return float(self.trace.table("steps")["time"][self.step])

    # Moves --------------------------------------------------------------------------------
    def step_by(self, delta: int) -> None:
        self.step_to(self.step + delta)

    def step_to(self, step: int) -> None:
        clamped = min(max(step, 0), self.n_steps - 1)
        self.message = (
            ""
            if clamped == step
            else ("at the last frame" if step > clamped else "at the first frame")
        )
        self.step = clamped

    def body_by(self, delta: int) -> None:
        self.body = (self.body + delta) % len(self.names)

    def joint_by(self, delta: int) -> None:
        if self.joint_names:
            self.joint = (self.joint + delta) % len(self.joint_names)

    def cycle_metric(self) -> None:
        keys = list(METRICS)
        self.metric = keys[(keys.index(self.metric) + 1) % len(keys)]

    # Series -------------------------------------------------------------------------------
    def series(self) -> np.ndarray:
        """(frames,) the timeline's values, ≥ 0."""
        s = self.trace.table("steps")
        if self.metric == "energy":
            return s["energy"] - s["energy"].min()
        if self.metric == "momentum":
            return np.linalg.norm(np.stack([s[f"momentum_{c}"] for c in "xyz"], 1), axis=1)
        return s["worst_position_error"].copy()

    # Texts --------------------------------------------------------------------------------
    def status(self) -> str:
        s = self.settings
        text = (
            f"frame {self.step}/{self.n_steps - 1} · t = {self.time:.3f} s · "
            f"{s['method']} · {s['solver']} × {s['iterations']}"
        )
        return text + (f" · {self.message}" if self.message else "")

    def body_table(self) -> Text:
        b = self.trace.step_table("bodies", self.step)
        masses = [d["mass"] for d in self.trace.meta["bodies"]]
        out = Text()
        out.append(
            f"  {'body':<16} {'mass':>7} {'|v|':>8} {'|ω|':>8} {'|Δv| joints':>11} {'|q|−1':>9}\n",
            style="bold",
        )
        for i, name in enumerate(self.names):
            v = np.array([b[f"v1_{c}"][i] for c in "xyz"])
            w = np.array([b[f"w1_{c}"][i] for c in "xyz"])
            dv = np.array([b[f"dv_{c}"][i] for c in "xyz"])
            mass = "static" if math.isinf(masses[i]) else f"{masses[i]:.3g}"
            line = (
                f"{'▶' if i == self.body else ' '} {name[:16]:<16} {mass:>7} "
                f"{np.linalg.norm(v):8.3f} {np.linalg.norm(w):8.3f} "
                f"{np.linalg.norm(dv):11.4f} {b['norm_q'][i] - 1:+9.1e}\n"
            )
            out.append(line, style="reverse" if i == self.body else "")
        return out

    def body_text(self) -> Text:
        """The selected body's frame: forces by term, the method's stages, the update."""
        i = self.body
        meta = self.trace.meta
        method = self.settings["method"]
        h = float(self.trace.table("steps")["dt"][self.step]) / self.settings["substeps"]
        b = self.trace.step_table("bodies", self.step)
        st = self.trace.step_table("stages", self.step)
        fo = self.trace.step_table("forces", self.step)
        mine = (st["body"] == i) & (st["substep"] == 0)
        out = Text()
        out.append(f"{self.names[i]}", style="bold")
        mass = meta["bodies"][i]["mass"]
        out.append(f"  m = {mass:.4g} kg, {method}, h = {h:.4g} s\n")

        def row(prefix: str, cols: dict[str, np.ndarray], k: int) -> np.ndarray:
            return np.array([cols[f"{prefix}_{c}"][k] for c in "xyz"])

        x0, v0, x1, v1 = (row(p, b, i) for p in ("x0", "v0", "x1", "v1"))
        dv = row("dv", b, i)
        out.append(f"x₀ = {vec(x0)} m   v₀ = {vec(v0)} m/s\n")
        if math.isinf(mass):
            out.append("static: no force moves it\n")
            return out
        first = (fo["body"] == i) & (fo["substep"] == 0) & (fo["stage"] == 0)
        out.append("forces at the start of the step:\n", style="bold")
        total = np.zeros(3)
        for k in np.flatnonzero(first):
            f = row("force", fo, int(k))
            tau = row("torque", fo, int(k))
            total += f
            out.append(
                f"  {meta['term_names'][fo['term'][k]]:<10} F = {vec(f)} N  τ = {vec(tau)} N m\n"
            )
        out.append(f"  ΣF = {vec(total)} N,  a₀ = ΣF/m = {vec(total / mass)} m/s²\n")
        names = STAGE_NAMES[method]
        accel = [row("a", st, int(k)) for k in np.flatnonzero(mine)]
        out.append(f"stages ({', '.join(names)}):\n", style="bold")
        for name, k in zip(names, np.flatnonzero(mine), strict=False):
            out.append(
                f"  {name:<6} at x = {vec(row('x', st, int(k)))}  a = "
                f"{vec(row('a', st, int(k)))}  α = {vec(row('alpha', st, int(k)))}\n"
            )
        formula, weights = VELOCITY_FORMULA[method]
        out.append("the update:\n", style="bold")
        if len(accel) == len(weights):
            kick = sum((wt * a for wt, a in zip(weights, accel, strict=True)), np.zeros(3))
            free = v0 + h * kick
            out.append(f"  {formula} = {vec(free)} m/s\n")
        if self.settings["solver"] == "impulses":
            out.append(f"  joints: v₁ ← v₁ + Δv, Δv = M⁻¹ Jᵀ Δλ = {vec(dv)} m/s\n")
        else:
            out.append(f"  relaxation: x₁ projected, v₁ ← v₁ + (x₁ − x̃)/h: Δv = {vec(dv)}\n")
        out.append(f"  v₁ = {vec(v1)} m/s   x₁ = {vec(x1)} m\n")
        if self.settings["substeps"] > 1:
            out.append(
                f"(frame of {self.settings['substeps']} substeps: forces and stages of "
                "the first; Δv, x₁, v₁ of the whole frame)\n",
                style="dim",
            )
        return out

    def joint_text(self) -> Text:
        out = Text()
        if not self.joint_names:
            return self.contact_text()
        it = self.trace.step_table("iterations", self.step)
        mine = (it["joint"] == self.joint) & (it["substep"] == 0)
        j = self.trace.meta["joints"][self.joint]
        out.append(f"{self.joint_names[self.joint]}", style="bold")
        other = "world" if j["b"] < 0 else self.names[j["b"]]
        out.append(f"  {j['kind']} · {self.names[j['a']]} – {other}\n")
        out.append(
            f"{'iter':>4} {'|J u + b|':>11} {'|C + hJu|':>11} {'|Δλ|':>11} {'|λ|':>11}\n",
            style="bold",
        )
        for k in np.flatnonzero(mine):
            out.append(
                f"{it['iteration'][k]:>4} {it['velocity_error'][k]:11.3e} "
                f"{it['position_error'][k]:11.3e} {it['impulse'][k]:11.3e} "
                f"{it['accumulated'][k]:11.3e}\n"
            )
        err = self.trace.step_table("joints", self.step)["position_error"][self.joint]
        out.append(f"after the frame |C| = {err:.3e}\n")
        return out

    def contact_text(self) -> Text:
        """The selected body's contacts at the frame (worlds without joints)."""
        c = self.trace.step_table("contacts", self.step)
        out = Text()
        mine = np.flatnonzero((c["body_a"] == self.body) | (c["body_b"] == self.body))
        out.append(f"no joints · {len(c['depth'])} contacts this frame, {len(mine)} of "
                   f"{self.names[self.body]}\n", style="bold")  # fmt: skip
        if len(mine):
            out.append(f"{'with':<14} {'depth (m)':>10} {'λ_n (N s)':>10} {'|λ_t| (N s)':>12}\n")
        for k in mine:
            other = int(c["body_b"][k] if c["body_a"][k] == self.body else c["body_a"][k])
            out.append(f"{self.names[other][:14]:<14} {c['depth'][k]:10.2e} "
                       f"{c['impulse'][k]:10.3e} {c['friction_impulse'][k]:12.3e}\n")  # fmt: skip
        return out

    def step_text(self) -> str:
        s = self.trace.step_table("steps", self.step)
        kinetic = float(s["kinetic_linear"][0] + s["kinetic_angular"][0])
        p = float(np.linalg.norm([s[f"momentum_{c}"][0] for c in "xyz"]))
        return (
            f"E = {s['energy'][0]:.6g} J (kinetic {kinetic:.4g}, gravity "
            f"{s['potential_gravity'][0]:.4g}, springs {s['potential_spring'][0]:.4g}) · "
            f"|Σ m v| = {p:.4g} · worst |C| = {s['worst_position_error'][0]:.3g}"
        )
