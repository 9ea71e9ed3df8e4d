"""``rtgp study broad-phase``: broad-phase time and box tests against the number of boxes.

For n boxes (half edges 0.2 to 0.5 m, moving at ~1.7 m/s, frames of 1/60 s) and each case:

    brute             every pair, fresh each frame                      (uniform cube)
    sap               SweepAndPrune kept between frames, sweeping x     (uniform cube)
    sap-corridor      the same in a corridor whose length grows with n  (corridor)
    sap-clustered     every box overlapping every other on x, sweeping x (clustered)
    sap-auto          the clustered boxes, sweep axis of largest variance (clustered)
    grid              hashed uniform grid, fresh each frame             (uniform cube)

Scenes keep a constant density as n grows: the uniform cube 0.05 boxes/m³ in a cube of side
(n / 0.05)^(1/3); the corridor 0.05 boxes/m³ in 4 m × 4 m × n/0.8 m; the clustered boxes have
x-centres in [0, 0.1] m (all x-intervals overlap) and spread over a y–z square at 0.1 boxes/m².

Measured per case and n: the median wall time of ``repeats`` warm frames (after one untimed
warm-up frame; a SweepAndPrune's first, sorting update is not timed either), and the box tests
(and swaps) of those frames. The first call of each method in the process, which includes
numba's JIT compile or its cache load, is timed apart. Exponents are least-squares slopes of
log(time) and log(tests) against log(n).

Theory: brute force makes n(n − 1)/2 tests (exponent 2). Sweep-and-prune costs O(n + s + k₁),
s the swaps (O(n) under coherence) and k₁ the pairs overlapping on the sweep axis: at constant
density in a cube a box's x-slab holds ~n^(2/3) boxes, so k₁ ~ n^(5/3); in a corridor along x
k₁ ~ n (the notes' O(n + k)); when all boxes overlap on x, k₁ = n(n − 1)/2 (exponent 2), which
choosing the axis of largest variance avoids (~n^(3/2) for boxes spread over a square). The
grid tests only boxes sharing a cell: O(n) at constant density.
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from rtgp_lab.collision import SweepAndPrune, broad_phase
from rtgp_lab.collision.boxes import BroadPhaseResult
from rtgp_lab.study.figures import report, save_figure
from rtgp_lab.study.fit import slope

CASES: tuple[str, ...] = ("brute", "sap", "sap-corridor", "sap-clustered", "sap-auto", "grid")
SCENE_OF: dict[str, str] = {
    "brute": "cube",
    "sap": "cube",
    "sap-corridor": "corridor",
    "sap-clustered": "clustered",
    "sap-auto": "clustered",
    "grid": "cube",
}
#: The exponents theory predicts for the box tests of each case.
THEORY: dict[str, float] = {
    "brute": 2.0,
    "sap": 5.0 / 3.0,
    "sap-corridor": 1.0,
    "sap-clustered": 2.0,
    "sap-auto": 1.5,
    "grid": 1.0,
}
DENSITY = 0.05  # boxes per m³ (cube and corridor)
DENSITY_2D = 0.1  # boxes per m² (clustered, in the y–z plane)
CORRIDOR = 4.0  # corridor width and height, m
DT = 1.0 / 60.0


@dataclass(frozen=True)
class BroadPhaseStudySettings:
    """sizes: box counts; repeats: timed warm frames per case and size; seed."""

    sizes: tuple[int, ...] = (100, 200, 500, 1000, 2000, 5000)
    repeats: int = 5
    seed: int = 0


def make_scene(kind: str, n: int, rng: np.random.Generator) -> dict[str, np.ndarray]:
    """Centres (n, 3), half edges (n, 3), velocities (n, 3) and the world box (lo, hi)."""
    half = rng.uniform(0.2, 0.5, (n, 3))
    velocity = rng.normal(0.0, 1.0, (n, 3))
    if kind == "cube":
        side = (n / DENSITY) ** (1.0 / 3.0)
        lo, hi = np.zeros(3), np.full(3, side)
    elif kind == "corridor":
        lo, hi = np.zeros(3), np.array([n / (DENSITY * CORRIDOR**2), CORRIDOR, CORRIDOR])
    elif kind == "clustered":
        side = (n / DENSITY_2D) ** 0.5
        lo, hi = np.zeros(3), np.array([0.1, side, side])
        velocity[:, 0] = 0.0  # they stay clustered on x
    else:
        raise ValueError(f"make_scene: kind must be cube, corridor or clustered, got {kind!r}")
    centres = rng.uniform(lo, hi, (n, 3))
    return {"centres": centres, "half": half, "velocity": velocity, "lo": lo, "hi": hi}


def advance(scene: dict[str, np.ndarray]) -> None:
    """One frame of straight-line motion, bouncing off the world box (in place)."""
    c, v = scene["centres"], scene["velocity"]
    c += v * DT
    for bound, side in ((scene["lo"], -1), (scene["hi"], 1)):
        out = (c - bound) * side > 0
        c[out] = 2 * np.broadcast_to(bound, c.shape)[out] - c[out]
        v[out] = -v[out]


def _method(case: str) -> Callable[[np.ndarray, np.ndarray], BroadPhaseResult]:
    """A per-frame broad phase for the case (a SAP object lives across its frames)."""
    if case in ("brute", "grid"):
        return lambda lo, hi: broad_phase(lo, hi, case)  # type: ignore[arg-type]
    sap = SweepAndPrune(axis=None if case == "sap-auto" else 0)
    return sap.update


def measure_case(case: str, n: int, settings: BroadPhaseStudySettings) -> dict[str, float]:
    """Median warm frame time, box tests and swaps of one case at one size."""
    rng = np.random.default_rng(settings.seed + n)
    scene = make_scene(SCENE_OF[case], n, rng)
    method = _method(case)

    def frame() -> BroadPhaseResult:
        advance(scene)
        c, h = scene["centres"], scene["half"]
        return method(c - h, c + h)

    frame()  # SAP: the first, sorting update; everyone: a warm-up
    frame()
    times, tests, swaps = [], [], []
    for _ in range(settings.repeats):
        advance(scene)
        lo, hi = scene["centres"] - scene["half"], scene["centres"] + scene["half"]
        start = time.perf_counter()
        result = method(lo, hi)
        times.append(time.perf_counter() - start)
        tests.append(result.tests)
        swaps.append(result.swaps)
    return {
        "median_s": statistics.median(times),
        "min_s": min(times),
        "tests": float(statistics.median(tests)),
        "swaps": float(statistics.median(swaps)),
        "pairs": float(len(result.pairs)),
    }


def first_calls() -> dict[str, float]:
    """Seconds of each method's first call in this process (JIT compile or cache load)."""
    lo = np.array([[0.0, 0, 0], [0.5, 0.5, 0.5], [3.0, 3, 3]])
    out = {}
    for name, call in (
        ("brute", lambda: broad_phase(lo, lo + 1, "brute")),
        ("sap", lambda: (lambda s: (s.update(lo, lo + 1), s.update(lo + 0.1, lo + 1.1)))(
            SweepAndPrune(0))),
        ("grid", lambda: broad_phase(lo, lo + 1, "grid")),
    ):  # fmt: skip
        start = time.perf_counter()
        call()
        out[name] = time.perf_counter() - start
    return out


def measure(settings: BroadPhaseStudySettings = BroadPhaseStudySettings()) -> dict[str, Any]:
    """The sweep over cases and sizes, JSON-ready."""
    if settings.repeats < 1 or len(settings.sizes) < 2:
        raise ValueError("broad-phase study: repeats >= 1 and at least two sizes")
    first = first_calls()
    cases: dict[str, dict[str, Any]] = {}
    for case in CASES:
        rows = [measure_case(case, n, settings) for n in settings.sizes]
        cases[case] = {key: [row[key] for row in rows] for key in rows[0]}
        cases[case]["time_exponent"] = slope(list(settings.sizes), cases[case]["median_s"])
        cases[case]["tests_exponent"] = slope(list(settings.sizes), cases[case]["tests"])
        cases[case]["tests_exponent_theory"] = THEORY[case]
        cases[case]["scene"] = SCENE_OF[case]
    return {
        "sizes": list(settings.sizes),
        "repeats": settings.repeats,
        "first_call_s": first,
        "first_call_what": "the first call of each method in this process: numba JIT compile, "
        "or loading its on-disk cache, included",
        "cases": cases,
    }


def format_table(result: dict[str, Any]) -> str:
    """The terminal table: per size the median frame time (ms) and box tests of each case."""
    sizes, cases = result["sizes"], result["cases"]
    lines = ["Broad phase: median warm frame time in ms / box tests per frame"]
    lines.append(f"{'n':>6}" + "".join(f"{case:>24}" for case in CASES))
    for i, n in enumerate(sizes):
        cells = [
            f"{cases[c]['median_s'][i] * 1e3:>11.3f} / {cases[c]['tests'][i]:<10.0f}" for c in CASES
        ]
        lines.append(f"{n:>6}" + "".join(f"{cell:>24}" for cell in cells))
    lines.append("")
    lines.append(f"{'case':<14}{'scene':<10}{'time exp.':>10}{'tests exp.':>11}{'theory':>8}"
                 f"{'swaps/frame at largest n':>26}")  # fmt: skip
    for c in CASES:
        r = cases[c]
        swaps = f"{r['swaps'][-1]:.0f}" if c.startswith("sap") else "-"
        lines.append(f"{c:<14}{r['scene']:<10}{r['time_exponent']:>10.2f}"
                     f"{r['tests_exponent']:>11.2f}{r['tests_exponent_theory']:>8.2f}"
                     f"{swaps:>26}")  # fmt: skip
    first = ", ".join(f"{k} {v * 1e3:.0f} ms" for k, v in result["first_call_s"].items())
    lines.append(f"first calls (JIT compile or cache load, not in the medians): {first}")
    return "\n".join(lines)


def chart(result: dict[str, Any], out: Path) -> Path:
    """Log-log time and tests against n, as ``out/broad_phase.png``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out.mkdir(parents=True, exist_ok=True)
    sizes = np.asarray(result["sizes"])
    fig, (ax_t, ax_n) = plt.subplots(1, 2, figsize=(12, 5))
    for case in CASES:
        r = result["cases"][case]
        ax_t.loglog(sizes, np.asarray(r["median_s"]) * 1e3, marker="o",
                    label=f"{case} (slope {r['time_exponent']:.2f})")  # fmt: skip
        ax_n.loglog(sizes, r["tests"], marker="o",
                    label=f"{case} (slope {r['tests_exponent']:.2f})")  # fmt: skip
    ax_t.set(xlabel="boxes n", ylabel="median frame time (ms)", title="Broad phase: time")
    ax_n.set(xlabel="boxes n", ylabel="box tests per frame", title="Broad phase: box tests")
    for ax in (ax_t, ax_n):
        ax.legend(fontsize=8)
        ax.grid(True, which="both", linewidth=0.3)
    fig.tight_layout()
    path = out / "broad_phase.png"
    return save_figure(fig, path)


def run(
    out: Path | None, settings: BroadPhaseStudySettings = BroadPhaseStudySettings()
) -> dict[str, Any]:
    """Measure, print the table, write the chart to ``out`` (unless None); the results."""
    return report(measure(settings), format_table, chart, out)
