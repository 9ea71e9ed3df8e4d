"""``rtgp study ao``: SSAO against ray-cast ambient occlusion, error against time.

The scene (``ao_scene``): a floor, a back wall, two boxes and a sphere, one box cut by the
image's left edge. It is drawn deferred through the pipeline; SSAO (``gi/ao.py``) reads the
frame's depth buffer and the G-buffer's normals (turned into view space); the truth is
ray-cast AO (``gi/ao.py``, BVH over the scene's triangles) at the G-buffer's world
positions and normals with ``truth_rays`` rays and the same distance R as SSAO's radius.

For each radius R and kernel size K: the mean |SSAO − AO| over the covered pixels, and apart
in two bands where SSAO is known to fail:

    halo band     covered pixels within ``band`` pixels of a depth discontinuity (view z
                  jumps by more than R between 4-neighbours)
    off-screen    pixels at least OFF_SCREEN_AO of whose truth rays hit geometry outside
                  the view (their hit points project off the image): occluders the depth
                  buffer does not hold, which SSAO misses

and the time of one SSAO image (the best of ``repeats``; the JIT compile excluded). Ray-cast
AO with fewer rays is charted the same way (error against the truth, time), the cost of the
truth itself. A configuration fails (×) in a band whose error is over twice the error
elsewhere and above FAIL_ERROR: there the failure dominates what the eye sees.

What it shows (128 × 96, 256 truth rays; times on a shared 2-core machine): SSAO costs
10–70 ms an image, ray-cast AO 0.5–2.6 s (30–100× more), and ray-cast AO's error falls as
1/√rays (R = 0.5: 0.023, 0.009, 0.003 at 4, 16, 64 rays). SSAO's error does not fall with K
(R = 0.5: 0.041 at K = 4, 0.031–0.034 from 8 to 64): it is bias, not noise. The kernel
crowds towards p (scale lerp(0.1, 1, (i/K)²)), so SSAO measures occlusion nearer than R and
reads creases lighter than the truth, and its volume measure is not the cosine-weighted one.
The halo band's error is 2–5× the rest's at every K (R = 0.5: 0.071–0.077 against
0.026–0.037), and at R = 1 it is over 0.15 (marked ×). Where a pixel's occluders are outside
the view (the box the left edge cuts; ≥ 5 % of the truth's rays hit off-screen geometry)
SSAO cannot see them at all: that band's error is 0.23–0.28 at every R and K, 4–20× the
rest's, and every configuration fails there (×).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from rtgp_lab.gi.ao import SsaoSettings, raycast_ao, ssao
from rtgp_lab.spatial.bvh import BVH
from rtgp_lab.study.figures import report, save_figure
from rtgp_lab.study.textplot import loglog
from rtgp_lab.study.timing import timed

#: Mean |error| of the halo band above which (and above twice the rest's) a config fails.
FAIL_ERROR = 0.1
#: The share of a pixel's truth rays hitting off-screen geometry that puts it in that band.
OFF_SCREEN_AO = 0.05


def ao_scene() -> dict[str, Any]:
    """The study's scene as a scene dict (``load_scene`` takes it)."""
    lambert = {"shading": "oren_nayar", "roughness": 0.0, "color": [0.8, 0.8, 0.8]}
    return {
        "name": "ao",
        "camera": {
            "eye": [0.6, 2.2, 5.2],
            "target": [0.0, 0.5, 0.0],
            "fovy": 45.0,
            "aspect": 4.0 / 3.0,
            "near": 0.5,
            "far": 30.0,
        },
        "state": {"cull": "back"},
        "light": [{"kind": "directional", "direction": [-0.3, -1.0, -0.4]}],
        "mesh": [
            {"name": "floor", "primitive": "plane", "size": [10.0, 10.0], "material": lambert},
            {
                "name": "wall",
                "primitive": "plane",
                "size": [10.0, 4.0],
                "rotate": [1.0, 0.0, 0.0, 90.0],
                "translate": [0.0, 2.0, -1.5],
                "material": lambert,
            },
            {
                "name": "box",
                "primitive": "cube",
                "size": 1.0,
                "translate": [0.3, 0.5, -0.4],
                "rotate": [0.0, 1.0, 0.0, 25.0],
                "material": lambert,
            },
            {
                "name": "edge_box",
                "primitive": "cube",
                "size": 1.2,
                "translate": [-3.0, 0.6, 0.2],
                "material": lambert,
            },
            {
                "name": "ball",
                "primitive": "icosphere",
                "subdivisions": 3,
                "radius": 0.45,
                "translate": [1.3, 0.45, 0.9],
                "normals": "auto",
                "material": lambert,
            },
        ],
    }


@dataclass(frozen=True, eq=False)
class AoBuffers:
    """What AO needs of a frame, images y up (row 0 = bottom).

    Attributes:
        depth: (H, W) window depth (1 where nothing was drawn).
        view_normal: (H, W, 3) unit view-space normals (0 where nothing was drawn).
        position, normal: (P, 3) world position and unit normal of the covered pixels.
        pixel: (P,) their index y·W + x; covered: (H, W) bool.
        clip_from_view: (4, 4); view_z: (H, W) view-space z (−inf where nothing was drawn).
        clip_from_world: (4, 4) the camera's whole projection.
        bvh: the scene's triangles in world space.
    """

    depth: np.ndarray
    view_normal: np.ndarray
    position: np.ndarray
    normal: np.ndarray
    pixel: np.ndarray
    covered: np.ndarray
    clip_from_view: np.ndarray
    view_z: np.ndarray
    clip_from_world: np.ndarray
    bvh: BVH


def ao_buffers(scene_dict: dict[str, Any], width: int, height: int) -> AoBuffers:
    """Render ``scene_dict`` deferred and gather the depth, normals and positions."""
    from rtgp_lab.pipeline.frame import render
    from rtgp_lab.scene.load import load_scene

    scene = load_scene(scene_dict)
    frame = render(scene, width, height, deferred=True)
    g = frame.gbuffer
    depth = np.ascontiguousarray(frame.depth[::-1], dtype=np.float64)
    normal = g.normal / np.linalg.norm(g.normal, axis=1, keepdims=True)
    view_from_world = scene.camera.view_from_world
    view_normal = np.zeros((height, width, 3))
    view_normal.reshape(-1, 3)[g.pixel] = normal @ view_from_world[:3, :3].T
    view_z = np.full((height, width), -np.inf)
    pos_h = np.c_[g.position, np.ones(len(g.position))] @ view_from_world.T
    view_z.reshape(-1)[g.pixel] = pos_h[:, 2]
    covered = np.zeros((height, width), dtype=bool)
    covered.reshape(-1)[g.pixel] = True
    tris = []
    for mesh in scene.meshes:
        m = np.asarray(mesh.world_from_model, dtype=np.float64)
        p = np.asarray(mesh.positions, dtype=np.float64)[:, :3] @ m[:3, :3].T + m[:3, 3]
        tris.append(p[np.asarray(mesh.indices, dtype=np.int64).reshape(-1, 3)])
    bvh = BVH.from_triangles(np.concatenate(tris))
    clip_from_view = np.asarray(scene.camera.clip_from_view, dtype=np.float64)
    return AoBuffers(depth, view_normal, g.position, normal, g.pixel, covered, clip_from_view,
                     view_z, clip_from_view @ view_from_world, bvh)  # fmt: skip


def off_screen_share(hit_points: np.ndarray, clip_from_world: np.ndarray) -> np.ndarray:
    """(n,) the share of each point's rays whose hit point (n, k, 3) projects outside the
    image (|x_ndc| > 1 or |y_ndc| > 1 or behind the eye); escaped rays (NaN) count as 0."""
    h = hit_points @ clip_from_world[:3, :3].T + clip_from_world[:3, 3]
    w = hit_points @ clip_from_world[3, :3] + clip_from_world[3, 3]
    with np.errstate(invalid="ignore", divide="ignore"):
        outside = (w <= 0) | (np.abs(h[..., 0] / w) > 1) | (np.abs(h[..., 1] / w) > 1)
    return (outside & np.isfinite(w)).mean(axis=1)


def halo_band(view_z: np.ndarray, covered: np.ndarray, jump: float, band: int) -> np.ndarray:
    """(H, W) bool covered pixels within ``band`` pixels (Chebyshev) of a pixel whose view
    z differs from a 4-neighbour's by more than ``jump`` (or borders the background)."""
    z = np.where(covered, view_z, -1e9)
    edge = np.zeros_like(covered)
    for axis in (0, 1):
        d = np.abs(np.diff(z, axis=axis)) > jump
        lo = [slice(None)] * 2
        hi = [slice(None)] * 2
        lo[axis], hi[axis] = slice(0, -1), slice(1, None)
        edge[tuple(lo)] |= d
        edge[tuple(hi)] |= d
    grown = edge.copy()
    h, w = edge.shape
    for dy in range(-band, band + 1):
        for dx in range(-band, band + 1):
            shifted = np.zeros_like(edge)
            ys, xs = slice(max(dy, 0), h + min(dy, 0)), slice(max(dx, 0), w + min(dx, 0))
            yd, xd = slice(max(-dy, 0), h + min(-dy, 0)), slice(max(-dx, 0), w + min(-dx, 0))
            shifted[yd, xd] = edge[ys, xs]
            grown |= shifted
    return grown & covered


@dataclass(frozen=True)
class AoStudySettings:
    width: int = 128
    height: int = 96
    radii: tuple[float, ...] = (0.25, 0.5, 1.0)
    kernels: tuple[int, ...] = (4, 8, 16, 32, 64)
    truth_rays: int = 256
    ray_counts: tuple[int, ...] = (4, 16, 64)
    band: int = 2
    repeats: int = 3


def _errors(ao: np.ndarray, truth: np.ndarray, masks: dict[str, np.ndarray]) -> dict[str, float]:
    err = np.abs(ao - truth)
    return {k: float(err[m].mean()) if m.any() else 0.0 for k, m in masks.items()}


def measure(settings: AoStudySettings = AoStudySettings()) -> dict[str, Any]:
    s = settings
    buf = ao_buffers(ao_scene(), s.width, s.height)
    cov = buf.covered
    ys, xs = np.divmod(buf.pixel, s.width)
    radii: dict[str, Any] = {}
    images: dict[str, Any] = {}
    for radius in s.radii:
        cast = raycast_ao(buf.bvh, buf.position, buf.normal, s.truth_rays, radius)
        truth = np.zeros(cov.shape)
        truth[ys, xs] = cast.occlusion
        hidden = np.zeros(cov.shape)
        hidden[ys, xs] = off_screen_share(cast.hit_points, buf.clip_from_world)
        edge = hidden >= OFF_SCREEN_AO
        band = halo_band(buf.view_z, cov, radius, s.band)
        rows = []
        for k in s.kernels:
            st = SsaoSettings(samples=k, radius=radius)
            ssao(buf.depth, buf.view_normal, buf.clip_from_view, st)  # compile, warm
            call = functools.partial(ssao, buf.depth, buf.view_normal, buf.clip_from_view, st)
            result, seconds = timed(call, s.repeats, best=True)
            masks = {"all": cov, "halo": band, "edge": edge & ~band, "rest": cov & ~band & ~edge}
            e = _errors(result.occlusion, truth, masks)
            rows.append({
                "samples": k, "seconds": seconds, **{f"error_{n}": v for n, v in e.items()},
                "rejected": int(result.rejected.sum()), "off_screen": int(result.off_screen.sum()),
                "occluded": int(result.occluded.sum()), "halo_pixels": int(band.sum()),
                "edge_pixels": int((edge & ~band).sum()),
                "fails": bool(e["halo"] > FAIL_ERROR and e["halo"] > 2 * e["rest"]),
                "fails_off_screen": bool(e["edge"] > FAIL_ERROR and e["edge"] > 2 * e["rest"]),
            })  # fmt: skip
            if k == 16 or (k == s.kernels[-1] and str(radius) not in images):
                images[str(radius)] = {"truth": truth.tolist(), "ssao": result.occlusion.tolist(),
                                       "band": band.tolist(), "edge": edge.tolist()}  # fmt: skip
        rays = []
        for n in s.ray_counts:
            again = functools.partial(raycast_ao, buf.bvh, buf.position, buf.normal, n, radius,
                                     seed=1)  # fmt: skip
            r, seconds = timed(again, 1, best=True)
            est = np.zeros(cov.shape)
            est[ys, xs] = r.occlusion
            rays.append(
                {
                    "rays": n,
                    "seconds": seconds,
                    **{f"error_{m}": v for m, v in _errors(est, truth, {"all": cov}).items()},
                }
            )
        radii[str(radius)] = {"ssao": rows, "raycast": rays,
                              "truth_mean": float(truth[cov].mean())}  # fmt: skip
    return {
        "settings": {
            "width": s.width,
            "height": s.height,
            "truth_rays": s.truth_rays,
            "band": s.band,
            "covered": int(cov.sum()),
        },
        "radii": radii,
        "images": images,
    }


def format_table(result: dict[str, Any]) -> str:
    st = result["settings"]
    lines = [
        f"AO: SSAO (normal-oriented hemisphere, range check, 4x4 blur) against ray-cast AO "
        f"({st['truth_rays']} cosine rays, BVH) on {st['width']}x{st['height']}, "
        f"{st['covered']} covered pixels; mean |SSAO - AO|; halo band: {st['band']} px around "
        f"depth jumps > R; edge: >= {100 * OFF_SCREEN_AO:g} % of the truth's rays hit off-screen "
        f"geometry; × = that band fails (> {FAIL_ERROR:g} and > 2x the rest)",
        f"{'R':>5} {'K':>4} {'ms':>8} {'all':>7} {'halo':>7} {'edge':>7} {'rest':>7} "
        f"{'occluded':>9} {'rejected':>9} {'off-scr':>8}",
    ]
    for radius, r in result["radii"].items():
        for row in r["ssao"]:
            mark = ("  × halo" if row["fails"] else "") + (
                "  × off-screen" if row["fails_off_screen"] else "")  # fmt: skip
            lines.append(f"{float(radius):5.2f} {row['samples']:4d} {1e3 * row['seconds']:8.2f} "
                         f"{row['error_all']:7.4f} {row['error_halo']:7.4f} "
                         f"{row['error_edge']:7.4f} {row['error_rest']:7.4f} "
                         f"{row['occluded']:9d} {row['rejected']:9d} "
                         f"{row['off_screen']:8d}{mark}")  # fmt: skip
        for row in r["raycast"]:
            lines.append(f"{float(radius):5.2f} ray-cast AO {row['rays']:4d} rays: "
                         f"{1e3 * row['seconds']:9.1f} ms, mean |error| {row['error_all']:.4f} "
                         f"(mean AO {r['truth_mean']:.3f})")  # fmt: skip
    symbols = "abcdefghij"
    series: dict[str, tuple[list[float], list[float]]] = {}
    marks: dict[str, str] = {}
    failed: dict[str, list[bool]] = {}
    for i, (radius, r) in enumerate(result["radii"].items()):
        name = f"SSAO R={float(radius):g}"
        series[name] = ([row["seconds"] for row in r["ssao"]],
                        [row["error_all"] for row in r["ssao"]])  # fmt: skip
        failed[name] = [row["fails"] or row["fails_off_screen"] for row in r["ssao"]]
        marks[name] = symbols[i]
        ray = f"rays R={float(radius):g}"
        series[ray] = ([row["seconds"] for row in r["raycast"]],
                       [row["error_all"] for row in r["raycast"]])  # fmt: skip
        marks[ray] = symbols[i].upper()
    lines += ["", "seconds per AO image against mean |error| (× = the halo or off-screen band "
              "fails)"]  # fmt: skip
    lines.append(loglog(series, marks, failed=failed, width=60, height=12, x_label="seconds",
                        y_label="mean |AO error|", failed_at_value=True))  # fmt: skip
    return "\n".join(lines)


def chart(result: dict[str, Any], out: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out.mkdir(parents=True, exist_ok=True)
    fig = plt.figure(figsize=(15, 8))
    ax = fig.add_subplot(2, 3, (1, 4))
    for radius, r in result["radii"].items():
        t = [row["seconds"] for row in r["ssao"]]
        e = [row["error_all"] for row in r["ssao"]]
        line = ax.loglog(t, e, "o-", label=f"SSAO R={float(radius):g} (K = "
                         f"{r['ssao'][0]['samples']} … {r['ssao'][-1]['samples']})")[0]  # fmt: skip
        eh = [row["error_halo"] for row in r["ssao"]]
        ax.loglog(t, eh, ":", color=line.get_color(), label=f"  halo band R={float(radius):g}")
        eo = [row["error_edge"] for row in r["ssao"]]
        ax.loglog(t, eo, "-.", color=line.get_color(),
                  label=f"  off-screen occluders R={float(radius):g}")  # fmt: skip
        for row in r["ssao"]:
            for flag, key in (("fails", "error_halo"), ("fails_off_screen", "error_edge")):
                if row[flag]:
                    ax.scatter(row["seconds"], row[key], marker="x", color="red", s=60,
                               zorder=3)  # fmt: skip
        tr = [row["seconds"] for row in r["raycast"]]
        er = [row["error_all"] for row in r["raycast"]]
        ax.loglog(tr, er, "s--", color=line.get_color(), label=f"ray-cast R={float(radius):g}")
    ax.set(xlabel="seconds per image", ylabel="mean |AO − ray-cast truth|",
           title="SSAO and ray-cast AO: error against time (× = a band fails)")  # fmt: skip
    ax.legend(fontsize=7)
    radius = sorted(result["images"])[len(result["images"]) // 2]
    im = {k: np.asarray(v) for k, v in result["images"][radius].items()}
    panels = [("ray-cast AO (truth)", im["truth"]), ("SSAO K=16", im["ssao"]),
              ("|SSAO − truth|", np.abs(im["ssao"] - im["truth"])),
              ("halo band (white), off-screen occluders (grey)",
               np.where(im["band"], 1.0, np.where(im["edge"], 0.5, 0.0)))]  # fmt: skip
    for k, (title, img) in enumerate(panels):
        a = fig.add_subplot(2, 3, (2, 3, 5, 6)[k])
        a.imshow(np.asarray(img), origin="lower", cmap="gray_r" if k < 3 else "gray",
                 vmin=0, vmax=1)  # fmt: skip
        a.set_title(f"{title}, R={float(radius):g}", fontsize=9)
        a.set_xticks([])
        a.set_yticks([])
    fig.tight_layout()
    return save_figure(fig, out / "ao.png")


def run(out: Path | None, settings: AoStudySettings = AoStudySettings()) -> dict[str, Any]:
    """Measure, print the table, write the chart to ``out`` (unless None); the results."""
    return report(measure(settings), format_table, chart, out)
