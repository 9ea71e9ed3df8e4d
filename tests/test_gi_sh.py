"""Spherical-harmonic irradiance (``gi/sh.py``) against closed forms and a Monte Carlo
reference, and the hemisphere light of ``shading/lights.py`` against the exact irradiance of
a sky-and-ground environment."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rtgp_lab.gi.cubemap import CubeMap
from rtgp_lab.gi.sh import irradiance_mc, irradiance_sh, project_cube, sh_basis
from rtgp_lab.scene.model import Light
from rtgp_lab.shading.lights import hemisphere_weight

SKY, GROUND = np.array([0.3, 0.5, 0.9]), np.array([0.3, 0.2, 0.1])
SUN = np.array([0.5, 0.7, 0.2]) / np.linalg.norm([0.5, 0.7, 0.2])


def soft_sky(d: np.ndarray) -> np.ndarray:
    """The test environment: a sky gradient and a soft sun, max(ω·s, 0)²."""
    return (0.4 + 0.3 * d[:, 1:2]) * SKY + 0.5 * np.maximum(d @ SUN, 0.0)[:, None] ** 2


def sky_ground(d: np.ndarray) -> np.ndarray:
    return np.where(d[:, 1:2] > 0, SKY, GROUND)


def normals(count: int, seed: int) -> np.ndarray:
    n = np.random.default_rng(seed).normal(size=(count, 3))
    return n / np.linalg.norm(n, axis=1, keepdims=True)


def test_constant_environment_is_exact() -> None:
    """L = c: L_00 = 2√π·c and every other coefficient 0 (to rounding), E = π·c."""
    cube = CubeMap.from_function(lambda d: np.full((len(d), 3), 0.625), 16, rgba8=False)
    coefficients = project_cube(cube)
    assert coefficients[0] == pytest.approx(np.full(3, 2 * math.sqrt(math.pi) * 0.625), rel=1e-13)
    assert np.abs(coefficients[1:]).max() < 1e-14
    np.testing.assert_allclose(irradiance_sh(coefficients, normals(20, 0)), math.pi * 0.625,
                               rtol=1e-13)  # fmt: skip


def test_linear_environment_closed_form() -> None:
    """L = a + ω·v has l ≤ 1, so nine coefficients hold it: E(n) = π·a + (2π/3)·n·v, to
    the cube map's discretization (32² texels a face)."""
    v = np.array([0.2, -0.3, 0.1])
    cube = CubeMap.from_function(lambda d: np.repeat(0.5 + d @ v[:, None], 3, axis=1), 32,
                                 rgba8=False)  # fmt: skip
    n = normals(20, 1)
    exact = math.pi * 0.5 + (2 * math.pi / 3) * (n @ v)
    np.testing.assert_allclose(irradiance_sh(project_cube(cube), n)[:, 0], exact, rtol=1e-3)


def test_sh_irradiance_within_one_percent_of_monte_carlo() -> None:
    """The Done-when figure: on the soft-sky environment (32² texels a face) SH irradiance is
    within 1 % of 128² stratified cosine samples at 24 random normals in every channel."""
    cube = CubeMap.from_function(soft_sky, 32, rgba8=False)
    n = normals(24, 2)
    mc = irradiance_mc(cube, n, side=128, seed=3)
    sh = irradiance_sh(project_cube(cube), n)
    assert np.abs(sh / mc - 1.0).max() < 0.01


def test_hemisphere_light_is_the_sky_ground_irradiance() -> None:
    """Sky above the horizon, ground below: E(n) = π·(sky·(1 + cos θ)/2 + ground·(1 − cos θ)/2)
    exactly, which is π times the hemisphere light's mix(ground, sky, ½(1 + n·up)); SH holds
    it exactly but for the texels (the step has no even band above l = 0, and Â_l = 0 for
    odd l ≥ 3): within 0.2 %, and so is Monte Carlo."""
    cube = CubeMap.from_function(sky_ground, 32, rgba8=False)
    n = normals(16, 4)
    cos = n[:, 1:2]
    exact = math.pi * (SKY * (1 + cos) / 2 + GROUND * (1 - cos) / 2)
    light = Light("hemisphere", (0.0, 1.0, 0.0), tuple(SKY), ground=tuple(GROUND))
    np.testing.assert_allclose(math.pi * hemisphere_weight(light, n), exact, rtol=1e-12)
    np.testing.assert_allclose(irradiance_sh(project_cube(cube), n), exact, rtol=2e-3)
    np.testing.assert_allclose(irradiance_mc(cube, n, side=96, seed=5), exact, rtol=2e-3)


def test_basis_is_orthonormal() -> None:
    """∫ Y_i Y_j dω = δ_ij, by a 200 × 400 Gauss-Legendre × midpoint product rule."""
    x, w = np.polynomial.legendre.leggauss(200)
    phi = (np.arange(400) + 0.5) * (2 * math.pi / 400)
    z, p = np.meshgrid(x, phi, indexing="ij")
    s = np.sqrt(1 - z * z)
    d = np.stack([s * np.cos(p), s * np.sin(p), z], -1).reshape(-1, 3)
    weight = np.repeat(w * (2 * math.pi / 400), 400)
    y = sh_basis(d)
    np.testing.assert_allclose(y.T @ (y * weight[:, None]), np.eye(9), atol=1e-12)


def test_bad_input_is_one_line() -> None:
    cube = CubeMap.from_function(soft_sky, 4)
    with pytest.raises(ValueError, match=r"normals\[1\] = .*finite and non-zero"):
        irradiance_sh(np.zeros((9, 3)), [[0, 1, 0], [np.nan, 0, 0]])
    with pytest.raises(ValueError, match="side must be a positive integer"):
        irradiance_mc(cube, [[0, 1, 0]], side=0)
    with pytest.raises(ValueError, match="size must be a positive integer"):
        CubeMap.from_function(soft_sky, -2)
