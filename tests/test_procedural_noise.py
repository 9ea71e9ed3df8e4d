"""Noise against independent oracles: Perlin's 2002 reference, finite differences, k-d trees.

* improved Perlin = a scalar transcription of Ken Perlin's published Java reference (written
  here, one point at a time, with his table), and his published value at (3.14, 42, 7);
* 0 on the lattice; the analytic gradient = central differences of the values;
* the second derivative across a lattice plane x = k: continuous for the improved (quintic)
  fade, a jump of order 1 for the classic (cubic) one, measured as one-sided differences of
  the analytic gradient;
* the value ranges over 10⁶ uniform samples, pinned (none of the gradient noises fills
  [−1, 1], classic Perlin not even ±0.75);
* Worley F1, F2 = the two nearest feature points found by scipy's cKDTree over all of them.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from scipy.spatial import cKDTree

from rtgp_lab.procedural import (
    fbm,
    feature_points,
    octave_terms,
    perlin,
    ridged,
    simplex,
    turbulence,
    value_noise,
    worley,
)

# Ken Perlin's permutation (Improved Noise reference, 2002).
_PERM = [
    151, 160, 137, 91, 90, 15, 131, 13, 201, 95, 96, 53, 194, 233, 7, 225, 140, 36, 103, 30,
    69, 142, 8, 99, 37, 240, 21, 10, 23, 190, 6, 148, 247, 120, 234, 75, 0, 26, 197, 62, 94,
    252, 219, 203, 117, 35, 11, 32, 57, 177, 33, 88, 237, 149, 56, 87, 174, 20, 125, 136, 171,
    168, 68, 175, 74, 165, 71, 134, 139, 48, 27, 166, 77, 146, 158, 231, 83, 111, 229, 122,
    60, 211, 133, 230, 220, 105, 92, 41, 55, 46, 245, 40, 244, 102, 143, 54, 65, 25, 63, 161,
    1, 216, 80, 73, 209, 76, 132, 187, 208, 89, 18, 169, 200, 196, 135, 130, 116, 188, 159,
    86, 164, 100, 109, 198, 173, 186, 3, 64, 52, 217, 226, 250, 124, 123, 5, 202, 38, 147,
    118, 126, 255, 82, 85, 212, 207, 206, 59, 227, 47, 16, 58, 17, 182, 189, 28, 42, 223, 183,
    170, 213, 119, 248, 152, 2, 44, 154, 163, 70, 221, 153, 101, 155, 167, 43, 172, 9, 129,
    22, 39, 253, 19, 98, 108, 110, 79, 113, 224, 232, 178, 185, 112, 104, 218, 246, 97, 228,
    251, 34, 242, 193, 238, 210, 144, 12, 191, 179, 162, 241, 81, 51, 145, 235, 249, 14, 239,
    107, 49, 192, 214, 31, 181, 199, 106, 157, 184, 84, 204, 176, 115, 121, 50, 45, 127, 4,
    150, 254, 138, 236, 205, 93, 222, 114, 67, 29, 24, 72, 243, 141, 128, 195, 78, 66, 215,
    61, 156, 180,
]  # fmt: skip
_P = _PERM + _PERM


def _fade(t: float) -> float:
    return t * t * t * (t * (t * 6 - 15) + 10)


def _lerp(t: float, a: float, b: float) -> float:
    return a + t * (b - a)


def _grad(hash_: int, x: float, y: float, z: float) -> float:
    h = hash_ & 15
    u = x if h < 8 else y
    v = y if h < 4 else (x if h in (12, 14) else z)
    return (u if h & 1 == 0 else -u) + (v if h & 2 == 0 else -v)


def reference_noise(x: float, y: float, z: float) -> float:
    """Perlin's ImprovedNoise.noise(x, y, z), transcribed one scalar at a time."""
    fx, fy, fz = math.floor(x), math.floor(y), math.floor(z)
    X, Y, Z = int(fx) & 255, int(fy) & 255, int(fz) & 255
    x, y, z = x - fx, y - fy, z - fz
    u, v, w = _fade(x), _fade(y), _fade(z)
    A = _P[X] + Y
    AA, AB = _P[A] + Z, _P[A + 1] + Z
    B = _P[X + 1] + Y
    BA, BB = _P[B] + Z, _P[B + 1] + Z
    return _lerp(
        w,
        _lerp(v, _lerp(u, _grad(_P[AA], x, y, z), _grad(_P[BA], x - 1, y, z)),
              _lerp(u, _grad(_P[AB], x, y - 1, z), _grad(_P[BB], x - 1, y - 1, z))),
        _lerp(v, _lerp(u, _grad(_P[AA + 1], x, y, z - 1), _grad(_P[BA + 1], x - 1, y, z - 1)),
              _lerp(u, _grad(_P[AB + 1], x, y - 1, z - 1),
                    _grad(_P[BB + 1], x - 1, y - 1, z - 1))),
    )  # fmt: skip


def test_the_transcription_reproduces_perlins_published_values() -> None:
    """Values printed by the Java reference (the first is the one on Perlin's page)."""
    assert sorted(_PERM) == list(range(256))
    assert reference_noise(3.14, 42.0, 7.0) == pytest.approx(0.13691995878400012, abs=1e-15)
    assert reference_noise(-4.20, 10.0, 6.0) == pytest.approx(0.14208000000000043, abs=1e-15)
    assert reference_noise(123.64, 456.3, 567.69) == pytest.approx(0.20741724708492298, abs=1e-15)


def test_improved_perlin_equals_the_2002_reference() -> None:
    """3-D on random points (negative, large, near cells' faces), and 2-D = the reference
    on z = 0, to 1e-12."""
    rng = np.random.default_rng(15)
    p = np.concatenate([
        rng.uniform(-300.0, 300.0, (1500, 3)),
        rng.uniform(-2.0, 2.0, (300, 3)),
        np.round(rng.uniform(-9, 9, (200, 3))) + rng.choice([-1e-9, 0.0, 1e-9], (200, 3)),
    ])  # fmt: skip
    ours = perlin(p, "improved")
    ref = np.array([reference_noise(*q) for q in p])
    assert np.max(np.abs(ours - ref)) < 1e-12
    ours2 = perlin(p[:, :2], "improved")
    ref2 = np.array([reference_noise(q[0], q[1], 0.0) for q in p])
    assert np.max(np.abs(ours2 - ref2)) < 1e-12


@pytest.mark.parametrize("version", ["improved", "classic"])
@pytest.mark.parametrize("d", [2, 3])
def test_zero_on_the_lattice(version: str, d: int) -> None:
    cells = np.random.default_rng(d).integers(-1000, 1000, (500, d)).astype(np.float64)
    assert np.all(perlin(cells, version) == 0.0)


@pytest.mark.parametrize("version", ["improved", "classic"])
@pytest.mark.parametrize("d", [2, 3])
def test_analytic_gradient_equals_central_differences(version: str, d: int) -> None:
    rng = np.random.default_rng(10 + d)
    p = rng.uniform(-20.0, 20.0, (2000, d))
    _, grad = perlin(p, version, gradient=True)
    h = 1e-6
    for k in range(d):
        e = np.zeros(d)
        e[k] = h
        numeric = (perlin(p + e, version) - perlin(p - e, version)) / (2 * h)
        assert np.max(np.abs(grad[:, k] - numeric)) < 1e-7, k


def second_derivative_jump(version: str, d: int, n: int = 4000) -> np.ndarray:
    """|∂²n/∂x²(k⁺) − ∂²n/∂x²(k⁻)| on random points of the planes x = k (one-sided
    differences of the analytic ∂n/∂x with step 1e-5)."""
    rng = np.random.default_rng(20 + d)
    p = rng.uniform(-50.0, 50.0, (n, d))
    p[:, 0] = np.round(p[:, 0])
    h = 1e-5
    e = np.zeros(d)
    e[0] = h

    def gx(q: np.ndarray) -> np.ndarray:
        return perlin(q, version, gradient=True)[1][:, 0]

    g0 = gx(p)
    return np.abs((gx(p + e) - g0) / h - (g0 - gx(p - e)) / h)


@pytest.mark.parametrize("d", [2, 3])
def test_second_derivative_continuous_for_improved_and_jumps_for_classic(d: int) -> None:
    """Measured: improved jumps < 1e-3 (the O(h) of the differences; 8e-4 at most), classic
    has a median jump ~3 (2.8 in 3-D, 3.8 in 2-D) and over 0.1 at 97 % of the points."""
    improved = second_derivative_jump("improved", d)
    classic = second_derivative_jump("classic", d)
    assert improved.max() < 1e-3
    assert np.median(classic) > 2.0
    assert np.mean(classic > 0.1) > 0.95


#: The measured (min, max) over 10⁶ uniform samples of [0, 256)^d, seed 0 (rtgp study noise).
RANGES = {
    ("value", 2): (-0.99999786, 0.99999907),  # std 0.455
    ("value", 3): (-0.99996384, 0.99940122),  # std 0.402
    ("classic", 2): (-0.68879422, 0.69578425),  # std 0.211
    ("classic", 3): (-0.66390334, 0.69458065),  # std 0.183
    ("improved", 2): (-0.89101533, 0.98369040),  # std 0.256
    ("improved", 3): (-0.94615514, 0.98232357),  # std 0.271
    ("simplex", 2): (-0.99788436, 0.99787995),  # std 0.447
    ("simplex", 3): (-0.98815418, 0.98819422),  # std 0.389
}
NOISES = {
    "value": value_noise,
    "classic": lambda p: perlin(p, "classic"),
    "improved": lambda p: perlin(p, "improved"),
    "simplex": simplex,
}


@pytest.mark.parametrize("name, d", sorted(RANGES))
def test_value_ranges_over_a_million_samples(name: str, d: int) -> None:
    p = np.random.default_rng(0).uniform(0.0, 256.0, (10**6, d))
    v = NOISES[name](p)
    lo, hi = RANGES[(name, d)]
    assert v.min() == pytest.approx(lo, abs=1e-7)
    assert v.max() == pytest.approx(hi, abs=1e-7)


def test_the_ranges_are_not_what_is_assumed() -> None:
    """The lesson of the table: classic Perlin stays within ±0.7, improved 2-D is lopsided
    (its z = 0 slice drops the z part of half of the gradients)."""
    assert max(abs(x) for x in RANGES[("classic", 2)] + RANGES[("classic", 3)]) < 0.70
    lo, hi = RANGES[("improved", 2)]
    assert hi + lo > 0.09


@pytest.mark.parametrize("d", [2, 3])
def test_simplex_and_value_noise_are_continuous(d: int) -> None:
    """A step of 1e-7 in a random direction changes them by less than 1e-4 (no jumps)."""
    rng = np.random.default_rng(30 + d)
    p = rng.uniform(-30.0, 30.0, (50_000, d))
    step = rng.normal(size=(50_000, d))
    step *= 1e-7 / np.linalg.norm(step, axis=1, keepdims=True)
    for f in (simplex, value_noise):
        assert np.max(np.abs(f(p + step) - f(p))) < 1e-4


def test_value_noise_hits_the_lattice_values() -> None:
    """On the lattice, value noise is the corner's own value 2·P[hash]/255 − 1."""
    v = value_noise(np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]))
    expected = [2 * _P[_P[0] + 0] / 255 - 1, 2 * _P[_P[1] + 0] / 255 - 1,
                2 * _P[_P[0] + 1] / 255 - 1]  # fmt: skip
    assert np.allclose(v, expected, atol=1e-15)


def test_fractal_sums() -> None:
    rng = np.random.default_rng(3)
    p = rng.uniform(-10, 10, (1000, 3))
    assert np.array_equal(fbm(p, 1), perlin(p))
    terms = octave_terms(p, 4)
    for i in range(4):
        assert np.allclose(terms[i], 0.5**i * perlin(p * 2.0**i), atol=1e-15)
    assert np.allclose(fbm(p, 4), terms.sum(axis=0))
    assert np.all(turbulence(p, 4) >= 0)
    assert np.allclose(turbulence(p, 4), np.abs(terms).sum(axis=0))
    # ridged: octave 0 is (1 − |n|)², later ones weighted by the previous octave's ridge.
    r = octave_terms(p, 2, kind="ridged")
    r0 = (1 - np.abs(perlin(p))) ** 2
    assert np.allclose(r[0], r0)
    assert np.allclose(r[1], 0.5 * np.clip(2 * r0, 0, 1) * (1 - np.abs(perlin(2 * p))) ** 2)
    assert np.allclose(ridged(p, 2), r.sum(axis=0))


def _brute_force(p: np.ndarray, lo: int, hi: int, jitter: float = 1.0) -> np.ndarray:
    d = p.shape[1]
    cells = np.array(list(itertools.product(range(lo, hi), repeat=d)))
    dist, _ = cKDTree(feature_points(cells, jitter)).query(p, k=2)
    return dist


@pytest.mark.parametrize("d", [2, 3])
def test_worley_equals_a_brute_force_search(d: int) -> None:
    """Over the same feature points, F1 and F2 of the 3 × 3 (× 3) window equal the two
    nearest found by the k-d tree when the feature points keep 0.1 away from the cell
    borders (jitter 0.8; measured exact on 10⁶ points). At jitter 1 a point's nine cells can
    all hold far points: the 3 × 3 window then misses F1 on a few points in 10⁶ and F2 on
    ~1.5 in 10⁴ (``rtgp study noise``); 4 × 4 and 5 × 5 miss none; 2 × 2 misses F1 on ~1 %.
    A window never finds a distance below the true one."""
    rng = np.random.default_rng(1)
    p = rng.uniform(0.0, 20.0, (200_000 if d == 2 else 100_000, d))
    tight = _brute_force(p, -3, 24, jitter=0.8)
    c = worley(p, 3, jitter=0.8)
    assert np.max(np.abs(c.f1 - tight[:, 0])) < 1e-12
    assert np.max(np.abs(c.f2 - tight[:, 1])) < 1e-12
    truth = _brute_force(p, -3, 24)
    for window in (2, 3, 4, 5):
        c = worley(p, window)
        f1_wrong = np.abs(c.f1 - truth[:, 0]) > 1e-12
        f2_wrong = np.abs(c.f2 - truth[:, 1]) > 1e-12
        assert np.all(c.f1 >= truth[:, 0] - 1e-12) and np.all(c.f2 >= truth[:, 1] - 1e-12)
        if window == 2:
            assert 0.002 < f1_wrong.mean() < 0.05
        elif window == 3:
            assert f1_wrong.mean() < 2e-5 and 0 < f2_wrong.sum() < 5e-4 * len(p)
        else:
            assert not f1_wrong.any() and not f2_wrong.any(), window


def test_worley_nearest_cell_and_jitter_zero() -> None:
    """Jitter 0 puts the feature points at cell centres: F1 is the distance to the centre of
    the point's own cell."""
    p = np.random.default_rng(4).uniform(-5, 5, (1000, 2))
    c = worley(p, 3, jitter=0.0)
    centre = np.floor(p) + 0.5
    assert np.allclose(c.f1, np.linalg.norm(p - centre, axis=1))
    assert np.array_equal(c.nearest, np.floor(p).astype(np.int64))
    assert np.all(c.f2_minus_f1 >= 0)


@pytest.mark.parametrize(
    "call, message",
    [
        (
            lambda: perlin(np.zeros((3, 4))),
            r"points must be an array of shape \(N, 2\) or \(N, 3\)",
        ),
        (lambda: perlin(np.zeros((3, 2)), "simplex"), "version must be one of improved, classic"),
        (lambda: perlin(np.full((1, 2), np.nan)), "points must be finite"),
        (lambda: worley(np.zeros((3, 2)), 7), "window must be one of 2, 3, 4, 5"),
        (lambda: worley(np.zeros((3, 2)), 3, jitter=2.0), r"jitter must be in \[0, 1\]"),
        (lambda: fbm(np.zeros((3, 2)), 0), "octaves must be an integer >= 1"),
        (lambda: octave_terms(np.zeros((3, 2)), kind="x"), "kind must be one of"),
    ],
)
def test_bad_input_is_named(call, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        call()
