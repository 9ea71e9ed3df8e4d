"""Integrators of Newton's second law x″ = a(x, x′, t) (notes: "Physics simulation",
"Accuracy"): one readable function per method, and the entry point ``integrate``.

Shapes: the state is x and v, float64 arrays of any one shape S (a single oscillator: (),
n particles: (n, 3)); ``accel(x, v, t)`` returns an array of shape S; a run of N steps is
x, v of shape (N + 1, *S) with row 0 the initial state, t_n = t₀ + n h.

The methods, one step from (x₀, v₀, t₀) with a₀ = a(x₀, v₀, t₀) (h the step):

    euler              x₁ = x₀ + h v₀                    v₁ = v₀ + h a₀
                       explicit: both from the old state; order 1, gains energy every step
    euler_cromer       v₁ = v₀ + h a₀                    x₁ = x₀ + h v₁
                       semi-implicit (symplectic) Euler: the new velocity moves x; order 1
    euler_richardson   v½ = v₀ + ½ h a₀,  x½ = x₀ + ½ h v₀,  a½ = a(x½, v½, t₀ + ½ h)
                       v₁ = v₀ + h a½                    x₁ = x₀ + h v½
                       the midpoint form: an Euler half step sets the slope; order 2
    rk4                classical Runge-Kutta on (x, v)′ = (v, a): four slopes k1..k4,
                       weights 1/6, 2/6, 2/6, 1/6; order 4
    verlet             x₁ = x₀ + h v₀ + ½ h² a₀,  a₁ = a(x₁, v₀ + h a₀, t₀ + h)
                       v₁ = v₀ + ½ h (a₀ + a₁)
                       velocity Verlet; a₁ is the next step's a₀; order 2
    stormer            x_{n+1} = 2 x_n − x_{n−1} + h² a_n  (the notes' position Verlet)
                       started by x₁ = x₀ + h v₀ + ½ h² a₀; v_n = (x_{n+1} − x_{n−1}) / 2h,
                       the central difference; order 2

Force evaluations (calls of ``accel``) per step: 1, 1, 2, 4 for the first four; Verlet and
Störmer evaluate once per step plus once at the start (the last step's acceleration is the
next one's first), so N + 1 over N steps. ``Trajectory.evaluations`` counts them.

Forces that depend on the velocity (drag, a spring's damping) need v where only x is known:
Verlet evaluates a₁ at the Euler-predicted v₀ + h a₀, Störmer at the backward estimate
(x_n − x_{n−1}) / h + ½ h a_{n−1}; both estimates are O(h²), so both methods stay second
order. (Exact for forces of x alone: the prediction only enters through v.)
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Literal, get_args

import numpy as np

Method = Literal["euler", "euler_cromer", "euler_richardson", "rk4", "verlet", "stormer"]
METHODS: tuple[Method, ...] = get_args(Method)

#: Calls of ``accel`` per step (Verlet and Störmer: plus one at the start).
EVALUATIONS_PER_STEP: dict[Method, int] = {
    "euler": 1,
    "euler_cromer": 1,
    "euler_richardson": 2,
    "rk4": 4,
    "verlet": 1,
    "stormer": 1,
}

#: The global order p of each method: the error at a fixed time T falls as h^p.
ORDER: dict[Method, int] = {
    "euler": 1,
    "euler_cromer": 1,
    "euler_richardson": 2,
    "rk4": 4,
    "verlet": 2,
    "stormer": 2,
}

Accel = Callable[[np.ndarray, np.ndarray, float], np.ndarray]


class Diverged(ValueError):
    """The state left float64's range (overflow to ±inf or NaN): the step is too large for
    the method. A ValueError, so that a command reports it as one line."""


def evaluations(method: Method, steps: int) -> int:
    """The number of ``accel`` calls of ``steps`` steps of ``method`` (module docstring)."""
    if method not in EVALUATIONS_PER_STEP:
        raise ValueError(f"method: expected one of {', '.join(METHODS)}, got {method!r}")
    start = 1 if method in ("verlet", "stormer") and steps > 0 else 0
    return EVALUATIONS_PER_STEP[method] * steps + start


# --- One step of each one-step method -------------------------------------------------------
# Each takes the acceleration a = a(x, v, t) at the start of the step and returns the new
# state and, if it evaluated it, the acceleration there (Verlet), else None.

StepResult = tuple[np.ndarray, np.ndarray, np.ndarray | None]


def euler_step(accel: Accel, x: np.ndarray, v: np.ndarray, a: np.ndarray, t: float,
               h: float) -> StepResult:  # fmt: skip
    """Explicit Euler: x₁ = x₀ + h v₀, v₁ = v₀ + h a₀ (both from the old state)."""
    return x + h * v, v + h * a, None


def euler_cromer_step(accel: Accel, x: np.ndarray, v: np.ndarray, a: np.ndarray, t: float,
                      h: float) -> StepResult:  # fmt: skip
    """Euler-Cromer (semi-implicit Euler): v₁ = v₀ + h a₀, then x₁ = x₀ + h v₁."""
    v1 = v + h * a
    return x + h * v1, v1, None


def euler_richardson_step(accel: Accel, x: np.ndarray, v: np.ndarray, a: np.ndarray, t: float,
                          h: float) -> StepResult:  # fmt: skip
    """Euler-Richardson: an Euler half step to the midpoint, whose slopes make the step.

    v½ = v₀ + ½ h a₀, x½ = x₀ + ½ h v₀, a½ = a(x½, v½, t₀ + ½ h);
    v₁ = v₀ + h a½, x₁ = x₀ + h v½.
    """
    v_mid = v + 0.5 * h * a
    x_mid = x + 0.5 * h * v
    a_mid = accel(x_mid, v_mid, t + 0.5 * h)
    return x + h * v_mid, v + h * a_mid, None


def rk4_step(accel: Accel, x: np.ndarray, v: np.ndarray, a: np.ndarray, t: float,
             h: float) -> StepResult:  # fmt: skip
    """Classical Runge-Kutta on y = (x, v), y′ = (v, a(x, v, t)).

    k1 = (v₀, a₀); k2 = f(y₀ + ½ h k1, t₀ + ½ h); k3 = f(y₀ + ½ h k2, t₀ + ½ h);
    k4 = f(y₀ + h k3, t₀ + h); y₁ = y₀ + h (k1 + 2 k2 + 2 k3 + k4) / 6.
    """
    k1x, k1v = v, a
    k2x = v + 0.5 * h * k1v
    k2v = accel(x + 0.5 * h * k1x, k2x, t + 0.5 * h)
    k3x = v + 0.5 * h * k2v
    k3v = accel(x + 0.5 * h * k2x, k3x, t + 0.5 * h)
    k4x = v + h * k3v
    k4v = accel(x + h * k3x, k4x, t + h)
    x1 = x + h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x)
    v1 = v + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v)
    return x1, v1, None


def verlet_step(accel: Accel, x: np.ndarray, v: np.ndarray, a: np.ndarray, t: float,
                h: float) -> StepResult:  # fmt: skip
    """Velocity Verlet: x₁ = x₀ + h v₀ + ½ h² a₀, a₁ = a(x₁, v₀ + h a₀, t₀ + h),
    v₁ = v₀ + ½ h (a₀ + a₁); a₁ is returned for the next step."""
    x1 = x + h * v + 0.5 * h * h * a
    a1 = accel(x1, v + h * a, t + h)
    return x1, v + 0.5 * h * (a + a1), a1


STEPS: dict[Method, Callable[..., StepResult]] = {
    "euler": euler_step,
    "euler_cromer": euler_cromer_step,
    "euler_richardson": euler_richardson_step,
    "rk4": rk4_step,
    "verlet": verlet_step,
}


def one_step_run(step: Callable[..., StepResult], accel: Accel, x0: np.ndarray,
                 v0: np.ndarray, h: float, steps: int, t0: float = 0.0
                 ) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """``steps`` steps of a one-step method; x, v of shape (steps + 1, *x0.shape)."""
    x = np.empty((steps + 1, *x0.shape))
    v = np.empty_like(x)
    x[0], v[0] = x0, v0
    a: np.ndarray | None = None
    for n in range(steps):
        t = t0 + n * h
        if a is None:
            a = accel(x[n], v[n], t)
        x[n + 1], v[n + 1], a = step(accel, x[n], v[n], a, t, h)
    return x, v


def stormer_run(accel: Accel, x0: np.ndarray, v0: np.ndarray, h: float, steps: int,
                t0: float = 0.0) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """Störmer (position) Verlet: x_{n+1} = 2 x_n − x_{n−1} + h² a_n.

    It keeps the previous position instead of a velocity; the velocity is the central
    difference v_n = (x_{n+1} − x_{n−1}) / 2h = (x_n − x_{n−1}) / h + ½ h a_n (the same
    number, written so that the last row needs no extra step).
    """
    x = np.empty((steps + 1, *x0.shape))
    v = np.empty_like(x)
    x[0], v[0] = x0, v0
    if steps == 0:
        return x, v
    # Start: a Taylor step gives x₁ (the recurrence needs two positions).
    a = accel(x0, v0, t0)
    x[1] = x0 + h * v0 + 0.5 * h * h * a
    for n in range(1, steps + 1):
        t = t0 + n * h
        back = (x[n] - x[n - 1]) / h
        a = accel(x[n], back + 0.5 * h * a, t)  # v estimated from the last a (O(h²))
        v[n] = back + 0.5 * h * a
        if n < steps:
            x[n + 1] = 2.0 * x[n] - x[n - 1] + h * h * a
    return x, v


# --- The entry point ------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class Trajectory:
    """The result of ``integrate``; unpacks as ``x, v = integrate(...)``.

    Attributes:
        x, v: (steps + 1, *S) float64 positions and velocities, row 0 the initial state.
        t: (steps + 1,) the times t₀ + n h.
        evaluations: calls of ``accel`` the run made.
        method, h: as given.
    """

    x: np.ndarray
    v: np.ndarray
    t: np.ndarray
    evaluations: int
    method: Method
    h: float

    def __iter__(self) -> Iterator[np.ndarray]:
        yield self.x
        yield self.v


class _CheckedAccel:
    """``accel`` wrapped: counts calls, checks the output has the state's shape and is
    finite; a non-finite output from a non-finite state means the method diverged."""

    def __init__(self, accel: Accel, shape: tuple[int, ...], method: str) -> None:
        self.accel = accel
        self.shape = shape
        self.method = method
        self.calls = 0

    def __call__(self, x: np.ndarray, v: np.ndarray, t: float) -> np.ndarray:
        self.calls += 1
        try:
            a = np.asarray(self.accel(x, v, t), dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"accel: returned no array of floats at t = {t:.6g} ({exc})") from None
        if a.shape != self.shape:
            raise ValueError(f"accel: returned shape {a.shape}, expected x0's shape {self.shape}")
        if not np.isfinite(a).all():
            # Whose fault: an overflowed state (the method) or accel itself (bad input).
            if not (np.isfinite(x).all() and np.isfinite(v).all()):
                raise Diverged(
                    f"method {self.method!r} diverged: the state overflowed by t = {t:.6g}"
                )
            raise ValueError(f"accel: returned a non-finite value at t = {t:.6g}")
        return a


def _float_array(name: str, value: object) -> np.ndarray:
    try:
        arr = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected an array of floats, got {value!r}") from None
    if not np.isfinite(arr).all():
        raise ValueError(f"{name}: must be finite (no NaN or infinity)")
    return arr


def integrate(accel: Accel, x0: object, v0: object, h: float, steps: int, method: Method,
              t0: float = 0.0) -> Trajectory:  # fmt: skip
    """Integrate x″ = accel(x, x′, t) from (x0, v0) at t0 with ``steps`` steps of ``h``.

    Args:
        accel: ``accel(x, v, t) -> a``, x, v and a of x0's shape S (m, m/s, m/s²).
        x0, v0: the initial position and velocity, float arrays of the same shape S.
        h: the step (s), finite and > 0.
        steps: the number of steps N ≥ 0.
        method: one of ``METHODS`` (module docstring).
        t0: the initial time (s).

    Returns:
        A ``Trajectory``: x, v of shape (N + 1, *S), row 0 = (x0, v0); it unpacks as (x, v)
        and counts the force evaluations.

    Raises:
        ValueError naming the argument: unknown method, h ≤ 0 or not finite, steps not a
        non-negative integer, x0 and v0 of different shapes or not finite, accel not
        callable or returning the wrong shape or a non-finite value. ``Diverged`` (a
        ValueError) when the state overflows: the step is too large for the method.
    """
    if method not in STEPS and method != "stormer":
        raise ValueError(f"method: expected one of {', '.join(METHODS)}, got {method!r}")
    if not callable(accel):
        raise ValueError(f"accel: expected a function accel(x, v, t), got {accel!r}")
    if isinstance(h, bool) or not isinstance(h, int | float | np.floating | np.integer):
        raise ValueError(f"h: expected a number, got {h!r}")
    if not (math.isfinite(h) and h > 0.0):
        raise ValueError(f"h: must be finite and > 0, got {h}")
    if isinstance(steps, bool) or not isinstance(steps, int | np.integer) or steps < 0:
        raise ValueError(f"steps: expected an integer >= 0, got {steps!r}")
    x = _float_array("x0", x0)
    v = _float_array("v0", v0)
    if x.shape != v.shape:
        raise ValueError(f"v0: shape {v.shape} does not match x0's {x.shape}")
    if not math.isfinite(t0):
        raise ValueError(f"t0: must be finite, got {t0}")
    h, steps, t0 = float(h), int(steps), float(t0)
    checked = _CheckedAccel(accel, x.shape, method)
    # Overflow is detected and reported as Diverged below, not warned about on the way.
    with np.errstate(over="ignore", invalid="ignore"):
        if method == "stormer":
            xs, vs = stormer_run(checked, x, v, h, steps, t0)
        else:
            xs, vs = one_step_run(STEPS[method], checked, x, v, h, steps, t0)
    if not (np.isfinite(xs).all() and np.isfinite(vs).all()):
        raise Diverged(f"method {method!r} diverged: the state overflowed within {steps} steps")
    return Trajectory(xs, vs, t0 + h * np.arange(steps + 1), checked.calls, method, h)
