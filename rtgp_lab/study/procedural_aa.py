"""``rtgp study procedural-aa``: antialiasing a procedural pattern, error against cost and
distance.

The grazing ground plane of ``rtgp study texture-filtering`` (``ground_map``: pixel centre →
uv), its uv scaled by ``cells`` so that the pattern coordinate q = cells·uv has unit cells
(the texture study's checker of 8-texel squares for cells = 32). Two patterns:

    stripes   s(q) = 1 where fract(q_v) < ½: bands across the view, finer towards the horizon
    checker   c(q) = 1 on cells with ⌊q_u⌋ + ⌊q_v⌋ even

and the ways a shader computes them per pixel centre:

    step         the pattern itself, point-sampled (``procedural.stripe``, ``checker``)
    smoothstep   a fixed fuzz: 1 − smoothstep(¼ − fuzz, ¼ + fuzz, t), t = |fract(q_v + ¼) − ½|
                 the triangle wave whose level ¼ is both edges of the band
    aastep       the same with the fuzz from the quad's derivatives: 1 − aastep(¼, t, dFdx t,
                 dFdy t) (the notes' aastep, widths 0.7·‖∇t‖)
    box filter   the exact box filter of the pattern over w = fwidth(q) per axis
                 (``procedural.filtered_stripe``, ``filtered_checker``)

Derivatives are GL's: differences inside 2 × 2 quads along the fragment's row and column, as
llvmpipe's dFdx and dFdy compute them (``procedural.derivatives``).
The reference is 64× supersampling: the mean of the point-sampled pattern at an 8 × 8 grid
inside each pixel (the box over the pixel). Error: RMSE in unorm8 steps (×255), over all
pixels and per distance band (rows from the bottom: near, mid, far, horizon quarter); a
method fails in a band when its RMSE there exceeds FAIL_RMSE. Time: median of ``repeats``
runs per pixel, derivatives included.

Theory: step aliases once a cell is smaller than a pixel, exactly like NEAREST on a texture;
a fixed fuzz is too wide near the camera and too narrow far away; aastep follows the pixel's
footprint and removes the jaggies, but a smoothstep cannot average several bands, so where
a band is thinner than a pixel it still aliases (its output stays near 0 or 1 instead of
the ½ the pixel sees); the box filter tends to the mean and is the closest, its error left
by the axis-aligned box that stands in for the pixel's slanted footprint.
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from rtgp_lab.procedural import (
    aastep,
    checker,
    derivatives,
    filtered_checker,
    filtered_stripe,
    fract,
    fwidth,
    smoothstep,
    stripe,
)
from rtgp_lab.study.figures import report, save_figure
from rtgp_lab.study.textplot import loglog
from rtgp_lab.study.texture_filtering import ground_map

FAIL_RMSE = 20.0  # unorm8 steps: a band with more error than this "fails"
BANDS = ("near", "mid", "far", "horizon")
FUZZ = 0.05

Uv = Callable[[np.ndarray, np.ndarray], np.ndarray]


@dataclass(frozen=True)
class AaSettings:
    """width, height: frame in pixels; cells: pattern cells per uv unit; repeats: timed runs."""

    width: int = 160
    height: int = 120
    cells: float = 32.0
    repeats: int = 3


def pattern_map(width: int, height: int, cells: float) -> Uv:
    """q(px, py) (n, 2): the pattern coordinate at pixel positions (y up)."""
    m = ground_map(width, height)

    def q(px: np.ndarray, py: np.ndarray) -> np.ndarray:
        h = [m[r, 0] * px + m[r, 1] * py + m[r, 2] for r in range(3)]
        return cells * np.stack([h[0] / h[2], h[1] / h[2]], axis=-1)

    return q


def triangle(qv: np.ndarray) -> np.ndarray:
    """|fract(q_v + ¼) − ½|: a triangle wave whose level ¼ is both edges of the stripe."""
    return np.abs(fract(qv + 0.25) - 0.5)


def stripe_methods(q: Uv) -> dict[str, Callable[[np.ndarray, np.ndarray], np.ndarray]]:
    """name -> f(x, y) (F,) for the stripes, evaluated at pixel centres of pixels x, y."""

    def at(x: np.ndarray, y: np.ndarray) -> np.ndarray:
        return q(x + 0.5, y + 0.5)

    def step_(x: np.ndarray, y: np.ndarray) -> np.ndarray:
        return stripe(at(x, y)[:, 1])

    def fuzz(x: np.ndarray, y: np.ndarray) -> np.ndarray:
        return 1.0 - smoothstep(0.25 - FUZZ, 0.25 + FUZZ, triangle(at(x, y)[:, 1]))

    def aa(x: np.ndarray, y: np.ndarray) -> np.ndarray:
        t = triangle(at(x, y)[:, 1])
        dx, dy = derivatives(x, y, lambda px, py: triangle(q(px, py)[:, 1]))
        return 1.0 - aastep(0.25, t, dx, dy)

    def box(x: np.ndarray, y: np.ndarray) -> np.ndarray:
        dx, dy = derivatives(x, y, lambda px, py: q(px, py)[:, 1])
        return filtered_stripe(at(x, y)[:, 1], fwidth(dx, dy))

    return {"step": step_, "smoothstep": fuzz, "aastep": aa, "box filter": box}


def checker_methods(q: Uv) -> dict[str, Callable[[np.ndarray, np.ndarray], np.ndarray]]:
    """name -> f(x, y) for the checker: point-sampled and box-filtered."""

    def step_(x: np.ndarray, y: np.ndarray) -> np.ndarray:
        c = q(x + 0.5, y + 0.5)
        return checker(c[:, 0], c[:, 1])

    def box(x: np.ndarray, y: np.ndarray) -> np.ndarray:
        c = q(x + 0.5, y + 0.5)
        du = derivatives(x, y, lambda px, py: q(px, py)[:, 0])
        dv = derivatives(x, y, lambda px, py: q(px, py)[:, 1])
        return filtered_checker(c[:, 0], c[:, 1], fwidth(*du), fwidth(*dv))

    return {"step": step_, "box filter": box}


def supersampled(pattern: Callable[[np.ndarray], np.ndarray], q: Uv, x: np.ndarray,
                 y: np.ndarray, n: int = 8) -> np.ndarray:  # fmt: skip
    """(F,) mean of ``pattern(q)`` over an n × n grid inside each pixel."""
    acc = np.zeros(len(x))
    for sy in range(n):
        for sx in range(n):
            acc += pattern(q(x + (sx + 0.5) / n, y + (sy + 0.5) / n))
    return acc / (n * n)


def measure(settings: AaSettings = AaSettings()) -> dict[str, Any]:
    """Error (overall, per band), failures and time of every method on both patterns."""
    w, h = settings.width, settings.height
    q = pattern_map(w, h, settings.cells)
    y, x = np.mgrid[0:h, 0:w]
    x, y = x.reshape(-1), y.reshape(-1)
    bands = np.minimum(y * 4 // h, 3)
    refs = {
        "stripes": supersampled(lambda c: stripe(c[:, 1]), q, x, y),
        "checker": supersampled(lambda c: checker(c[:, 0], c[:, 1]), q, x, y),
    }
    patterns: dict[str, Any] = {}
    for pname, methods in (("stripes", stripe_methods(q)), ("checker", checker_methods(q))):
        rows = {}
        for name, f in methods.items():
            times = []
            value = np.zeros(0)
            for _ in range(max(1, settings.repeats)):
                start = time.perf_counter()
                value = f(x, y)
                times.append(time.perf_counter() - start)
            err = 255.0 * (value - refs[pname])
            band_rmse = [float(np.sqrt(np.mean(err[bands == b] ** 2))) for b in range(4)]
            rows[name] = {
                "rmse": float(np.sqrt(np.mean(err**2))),
                "rmse_bands": band_rmse,
                "fails_in": [BANDS[b] for b in range(4) if band_rmse[b] > FAIL_RMSE],
                "ns_per_pixel": 1e9 * statistics.median(times) / len(x),
            }
        patterns[pname] = rows
    dx, dy = derivatives(x, y, lambda px, py: q(px, py)[:, 1])
    periods = fwidth(dx, dy)
    return {
        "settings": {"width": w, "height": h, "cells": settings.cells,
                     "repeats": settings.repeats},
        "patterns": patterns,
        "periods_per_pixel": [float(np.median(periods[bands == b])) for b in range(4)],
    }  # fmt: skip


def format_table(result: dict[str, Any]) -> str:
    s = result["settings"]
    lines = [
        f"procedural antialiasing on a grazing plane ({s['width']}x{s['height']}, "
        f"vs 64x supersampling; RMSE in unorm8 steps; fails: band RMSE > {FAIL_RMSE:g})",
        f"{'pattern':<8} {'method':<11} {'RMSE':>7} " + " ".join(f"{b:>7}" for b in BANDS)
        + f" {'ns/px':>7}  fails in",
    ]  # fmt: skip
    for pname, rows in result["patterns"].items():
        for name, r in rows.items():
            bands = " ".join(f"{v:7.2f}" for v in r["rmse_bands"])
            fails = ", ".join(r["fails_in"]) or "-"
            lines.append(f"{pname:<8} {name:<11} {r['rmse']:7.2f} {bands} "
                         f"{r['ns_per_pixel']:7.0f}  {fails}")  # fmt: skip
    per = ", ".join(f"{b} {p:.2g}" for b, p in zip(BANDS, result["periods_per_pixel"],
                                                  strict=True))  # fmt: skip
    lines.append(f"stripe periods per pixel (median fwidth of q_v): {per}; the reference "
                 "resolves up to ~4")  # fmt: skip
    rows = result["patterns"]["stripes"]
    symbols = {"step": "s", "smoothstep": "f", "aastep": "a", "box filter": "b"}
    lines += [
        "",
        f"stripes: RMSE by distance band (1 near .. 4 horizon; fails above {FAIL_RMSE:g})",
    ]
    lines.append(loglog(
        {n: ([1, 2, 3, 4], r["rmse_bands"]) for n, r in rows.items()}, symbols,
        failed={n: [e > FAIL_RMSE for e in r["rmse_bands"]] for n, r in rows.items()},
        width=56, height=10, x_label="band", y_label="RMSE", failed_at_value=True,
    ))  # fmt: skip
    fails = ", ".join(f"{n} ({', '.join(r['fails_in'])})" for n, r in rows.items()
                      if r["fails_in"])  # fmt: skip
    lines += ["", f"stripes: ns/pixel against RMSE; failing (band RMSE > {FAIL_RMSE:g}): {fails}"]
    lines.append(loglog(
        {n: ([r["ns_per_pixel"]], [r["rmse"]]) for n, r in rows.items()}, symbols,
        failed={n: [bool(r["fails_in"])] for n, r in rows.items()},
        width=56, height=10, x_label="ns/pixel", y_label="RMSE", failed_at_value=True,
    ))  # fmt: skip
    return "\n".join(lines)


def chart(result: dict[str, Any], out: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out.mkdir(parents=True, exist_ok=True)
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    cost = axes[0]
    for k, (pname, rows) in enumerate(result["patterns"].items()):
        by_band = axes[1 + k]
        for name, r in rows.items():
            label = f"{pname} {name}"
            cost.scatter(r["ns_per_pixel"], r["rmse"], marker="x" if r["fails_in"] else "o",
                         label=label)  # fmt: skip
            cost.annotate(label, (r["ns_per_pixel"], r["rmse"]), fontsize=7)
            by_band.plot(BANDS, r["rmse_bands"], marker="o", label=name)
            for b, v in enumerate(r["rmse_bands"]):
                if v > FAIL_RMSE:
                    by_band.scatter(b, v, marker="x", color="red", s=70, zorder=3)
        by_band.axhline(FAIL_RMSE, color="grey", linewidth=0.8)
        by_band.set(ylabel="RMSE vs 64x SSAA (unorm8 steps)",
                    title=f"{pname}: error by distance (× = fails)")  # fmt: skip
        by_band.legend(fontsize=8)
    cost.set(xlabel="ns per pixel (numpy, derivatives included)",
             ylabel="RMSE (unorm8 steps)",
             title="error against cost (× = fails somewhere)")  # fmt: skip
    fig.tight_layout()
    return save_figure(fig, out / "procedural_aa.png")


def run(out: Path | None, settings: AaSettings = AaSettings()) -> dict[str, Any]:
    """Measure, print the table, write the chart to ``out`` (unless None); the results."""
    return report(measure(settings), format_table, chart, out)
