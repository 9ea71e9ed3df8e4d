"""GLSL pattern functions, their box filters and quad derivatives against closed forms and
brute force (dense sub-sampling of the unfiltered pattern)."""

from __future__ import annotations

import numpy as np
import pytest

from rtgp_lab.procedural import (
    aastep,
    checker,
    clamp,
    derivatives,
    filtered_checker,
    filtered_stripe,
    fract,
    fwidth,
    marble,
    mix,
    mod,
    pulse,
    smoothstep,
    step,
    stripe,
    wood,
)


def test_glsl_semantics() -> None:
    """mod takes the divisor's sign (C's fmod would not); step is 1 at the edge."""
    assert mod(-1.0, 3.0) == 2.0 and mod(1.0, -3.0) == -2.0 and mod(7.5, 2.0) == 1.5
    assert fract(-0.25) == 0.75
    assert step(0.5, 0.5) == 1.0 and step(0.5, 0.49) == 0.0
    assert list(pulse(0.2, 0.6, np.array([0.1, 0.2, 0.59, 0.6]))) == [0, 1, 1, 0]
    assert clamp(2.0, 0.0, 1.0) == 1.0 and clamp(-1.0, 0.0, 1.0) == 0.0
    assert mix(2.0, 4.0, 0.25) == 2.5
    x = np.linspace(-1, 2, 301)
    t = np.clip(x, 0, 1)
    assert np.allclose(smoothstep(0.0, 1.0, x), 3 * t**2 - 2 * t**3, atol=1e-15)
    assert smoothstep(0.25, 0.75, 0.5) == 0.5
    with pytest.raises(ValueError, match="smoothstep needs e0 < e1"):
        smoothstep(1.0, 1.0, 0.5)


def test_aastep() -> None:
    """Far from the threshold it is step; at it ½; its ramp is 2·0.7·‖∇v‖ wide; a zero
    derivative gives step."""
    v = np.array([0.0, 0.49, 0.5, 0.51, 1.0])
    a = aastep(0.5, v, 0.01, 0.0)
    assert a[0] == 0.0 and a[-1] == 1.0 and a[2] == 0.5
    assert a[1] == pytest.approx(smoothstep(0.493, 0.507, 0.49))
    assert np.array_equal(aastep(0.5, v, 0.0, 0.0), step(0.5, v))
    assert aastep(0.5, 0.5 + 0.7 * 0.05, 0.03, 0.04) == 1.0


def _box_mean(f, x: np.ndarray, w: np.ndarray, n: int = 4096) -> np.ndarray:
    s = (np.arange(n) + 0.5) / n - 0.5
    return f(x[:, None] + w[:, None] * s[None, :]).mean(axis=1)


def test_filtered_stripe_is_the_box_filter_of_the_stripe() -> None:
    """Against the mean of 4096 point samples across the box (error ≤ 1/4096 + rounding)."""
    rng = np.random.default_rng(0)
    x = rng.uniform(-5, 5, 500)
    w = rng.uniform(0.01, 3.0, 500)
    for duty in (0.5, 0.2):
        exact = filtered_stripe(x, w, duty)
        brute = _box_mean(lambda t, d=duty: stripe(t, d), x, w)
        assert np.max(np.abs(exact - brute)) < 2.5 / 4096
    assert np.array_equal(filtered_stripe(x, 0.0), stripe(x))
    assert np.allclose(filtered_stripe(x, 1.0, 0.3), 0.3)  # a whole period: the duty
    with pytest.raises(ValueError, match="duty must be in"):
        filtered_stripe(x, w, 1.5)


def test_filtered_checker_is_the_box_filter_of_the_checker() -> None:
    rng = np.random.default_rng(1)
    u, v = rng.uniform(-4, 4, (2, 300))
    wu, wv = rng.uniform(0.01, 2.5, (2, 300))
    n = 256
    s = (np.arange(n) + 0.5) / n - 0.5
    su = u[:, None, None] + wu[:, None, None] * s[None, :, None]
    sv = v[:, None, None] + wv[:, None, None] * s[None, None, :]
    brute = checker(su, sv).mean(axis=(1, 2))
    assert np.max(np.abs(filtered_checker(u, v, wu, wv) - brute)) < 4.0 / n
    assert np.array_equal(filtered_checker(u, v, 0.0, 0.0), checker(u, v))
    assert np.allclose(filtered_checker(u, v, 2.0, 2.0), 0.5)  # a whole period: grey
    assert checker(0.5, 0.5) == 1.0 and checker(1.5, 0.5) == 0.0


def test_quad_derivatives_of_linear_and_nonlinear_expressions() -> None:
    """Linear f = 3x − 2y: every quad's dFdx = 3, dFdy = −2, helpers included. Non-linear
    f = x²: the quad's x difference (2a + 1.5)² − (2a + 0.5)² = 4a + 2 on both rows; for
    g = x·y coarse takes the quad's lower row (y = 2b + ½) for every member, fine (the
    default, llvmpipe's dFdx) the fragment's own row."""
    y, x = np.mgrid[0:6, 0:8]
    x, y = x.reshape(-1), y.reshape(-1)
    keep = x + y < 9  # a triangle-ish set: some quads are partly covered (helpers)
    x, y = x[keep], y[keep]
    dx, dy = derivatives(x, y, lambda px, py: 3 * px - 2 * py)
    assert np.allclose(dx, 3.0) and np.allclose(dy, -2.0)
    dx, dy = derivatives(x, y, lambda px, py: px**2)
    assert np.allclose(dx, 4 * (x // 2) + 2) and np.allclose(dy, 0.0)
    coarse = derivatives(x, y, lambda px, py: px * py, mode="coarse")
    fine = derivatives(x, y, lambda px, py: px * py)
    assert np.allclose(coarse[0], (y & ~1) + 0.5)  # lower row's y centre
    assert np.allclose(fine[0], y + 0.5)
    assert np.allclose(fwidth(*coarse), np.abs(coarse[0]) + np.abs(coarse[1]))


def test_marble_and_wood_masks_are_in_range() -> None:
    p = np.random.default_rng(2).uniform(-3, 3, (5000, 3))
    for m in (marble(p), wood(p)):
        assert m.min() >= 0.0 and m.max() <= 1.0 and m.std() > 0.1
