"""Force terms: closed-form motions, conservation laws and bad input.

Oracles: free fall x = x₀ + v₀ t + ½ g t²; terminal fall under linear drag
v = v_t (1 − e^(−k t / m)) and under quadratic drag v = v_t tanh(g t / v_t); a mass on an
anchored spring x = L + A cos(√(k/m) t).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, note
from strategies import spring_networks

from rtgp_lab.physics import METHODS, integrate
from rtgp_lab.physics.forces import (
    ANCHOR,
    Gravity,
    LinearDrag,
    ParticleSystem,
    QuadraticDrag,
    Springs,
)

G = 9.81


def apart(x: np.ndarray, ends: list[tuple[int, int]]) -> float:
    """The shortest spring (anchors at the origin): springs of near-zero length have no
    direction, the properties exclude them."""
    return min(float(np.linalg.norm(x[a] - (x[b] if b != ANCHOR else 0.0))) for a, b in ends)


# --- Closed-form motions ---------------------------------------------------------------------


@pytest.mark.parametrize("method", ["euler_richardson", "rk4", "verlet", "stormer"])
def test_free_fall_is_exact_for_second_order_methods(method: str) -> None:
    """Constant acceleration: every method of order ≥ 2 lands on x₀ + v₀ t + ½ g t²."""
    system = ParticleSystem(np.array([2.0]), (Gravity(),))
    x, v = system.integrate([[0.0, 10.0, 0.0]], [[1.0, 5.0, 0.0]], 0.1, 30, method)
    t = 3.0
    np.testing.assert_allclose(x[-1, 0], [t, 10.0 + 5.0 * t - 0.5 * G * t * t, 0.0], atol=1e-12)
    np.testing.assert_allclose(v[-1, 0], [1.0, 5.0 - G * t, 0.0], atol=1e-12)


def test_free_fall_euler_lags_by_half_a_step() -> None:
    """From rest with a = 10, h = 1: explicit Euler gives x_n = ½ a h² n(n − 1) (450 at
    t = 10, against the exact 500), Euler-Cromer ½ a h² n(n + 1) (550): first order."""
    drop = ParticleSystem(np.array([1.0]), (Gravity((0.0, 10.0, 0.0)),))
    n = np.arange(11)
    x, _ = drop.integrate(np.zeros((1, 3)), np.zeros((1, 3)), 1.0, 10, "euler")
    np.testing.assert_allclose(x[:, 0, 1], 5.0 * n * (n - 1))
    x, _ = drop.integrate(np.zeros((1, 3)), np.zeros((1, 3)), 1.0, 10, "euler_cromer")
    np.testing.assert_allclose(x[:, 0, 1], 5.0 * n * (n + 1))
    assert (x[-1, 0, 1], 5.0 * 10 * 9) == (550.0, 450.0)


def test_linear_drag_terminal_fall() -> None:
    """v(t) = v_t (1 − e^(−k t/m)), v_t = m g / k (RK4, h = 0.01, 1e-9)."""
    m, k = 2.0, 0.8
    system = ParticleSystem(np.array([m]), (Gravity(), LinearDrag(k)))
    _, v = system.integrate(np.zeros((1, 3)), np.zeros((1, 3)), 0.01, 500, "rk4")
    t = 0.01 * np.arange(501)
    np.testing.assert_allclose(v[:, 0, 1], -m * G / k * (1 - np.exp(-k * t / m)), atol=1e-9)


def test_quadratic_drag_terminal_fall() -> None:
    """v(t) = v_t tanh(g t / v_t), v_t = √(m g / k) (RK4, h = 0.01, 1e-9)."""
    m, k = 1.5, 0.3
    system = ParticleSystem(np.array([m]), (Gravity(), QuadraticDrag(k)))
    _, v = system.integrate(np.zeros((1, 3)), np.zeros((1, 3)), 0.01, 500, "rk4")
    t = 0.01 * np.arange(501)
    terminal = math.sqrt(m * G / k)
    np.testing.assert_allclose(v[:, 0, 1], -terminal * np.tanh(G * t / terminal), atol=1e-9)


def test_anchored_spring_oscillates_at_sqrt_k_over_m() -> None:
    """A mass on a spring of rest length L to an anchor: x = L + A cos(√(k/m) t) along the
    spring; its energy ½ k A² is kept by RK4 to 1e-8."""
    m, k, rest, amp = 0.5, 8.0, 1.0, 0.2
    springs = Springs.of([(0, ANCHOR)], rest, k, anchor=[0.0, 0.0, 0.0])
    system = ParticleSystem(np.array([m]), (springs,))
    x, v = system.integrate([[rest + amp, 0.0, 0.0]], np.zeros((1, 3)), 0.001, 2000, "rk4")
    t = 0.001 * np.arange(2001)
    np.testing.assert_allclose(x[:, 0, 0], rest + amp * np.cos(math.sqrt(k / m) * t), atol=1e-9)
    energies = [system.energy(a, b) for a, b in zip(x, v, strict=True)]
    np.testing.assert_allclose(energies, 0.5 * k * amp**2, rtol=1e-8)


def test_spring_force_is_hooke_along_the_spring() -> None:
    """F_a = −(k (|d| − L) + c (v_a − v_b)·n) n = −F_b, and U = ½ k (|d| − L)²."""
    springs = Springs.of([(0, 1)], 1.0, 10.0, 2.0)
    system = ParticleSystem(np.array([1.0, 3.0]), (springs,))
    x = np.array([[0.0, 0.0, 0.0], [3.0, 4.0, 0.0]])  # |d| = 5
    v = np.array([[0.0, 0.0, 0.0], [0.6, 0.8, 0.0]])  # opening at 1 m/s
    f = system.forces(x, v)["springs"]
    n = np.array([-0.6, -0.8, 0.0])  # d = x_a − x_b, normalized
    np.testing.assert_allclose(f[0], -(10.0 * 4.0 + 2.0 * 1.0) * n)  # (v_a − v_b)·n = +1
    np.testing.assert_allclose(f[1], -f[0])
    assert system.potential_energies(x)["springs"] == pytest.approx(0.5 * 10.0 * 16.0)
    assert springs.tension(x, v)[0] == pytest.approx(42.0)


# --- Conservation laws (hypothesis) ----------------------------------------------------------


@pytest.mark.parametrize("method", METHODS)
@given(network=spring_networks(anchors=False))
def test_internal_springs_conserve_momentum(method: str, network: tuple) -> None:
    """Σ m v is constant and the centre of mass moves uniformly, x_c(t) = x_c(0) + t P / M,
    under internal springs with damping: every force pair sums to zero at every
    evaluation, so every method keeps P (to round-off)."""
    mass, ends, rest, k, c, x0, v0 = network
    assume(apart(x0, ends) > 0.1)
    system = ParticleSystem(mass, (Springs.of(ends, rest, k, c),))
    x, v = system.integrate(x0, v0, 1e-3, 20, method)
    p0 = system.momentum(v0)
    scale = float(np.sum(mass * np.linalg.norm(v0, axis=1))) + 1.0
    for row in v:
        np.testing.assert_allclose(system.momentum(row), p0, atol=1e-12 * scale)
    centre = mass @ x[-1] / mass.sum()
    np.testing.assert_allclose(centre, mass @ x0 / mass.sum() + 0.02 * p0 / mass.sum(),
                               atol=1e-12 * (scale + 2.0))  # fmt: skip


@given(network=spring_networks())
def test_dissipative_terms_have_no_positive_power(network: tuple) -> None:
    """P = Σ F·v ≤ 0 for the drags (−k|v|², −k|v|³) and for spring damping alone
    (−c Σ ((v_a − v_b)·n)²): they only take energy out."""
    mass, ends, rest, _, c, x, v = network
    assume(apart(x, ends) > 0.1)
    damping_only = Springs.of(ends, rest, 0.0, c, name="damping")
    system = ParticleSystem(mass, (LinearDrag(0.3), QuadraticDrag(0.2), damping_only))
    power = system.power(x, v)
    note(str(power))
    assert power["linear drag"] == pytest.approx(-0.3 * float(np.sum(v * v)))
    assert power["quadratic drag"] <= 0.0
    assert power["damping"] <= 1e-12


@given(network=spring_networks())
def test_energy_never_rises_with_damping(network: tuple) -> None:
    """E_{n+1} ≤ E_n at every step of a damped, dragged spring network under gravity (RK4 at
    ω h < 0.03, whose own energy error per step is below 1e-9 of the energy's scale:
    tests/strategies.py), and E falls overall by the work of the dissipative terms."""
    mass, ends, rest, k, c, x0, v0 = network
    assume(apart(x0, ends) > 0.1)
    system = ParticleSystem(mass, (Gravity(), Springs.of(ends, rest, k, c), LinearDrag(0.1)))
    x, v = system.integrate(x0, v0, 1e-3, 100, "rk4")
    energy = np.array([system.energy(a, b) for a, b in zip(x, v, strict=True)])
    scale = system.kinetic_energy(v0) + sum(abs(u) for u in system.potential_energies(x0).values())
    rise = float(np.max(np.diff(energy)))
    note(f"largest rise {rise} of scale {scale}")
    assert rise <= 1e-9 * scale
    assert energy[-1] < energy[0]


# --- Bad input -------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("build", "message"),
    [
        (lambda: ParticleSystem(np.array([1.0, -2.0])), r"^mass: particle 1 has mass -2"),
        (lambda: ParticleSystem(np.array([1.0, math.nan])), r"^mass: particle 1"),
        (lambda: Springs.of([(0, 1)], 0.0, 1.0), r"rest length 0.0: must be > 0"),
        (lambda: Springs.of([(0, 0)], 1.0, 1.0), r"joins a particle to itself"),
        (lambda: Springs.of([(0, 1)], 1.0, -5.0), r"stiffness and damping must be >= 0"),
        (lambda: Springs.of([(0, 1)], 1.0, math.nan), r"stiffness must be finite"),
        (lambda: ParticleSystem(np.ones(2), (Springs.of([(0, 2)], 1.0, 1.0),)),
         r"spring 0 joins particles 0 and 2, but there are 2"),
        (lambda: ParticleSystem(np.ones(1), (LinearDrag(-1.0),)), r"^linear drag: k"),
        (lambda: ParticleSystem(np.ones(1), (Gravity((0.0, math.inf, 0.0)),)), r"^gravity"),
        (lambda: ParticleSystem(np.ones(2)).integrate(np.zeros((3, 3)), np.zeros((3, 3)), 0.1,
                                                      1, "rk4"), r"^x: expected shape \(2, 3\)"),
        (lambda: ParticleSystem(np.ones(1)).integrate([[0, 0, math.nan]], np.zeros((1, 3)), 0.1,
                                                      1, "rk4"), r"^x: must be finite"),
    ],
)  # fmt: skip
def test_bad_input_is_one_clear_line(build, message: str) -> None:
    with pytest.raises(ValueError, match=message) as info:
        build()
    assert "\n" not in str(info.value)


def test_accel_is_what_integrate_takes() -> None:
    """``ParticleSystem.accel`` plugs into ``integrate`` directly (same as the method)."""
    system = ParticleSystem(np.array([1.0, 2.0]), (Gravity(), Springs.of([(0, 1)], 1.0, 4.0)))
    x0 = np.array([[0.0, 0.0, 0.0], [1.5, 0.0, 0.0]])
    a = integrate(system.accel, x0, np.zeros((2, 3)), 0.01, 10, "verlet")
    b = system.integrate(x0, np.zeros((2, 3)), 0.01, 10, "verlet")
    np.testing.assert_array_equal(a.x, b.x)
