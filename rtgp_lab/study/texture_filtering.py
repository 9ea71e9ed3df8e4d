"""``rtgp study texture-filtering``: error against time for the texture filters.

A grazing checkerboard: a ground plane seen from 1.5 units up, the projective map
uv = (M·(x + ½, y + ½, 1)).xy / (...).z from pixel centres to texture coordinates (the plane
repeats a 256 × 256 checker of 8-texel squares; at the horizon one pixel covers hundreds of
texels). For each filter, ``sample`` (texture/sample.py) runs on every pixel with per-quad
derivatives (texture/quad.py), and its result is compared with a 16× supersampled
reference: the mean of NEAREST lookups of level 0 at a 4 × 4 grid of positions inside each
pixel (a box filter over the pixel, the image a perfect camera would record).

    error  RMSE over pixels of the luminance, in unorm8 steps (×255); also per distance band
           (image rows from the bottom: near, middle, far, horizon quarter)
    time   median of ``repeats`` runs of ``sample`` (no JIT here: plain numpy), the first
           run reported apart

Theory: without mipmaps NEAREST and LINEAR point-sample a signal far above the pixel's
Nyquist rate, so far rows alias (error ~ the checker's contrast / √2 once a pixel spans
several squares); trilinear filtering removes the aliasing but blurs along the short axis
of the footprint because λ follows the longer one (ρ = max); anisotropic probes along the
major axis keep λ at log2(P_max/N) and recover detail until N hits the cap. llvmpipe's
EWA (``texture/ewa.py``) takes λ from the minor axis without a cap and averages every texel
inside the footprint's ellipse with Gaussian weights exp(−2r²): it never aliases (better
than trilinear toward the horizon) but it is blurrier than the pixel's box, since its
ellipse is the image of the unit circle around the pixel (2 px across, σ ≈ ½ px against
the box's 0.29 px) widened by a texel, so near the camera its error is the largest of
the mipmapped filters. Its cost is the texels in the ellipse, ~P_max/P_min per pixel
(hundreds at the horizon). Times are not comparable across rows: EWA is a numba kernel,
the others numpy.
"""

from __future__ import annotations

import statistics
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from rtgp_lab.study.figures import report, save_figure
from rtgp_lab.texture.image import Texture
from rtgp_lab.texture.quad import quad_derivatives
from rtgp_lab.texture.sample import sample
from rtgp_lab.texture.sampler import Sampler

#: The filters compared, in chart order.
METHODS: dict[str, Sampler] = {
    "nearest": Sampler(mag_filter="nearest", min_filter="nearest"),
    "bilinear": Sampler(mag_filter="linear", min_filter="linear"),
    "trilinear": Sampler(mag_filter="linear", min_filter="linear_mipmap_linear"),
    "anisotropic x4": Sampler(
        min_filter="linear_mipmap_linear", max_anisotropy=4.0, aniso_filter="probes"
    ),
    "anisotropic x16": Sampler(
        min_filter="linear_mipmap_linear", max_anisotropy=16.0, aniso_filter="probes"
    ),
    "ewa llvmpipe": Sampler(min_filter="linear_mipmap_linear", max_anisotropy=16.0),
}


@dataclass(frozen=True)
class FilteringSettings:
    """width, height: frame in pixels; repeats: timed runs; size, square: the checker."""

    width: int = 160
    height: int = 120
    repeats: int = 3
    size: int = 256
    square: int = 8


def checker_texture(size: int, square: int) -> Texture:
    i, j = np.meshgrid(np.arange(size), np.arange(size))
    img = np.where(((i // square) + (j // square)) % 2 == 0, 255, 0).astype(np.uint8)
    return Texture.from_array(img)


def ground_map(width: int, height: int) -> np.ndarray:
    """(3, 3) M: pixel centre (y up) → homogeneous uv of a ground plane up to the horizon.

    A camera 1.5 units above the plane looking along it (horizon just above the top row);
    the plane is 16 × 16 checker repeats per 64 units.
    """
    f = 0.5 * height  # focal length in pixels (90° vertical field of view)
    cx, cy = 0.5 * width, 1.02 * height  # horizon slightly above the frame
    eye_h, scale = 1.5, 16.0 / 64.0
    # A ground point at depth z projects to y = cy − f·eye_h/z and x = cx + f·X/z, so
    # 1/z = (cy − y)/(f·eye_h) and X = (x − cx)·z/f; uv = scale·(X, z), i.e. with
    # h = (scale·eye_h·(x − cx), scale·eye_h·f, cy − y): uv = h.xy / h.z.
    k = scale * eye_h
    return np.array([[k, 0.0, -k * cx], [0.0, 0.0, k * f], [0.0, -1.0, cy]])


def _uv(m: np.ndarray, px: np.ndarray, py: np.ndarray) -> np.ndarray:
    h = [m[r, 0] * px + m[r, 1] * py + m[r, 2] for r in range(3)]
    return np.stack([h[0] / h[2], h[1] / h[2]], axis=-1)


def reference(tex: Texture, m: np.ndarray, width: int, height: int) -> np.ndarray:
    """(H, W) luminance, y up: mean of 16 NEAREST level-0 lookups per pixel (4 × 4 grid)."""
    y, x = np.mgrid[0:height, 0:width].astype(np.float64)
    level = tex.texels(0)[..., 0]
    acc = np.zeros((height, width))
    for sy in range(4):
        for sx in range(4):
            uv = _uv(m, x + (sx + 0.5) / 4, y + (sy + 0.5) / 4)
            i = np.mod(np.floor(uv[..., 0] * tex.width).astype(np.int64), tex.width)
            j = np.mod(np.floor(uv[..., 1] * tex.height).astype(np.int64), tex.height)
            acc += level[j, i]
    return acc / 16.0


def measure(settings: FilteringSettings = FilteringSettings()) -> dict[str, Any]:
    """Error (RMSE, unorm8 steps, overall and per band) and time of every method."""
    w, h = settings.width, settings.height
    tex = checker_texture(settings.size, settings.square)
    m = ground_map(w, h)
    ref = reference(tex, m, w, h)
    y, x = np.mgrid[0:h, 0:w]
    x, y = x.reshape(-1), y.reshape(-1)
    uv = _uv(m, x + 0.5, y + 0.5)

    def uv_at(piece: np.ndarray, px: np.ndarray, py: np.ndarray) -> np.ndarray:
        return _uv(m, px, py)

    derivs, _ = quad_derivatives(x, y, np.zeros_like(x), uv_at)
    bands = np.minimum(y * 4 // h, 3)
    results: dict[str, Any] = {}
    for name, sampler in METHODS.items():
        times = []
        first = 0.0
        rgba = np.zeros((0, 4))
        for k in range(settings.repeats + 1):
            start = time.perf_counter()
            rgba = sample(tex, sampler, uv, derivs).rgba
            elapsed = time.perf_counter() - start
            if k == 0:
                first = elapsed
            else:
                times.append(elapsed)
        err = (rgba[:, 0] - ref[y, x]) * 255.0
        results[name] = {
            "rmse": float(np.sqrt(np.mean(err**2))),
            "rmse_bands": [float(np.sqrt(np.mean(err[bands == b] ** 2))) for b in range(4)],
            "time_s": statistics.median(times),
            "first_call_s": first,
        }
    return {
        "settings": {"width": w, "height": h, "repeats": settings.repeats,
                     "size": settings.size, "square": settings.square},
        "methods": results,
        "pixels": w * h,
    }  # fmt: skip


def format_table(result: dict[str, Any]) -> str:
    lines = [
        f"texture filtering on a grazing checkerboard ({result['settings']['width']}x"
        f"{result['settings']['height']}, vs 16x supersampling; error = RMSE in unorm8 steps)",
        f"{'method':<16} {'RMSE':>7} {'near':>7} {'mid':>7} {'far':>7} {'horizon':>8} "
        f"{'time ms':>9}",
    ]
    for name, r in result["methods"].items():
        b = r["rmse_bands"]
        lines.append(
            f"{name:<16} {r['rmse']:7.2f} {b[0]:7.2f} {b[1]:7.2f} {b[2]:7.2f} {b[3]:8.2f} "
            f"{1e3 * r['time_s']:9.2f}"
        )
    return "\n".join(lines)


def chart(result: dict[str, Any], out: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out.mkdir(parents=True, exist_ok=True)
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4))
    for name, r in result["methods"].items():
        ax.scatter(1e3 * r["time_s"], r["rmse"], label=name)
        ax.annotate(name, (1e3 * r["time_s"], r["rmse"]), fontsize=8)
        bx.plot(["near", "mid", "far", "horizon"], r["rmse_bands"], marker="o", label=name)
    ax.set(xlabel="time per frame of samples (ms)", ylabel="RMSE vs 16x SSAA (unorm8 steps)",
           title="error against time")  # fmt: skip
    bx.set(ylabel="RMSE (unorm8 steps)", title="error by distance band")
    bx.legend(fontsize=8)
    fig.tight_layout()
    path = out / "texture_filtering.png"
    return save_figure(fig, path)


def run(out: Path | None, settings: FilteringSettings = FilteringSettings()) -> dict[str, Any]:
    """Measure, print the table, write the chart into ``out`` (None: print only)."""
    return report(measure(settings), format_table, chart, out)
