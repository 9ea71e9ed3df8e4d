"""Where an integrator fails: the one-step amplification on the (damped) oscillator and the
largest stable step, found by bisection (notes: "Accuracy").

The test equation is the damped spring x″ = −ω₀² x − 2ζ ω₀ x′ (ζ = 0: the undamped
oscillator x″ = −ω² x). Every method is linear on it, so one step is a 2 × 2 matrix M(h)
acting on (x, v), and it is *measured*: one ``integrate`` step from (1, 0) and from (0, 1)
gives M's columns. The amplification is M's spectral radius |λ|; a method is stable at h
when |λ| ≤ 1 (``TOLERANCES.stable_margin`` above 1 for round-off), and on the undamped
oscillator the energy ratio per step is |λ|².

The closed forms on x″ = −x, y = ω h (the stability polynomial R(iy) of each method):

    euler              |λ| = √(1 + y²)                 > 1 for every y > 0: never stable
    euler_cromer       |λ| = 1 for y ≤ 2               (det M = 1, complex pair)
    euler_richardson   |λ| = (1 + y⁴/4)^½              > 1 for every y > 0
    rk4                |λ|² = 1 − y⁶/72 + y⁸/576       ≤ 1 for y ≤ 2√2 ≈ 2.828
    verlet, stormer    |λ| = 1 for y ≤ 2

With damping ζ ∈ (0, 1] explicit Euler is stable up to ω₀ h = 2ζ and Euler-Cromer up to
ω₀ h = 2(√(ζ² + 1) − ζ) (where M's eigenvalue reaches −1).
"""

from __future__ import annotations

import math

import numpy as np

from rtgp_lab.physics.integrators import METHODS, Method, integrate
from rtgp_lab.physics.tolerances import TOLERANCES

#: The closed-form largest stable ω h on the undamped oscillator (module docstring).
STABILITY_LIMIT: dict[Method, float] = {
    "euler": 0.0,
    "euler_cromer": 2.0,
    "euler_richardson": 0.0,
    "rk4": 2.0 * math.sqrt(2.0),
    "verlet": 2.0,
    "stormer": 2.0,
}


def one_step_matrix(method: Method, h: float, omega: float = 1.0, zeta: float = 0.0) -> np.ndarray:
    """(2, 2) M with (x₁, v₁) = M (x₀, v₀) for one step of ``method`` on the damped spring.

    Args:
        method: one of ``METHODS``.
        h: the step (s).
        omega: ω₀ (rad/s), > 0.
        zeta: the damping ratio ζ ≥ 0.
    """

    def accel(x: np.ndarray, v: np.ndarray, t: float) -> np.ndarray:
        return -omega * omega * x - 2.0 * zeta * omega * v

    # Both unit initial states at once: column j of M is the step from e_j.
    x, v = integrate(accel, np.array([1.0, 0.0]), np.array([0.0, 1.0]), h, 1, method)
    return np.array([x[1], v[1]])


def spectral_radius(m: np.ndarray) -> float:
    """max |λ| of a real (2, 2) matrix, from its trace and determinant.

    A complex pair has |λ|² = det M exactly, which stays accurate where the eigenvalues
    nearly coincide (Euler-Cromer and Verlet near y = 2, where M is almost defective and a
    general eigenvalue solver loses half the digits).
    """
    tr = float(m[0, 0] + m[1, 1])
    det = float(m[0, 0] * m[1, 1] - m[0, 1] * m[1, 0])
    disc = tr * tr - 4.0 * det
    if disc < 0.0:
        return math.sqrt(det)
    return (abs(tr) + math.sqrt(disc)) / 2.0


def amplification(method: Method, h: float, omega: float = 1.0, zeta: float = 0.0) -> float:
    """The measured one-step amplification |λ| (spectral radius of ``one_step_matrix``)."""
    return spectral_radius(one_step_matrix(method, h, omega, zeta))


def is_stable(method: Method, h: float, omega: float = 1.0, zeta: float = 0.0) -> bool:
    """|λ| ≤ 1 + ``TOLERANCES.stable_margin``: the step does not make solutions grow."""
    return amplification(method, h, omega, zeta) <= 1.0 + TOLERANCES.stable_margin


def largest_stable_step(method: Method, omega: float = 1.0, zeta: float = 0.0,
                        iterations: int = 60) -> float:  # fmt: skip
    """The largest stable h on the damped spring, by bisection over (0, 4/ω₀].

    Every method here is stable on an interval [0, h*) (possibly empty: then the answer is
    the smallest step bisection reaches, ~4/ω₀ · 2⁻ⁱᵗᵉʳᵃᵗⁱᵒⁿˢ, that is 0); 4/ω₀ is unstable
    for all of them (the widest limit, RK4's, is 2√2/ω₀).

    Raises:
        ValueError: unknown method, ω₀ ≤ 0 or ζ < 0, or 4/ω₀ stable (no bracket).
    """
    if method not in METHODS:
        raise ValueError(f"method: expected one of {', '.join(METHODS)}, got {method!r}")
    if not (math.isfinite(omega) and omega > 0.0):
        raise ValueError(f"omega: must be finite and > 0, got {omega}")
    if not (math.isfinite(zeta) and zeta >= 0.0):
        raise ValueError(f"zeta: must be finite and >= 0, got {zeta}")
    lo, hi = 0.0, 4.0 / omega
    if is_stable(method, hi, omega, zeta):
        raise ValueError(f"largest_stable_step: {method} is stable at h = {hi}: no bracket")
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        if is_stable(method, mid, omega, zeta):
            lo = mid
        else:
            hi = mid
    return lo
