"""The integrators against the theory of the oscillator (closed forms) and scipy.

x″ = −x, y = ω h. Every closed form below is written out here from the method's stability
polynomial, independently of ``rtgp_lab.physics.stability``; the measured side runs
``integrate``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import example, given, note
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from rtgp_lab.physics import (
    METHODS,
    Diverged,
    amplification,
    evaluations,
    integrate,
    largest_stable_step,
)
from rtgp_lab.study.fit import slope


def oscillator(x: np.ndarray, v: np.ndarray, t: float) -> np.ndarray:
    return -x


def real_pair_radius(tr: float) -> float:
    """Spectral radius of a 2 × 2 matrix with det 1 and trace ``tr``, |tr| > 2."""
    return (abs(tr) + math.sqrt(tr * tr - 4.0)) / 2.0


def amplification_theory(method: str, y: float) -> float:
    """|λ| of one step on x″ = −x, from each method's one-step matrix."""
    if method == "euler":
        return math.sqrt(1.0 + y * y)
    if method == "euler_richardson":
        return math.sqrt(1.0 + y**4 / 4.0)
    if method == "rk4":
        # R(z) = 1 + z + z²/2 + z³/6 + z⁴/24 at z = iy.
        return abs(1 + 1j * y + (1j * y) ** 2 / 2 + (1j * y) ** 3 / 6 + (1j * y) ** 4 / 24)
    # Euler-Cromer and both Verlets: det M = 1, trace 2 − y².
    return 1.0 if y <= 2.0 else real_pair_radius(2.0 - y * y)


# --- Amplification, stability limits, orders -------------------------------------------------


@pytest.mark.parametrize("method", METHODS)
@given(y=st.floats(1e-3, 3.5))
@example(y=0.1)
@example(y=1.999)
@example(y=2.001)
@example(y=2.828)
def test_amplification_equals_its_closed_form(method: str, y: float) -> None:
    """measured |λ(y)| = closed form (explicit Euler √(1 + y²), Euler-Richardson
    (1 + y⁴/4)^½, RK4 |R(iy)|, Euler-Cromer and Verlet 1 for y ≤ 2)."""
    measured = amplification(method, y)
    expected = amplification_theory(method, y)
    note(f"measured {measured!r}, theory {expected!r}")
    # Just above y = 2 the radius is 1 + 2√(y − 2) + ...: sensitive, so 1e-7 there.
    tolerance = 1e-7 if abs(y - 2.0) < 1e-2 else 1e-12
    assert measured == pytest.approx(expected, rel=tolerance, abs=tolerance)


def test_rk4_amplification_series() -> None:
    """RK4's |λ|² = 1 − y⁶/72 + y⁸/576 (its energy loss per step, the root of 0.9991)."""
    for y in (0.1, 0.5, 1.0, 2.0, 2.5):
        assert amplification("rk4", y) ** 2 == pytest.approx(1 - y**6 / 72 + y**8 / 576, 1e-12)


@pytest.mark.parametrize(
    ("method", "limit"),
    [
        ("euler", 0.0),
        ("euler_cromer", 2.0),
        ("euler_richardson", 0.0),
        ("rk4", 2.0 * math.sqrt(2.0)),
        ("verlet", 2.0),
        ("stormer", 2.0),
    ],
)
def test_largest_stable_step_by_bisection(method: str, limit: float) -> None:
    """The largest stable y: 0, 2, 0, 2√2 ≈ 2.83 and 2 (and 2 for Störmer) to three digits."""
    found = largest_stable_step(method)
    assert round(found, 3) == round(limit, 3), found
    if limit > 0:
        assert found == pytest.approx(limit, rel=1e-9)
    else:
        assert found < 5e-4  # the energy gain per step, y²/2 or y⁴/8, shows from there on


def global_error(method: str, steps: int, t_end: float = 1.0) -> float:
    """|(x, v)(T) − (cos T, −sin T)| with h = T / steps, from (1, 0)."""
    x, v = integrate(oscillator, 1.0, 0.0, t_end / steps, steps, method)
    return math.hypot(float(x[-1]) - math.cos(t_end), float(v[-1]) + math.sin(t_end))


@pytest.mark.parametrize(
    ("method", "order"),
    [
        ("euler", 1),
        ("euler_cromer", 1),
        ("euler_richardson", 2),
        ("rk4", 4),
        ("verlet", 2),
        ("stormer", 2),
    ],
)
def test_fitted_global_order(method: str, order: int) -> None:
    """The error at T = 1 falls as h^p: fitted p = 1, 1, 2, 4, 2 (and 2 for Störmer)."""
    steps = [40, 80, 160, 320]
    errors = [global_error(method, n) for n in steps]
    assert -slope(steps, errors) == pytest.approx(order, abs=0.05), errors


# --- Energy after 1000 periods at ω h = 0.1 --------------------------------------------------

Y = 0.1
PERIODS = 1000
STEPS = int(PERIODS * 2.0 * math.pi / Y)  # 62831: 1000 periods, whole steps


@pytest.fixture(scope="module")
def energy_ratio() -> dict[str, float]:
    """E(n h) / E(0) = x² + v² from (1, 0) for every method, and Euler-Cromer's range."""
    out = {}
    for method in METHODS:
        x, v = integrate(oscillator, 1.0, 0.0, Y, STEPS, method)
        energy = x**2 + v**2
        out[method] = float(energy[-1])
        out[method + "_max"], out[method + "_min"] = float(energy.max()), float(energy.min())
    return out


def test_energy_rk4_after_1000_periods(energy_ratio: dict[str, float]) -> None:
    """RK4 loses y⁶/72 per step: 1 − n y⁶/72 = 0.9991 (exactly |R(iy)|^{2n})."""
    assert round(energy_ratio["rk4"], 4) == 0.9991
    assert round(1 - STEPS * Y**6 / 72, 4) == 0.9991
    assert energy_ratio["rk4"] == pytest.approx((1 - Y**6 / 72 + Y**8 / 576) ** STEPS, rel=1e-9)


@pytest.mark.parametrize("method", ["verlet", "stormer"])
def test_energy_verlet_after_1000_periods(energy_ratio: dict[str, float], method: str) -> None:
    """Verlet keeps v² + (1 − y²/4) x² exactly; E oscillates as 1 − (y²/4) sin² nθ,
    cos θ = 1 − y²/2; after 62831 steps that is 0.9992, and E never leaves [1 − y²/4, 1]."""
    theta = math.acos(1 - Y * Y / 2)
    expected = 1 - Y * Y / 4 * math.sin(STEPS * theta) ** 2
    assert energy_ratio[method] == pytest.approx(expected, abs=1e-9)
    assert round(energy_ratio[method], 4) == 0.9992
    assert energy_ratio[method + "_min"] >= 1 - Y * Y / 4 - 1e-9
    assert energy_ratio[method + "_max"] <= 1 + 1e-9


def test_energy_euler_cromer_bounded(energy_ratio: dict[str, float]) -> None:
    """Euler-Cromer keeps x² + v² − y x v exactly, so E stays within [1/(1 + y/2),
    1/(1 − y/2)] = [0.952, 1.053]: bounded, and within ±5 % after the 1000 periods."""
    assert abs(energy_ratio["euler_cromer"] - 1) < 0.05
    assert energy_ratio["euler_cromer_max"] == pytest.approx(1 / (1 - Y / 2), rel=1e-6)
    assert energy_ratio["euler_cromer_min"] == pytest.approx(1 / (1 + Y / 2), rel=1e-6)


def test_energy_euler_diverges(energy_ratio: dict[str, float]) -> None:
    """Explicit Euler multiplies E by 1 + y² every step: (1.01)^62831 ≈ 3e271. Euler-
    Richardson by 1 + y⁴/4: 4.8 (slower, but growing without bound too)."""
    assert math.log(energy_ratio["euler"]) == pytest.approx(STEPS * math.log1p(Y * Y), 1e-9)
    assert energy_ratio["euler"] > 1e270
    expected = STEPS * math.log1p(Y**4 / 4)
    assert math.log(energy_ratio["euler_richardson"]) == pytest.approx(expected, rel=1e-6)


# --- The damped spring ----------------------------------------------------------------------


@given(zeta=st.floats(0.01, 1.0), omega=st.floats(0.1, 100.0))
@example(zeta=0.1, omega=1.0)
@example(zeta=1.0, omega=10.0)
def test_damped_spring_stability_limits(zeta: float, omega: float) -> None:
    """x″ = −ω₀² x − 2ζ ω₀ x′: explicit Euler is stable up to h = 2ζ/ω₀ (|λ|² = 1 − 2ζy +
    y² for the complex pair), Euler-Cromer up to 2(√(ζ² + 1) − ζ)/ω₀ (its eigenvalue
    reaches −1)."""
    euler = largest_stable_step("euler", omega, zeta)
    cromer = largest_stable_step("euler_cromer", omega, zeta)
    assert euler == pytest.approx(2 * zeta / omega, rel=1e-9)
    assert cromer == pytest.approx(2 * (math.sqrt(zeta * zeta + 1) - zeta) / omega, rel=1e-9)


# --- A nonlinear, velocity-dependent problem against scipy -----------------------------------


def pendulum_with_drag(x: np.ndarray, v: np.ndarray, t: float) -> np.ndarray:
    """θ″ = −sin θ − 0.3 θ′ |θ′| + 0.2 cos t (large swings, quadratic drag, a drive)."""
    return -np.sin(x) - 0.3 * v * np.abs(v) + 0.2 * np.cos(t)


@pytest.fixture(scope="module")
def pendulum_reference() -> np.ndarray:
    """(θ, θ′) at T = 2 from (2.5, 0) by scipy's DOP853, rtol = atol = 1e-12."""
    sol = solve_ivp(
        lambda t, y: [y[1], float(pendulum_with_drag(y[0], y[1], t))],
        (0.0, 2.0), [2.5, 0.0], method="DOP853", rtol=1e-12, atol=1e-12,
    )  # fmt: skip
    return sol.y[:, -1]


@pytest.mark.parametrize("method", METHODS)
def test_order_on_a_velocity_dependent_force(method: str, pendulum_reference: np.ndarray) -> None:
    """With drag the orders hold: Verlet's predicted velocity and Störmer's backward
    estimate are O(h²), so both stay second order (errors against scipy, T = 2)."""
    steps = [40, 80, 160, 320]
    errors = []
    for n in steps:
        x, v = integrate(pendulum_with_drag, 2.5, 0.0, 2.0 / n, n, method)
        errors.append(math.hypot(x[-1] - pendulum_reference[0], v[-1] - pendulum_reference[1]))
    order = {"euler": 1, "euler_cromer": 1, "euler_richardson": 2, "rk4": 4}.get(method, 2)
    assert -slope(steps, errors) == pytest.approx(order, abs=0.1), errors


# --- Shapes, counts, bad input ---------------------------------------------------------------


@pytest.mark.parametrize("method", METHODS)
def test_shapes_row_zero_and_counted_evaluations(method: str) -> None:
    """x, v: (N + 1, *S), row 0 the initial state; the calls of accel, counted here by a
    wrapper, equal the trajectory's count and the method's formula (1, 1, 2, 4 per step;
    Verlet and Störmer N + 1)."""
    calls = []

    def springs(x: np.ndarray, v: np.ndarray, t: float) -> np.ndarray:
        calls.append(t)
        return -4.0 * x - 0.1 * v

    x0 = np.arange(12.0).reshape(4, 3)
    v0 = np.ones((4, 3))
    traj = integrate(springs, x0, v0, 0.01, 7, method)
    x, v = traj
    assert x.shape == v.shape == (8, 4, 3)
    np.testing.assert_array_equal(x[0], x0)
    np.testing.assert_array_equal(v[0], v0)
    np.testing.assert_allclose(traj.t, 0.01 * np.arange(8))
    per_step = {"euler": 1, "euler_cromer": 1, "euler_richardson": 2, "rk4": 4}
    expected = 7 * per_step[method] if method in per_step else 7 + 1
    assert len(calls) == traj.evaluations == evaluations(method, 7) == expected
    assert integrate(springs, x0, v0, 0.01, 0, method).x.shape == (1, 4, 3)


@pytest.mark.parametrize(
    ("kwargs", "argument"),
    [
        ({"method": "leapfrog"}, "method"),
        ({"h": 0.0}, "h"),
        ({"h": -0.1}, "h"),
        ({"h": math.nan}, "h"),
        ({"h": math.inf}, "h"),
        ({"steps": -1}, "steps"),
        ({"steps": 2.5}, "steps"),
        ({"x0": np.zeros(3), "v0": np.zeros(2)}, "v0"),
        ({"x0": np.array([0.0, math.nan])}, "x0"),
        ({"x0": "up"}, "x0"),
        ({"accel": lambda x, v, t: np.zeros(5)}, "accel"),
        ({"accel": lambda x, v, t: x * math.nan}, "accel"),
        ({"accel": lambda x, v, t: None}, "accel"),
        ({"accel": 3.0}, "accel"),
    ],
)
def test_bad_input_names_the_argument(kwargs: dict, argument: str) -> None:
    args = {"accel": oscillator, "x0": np.zeros(2), "v0": np.ones(2), "h": 0.1, "steps": 3,
            "method": "rk4"} | kwargs  # fmt: skip
    with pytest.raises(ValueError, match=rf"^{argument}: ") as info:
        integrate(**args)
    assert "\n" not in str(info.value)


def test_divergence_is_reported_not_crashed() -> None:
    """Explicit Euler at y = 10 multiplies E by 101 each step: float64 overflows near
    step 154 (101^154 ≈ 1e308); that is ``Diverged``, a one-line ValueError."""
    with pytest.raises(Diverged, match="'euler' diverged"):
        integrate(oscillator, 1.0, 0.0, 10.0, 400, "euler")
