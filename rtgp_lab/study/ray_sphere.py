"""``rtgp study ray-sphere``: how far from a sphere can each ray/sphere form be trusted?

For distance/radius ratios D/r = 10^(k/4), k = 1..32 (about 1.8 to 1e8), and for float32 and
float64: ``rays`` random rays from near the origin aimed at a unit sphere at distance D, with
an impact parameter up to 0.9 r. Each form (algebraic, geometric, stable; geometry/rays.py)
computes t in that precision; the reference t* is computed from the same (rounded) inputs
with 80-digit decimals. The error is that of the hit point relative to the radius,
|t − t*|·|d|/r (a false miss counts as inf); the table shows the median over the rays.

Theory: the algebraic discriminant b² − 4ac and the geometric m² = l² − s² are differences of
numbers of size (D/r)² r², so their error is ~ε·(D/r)²: the hit point is off by 1% of the
radius once D/r ≈ √(0.01/ε) (≈ 290 in float32, ≈ 6.7e6 in float64). The stable form builds
the perpendicular as a vector and takes the roots by q = s + sign(s)√h²; its error is
~ε·D/r, which is the precision of the coordinates themselves. Rays whose rounded inputs miss
the sphere exactly (float32 beyond D/r ≈ 1/ε) are left out and counted.
"""

from __future__ import annotations

import decimal
import math
from dataclasses import dataclass
from decimal import Decimal
from pathlib import Path
from typing import Any

import numpy as np

from rtgp_lab.geometry.rays import ray_sphere_algebraic, ray_sphere_geometric, ray_sphere_stable
from rtgp_lab.study.figures import report, save_figure

FORMS = {
    "algebraic": ray_sphere_algebraic,
    "geometric": ray_sphere_geometric,
    "stable": ray_sphere_stable,
}
PRECISIONS: dict[str, type[np.floating[Any]]] = {"float32": np.float32, "float64": np.float64}
FAIL_ERROR = 0.01  # a hit point off by 1% of the radius "fails"


@dataclass(frozen=True)
class RaySphereSettings:
    """rays: rays per ratio and precision; quarter_decades: ratios 10^(k/4), k = 1..this."""

    rays: int = 64
    quarter_decades: int = 32
    seed: int = 0


def _exact_t(
    o: np.ndarray, d: np.ndarray, c: np.ndarray, r: float
) -> tuple[Decimal, Decimal] | None:
    """(t*, |d|) in 80-digit decimals from the exact values of the float inputs, or None."""
    with decimal.localcontext() as ctx:
        ctx.prec = 80
        od = [Decimal(float(x)) for x in o]
        dd = [Decimal(float(x)) for x in d]
        cd = [Decimal(float(x)) for x in c]
        rd = Decimal(float(r))
        f = [a - b for a, b in zip(od, cd, strict=True)]
        zero = Decimal(0)
        a = sum((x * x for x in dd), zero)
        b = sum((x * y for x, y in zip(f, dd, strict=True)), zero)
        cc = sum((x * x for x in f), zero) - rd * rd
        disc = b * b - a * cc
        if disc < 0:
            return None
        t = (-b - disc.sqrt()) / a
        if t < 0:
            t = (-b + disc.sqrt()) / a
        return (t, a.sqrt()) if t >= 0 else None


def _rays(ratio: float, n: int, rng: np.random.Generator) -> tuple[np.ndarray, ...]:
    """Origins in the unit cube, unit spheres at distance ``ratio``, directions through them."""
    u = rng.normal(size=(n, 3))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    w = np.cross(u, rng.normal(size=(n, 3)))
    w /= np.linalg.norm(w, axis=1, keepdims=True)
    o = rng.uniform(-1.0, 1.0, (n, 3))
    c = o + ratio * u
    d = c + rng.uniform(0.0, 0.9, (n, 1)) * w - o
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    return o, d, c, np.ones(n)


def measure(settings: RaySphereSettings = RaySphereSettings()) -> dict[str, Any]:
    """The sweep: ratios, per precision and form the median error, valid ray counts."""
    rng = np.random.default_rng(settings.seed)
    ratios = [10.0 ** (k / 4) for k in range(1, settings.quarter_decades + 1)]
    errors: dict[str, dict[str, list[float]]] = {p: {f: [] for f in FORMS} for p in PRECISIONS}
    valid: dict[str, list[int]] = {p: [] for p in PRECISIONS}
    for pname, dtype in PRECISIONS.items():
        for ratio in ratios:
            o, d, c, r = (x.astype(dtype) for x in _rays(ratio, settings.rays, rng))
            refs = [_exact_t(o[i], d[i], c[i], float(r[i])) for i in range(len(o))]
            keep = [i for i, ref in enumerate(refs) if ref is not None]
            valid[pname].append(len(keep))
            for fname, form in FORMS.items():
                t = form(o, d, c, r, dtype=dtype)
                errs = []
                for i in keep:
                    t_ref, length = refs[i]  # type: ignore[misc]
                    if not np.isfinite(t[i]):
                        errs.append(math.inf)
                        continue
                    err = abs(Decimal(float(t[i])) - t_ref) * length / Decimal(float(r[i]))
                    errs.append(float(err))
                errors[pname][fname].append(float(np.median(errs)) if errs else math.nan)
    thresholds = {p: {f: _threshold(ratios, errors[p][f]) for f in FORMS} for p in PRECISIONS}
    eps = {p: float(np.finfo(t).eps) for p, t in PRECISIONS.items()}
    predicted = {p: math.sqrt(FAIL_ERROR / eps[p]) for p in PRECISIONS}
    slopes = {p: {f: _slope(ratios, errors[p][f], eps[p]) for f in FORMS} for p in PRECISIONS}
    return {
        "ratios": ratios,
        "median_error": errors,
        "valid_rays": valid,
        "threshold": thresholds,
        "predicted_threshold": predicted,
        "slope": slopes,
    }


def _slope(ratios: list[float], errors: list[float], eps: float) -> float:
    """The log-log slope of error against D/r where it is measurable and not yet failed
    (100ε < error < 1%): 2 for the cancelling forms, 1 for the stable one."""
    x, y = np.log10(ratios), np.log10(np.asarray(errors))
    ok = (np.asarray(errors) > 100 * eps) & (np.asarray(errors) < FAIL_ERROR)
    if ok.sum() < 3:
        return math.nan
    return float(np.polyfit(x[ok], y[ok], 1)[0])


def _threshold(ratios: list[float], errors: list[float]) -> float:
    """The first sampled D/r whose median error exceeds FAIL_ERROR (inf if none)."""
    for ratio, err in zip(ratios, errors, strict=True):
        if err > FAIL_ERROR:
            return ratio
    return math.inf


def format_table(result: dict[str, Any]) -> str:
    """The terminal table: one row per ratio, median error per precision and form."""
    forms = list(FORMS)
    head = "   D/r    " + "".join(f"{p + ' ' + f:>20}" for p in PRECISIONS for f in forms)
    lines = ["Ray/sphere: median |Δ hit point| / r", head]
    for i, ratio in enumerate(result["ratios"]):
        cells = []
        for p in PRECISIONS:
            for f in forms:
                e = result["median_error"][p][f][i]
                cells.append(f"{'miss' if math.isinf(e) else f'{e:.2e}':>20}")
        lines.append(f"{ratio:10.3g}" + "".join(cells))
    lines.append("")
    for p in PRECISIONS:
        th = result["threshold"][p]
        measured = ", ".join(f"{f} {th[f]:.3g}" for f in forms)
        slopes = ", ".join(f"{f} {result['slope'][p][f]:.2f}" for f in forms)
        lines.append(
            f"{p}: first D/r with error > 1% of r: {measured}; "
            f"theory √(0.01/ε) = {result['predicted_threshold'][p]:.3g} (up to a "
            "factor of order 1)"
        )
        lines.append(f"{p}: log-log slope of error vs D/r: {slopes} (theory 2, 2, 1)")
    return "\n".join(lines)


def chart(result: dict[str, Any], out: Path) -> Path:
    """Log-log chart of median error against D/r, as ``out/ray_sphere.png``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out.mkdir(parents=True, exist_ok=True)
    fig, ax = plt.subplots(figsize=(8, 5))
    ratios = np.array(result["ratios"])
    styles = {"float32": "-", "float64": "--"}
    for p in PRECISIONS:
        for f in FORMS:
            e = np.array(result["median_error"][p][f])
            ax.loglog(ratios, np.minimum(e, 1e3), styles[p], marker=".", label=f"{f} {p}")
    ax.axhline(FAIL_ERROR, color="grey", linewidth=0.8)
    ax.set(
        xlabel="distance / radius",
        ylabel="median |Δ hit point| / radius (misses drawn at 1e3)",
        title="Ray/sphere: catastrophic cancellation of the algebraic form",
    )
    ax.legend(fontsize=8)
    fig.tight_layout()
    path = out / "ray_sphere.png"
    return save_figure(fig, path)


def run(out: Path | None, settings: RaySphereSettings = RaySphereSettings()) -> dict[str, Any]:
    """Measure, print the table, write the chart to ``out`` (unless None); the results."""
    return report(measure(settings), format_table, chart, out)
