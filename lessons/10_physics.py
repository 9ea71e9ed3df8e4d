"""Lesson 10: physics simulation, the integrators and where they fail (notes: "Physics
simulation", "Accuracy", "Forces in Physic simulation").

1. The notes' falling body, a = 10 m/s² for 10 s in steps of 1 s: explicit Euler, Euler-
   Cromer and Verlet against x = ½ a t² = 500 m.
2. The oscillator x″ = −x under each integrator: the energy after 1000 periods at ω h = 0.1
   against its closed form (RK4 1 − n y⁶/72, Verlet 1 − (y²/4) sin² nθ, Euler-Cromer
   bounded, explicit Euler (1 + y²)ⁿ).
3. The stability limit, found by bisection on the measured one-step amplification |λ|:
   0, 2, 0, 2√2, 2, 2.
4. A damped spring (a mass on a Hooke spring to an anchor, ζ = 0.1, ω₀ = 10 rad/s): explicit
   Euler is stable up to h = 2ζ/ω₀, Euler-Cromer up to 2(√(ζ² + 1) − ζ)/ω₀; just below, the
   mass settles; just above, it flies off.
5. A pendulum of joints: a rod on a point joint swings with the physical pendulum's period
   2π √(I_p / (m g d)) (sequential impulses hold the joint); three rods in a chain, solved
   with 2 or 20 iterations, split-impulse correction, or 4 substeps: the joint error each
   leaves and the energy each takes out.
6. The ragdoll: 11 boxes, point joints with cone limits at the neck, waist, shoulders and
   hips, hinges at the elbows and knees, hung by the head and kicked: the worst joint error,
   how far past its cone a limb ever swings. ``rtgp physics ragdoll`` steps through it.

Run: ``python lessons/10_physics.py [--out DIR | --no-figures]``; the charts go to
``DIR/amplification.png``, ``DIR/energy.png`` and ``DIR/damped_spring.png`` (default folder
``./out/lesson_10``). ``rtgp study integrators`` charts each method's error against its cost.
"""

from __future__ import annotations

import math
import pathlib

import numpy as np

from rtgp_lab.lesson import lesson_main
from rtgp_lab.physics import (
    ANCHOR,
    METHODS,
    STABILITY_LIMIT,
    Gravity,
    ParticleSystem,
    Springs,
    amplification,
    integrate,
    largest_stable_step,
)

ENERGY_Y = 0.1  # part 2: ω h
ENERGY_PERIODS = 1000
SPRING_ZETA = 0.1  # part 4
SPRING_OMEGA = 10.0  # rad/s
SPRING_MASS = 1.0  # kg
SPRING_REST = 2.0  # m
SPRING_PULL = 0.05  # m: the start; ×10 growth above the limit stays far from the anchor
SPRING_TIME = 10.0  # s of simulated time either side of the limit


def falling_body() -> dict[str, float]:
    """Part 1: a = 10 m/s² from rest, h = 1 s, 10 steps (the notes' example)."""
    body = ParticleSystem(np.array([1.0]), (Gravity((0.0, 10.0, 0.0)),))
    rows = {}
    for method in ("euler", "euler_cromer", "verlet"):
        x, v = body.integrate(np.zeros((1, 3)), np.zeros((1, 3)), 1.0, 10, method)
        rows[method] = (x[:, 0, 1], v[:, 0, 1])
    print("1. A body falling with a = 10 m/s², h = 1 s (x in m; exact x = ½ a t²)")
    print(f"   {'t':>3} {'exact':>7} {'Euler':>7} {'E-Cromer':>9} {'Verlet':>7}   v (all three)")
    for n in range(11):
        print(f"   {n:>3} {5.0 * n * n:>7.0f} {rows['euler'][0][n]:>7.0f} "
              f"{rows['euler_cromer'][0][n]:>9.0f} {rows['verlet'][0][n]:>7.0f}"
              f"   {rows['euler'][1][n]:.0f}")  # fmt: skip
    print("   Euler moves with the old velocity: x_n = ½ a h² n(n − 1), 50 m short at t = 10 (the")
    print("   error ½ a h t is first order in h). Euler-Cromer moves with the new one:")
    print("   ½ a h² n(n + 1), 50 m long. Verlet's ½ a h² term makes it exact for constant a.")
    print("   (The notes' table has 70 at t = 4 and 470 at t = 10; the recurrence gives 60 and")
    print("   450.)")
    return {
        "fall_exact": 500.0,
        "fall_euler": float(rows["euler"][0][-1]),
        "fall_euler_cromer": float(rows["euler_cromer"][0][-1]),
        "fall_verlet": float(rows["verlet"][0][-1]),
        "fall_euler_t4": float(rows["euler"][0][4]),
    }


def oscillator(x: np.ndarray, v: np.ndarray, t: float) -> np.ndarray:
    return -x


def energy_after_many_periods() -> tuple[dict[str, float], dict[str, np.ndarray]]:
    """Part 2: E/E₀ = x² + v² from (1, 0) after 1000 periods at y = ω h = 0.1."""
    y = ENERGY_Y
    n = int(ENERGY_PERIODS * 2.0 * math.pi / y)
    theta = math.acos(1.0 - y * y / 2.0)
    theory = {
        "euler": (1.0 + y * y) ** n,
        "euler_cromer": math.nan,  # bounded: printed as its range
        "euler_richardson": (1.0 + y**4 / 4.0) ** n,
        "rk4": (1.0 - y**6 / 72.0 + y**8 / 576.0) ** n,
        "verlet": 1.0 - y * y / 4.0 * math.sin(n * theta) ** 2,
        "stormer": 1.0 - y * y / 4.0 * math.sin(n * theta) ** 2,
    }
    formula = {
        "euler": "(1 + y²)ⁿ: gains at every step",
        "euler_cromer": "range [1/(1 + y/2), 1/(1 − y/2)]",
        "euler_richardson": "(1 + y⁴/4)ⁿ: gains, slowly",
        "rk4": "(1 − y⁶/72 + y⁸/576)ⁿ ≈ 1 − n y⁶/72",
        "verlet": "1 − (y²/4) sin² nθ, cos θ = 1 − y²/2",
        "stormer": "the same numbers as velocity Verlet",
    }
    print(f"\n2. x″ = −x from (1, 0): energy E/E₀ after {ENERGY_PERIODS} periods at ωh = {y} "
          f"({n} steps)")  # fmt: skip
    figures: dict[str, float] = {"energy_steps": float(n)}
    curves = {}
    for method in METHODS:
        x, v = integrate(oscillator, 1.0, 0.0, y, n, method)
        energy = x * x + v * v
        curves[method] = energy[: 40 * 63]  # the first 40 periods, for the chart
        figures[f"energy_{method}"] = float(energy[-1])
        figures[f"energy_{method}_theory"] = theory[method]
        if method == "euler_cromer":
            figures["energy_euler_cromer_max"] = float(energy.max())
            figures["energy_euler_cromer_min"] = float(energy.min())
            shown = f"{energy[-1]:.4f}  in [{energy.min():.4f}, {energy.max():.4f}]"
            expected = f"[{1 / (1 + y / 2):.4f}, {1 / (1 - y / 2):.4f}]"
        else:
            shown, expected = f"{energy[-1]:.4g}", f"{theory[method]:.4g}"
        print(f"   {method:<17} {shown:<28} theory {expected}")
        print(f"   {'':<17} {formula[method]}")
    print(f"   RK4's 1 − n y⁶/72 = {1 - n * y**6 / 72:.4f}: it loses a little at every step.")
    print("   Verlet keeps v² + (1 − y²/4) x² exactly and Euler-Cromer x² + v² − y x v: their")
    print("   energy oscillates, bounded, and never drifts (both are symplectic).")
    return figures, curves


def stability_limits() -> tuple[dict[str, float], dict[str, np.ndarray]]:
    """Part 3: the measured |λ(y)| and the largest stable y by bisection."""
    print("\n3. One step on x″ = −x is a 2 × 2 matrix M (measured: a step from (1, 0) and from")
    print("   (0, 1)); |λ| is its spectral radius; bisection finds the largest y with |λ| ≤ 1")
    ys = np.linspace(0.01, 3.5, 200)
    curves = {m: np.array([amplification(m, float(y)) for y in ys]) for m in METHODS}
    curves["y"] = ys
    figures = {}
    print(f"   {'method':<17} {'|λ(0.5)|':>10} {'|λ(1.9)|':>10} {'largest stable y':>17}"
          f" {'theory':>7}")  # fmt: skip
    for method in METHODS:
        limit = largest_stable_step(method)
        figures[f"limit_{method}"] = limit
        figures[f"amplification_{method}_0.5"] = amplification(method, 0.5)
        print(f"   {method:<17} {amplification(method, 0.5):>10.6f} "
              f"{amplification(method, 1.9):>10.6f} {limit:>17.4f} "
              f"{STABILITY_LIMIT[method]:>7.4f}")  # fmt: skip
    print("   Explicit Euler: √(1 + y²) > 1 for any y; Euler-Richardson (1 + y⁴/4)^½ > 1 too")
    print("   (bisection stops where the gain passes round-off, y < 5e-4: 0 to three digits);")
    print("   RK4: |R(iy)|² = 1 − y⁶/72 + y⁸/576 ≤ 1 up to y = 2√2; Euler-Cromer and Verlet: a")
    print("   complex pair on the unit circle until the trace 2 − y² reaches −2, at y = 2.")
    return figures, curves


def damped_spring() -> tuple[dict[str, float], dict[str, np.ndarray]]:
    """Part 4: a mass on a damped spring to an anchor, just below and above each limit."""
    zeta, omega, m = SPRING_ZETA, SPRING_OMEGA, SPRING_MASS
    k, c = m * omega * omega, 2.0 * zeta * omega * m
    spring = Springs.of([(0, ANCHOR)], SPRING_REST, k, c, anchor=[0.0, 0.0, 0.0])
    system = ParticleSystem(np.array([m]), (spring,))
    x0 = np.array([[SPRING_REST + SPRING_PULL, 0.0, 0.0]])
    theory = {
        "euler": 2.0 * zeta / omega,
        "euler_cromer": 2.0 * (math.sqrt(zeta * zeta + 1.0) - zeta) / omega,
    }
    print(f"\n4. A damped spring: m = {m} kg, k = {k:.0f} N/m, c = {c:.0f} N s/m (ω₀ = {omega} "
          f"rad/s,\n   ζ = {zeta}) to an anchor, pulled 5 cm")  # fmt: skip
    figures: dict[str, float] = {}
    curves: dict[str, np.ndarray] = {}
    for method, label in (("euler", "2ζ/ω₀"), ("euler_cromer", "2(√(ζ² + 1) − ζ)/ω₀")):
        limit = largest_stable_step(method, omega, zeta)
        figures[f"damped_{method}_limit"] = limit
        figures[f"damped_{method}_theory"] = theory[method]
        print(f"   {method:<13} largest stable h {limit:.6f} s; {label} = {theory[method]:.6f} s")
        for side, factor in (("below", 0.95), ("above", 1.05)):
            h = factor * limit
            steps = int(SPRING_TIME / h)
            x, v = system.integrate(x0, np.zeros((1, 3)), h, steps, method)
            energy0 = system.energy(x[0], v[0])
            ratio = system.energy(x[-1], v[-1]) / energy0
            figures[f"damped_{method}_{side}"] = ratio
            curves[f"{method}_{side}"] = np.stack([h * np.arange(steps + 1), x[:, 0, 0]])
            print(f"     h = {factor:.2f} × limit: E/E₀ after {SPRING_TIME:.0f} s = {ratio:.3g}")
    decay = math.exp(-2.0 * zeta * omega * SPRING_TIME)
    print(f"   The exact motion's energy falls about as e^(−2ζω₀t) = {decay:.3g} in 10 s. Damping")
    print("   lets explicit Euler be stable, but only below 2ζ/ω₀ (and there it barely decays):")
    print("   a stiff, lightly damped spring sets the step.")
    return figures, curves


PENDULUM_DT = 2e-3
PENDULUM_STEPS = 2500  # 5 s: three periods of the 1 m rod


def pendulum_of_joints() -> dict[str, float]:
    """Part 5: one rod on a point joint against its period; three rods, four solvers."""
    from rtgp_lab.physics import PhysicsSettings, PhysicsWorld, UniformGravity, box, point
    from rtgp_lab.physics.worlds import pendulum_parts

    length, m, g, amp = 1.0, 1.0, 9.81, 0.05
    rod = box("rod", m, (0.02, length / 2, 0.02),
              (length / 2 * math.sin(amp), 1.0 - length / 2 * math.cos(amp), 0.0),
              orientation=(math.cos(amp / 2), 0.0, 0.0, math.sin(amp / 2)))  # fmt: skip
    pivot = point(0, -1, (0.0, length / 2, 0.0), (0.0, 1.0, 0.0), name="pivot")
    world = PhysicsWorld([rod], [UniformGravity()], [pivot], PhysicsSettings(iterations=4))
    xs = []
    for _ in range(PENDULUM_STEPS):
        world.step(PENDULUM_DT)
        xs.append(world.x[0, 0])
    x = np.array(xs)
    up = np.flatnonzero((x[:-1] < 0) & (x[1:] >= 0))
    crossings = (up + x[up] / (x[up] - x[up + 1])) * PENDULUM_DT
    measured = float(np.mean(np.diff(crossings)))
    i_pivot = rod.inertia[2] + m * (length / 2) ** 2
    theory = 2 * math.pi * math.sqrt(i_pivot / (m * g * length / 2)) * (1 + amp**2 / 16)
    worst = float(world.trace.table("steps")["worst_position_error"].max())
    print("\n5. A pendulum of joints. One rod (1 m, 1 kg) on a point joint, 5 cm off vertical:")
    print(f"   period {measured:.4f} s; 2π √(I_p/(m g d)) (1 + θ₀²/16) = {theory:.4f} s; the "
          f"joint error never exceeds {worst:.1e} m")  # fmt: skip
    figures = {"pendulum_period": measured, "pendulum_theory": theory, "pendulum_error": worst}
    print("   Three rods released horizontal, 2 s at 120 Hz:")
    print(f"   {'solver':<28} {'worst |C| (m)':>14} {'E after / E before':>19}")
    for key, label, settings in (
        ("it2", "2 iterations", PhysicsSettings(iterations=2)),
        ("it20", "20 iterations", PhysicsSettings(iterations=20)),
        ("it20_split", "20 iterations, split", PhysicsSettings(iterations=20, correction="split")),
        ("sub4", "4 substeps × 5 iterations", PhysicsSettings(iterations=5, substeps=4)),
    ):
        chain = PhysicsWorld(*pendulum_parts(), settings)
        e0 = chain.energies()["energy"]
        for _ in range(240):
            chain.step(1 / 120)
        s = chain.trace.table("steps")
        ratio = float(s["energy"][-1]) / e0
        figures[f"chain3_{key}_error"] = float(s["worst_position_error"].max())
        figures[f"chain3_{key}_energy"] = ratio
        print(f"   {label:<28} {s['worst_position_error'].max():>14.2e} {ratio:>19.4f}")
    gain = figures["chain3_it20_error"] / figures["chain3_sub4_error"]
    print("   More iterations barely help: a fast swing drifts off joints linearized at the start")
    print(f"   of each step (it shrinks with the step); four substeps cut it {gain:.1f}×.")
    print("   The Baumgarte bias is a real impulse (it changes the energy); split impulses move")
    print("   only the positions.")
    return figures


def ragdoll() -> dict[str, float]:
    """Part 6: the built-in ragdoll, 180 frames."""
    from rtgp_lab.physics.worlds import WORLDS, make_world, simulate

    spec = WORLDS["ragdoll"]
    world = simulate(make_world("ragdoll"), spec.steps, spec.dt)
    errors = world.trace.table("joints")
    names = [j.name for j in world.joints]
    cones = [k for k, j in enumerate(world.joints) if j.kind == "cone"]
    past = max(float(errors["position_error"][errors["joint"] == k].max()) for k in cones)
    worst = float(world.trace.table("steps")["worst_position_error"].max())
    s = world.trace.table("steps")
    print(f"\n6. The ragdoll: {world.n} boxes, {len(names)} joints ({len(cones)} cone limits), "
          f"{spec.steps} frames of {spec.dt * 1e3:.2f} ms,\n   {world.settings.iterations} "
          f"iterations: worst joint error {worst:.3g} (m or rad), a limb at most "
          f"{math.degrees(past):.2f}° past its cone;\n   energy {s['energy'][0]:.1f} → "
          f"{s['energy'][-1]:.1f} J (drag and the solver take it). rtgp physics ragdoll shows "
          "it frame by frame.")  # fmt: skip
    return {"ragdoll_worst_error": worst, "ragdoll_cone_excess": past,
            "ragdoll_energy_ratio": float(s["energy"][-1] / s["energy"][0])}  # fmt: skip


def write_figures(out: pathlib.Path, amp: dict[str, np.ndarray], energy: dict[str, np.ndarray],
                  spring: dict[str, np.ndarray]) -> list[pathlib.Path]:  # fmt: skip
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out.mkdir(parents=True, exist_ok=True)
    paths = []
    fig, ax = plt.subplots(figsize=(7, 4))
    for method in METHODS:
        ax.plot(amp["y"], amp[method], label=method)
    ax.axhline(1.0, color="grey", linewidth=0.8)
    ax.set_ylim(0.6, 2.5)
    ax.set(xlabel="y = ω h", ylabel="|λ| (one-step amplification)",
           title="Stable where |λ| ≤ 1: Euler-Cromer, Verlet to 2, RK4 to 2√2")  # fmt: skip
    ax.legend(fontsize=8)
    fig.tight_layout()
    paths.append(out / "amplification.png")
    fig.savefig(paths[-1], dpi=100)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(7, 4))
    for method in METHODS:
        e = energy[method]
        ax.plot(ENERGY_Y * np.arange(len(e)) / (2 * math.pi), e, label=method, linewidth=0.8)
    ax.set_ylim(0.9, 1.15)
    ax.set(xlabel="periods", ylabel="E / E₀", title=f"x″ = −x at ωh = {ENERGY_Y}")
    ax.legend(fontsize=8)
    fig.tight_layout()
    paths.append(out / "energy.png")
    fig.savefig(paths[-1], dpi=100)
    plt.close(fig)

    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for ax, method in zip(axes, ("euler", "euler_cromer"), strict=True):
        for side in ("below", "above"):
            t, x = spring[f"{method}_{side}"]
            factor = "0.95" if side == "below" else "1.05"
            ax.plot(t, x - SPRING_REST, label=f"h = {factor} × limit")
        ax.set_ylim(-0.6, 0.6)
        ax.set(xlabel="time (s)", ylabel="stretch (m)", title=f"damped spring, {method}")
        ax.legend(fontsize=8)
    fig.tight_layout()
    paths.append(out / "damped_spring.png")
    fig.savefig(paths[-1], dpi=100)
    plt.close(fig)
    print(f"charts: {', '.join(str(p) for p in paths)}")
    return paths


def run(out: pathlib.Path | None) -> dict[str, float]:
    """Run the six parts; write the charts to ``out`` unless it is None.

    Returns:
        The printed key figures by name.
    """
    figures = falling_body()
    energy, energy_curves = energy_after_many_periods()
    limits, amp_curves = stability_limits()
    spring, spring_curves = damped_spring()
    figures |= energy | limits | spring | pendulum_of_joints() | ragdoll()
    if out is not None:
        write_figures(out, amp_curves, energy_curves, spring_curves)
    return figures


def main(argv: list[str] | None = None) -> int:
    return lesson_main("10", __doc__, run, argv)


if __name__ == "__main__":
    raise SystemExit(main())
