"""``rtgp study integrators``: accuracy against cost of the six integrators, and where each
fails (notes: "Physics simulation", "Accuracy").

1. Work-precision: the global error at time T against the force evaluations spent, over
   step counts N = 4 … 4096, on three problems; the fitted log-log slope is −p, p the
   method's order (1, 1, 2, 4, 2, 2), seen only where the error is above round-off and
   below the solution's scale:
       oscillator   x″ = −x from (1, 0), T = 10; oracle the closed form (cos T, −sin T)
       pendulum     θ″ = −sin θ from (2 rad, 0) (115°: far from the linear regime),
                    T = 10; oracle scipy's solve_ivp (DOP853, rtol = atol = 1e-12)
       kepler       r″ = −r/|r|³ (GM = 1, a = 1), from perihelion with eccentricity e,
                    T = one period 2π; oracle: the orbit closes, r(T) = r(0), v(T) = v(0)
   A run fails when it overflows (``Diverged``) or ends farther from the oracle than twice
   the largest |(x, v)| of the true motion (``Problem.scale``): a bounded solution with a
   wrong phase is at most that far, so such a run has blown up. It is marked, not fitted.
   The slope is fitted over the finest ``FIT_POINTS`` runs whose error lies between
   round-off and a tenth of the scale. Euler-Cromer shows order 2 on the Kepler orbit,
   not 1: it is Verlet between two half kicks, EC^n = K(−h/2) ∘ Verlet^n ∘ K(h/2) with
   K(τ): v ← v + τ a(x), and on a closed orbit the end position is the start one, so the
   two kicks cancel and Verlet's h² is what remains. Explicit Euler needs ~10⁵ steps per
   orbit to reach its asymptotic regime on Kepler: there it has no fitted slope.
2. Energy against time over many periods of the oscillator at ω h = 0.1: RK4 loses
   y⁶/72 per step, Verlet oscillates within y²/4, Euler-Cromer within ±y/2, explicit
   Euler gains (1 + y²) per step and Euler-Richardson (1 + y⁴/4).
3. The largest stable ω h, by bisection on the measured one-step amplification
   (``rtgp_lab.physics.stability``), against its closed form.
4. Time reversal: N steps of h = 0.05 forward on the pendulum, flip v, N steps more; a
   time-symmetric method (Verlet, Störmer) returns to the start up to round-off, the others
   miss it by their truncation error.
Wall time per step is measured (median of repeats) and printed, never asserted.
"""

from __future__ import annotations

import math
import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from rtgp_lab.physics import (
    METHODS,
    ORDER,
    STABILITY_LIMIT,
    Diverged,
    Method,
    evaluations,
    integrate,
    largest_stable_step,
)
from rtgp_lab.study.figures import report, save_figure
from rtgp_lab.study.fit import slope
from rtgp_lab.study.textplot import loglog

SYMBOLS: dict[str, str] = {
    "euler": "E",
    "euler_cromer": "C",
    "euler_richardson": "R",
    "rk4": "4",
    "verlet": "V",
    "stormer": "S",
}
PROBLEMS: tuple[str, ...] = ("oscillator", "pendulum", "kepler")

#: Errors inside [FIT_FLOOR, FIT_CEILING · scale] enter the fitted slope, at most the finest
#: FIT_POINTS of them: below 1e-11 float64 round-off, summed over thousands of steps (4096 ·
#: 1e-16 ≈ 4e-13 and more), bends the curve; above a tenth of the scale the run is not yet in
#: its asymptotic regime, and the coarse end of that range still bends (the pendulum's
#: Euler-Richardson dips at N = 64), hence the finest points only.
FIT_FLOOR = 1e-11
FIT_CEILING = 0.1
FIT_POINTS = 4


@dataclass(frozen=True)
class IntegratorStudySettings:
    """steps: the step counts N of the work-precision runs; periods: of the energy run (at
    ω h = energy_y); eccentricity: the Kepler orbit's; repeats: of the timing."""

    steps: tuple[int, ...] = tuple(2**k for k in range(2, 13))
    periods: int = 1000
    energy_y: float = 0.1
    eccentricity: float = 0.5
    reversal_steps: int = 1000
    repeats: int = 3


Accel = Callable[[np.ndarray, np.ndarray, float], np.ndarray]


@dataclass(frozen=True)
class Problem:
    """accel, the initial state (x0, v0), the end time T, the reference state there and
    the scale: the largest |(x, v)| along the true motion."""

    accel: Accel
    x0: np.ndarray
    v0: np.ndarray
    t_end: float
    x_end: np.ndarray
    v_end: np.ndarray
    scale: float


def oscillator(x: np.ndarray, v: np.ndarray, t: float) -> np.ndarray:
    return -x


def pendulum(x: np.ndarray, v: np.ndarray, t: float) -> np.ndarray:
    return -np.sin(x)


def kepler(x: np.ndarray, v: np.ndarray, t: float) -> np.ndarray:
    return -x / float(np.linalg.norm(x)) ** 3


def problem(name: str, eccentricity: float = 0.5) -> Problem:
    """The named problem with its oracle (module docstring)."""
    if name == "oscillator":
        t = 10.0
        return Problem(oscillator, np.array(1.0), np.array(0.0), t, np.array(math.cos(t)),
                       np.array(-math.sin(t)), 1.0)  # fmt: skip
    if name == "pendulum":
        from scipy.integrate import solve_ivp

        t = 10.0
        sol = solve_ivp(lambda _, y: [y[1], -math.sin(y[0])], (0.0, t), [2.0, 0.0],
                        method="DOP853", rtol=1e-12, atol=1e-12)  # fmt: skip
        # |θ| ≤ θ₀ and |θ′| ≤ √(2 (1 − cos θ₀)) (energy), so |(θ, θ′)| ≤ their hypot.
        scale = math.hypot(2.0, math.sqrt(2.0 * (1.0 - math.cos(2.0))))
        return Problem(pendulum, np.array(2.0), np.array(0.0), t, np.array(sol.y[0, -1]),
                       np.array(sol.y[1, -1]), scale)  # fmt: skip
    if name == "kepler":
        if not 0.0 <= eccentricity < 1.0:
            raise ValueError(f"eccentricity: must be in [0, 1), got {eccentricity}")
        # Perihelion of an orbit with a = 1, GM = 1: r = 1 − e, v = √((1 + e)/(1 − e)).
        x0 = np.array([1.0 - eccentricity, 0.0])
        v0 = np.array([0.0, math.sqrt((1.0 + eccentricity) / (1.0 - eccentricity))])
        # |r| ≤ 1 + e (aphelion), |v| ≤ its perihelion value.
        scale = math.hypot(1.0 + eccentricity, float(v0[1]))
        return Problem(kepler, x0, v0, 2.0 * math.pi, x0, v0, scale)
    raise ValueError(f"problem: expected one of {', '.join(PROBLEMS)}, got {name!r}")


def global_error(p: Problem, method: Method, steps: int) -> tuple[float, int, bool]:
    """(error at T, force evaluations, failed) of one run of ``steps`` steps."""
    try:
        traj = integrate(p.accel, p.x0, p.v0, p.t_end / steps, steps, method)
    except Diverged:
        return math.inf, 0, True
    dx = np.linalg.norm(traj.x[-1] - p.x_end)
    dv = np.linalg.norm(traj.v[-1] - p.v_end)
    error = float(math.hypot(dx, dv))
    return error, traj.evaluations, not error <= 2.0 * p.scale


def work_precision(p: Problem, settings: IntegratorStudySettings) -> dict[str, Any]:
    """Per method: steps, evaluations, errors, failed flags and the fitted slope."""
    out: dict[str, Any] = {}
    for method in METHODS:
        rows = [global_error(p, method, n) for n in settings.steps]
        errors = [r[0] for r in rows]
        failed = [r[2] for r in rows]
        # A diverged run's cost: what it would have spent.
        evals = [evaluations(method, n) for n in settings.steps]
        fit = [(e, err) for e, err, f in zip(evals, errors, failed, strict=True)
               if not f and FIT_FLOOR <= err <= FIT_CEILING * p.scale][-FIT_POINTS:]  # fmt: skip
        out[method] = {
            "steps": list(settings.steps),
            "evaluations": evals,
            "errors": errors,
            "failed": failed,
            "slope": slope([e for e, _ in fit], [err for _, err in fit]),
            "fitted_points": len(fit),
            "order": ORDER[method],
            "first_failure_h": max(
                (p.t_end / n for n, f in zip(settings.steps, failed, strict=True) if f),
                default=None,
            ),
        }
    return out


def energy_history(settings: IntegratorStudySettings) -> dict[str, Any]:
    """E/E₀'s range within each period (max and min over its steps: sampling once per
    period would alias E's oscillation at twice the frequency into a false slow beat)
    over ``periods`` periods at ω h = energy_y, and the end value."""
    y = settings.energy_y
    steps = int(settings.periods * 2.0 * math.pi / y)
    every = max(1, round(2.0 * math.pi / y))
    out: dict[str, Any] = {"y": y, "periods": settings.periods, "steps": steps, "methods": {}}
    for method in METHODS:
        x, v = integrate(oscillator, 1.0, 0.0, y, steps, method)
        energy = x * x + v * v
        whole = energy[: (len(energy) // every) * every].reshape(-1, every)
        out["methods"][method] = {
            "period": list(range(len(whole))),
            "period_max": whole.max(axis=1).tolist(),
            "period_min": whole.min(axis=1).tolist(),
            "final": float(energy[-1]),
            "max": float(energy.max()),
            "min": float(energy.min()),
        }
    return out


def stability() -> dict[str, dict[str, float]]:
    """The largest stable ω h per method: bisection and closed form."""
    return {m: {"bisection": largest_stable_step(m), "theory": STABILITY_LIMIT[m]}
            for m in METHODS}  # fmt: skip


def reversal(settings: IntegratorStudySettings) -> dict[str, float]:
    """|(x, v) after N steps, a velocity flip and N steps − (x₀, −v₀)| on the pendulum."""
    p = problem("pendulum")
    h = 0.05
    out: dict[str, float] = {}
    for method in METHODS:
        x, v = integrate(pendulum, p.x0, p.v0, h, settings.reversal_steps, method)
        xb, vb = integrate(pendulum, x[-1], -v[-1], h, settings.reversal_steps, method)
        out[method] = float(math.hypot(float(xb[-1] - p.x0), float(vb[-1] + p.v0)))
    return out


def step_times(settings: IntegratorStudySettings) -> dict[str, float]:
    """Median wall time per step (µs) on the oscillator, 1000 steps a run."""
    out: dict[str, float] = {}
    for method in METHODS:
        times = []
        for _ in range(settings.repeats):
            start = time.perf_counter()
            integrate(oscillator, 1.0, 0.0, 0.01, 1000, method)
            times.append(time.perf_counter() - start)
        out[method] = statistics.median(times) / 1000 * 1e6
    return out


def measure(settings: IntegratorStudySettings = IntegratorStudySettings()) -> dict[str, Any]:
    """Every part, JSON-ready."""
    if not settings.steps or min(settings.steps) < 1 or settings.periods < 1:
        raise ValueError("integrators study: steps >= 1 and periods >= 1")
    return {
        "problems": {
            name: work_precision(problem(name, settings.eccentricity), settings)
            for name in PROBLEMS
        },
        "eccentricity": settings.eccentricity,
        "energy": energy_history(settings),
        "stability": stability(),
        "reversal": reversal(settings),
        "step_us": step_times(settings),
    }


def format_table(result: dict[str, Any]) -> str:
    """The terminal output: slopes, energies, limits, reversal and the oscillator's chart."""
    lines = ["Integrators: global error at T against force evaluations (slope = −order)"]
    header = f"  {'method':<17}" + "".join(f"{p:>12}" for p in PROBLEMS)
    lines += [header.rstrip() + "   order", ""]
    for m in METHODS:
        cells = "".join(f"{result['problems'][p][m]['slope']:>12.2f}" for p in PROBLEMS)
        lines.append(f"  {m:<17}{cells}   {ORDER[m]:>5}")
    lines.append("  (nan: no run in the asymptotic range)")
    lines.append("  largest h that failed (diverged, or error > 2 × the motion's scale):")
    for m in METHODS:
        worst = [result["problems"][p][m]["first_failure_h"] for p in PROBLEMS]
        cells = "".join(f"{'-' if h is None else f'{h:.3g}':>12}" for h in worst)
        lines.append(f"  {m:<17}{cells}")
    e = result["energy"]
    lines += ["", f"Energy E/E₀ of x″ = −x after {e['periods']} periods at ωh = {e['y']} "
              f"({e['steps']} steps), and its range over the run"]  # fmt: skip
    for m in METHODS:
        r = e["methods"][m]
        lines.append(f"  {m:<17}{r['final']:>12.6g}   [{r['min']:.6g}, {r['max']:.6g}]")
    lines += ["", "Largest stable ωh (bisection on the measured |λ|; theory)   reversal error"]
    for m in METHODS:
        s = result["stability"][m]
        lines.append(f"  {m:<17}{s['bisection']:>10.4f}{s['theory']:>10.4f}"
                     f"{result['reversal'][m]:>22.2e}   "
                     f"{result['step_us'][m]:6.1f} µs/step")  # fmt: skip
    osc = result["problems"]["oscillator"]
    lines += ["", "Oscillator: error at T = 10 against force evaluations", loglog(
        {m: (osc[m]["evaluations"], osc[m]["errors"]) for m in METHODS},
        SYMBOLS, {m: osc[m]["failed"] for m in METHODS}, x_label="evaluations",
        y_label="error")]  # fmt: skip
    return "\n".join(lines)


def chart(result: dict[str, Any], out: Path) -> Path:
    """Work-precision on each problem, and energy against time."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out.mkdir(parents=True, exist_ok=True)
    fig, axes = plt.subplots(1, len(PROBLEMS) + 1, figsize=(20, 5))
    for ax, name in zip(axes, PROBLEMS, strict=False):
        data = result["problems"][name]
        top = max(max((e for e, f in zip(d["errors"], d["failed"], strict=True) if not f),
                      default=1.0) for d in data.values())  # fmt: skip
        for m in METHODS:
            d = data[m]
            ok = [(n, e) for n, e, f in zip(d["evaluations"], d["errors"], d["failed"],
                                            strict=True) if not f]  # fmt: skip
            bad = [n for n, f in zip(d["evaluations"], d["failed"], strict=True) if f]
            (line,) = ax.loglog([n for n, _ in ok], [e for _, e in ok], marker=".",
                                label=f"{m} (slope {d['slope']:.2f})")  # fmt: skip
            if bad:
                ax.scatter(bad, [top * 3] * len(bad), marker="x", color=line.get_color())
        title = name if name != "kepler" else f"kepler, e = {result['eccentricity']}"
        ax.set(xlabel="force evaluations", ylabel="global error at T",
               title=f"{title} (× = failed)")  # fmt: skip
        ax.grid(True, which="both", linewidth=0.3)
        ax.legend(fontsize=7)
    ax = axes[-1]
    e = result["energy"]
    for m in METHODS:
        r = e["methods"][m]
        (line,) = ax.plot(r["period"], r["period_max"], label=m, linewidth=0.8)
        ax.fill_between(r["period"], r["period_min"], r["period_max"], alpha=0.3,
                        color=line.get_color())  # fmt: skip
    ax.set_ylim(0.9, 1.1)
    ax.set(xlabel="periods", ylabel="E / E₀ (range within each period)",
           title=f"energy at ωh = {e['y']} (Euler, E-Richardson: off the top)")  # fmt: skip
    ax.grid(True, linewidth=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    return save_figure(fig, out / "integrators.png")


def run(
    out: Path | None, settings: IntegratorStudySettings = IntegratorStudySettings()
) -> dict[str, Any]:
    """Measure, print the table and chart, write the PNG to ``out`` (unless None)."""
    return report(measure(settings), format_table, chart, out)
