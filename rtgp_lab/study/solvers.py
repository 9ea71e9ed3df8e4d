"""``rtgp study solvers``: joint error against cost for sequential impulses (with and without
warm starting), Jakobsen's relaxation and sub-stepping (notes: "Constraints"; Solver2D's
hard cases).

Cases (``physics.worlds.chain_parts``: 12 beads on rods of 0.25 m from a fixed point):
    chain        equal masses, released horizontal: a fast swing (2 s at 60 Hz)
    chain 1:100  the same with the last bead 100 times heavier: a light rod between heavy
                 ends is what Gauss-Seidel sweeps handle worst
    settle       the 1:100 chain hanging straight down at rest, every rod stretched by 10 %:
                 how many frames until every rod is within ``SETTLED`` of its length
    settle 1:1   the same with equal masses
A run's *error* is the worst rod error |C| over the second second (settle: at the end);
its *cost* is the joint updates per frame (iterations × substeps × joints, a count) and the
median wall time per frame (printed, never asserted). A run *fails* when its error exceeds
``FAIL_FRACTION`` of a rod (the chain visibly comes apart) or it diverges; failures are
marked (× on the chart, "FAIL" in the table), not dropped.

The configurations: "warm" (sequential impulses, warm-started, Baumgarte β = 0.2), "cold"
(no warm start), "split" (warm-started, split-impulse correction), "relax" (position
relaxation), each over ``iterations``; "substeps": split, warm-started impulses with
``substep_iterations`` iterations per substep, over ``substeps``. (Warm starting with the
Baumgarte bias carries last step's correcting impulse into the next: on the stretched 1:100
chain with 4 iterations and 4 substeps that feedback diverges; split impulses keep the
correction out of the warm start.)
Piles (``contacts=True``: normal and friction rows beside the joints):
    pyramid      20 boxes in rows of 6 to 2 on the ground
    stack        a tower of 10 boxes
their error is the farthest a box ends from where it started (a pile should stay put),
failing beyond ``DRIFT_FAIL``; "settle" counts the frames until no box moves faster than
``AT_REST``; the cost is contact points × iterations × substeps per frame.
"""

from __future__ import annotations

import statistics
import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from rtgp_lab.physics.world import PhysicsSettings, PhysicsWorld
from rtgp_lab.physics.worlds import chain_parts
from rtgp_lab.study.figures import report, save_figure
from rtgp_lab.study.textplot import loglog

LINK = 0.25
FAIL_FRACTION = 0.1
SETTLED = 1e-3
FAMILIES = ("warm", "cold", "split", "relax", "substeps")
SYMBOLS = {"warm": "W", "cold": "C", "split": "P", "relax": "R", "substeps": "S"}
CASES = ("chain", "chain 1:100", "settle 1:1", "settle")
#: Contact cases: boxes on the ground (``physics.worlds``), their own error and failure.
STACKS = ("pyramid", "stack")
#: A box that ends farther than this from where it started (metres, ⅕ of its edge) has
#: slid or toppled: the pile failed.
DRIFT_FAIL = 0.1
#: A pile has settled when no box moves faster than this (m/s).
AT_REST = 0.01


@dataclass(frozen=True)
class SolverStudySettings:
    """Sizes of the study (the test runs it smaller)."""

    iterations: tuple[int, ...] = (1, 2, 4, 8, 16, 32)
    substeps: tuple[int, ...] = (1, 2, 4, 8)
    substep_iterations: int = 4
    frames: int = 120
    dt: float = 1 / 60
    links: int = 12
    stack_iterations: tuple[int, ...] = (4, 16)
    stack_substeps: tuple[int, ...] = (1, 2)
    stack_frames: int = 90
    stack_height: int = 10
    pyramid_base: int = 6


def _world(case: str, settings: PhysicsSettings, links: int = 12) -> PhysicsWorld:
    ratio = 1.0 if case in ("chain", "settle 1:1") else 100.0
    bodies, terms, joints = chain_parts(links=links, mass_ratio=ratio)
    if case.startswith("settle"):
        bodies = [replace(b, position=(0.0, 2.0 - 1.1 * LINK * (i + 1), 0.0))
                  for i, b in enumerate(bodies)]  # fmt: skip
    return PhysicsWorld(bodies, terms, joints, replace(settings, record=False))


def run_one(case: str, settings: PhysicsSettings, s: SolverStudySettings) -> dict[str, Any]:
    """One configuration on one case: error, frames to settle, cost."""
    world = _world(case, settings, s.links)
    errors, times = [], []
    diverged = False
    for _ in range(s.frames):
        start = time.perf_counter()
        try:
            world.step(s.dt)
        except ValueError:
            diverged = True
            break
        times.append(time.perf_counter() - start)
        errors.append(float(world.joint_errors().max()))
    e = np.array(errors) if errors else np.array([np.inf])
    window = e[-1:] if case.startswith("settle") else e[len(e) // 2 :]
    error = float(window.max()) if not diverged else float("inf")
    above = np.flatnonzero(e > SETTLED)
    settle = int(above[-1] + 1) if len(above) else 0
    return {
        "error": error,
        "settle_frames": settle if settle < len(e) else None,
        "updates": settings.iterations * settings.substeps * len(world.joints),
        "ms_per_frame": statistics.median(times) * 1e3 if times else float("nan"),
        "failed": diverged or error > FAIL_FRACTION * LINK,
    }


def configurations(s: SolverStudySettings) -> dict[str, list[tuple[int, PhysicsSettings]]]:
    """family -> [(the swept value, settings)]."""
    return {
        "warm": [(n, PhysicsSettings(iterations=n)) for n in s.iterations],
        "cold": [(n, PhysicsSettings(iterations=n, warm_start=False)) for n in s.iterations],
        "split": [(n, PhysicsSettings(iterations=n, correction="split")) for n in s.iterations],
        "relax": [(n, PhysicsSettings(solver="relax", iterations=n)) for n in s.iterations],
        "substeps": [
            (k, PhysicsSettings(iterations=s.substep_iterations, substeps=k, correction="split"))
            for k in s.substeps
        ],
    }


def run_pile(case: str, settings: PhysicsSettings, s: SolverStudySettings) -> dict[str, Any]:
    """A pile of boxes: its error is the largest distance a box ends from its start; it
    fails beyond ``DRIFT_FAIL``; it settles when every box is slower than ``AT_REST``."""
    from rtgp_lab.physics.worlds import pyramid_parts, stack_parts

    parts = (pyramid_parts(s.pyramid_base) if case == "pyramid"
             else stack_parts(s.stack_height))  # fmt: skip
    world = PhysicsWorld(*parts, replace(settings, contacts=True, record=False))
    start = world.x.copy()
    times, speeds, contacts = [], [], []
    diverged = False
    for _ in range(s.stack_frames):
        t0 = time.perf_counter()
        try:
            world.step(s.dt)
        except ValueError:
            diverged = True
            break
        times.append(time.perf_counter() - t0)
        speeds.append(float(np.abs(world.v).max()))
        contacts.append(len(world._last_contacts))
    drift = float(np.linalg.norm(world.x - start, axis=1).max()) if not diverged else np.inf
    moving = np.flatnonzero(np.array(speeds) > AT_REST)
    settle = int(moving[-1] + 1) if len(moving) else 0
    return {
        "error": drift,
        "settle_frames": settle if settle < len(speeds) else None,
        "updates": round(float(np.mean(contacts)) if contacts else 0.0)
        * settings.iterations
        * settings.substeps,
        "ms_per_frame": statistics.median(times) * 1e3 if times else float("nan"),
        "failed": diverged or drift > DRIFT_FAIL,
    }


def pile_configurations(s: SolverStudySettings) -> dict[str, list[tuple[int, PhysicsSettings]]]:
    """Warm and cold impulses over iterations, sub-steps (8 iterations each)."""
    return {
        "warm": [(n, PhysicsSettings(iterations=n)) for n in s.stack_iterations],
        "cold": [(n, PhysicsSettings(iterations=n, warm_start=False)) for n in s.stack_iterations],
        "substeps": [(k, PhysicsSettings(iterations=8, substeps=k)) for k in s.stack_substeps],
    }


def measure(s: SolverStudySettings = SolverStudySettings()) -> dict[str, Any]:
    """Every case × configuration, JSON-ready."""
    out: dict[str, Any] = {
        "cases": {},
        "link": LINK,
        "fail_fraction": FAIL_FRACTION,
        "settled": SETTLED,
        "substep_iterations": s.substep_iterations,
    }
    for case in CASES:
        out["cases"][case] = {
            family: [{"value": v, **run_one(case, settings, s)} for v, settings in runs]
            for family, runs in configurations(s).items()
        }
    for case in STACKS:
        out["cases"][case] = {
            family: [{"value": v, **run_pile(case, settings, s)} for v, settings in runs]
            for family, runs in pile_configurations(s).items()
        }
    return out


def format_table(result: dict[str, Any]) -> str:
    lines = [
        "Solvers: worst rod error |C| (m) against joint updates per frame; FAIL = error > "
        f"{result['fail_fraction']:.0%} of a rod or diverged; settle = frames until every "
        f"rod is within {result['settled'] * 1e3:.0f} mm (— never)",
    ]
    for case, families in result["cases"].items():
        pile = case in STACKS
        lines.append(f"\n{case}" + (f": error = the farthest a box ends from its start (m); FAIL "
                                    f"beyond {DRIFT_FAIL} m; settle = frames until every box is "
                                    f"slower than {AT_REST} m/s; updates = contact points × "
                                    "iterations × substeps" if pile else ""))  # fmt: skip
        lines.append(f"  {'solver':<9} {'n':>3} {'updates':>8} {'error (m)':>11} "
                     f"{'settle':>7} {'ms/frame':>9}")  # fmt: skip
        for family, runs in families.items():
            for r in runs:
                label = "FAIL" if r["failed"] else ""
                settle = "—" if r["settle_frames"] is None else str(r["settle_frames"])
                lines.append(
                    f"  {family:<9} {r['value']:>3} {r['updates']:>8} {r['error']:>11.3e} "
                    f"{settle:>7} {r['ms_per_frame']:>9.2f} {label}"
                )
        series = {f: ([r["updates"] for r in runs], [r["error"] for r in runs])
                  for f, runs in families.items()}  # fmt: skip
        failed = {f: [r["failed"] for r in runs] for f, runs in families.items()}
        lines.append(loglog(series, SYMBOLS, failed, x_label="joint updates per frame",
                            y_label="worst |C| (m)"))  # fmt: skip
    return "\n".join(lines)


def chart(result: dict[str, Any], out: Path) -> Path:
    import matplotlib
    import matplotlib.ticker

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cases = result["cases"]
    fig, axes = plt.subplots(1, len(cases), figsize=(5 * len(cases), 4.2))
    for ax, (case, families) in zip(np.atleast_1d(axes), cases.items(), strict=True):
        for family, runs in families.items():
            ok = [(r["updates"], r["error"]) for r in runs if not r["failed"]]
            bad = [r["updates"] for r in runs if r["failed"]]
            (line,) = ax.loglog([u for u, _ in ok], [e for _, e in ok], marker="o",
                                label=family)  # fmt: skip
            top = max((r["error"] for rs in families.values() for r in rs
                       if np.isfinite(r["error"])), default=1.0)  # fmt: skip
            if bad:
                ax.scatter(bad, [top * 1.5] * len(bad), marker="x", color=line.get_color())
        ax.axhline(result["fail_fraction"] * result["link"], color="grey", ls=":", lw=1)
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.set_title(f"{case} (× = failed)")
        ax.set_xlabel("joint updates per frame")
        ax.set_ylabel("worst rod error |C| (m)")
        ax.legend(fontsize=8)
    fig.tight_layout()
    out.mkdir(parents=True, exist_ok=True)
    return save_figure(fig, out / "solvers.png")


def run(out: Path | None, settings: SolverStudySettings = SolverStudySettings()) -> dict[str, Any]:
    """Measure, print the tables and charts, write solvers.png into ``out``."""
    return report(measure(settings), format_table, chart, out)
