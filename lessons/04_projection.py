"""Lesson 04: projection and camera (notes: "Perspective projection" to "Window to Viewport").

1. The perspective matrix from fovy, aspect, near and far, entry by entry.
2. One point's journey: world → view (look_at) → clip → NDC (divide by w = −z_view) → window.
3. A depth precision study: for eye distances from near to far, the smallest eye-space depth
   difference that a depth buffer can still separate, for
     (a) standard depth stored as float32,
     (b) standard depth stored as D24 unorm, round(d·(2^24 − 1)),
     (c) reversed-Z stored as float32 with glClipControl(ZERO_TO_ONE),
     (d) reversed-Z stored as float32 without it (OpenGL's default NDC z in [−1, 1]),
   found by brute force: quantize the depth, step to the next representable stored value, and
   map both back to eye distance through the inverse matrices.

Run: ``python lessons/04_projection.py [--out DIR | --no-figures]``; the chart goes to
``DIR/depth_precision.png`` (default folder ``./out/lesson_04``).
"""

from __future__ import annotations

import math
import pathlib
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from rtgp_lab.geometry import (
    inverse,
    look_at,
    perspective,
    perspective_reversed_z,
    transform_points,
    viewport,
)
from rtgp_lab.lesson import lesson_main

FOVY = math.radians(60.0)
ASPECT = 16.0 / 9.0
NEAR, FAR = 0.1, 1000.0
WIDTH, HEIGHT = 640, 360
D24_MAX = 2**24 - 1
SWEEP_SAMPLES = 400
PRINT_DISTANCES = (1.0, 10.0, 100.0, 500.0)


def perspective_matrix() -> dict[str, float]:
    """Part 1: the notes' matrix with c = 1/tan(fovy/2)."""
    m = perspective(FOVY, ASPECT, NEAR, FAR)
    c = 1.0 / math.tan(FOVY / 2.0)
    print(f"1. perspective(fovy = 60°, aspect = 16/9, near = {NEAR:g}, far = {FAR:g})")
    print(f"   c = 1/tan(fovy/2) = {c:.6f}")
    print(f"   [0,0] = c/aspect          = {m[0, 0]:.6f}")
    print(f"   [1,1] = c                 = {m[1, 1]:.6f}")
    print(f"   [2,2] = −(f + n)/(f − n)  = {m[2, 2]:.6f}")
    print(f"   [2,3] = −2fn/(f − n)      = {m[2, 3]:.6f}")
    print("   [3,2] = −1                  (so clip w = −z_view)\n")
    return {"p00": float(m[0, 0]), "p11": float(m[1, 1]), "p22": float(m[2, 2]),
            "p23": float(m[2, 3])}  # fmt: skip


def point_journey() -> dict[str, float]:
    """Part 2: world → view → clip → NDC → window for one point."""
    view_from_world = look_at([0.0, 1.0, 5.0], [0.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    clip_from_view = perspective(FOVY, ASPECT, NEAR, FAR)
    window_from_ndc = viewport(0.0, 0.0, WIDTH, HEIGHT)
    p_world = np.array([1.0, 0.5, -2.0])
    p_view = transform_points(view_from_world, p_world)
    p_clip = clip_from_view @ np.append(p_view, 1.0)
    p_ndc = p_clip[:3] / p_clip[3]
    p_window = transform_points(window_from_ndc, p_ndc)
    print("2. A point's journey, camera at (0, 1, 5) looking at the origin, 640x360 viewport")
    print(f"   world  {np.round(p_world, 6).tolist()}")
    print(f"   view   {np.round(p_view, 6).tolist()}    (look_at: rotate, then move eye to 0)")
    print(f"   clip   {np.round(p_clip, 6).tolist()}    (w = −z_view = {-p_view[2]:.6f})")
    print(f"   NDC    {np.round(p_ndc, 6).tolist()}    (x, y, z divided by w)")
    print(f"   window {np.round(p_window, 6).tolist()}    (x_w = (w/2)(x_d + 1), "
          "z_w = (z_d + 1)/2)\n")  # fmt: skip
    return {
        "journey_clip_w": float(p_clip[3]),
        "journey_view_z": float(p_view[2]),
        "journey_window_x": float(p_window[0]),
        "journey_window_y": float(p_window[1]),
        "journey_window_z": float(p_window[2]),
    }


# ---------------------------------------------------------------------------------------------
# Depth precision, by brute force.
#
# A depth format stores a value s = Q(d) for the depth d of a fragment. Two surfaces at eye
# distances z and z + Δz can only be told apart if their depths land on different stored
# values. The smallest such Δz at distance z is the width, mapped back to eye space, of the
# stored value's bucket: take s = Q(d(z)), the next representable stored value s⁺ on the far
# side, and Δz = z(s⁺) − z(s), where z(·) is the inverse of the depth mapping, computed here
# with the inverse 4x4 matrices (the projective path of ``inverse``). float64 is exact enough
# for that: the buckets are at least ~1e-8 relative, float64 resolves ~1e-16.


@dataclass(frozen=True)
class DepthScheme:
    """One way of turning an eye distance into a stored depth value.

    Attributes:
        name: label for the chart.
        label: short label for the printed table and the returned figures' keys.
        stored_from_view: (4, 4) matrix whose z after the divide is the value the format
            quantizes (window depth, or NDC z for scheme (d)).
        quantize: float64 values -> (stored value, next stored value on the far side), both
            as float64.
    """

    name: str
    label: str
    stored_from_view: np.ndarray
    quantize: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]


def _float32_toward(direction: float) -> Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]:
    """Round to float32 (nearest) and step one float32 towards ``direction`` (±inf)."""

    def quantize(d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        s = d.astype(np.float32)
        s_next = np.nextafter(s, np.float32(direction))
        return s.astype(np.float64), s_next.astype(np.float64)

    return quantize


def _unorm24_toward(direction: float) -> Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]:
    """docs/conformance.md R13: k = round(d·(2^24 − 1)); step k by ±1."""

    def quantize(d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        k = np.round(np.clip(d, 0.0, 1.0) * D24_MAX)
        return k / D24_MAX, (k + np.sign(direction)) / D24_MAX

    return quantize


def depth_schemes(near: float = NEAR, far: float = FAR) -> list[DepthScheme]:
    """The schemes (a) to (d) of the study, plus reversed-Z in D24 for comparison."""
    # Standard: window depth d = (z_ndc + 1)/2 from viewport's depth range [0, 1]; far is d = 1.
    standard = viewport(0.0, 0.0, 1.0, 1.0) @ perspective(FOVY, ASPECT, near, far)
    # Reversed-Z, ZERO_TO_ONE: window depth = z_ndc, near at 1, far at 0 (docs/conformance.md R4).
    reversed_01 = perspective_reversed_z(FOVY, ASPECT, near, far)
    # Reversed-Z without glClipControl: GL's NDC z is 2·z_01 − 1, i.e. z_clip' = 2 z_clip − w.
    # The float32 value that loses the precision is this NDC z, computed by the divide: near
    # −1 its spacing is 2^-24, uniform, before the viewport's (z + 1)/2 can help.
    clip_gl_from_clip_01 = np.array(
        [[1.0, 0, 0, 0], [0, 1.0, 0, 0], [0, 0, 2.0, -1.0], [0, 0, 0, 1.0]]
    )
    reversed_gl = clip_gl_from_clip_01 @ reversed_01
    return [
        DepthScheme("(a) standard, float32", "float32", standard, _float32_toward(np.inf)),
        DepthScheme("(b) standard, D24 unorm", "d24", standard, _unorm24_toward(np.inf)),
        DepthScheme(
            "(c) reversed-Z, float32, ZERO_TO_ONE",
            "reversed_float32",
            reversed_01,
            _float32_toward(-np.inf),
        ),
        DepthScheme(
            "(d) reversed-Z, float32, NDC z in [-1, 1]",
            "reversed_gl_float32",
            reversed_gl,
            _float32_toward(-np.inf),
        ),
        DepthScheme(
            "(e) reversed-Z, D24 unorm", "reversed_d24", reversed_01, _unorm24_toward(-np.inf)
        ),
    ]


def depth_steps(scheme: DepthScheme, z: np.ndarray) -> np.ndarray:
    """The smallest separable eye-space depth difference Δz at each eye distance z.

    Args:
        scheme: the depth mapping and its format.
        z: (n,) eye distances (positive, along −z_view).

    Returns:
        (n,) Δz in the units of z.
    """
    points = np.stack([np.zeros_like(z), np.zeros_like(z), -z], axis=1)
    d = transform_points(scheme.stored_from_view, points)[:, 2]
    s, s_next = scheme.quantize(d)
    view_from_stored = inverse(scheme.stored_from_view)

    def distance(stored: np.ndarray) -> np.ndarray:
        back = np.stack([np.zeros_like(stored), np.zeros_like(stored), stored], axis=1)
        return -transform_points(view_from_stored, back)[:, 2]

    return np.abs(distance(s_next) - distance(s))


def d24_step_formula(z: np.ndarray, near: float = NEAR, far: float = FAR) -> np.ndarray:
    """First-order D24 step: Δz ≈ Δd / (dd/dz) = z²(f − n) / (f n (2^24 − 1)),
    from d = f(z − n) / ((f − n) z)."""
    return z**2 * (far - near) / (far * near * D24_MAX)


def depth_precision_study(out: pathlib.Path | None) -> dict[str, float]:
    """Part 3: sweep eye distance from near to far, print a few, chart all."""
    schemes = depth_schemes()
    # At exactly z = near, standard depth is 0 and the next float32 is the subnormal 1.4e-45:
    # its step, ~1e-47 m, is below what a difference of float64 distances can resolve, so the
    # sweep starts a hair beyond the near plane. It stops short of the far plane, where the
    # next stored value would lie outside the depth range.
    z = np.geomspace(NEAR * (1.0 + 1e-3), FAR, SWEEP_SAMPLES, endpoint=False)
    steps = {s.label: depth_steps(s, z) for s in schemes}
    at = np.array(PRINT_DISTANCES)
    steps_at = {s.label: depth_steps(s, at) for s in schemes}

    print(f"3. Depth precision, near = {NEAR:g}, far = {FAR:g}: the smallest separable Δz")
    print("   (brute force: quantize d(z), step to the next stored value, map both back to z)")
    for scheme in schemes:
        print(f"   {scheme.name}")
    print("   z".ljust(10) + "".join(f"{s.name[:3]:>12}" for s in schemes) + "   D24 formula")
    for i, zi in enumerate(PRINT_DISTANCES):
        row = f"   {zi:<7g}" + "".join(f"{steps_at[s.label][i]:>12.3e}" for s in schemes)
        print(row + f"{d24_step_formula(np.array(zi)):>14.3e}")
    print("   D24 formula: Δz ≈ z²(f − n) / (f n (2^24 − 1))")

    # (a) against (b). Window depth d >= 1/2 for z >= 2fn/(f + n); there float32's spacing is
    # 2^-24, the same as D24's 1/(2^24 − 1) to 6e-8, so the two resolve the same Δz. Below it
    # float32's exponent gives finer steps: its 8 exponent bits are spent right at the near
    # plane, where standard depth has resolution to spare already.
    crossover = 2.0 * FAR * NEAR / (FAR + NEAR)
    ratio = steps["float32"] / steps["d24"]
    beyond = z >= crossover
    worse = float(np.mean(ratio[beyond] > 1.0 + 1e-6))
    print(f"   (a)/(b): float32 is finer than D24 only for z < 2fn/(f + n) = {crossover:.5f} "
          f"(d < 1/2, {100 * np.mean(~beyond):.1f}% of the log sweep, up to "
          f"{1 / ratio.min():.0f}x);")  # fmt: skip
    print(f"            beyond it the ratio is {ratio[beyond].min():.7f} to "
          f"{ratio[beyond].max():.7f}: both step by 2^-24 in d. Float32 is worse than D24 "
          f"by more than 1e-6 at {100 * worse:.1f}% of the distances: nowhere.")  # fmt: skip

    rel = steps["reversed_float32"] / z
    rel_far_half = rel[z <= FAR / 2]
    rel_std = steps["float32"] / z
    print(
        f"   (c): Δz/z from {rel_far_half.min():.2e} to {rel_far_half.max():.2e} for "
        f"z <= far/2, roughly constant (Δz/z ≈ (ulp(d)/d)(1 − z/f), 2^-24 = {2**-24:.2e});"
    )
    print(
        f"        standard float32 spans {rel_std.min():.1e} to {rel_std.max():.1e}. "
        f"At z = {PRINT_DISTANCES[-1]:g} (c) is "
        f"{steps_at['float32'][-1] / steps_at['reversed_float32'][-1]:.0f}x finer than (a)."
    )
    gl_ratio = float(np.median(steps["reversed_gl_float32"] / steps["d24"]))
    d24_ratio = float(np.median(steps["reversed_d24"] / steps["d24"]))
    print(
        f"   (d): without glClipControl NDC z near −1 has uniform float32 spacing 2^-24, so "
        f"reversed-Z is only {1 / gl_ratio:.1f}x finer than D24 (median ratio {gl_ratio:.3f})."
    )
    print(
        f"   (e): reversed-Z in D24 equals standard D24 (median ratio {d24_ratio:.4f}): "
        "d_rev = 1 − d and unorm steps are uniform."
    )

    figures: dict[str, float] = {
        "near": NEAR,
        "far": FAR,
        "float32_d24_crossover": crossover,
        "float32_over_d24_min_beyond_crossover": float(ratio[beyond].min()),
        "float32_over_d24_max_beyond_crossover": float(ratio[beyond].max()),
        "float32_over_d24_min_below_crossover": float(ratio[~beyond].min()),
        "float32_worse_than_d24_fraction": worse,
        "reversed_float32_rel_min": float(rel_far_half.min()),
        "reversed_float32_rel_max": float(rel_far_half.max()),
        "float32_rel_min": float(rel_std.min()),
        "float32_rel_max": float(rel_std.max()),
        "reversed_gl_over_d24_median": gl_ratio,
        "reversed_d24_over_d24_median": d24_ratio,
    }
    for scheme in schemes:
        for zi, step in zip(PRINT_DISTANCES, steps_at[scheme.label], strict=True):
            figures[f"{scheme.label}_step_at_{zi:g}"] = float(step)
    if out is not None:
        named = {s.name: steps[s.label] for s in schemes}
        path = _chart_depth_precision(out, z, named, d24_step_formula(z))
        print(f"   chart: {path}")
    print()
    return figures


def _chart_depth_precision(
    out: pathlib.Path, z: np.ndarray, steps: dict[str, np.ndarray], d24_formula: np.ndarray
) -> pathlib.Path:
    """Δz and Δz/z against z, log-log, as ``out/depth_precision.png``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out.mkdir(parents=True, exist_ok=True)
    fig, (ax_step, ax_rel) = plt.subplots(1, 2, figsize=(12, 4.5))
    for name, step in steps.items():
        style = "--" if "D24" in name and "reversed" in name else "-"
        ax_step.loglog(z, step, style, label=name, linewidth=1.2)
        ax_rel.loglog(z, step / z, style, label=name, linewidth=1.2)
    ax_step.loglog(z, d24_formula, ":", color="black", label="z²(f−n)/(fn(2²⁴−1))")
    ax_step.set(xlabel="eye distance z", ylabel="smallest separable Δz",
                title=f"depth resolution, near={NEAR:g}, far={FAR:g}")  # fmt: skip
    ax_rel.set(xlabel="eye distance z", ylabel="Δz / z", title="relative resolution")
    ax_step.legend(fontsize=7)
    ax_step.grid(True, which="major", alpha=0.3)
    ax_rel.grid(True, which="major", alpha=0.3)
    fig.tight_layout()
    path = out / "depth_precision.png"
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def run(out: pathlib.Path | None) -> dict[str, float]:
    """Run the three parts; write the chart to ``out`` unless it is None.

    Returns:
        The printed key figures by name.
    """
    figures: dict[str, float] = {}
    figures |= perspective_matrix()
    figures |= point_journey()
    figures |= depth_precision_study(out)
    return figures


def main(argv: list[str] | None = None) -> int:
    return lesson_main("04", __doc__, run, argv)


if __name__ == "__main__":
    raise SystemExit(main())
