"""``rtgp study springs``: where each integrator fails on springs, and what a stable step
costs (notes: "Physics simulation", "Accuracy"; stiff springs set the step).

1. The stability map over (ζ, ω₀h) of the damped spring x″ = −ω₀² x − 2ζω₀ x′, per method:
   stable where the measured one-step amplification |λ| ≤ 1 (``physics.stability``), and
   the boundary ω₀h*(ζ) by bisection, against its closed forms 2ζ (explicit Euler) and
   2(√(ζ² + 1) − ζ) (Euler-Cromer). The cost of a stable simulated second at ζ = 0.1 is the
   force evaluations per step over h*.
2. A hanging chain of N unit masses on springs of stiffness k from a fixed point, moving
   along its length: its largest stable step by bisection on the spectral radius of the
   measured one-step matrix (the chain's ``ParticleSystem`` stepped once from each unit
   displacement and velocity), against 2/ω_max (Euler-Cromer, Verlet), 2√2/ω_max (RK4),
   with ω_max = 2√(k/m) sin((2N − 1)π / (2(2N + 1))) the chain's fastest mode. The step
   falls as 1/√k and barely with N (ω_max → 2√(k/m)).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, cast

import numpy as np

from rtgp_lab.physics import (
    ANCHOR,
    EVALUATIONS_PER_STEP,
    METHODS,
    ForceTerm,
    Method,
    ParticleSystem,
    Springs,
    is_stable,
    largest_stable_step,
)
from rtgp_lab.study.figures import report, save_figure
from rtgp_lab.study.textplot import loglog

SYMBOLS = {"euler": "E", "euler_cromer": "C", "euler_richardson": "R", "rk4": "4",
           "verlet": "V", "stormer": "S"}  # fmt: skip
#: The chain's methods: those with a stable range (explicit Euler and Euler-Richardson have
#: none on an undamped spring: their h* is 0 for every k).
CHAIN_METHODS: tuple[Method, ...] = ("euler_cromer", "rk4", "verlet")
#: A measured spectral radius within this of 1 is stable (the one-step matrix is built from
#: N-particle steps: round-off of a few ulps per entry, far below this).
RADIUS_MARGIN = 1e-9


@dataclass(frozen=True)
class SpringStudySettings:
    zetas: tuple[float, ...] = tuple(round(0.05 * i, 2) for i in range(21))
    steps: tuple[float, ...] = tuple(round(0.1 * i, 1) for i in range(1, 41))
    stiffness: tuple[float, ...] = (10.0, 100.0, 1e3, 1e4)
    lengths: tuple[int, ...] = (1, 4, 16)
    bisections: int = 40


def stability_map(s: SpringStudySettings) -> dict[str, Any]:
    """Per method: the stable cells of the (ζ, ω₀h) grid and the boundary by bisection."""
    out: dict[str, Any] = {}
    for method in METHODS:
        grid = [[bool(is_stable(method, y, 1.0, z)) for y in s.steps] for z in s.zetas]
        boundary = [largest_stable_step(method, 1.0, z) for z in s.zetas]
        out[method] = {"stable": grid, "boundary": boundary}
    out["theory"] = {
        "euler": [2.0 * z for z in s.zetas],
        "euler_cromer": [2.0 * (math.sqrt(z * z + 1.0) - z) for z in s.zetas],
    }
    return out


def chain_system(n: int, k: float) -> ParticleSystem:
    """n unit masses hanging in a line below an anchor at the origin, springs of rest 1."""
    ends = [(0, ANCHOR)] + [(i, i - 1) for i in range(1, n)]
    springs = Springs.of(ends, 1.0, k, 0.0, anchor=[0.0, 0.0, 0.0])
    # A frozen dataclass's read-only name satisfies ForceTerm at run time; mypy wants it settable.
    return ParticleSystem(np.ones(n), (cast(ForceTerm, springs),))


def chain_radius(system: ParticleSystem, method: Method, h: float) -> float:
    """The spectral radius of one step of ``method`` on the chain's lengthwise motion,
    measured: one step from the rest pose moved by each unit displacement or velocity (the
    springs are exactly linear along the line while the masses keep their order)."""
    n = system.n
    rest = np.zeros((n, 3))
    rest[:, 1] = -np.arange(1, n + 1, dtype=np.float64)
    eps = 1e-3
    columns = []
    for j in range(2 * n):
        x0, v0 = rest.copy(), np.zeros((n, 3))
        if j < n:
            x0[j, 1] += eps
        else:
            v0[j - n, 1] += eps
        x, v = system.integrate(x0, v0, h, 1, method)
        columns.append(np.concatenate([x[1, :, 1] - rest[:, 1], v[1, :, 1]]) / eps)
    return float(np.abs(np.linalg.eigvals(np.array(columns).T)).max())


def omega_max(n: int, k: float) -> float:
    return 2.0 * math.sqrt(k) * math.sin((2 * n - 1) * math.pi / (2 * (2 * n + 1)))


def chain_limits(s: SpringStudySettings) -> dict[str, Any]:
    """Largest stable h of each chain (length × stiffness) per method, and theory."""
    factor = {"euler_cromer": 2.0, "rk4": 2.0 * math.sqrt(2.0), "verlet": 2.0}
    out: dict[str, Any] = {"methods": {}, "theory": {}}
    for method in CHAIN_METHODS:
        rows: dict[str, list[float]] = {}
        theory: dict[str, list[float]] = {}
        for n in s.lengths:
            found, expected = [], []
            for k in s.stiffness:
                system = chain_system(n, k)
                w = omega_max(n, k)
                lo, hi = 0.0, 4.0 / w
                for _ in range(s.bisections):
                    mid = 0.5 * (lo + hi)
                    if chain_radius(system, method, mid) <= 1.0 + RADIUS_MARGIN:
                        lo = mid
                    else:
                        hi = mid
                found.append(lo)
                expected.append(factor[method] / w)
            rows[str(n)], theory[str(n)] = found, expected
        out["methods"][method] = rows
        out["theory"][method] = theory
    return out


def measure(s: SpringStudySettings = SpringStudySettings()) -> dict[str, Any]:
    m = stability_map(s)
    i = s.zetas.index(0.1) if 0.1 in s.zetas else 0
    cost = {
        method: {"h": m[method]["boundary"][i],
                 "evaluations_per_second": EVALUATIONS_PER_STEP[method] / m[method]["boundary"][i]
                 if m[method]["boundary"][i] > 1e-9 else math.inf}
        for method in METHODS
    }  # fmt: skip
    return {"zetas": list(s.zetas), "steps": list(s.steps), "map": m, "cost_zeta": s.zetas[i],
            "cost": cost, "chain": chain_limits(s), "stiffness": list(s.stiffness),
            "lengths": list(s.lengths)}  # fmt: skip


def _map_text(result: dict[str, Any], method: str) -> list[str]:
    grid = result["map"][method]["stable"]
    zetas = result["zetas"]
    first, last = result["steps"][0], result["steps"][-1]
    lines = [f"{method} (# stable, · fails; rows ζ, columns ω₀h {first}..{last})"]
    for z, row in reversed(list(zip(zetas, grid, strict=True))):
        if round(z * 20) % 4 == 0:
            lines.append(f"  ζ={z:4.2f} " + "".join("#" if c else "·" for c in row))
    return lines


def format_table(result: dict[str, Any]) -> str:
    lines = ["Springs: where each method is stable on the damped spring x″ = −ω₀²x − 2ζω₀x′"]
    for method in METHODS:
        lines += _map_text(result, method)
    lines.append("\nBoundary ω₀h* by bisection against the closed forms")
    lines.append(f"  {'ζ':>5} {'euler':>8} {'2ζ':>8} {'e-cromer':>9} {'2(√(ζ²+1)−ζ)':>13} "
                 f"{'rk4':>7} {'verlet':>7}")  # fmt: skip
    m, th = result["map"], result["map"]["theory"]
    for i, z in enumerate(result["zetas"]):
        if round(z * 20) % 4:
            continue
        lines.append(
            f"  {z:5.2f} {m['euler']['boundary'][i]:8.4f} {th['euler'][i]:8.4f} "
            f"{m['euler_cromer']['boundary'][i]:9.4f} {th['euler_cromer'][i]:13.4f} "
            f"{m['rk4']['boundary'][i]:7.4f} {m['verlet']['boundary'][i]:7.4f}"
        )
    lines.append(f"\nCost of one stable simulated second at ζ = {result['cost_zeta']} (ω₀ = 1): "
                 "force evaluations per step / h*")  # fmt: skip
    for method, c in result["cost"].items():
        cost = "fails at every step" if math.isinf(c["evaluations_per_second"]) else (
            f"{c['evaluations_per_second']:.2f} evaluations/s")  # fmt: skip
        lines.append(f"  {method:<17} h* = {c['h']:.4f}  {cost}")
    lines.append("\nA hanging spring chain: largest stable h against k (unit masses), measured"
                 " and 2/ω_max (RK4: 2√2/ω_max)")  # fmt: skip
    chain = result["chain"]
    for method in CHAIN_METHODS:
        for n, found in chain["methods"][method].items():
            theory = chain["theory"][method][n]
            lines.append(f"  {method:<13} N = {n:>2}: " + "  ".join(
                f"k={k:g}: {h:.4g} ({t:.4g})" for k, h, t in
                zip(result["stiffness"], found, theory, strict=True)))  # fmt: skip
    n_last = str(result["lengths"][-1])
    series: dict[str, tuple[list[float], list[float]]] = {
        m: (result["stiffness"], chain["methods"][m][n_last]) for m in CHAIN_METHODS
    }
    lines.append(loglog(series, SYMBOLS, x_label="stiffness k (N/m)",
                        y_label=f"largest stable h (s), N = {n_last}"))  # fmt: skip
    return "\n".join(lines)


def chart(result: dict[str, Any], out: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5))
    ax = axes[0]
    z = result["zetas"]
    for method in METHODS:
        ax.plot(z, result["map"][method]["boundary"], label=method, marker=".")
    for method, style in (("euler", "k:"), ("euler_cromer", "k--")):
        ax.plot(z, result["map"]["theory"][method], style, lw=1, label=f"{method} closed form")
    ax.set(xlabel="damping ratio ζ", ylabel="largest stable ω₀h (above: fails)",
           title="Damped spring: the stability boundary")  # fmt: skip
    ax.legend(fontsize=7)
    ax = axes[1]
    for method in CHAIN_METHODS:
        for n, found in result["chain"]["methods"][method].items():
            (line,) = ax.loglog(result["stiffness"], found, marker="o", label=f"{method} N={n}")
            ax.loglog(result["stiffness"], result["chain"]["theory"][method][n], ls=":",
                      color=line.get_color(), lw=1)  # fmt: skip
    ax.set(xlabel="spring stiffness k (N/m)", ylabel="largest stable h (s)",
           title="Spring chain: stiff springs set the step (dotted: theory)")  # fmt: skip
    ax.legend(fontsize=6)
    fig.tight_layout()
    out.mkdir(parents=True, exist_ok=True)
    return save_figure(fig, out / "springs.png")


def run(out: Path | None, settings: SpringStudySettings = SpringStudySettings()) -> dict[str, Any]:
    return report(measure(settings), format_table, chart, out)
