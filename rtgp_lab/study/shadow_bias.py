"""``rtgp study shadow-bias``: shadow maps against ray-traced truth, over the biases, the
filters and the map's resolution.

Truth: a shadow ray from each visible pixel's surface point (its window position unprojected
through the camera) towards the light, against every triangle of the scene in the spatial
module's BVH (``BVH.ray_cast``: watertight ray/triangle), started ``RAY_EPSILON`` along the
normal. A pixel counts where its surface faces the light (n·l > 0); the map calls it lit
where the visibility s ≥ ½. Two ways to be wrong:

    acne           lit by truth, dark by the map: the surface shadows itself, because a
                   texel's one depth covers a strip of a sloped receiver half of which lies
                   below it (needs bias: slope-scaled, or constant, or normal offset)
    peter-panning  dark by truth, lit by the map: the bias pushed the compared depth past
                   the caster, so the shadow leaves the caster's foot (too much bias)

Each fraction is of the pixels truth calls lit (acne) or dark (peter-panning), farther than
ALIASING_TEXELS from a truth shadow edge in the map's plane (``Classified.near_edge``). The scene is
the built-in ``shadow_acne`` (a slope with a cube resting on it); its map's slope bias is
swept as glPolygonOffset(factor, units = factor) for each filter, the constant bias and the
normal offset each on its own, and the map size at the default biases; time is the
untraced frame (both passes), the least disturbed of ``repeats`` runs. A setting fails (×)
where either fraction is above FAIL_FRACTION.

Theory: a nearest lookup is off its texel's centre by up to ½ texel in each axis, so the
receiver's depth differs from the stored one by up to ½(|∂z/∂x| + |∂z/∂y|) ≤ DZ: factor 1
cures nearest acne, the 2×2 hardware filter reads texels a whole texel away (factor 2) and
a k×k PCF (k − 1)/2 + ½ texels away (factor ≈ k); peter-panning starts where the offset
exceeds the caster's distance above the receiver in depth.

Measured (320x240, 256² map, one run on a shared two-core machine): without bias half the
light-facing slope is acne (nearest 0.50, hardware 0.50, 3×3 PCF 0.49, Poisson 0.64); at
factor 0.5 nearest still has 0.020 (fails), hardware 0.001; factor 1 cures nearest and PCF
(≤ 0.001), factor 2 the Poisson disc (0.000); peter-panning starts at factor 4 (0.020 for
nearest, 0.030 Poisson: fails) and reaches 0.09–0.12 from factor 8 on, where the shadow has
left the cube's foot. A constant bias alone needs 0.01 of the depth range (acne 0.006) and
is still 0.227 at 0.001. A normal offset of ½ texel cures acne alone (0.001); from 2 texels
it peter-pans (0.013, 0.073 at 4, 0.209 at 8). At the default biases a 64² map peter-pans
(0.052: its texel is larger than the cube's contact), 128² and up pass. The time per frame
(both passes, 320x240) grew from about 100 ms at 64² to 490 ms at 1024². The filters'
times at their best factors (nearest 83, hardware 103, 3×3 PCF 183, Poisson 34 ms) were set
by the shared machine's load more than by the filter (the 8-tap disc measured fastest):
measure on a quiet machine before reading them as costs.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from rtgp_lab.pipeline.frame import render
from rtgp_lab.pipeline.shadow import light_camera, shadowed, texel_size
from rtgp_lab.scene.builtin import builtin_scene
from rtgp_lab.scene.model import Scene, Shadow
from rtgp_lab.shading.lights import unit
from rtgp_lab.spatial.bvh import BVH
from rtgp_lab.study.figures import report, save_figure
from rtgp_lab.study.textplot import loglog
from rtgp_lab.study.timing import timed

#: Where the truth's shadow ray starts, along the normal, as a fraction of the scene's size.
RAY_EPSILON = 1e-4
#: Pixels this close to a truth shadow edge (in map texels) are left out: the aliasing of
#: the map's texel grid, which every setting has, is neither acne nor peter-panning.
ALIASING_TEXELS = 1.0
#: A setting fails where acne or peter-panning reaches this fraction of its pixels.
FAIL_FRACTION = 0.01
#: The filters compared: (label, filter, kernel).
FILTERS = (("nearest", "nearest", 1), ("hardware", "hardware", 1), ("pcf 3x3", "pcf", 3),
           ("poisson 8", "poisson", 8))  # fmt: skip


def _triangles(scene: Scene) -> tuple[np.ndarray, np.ndarray]:
    """(T, 3, 3) every triangle of the scene in world space, and (T,) its mesh."""
    out, mesh_of = [], []
    for d, mesh in enumerate(scene.meshes):
        p = np.asarray(mesh.positions, dtype=np.float64)[:, :3]
        w = p @ mesh.world_from_model[:3, :3].T + mesh.world_from_model[:3, 3]
        out.append(w[np.asarray(mesh.indices)])
        mesh_of.append(np.full(len(mesh.indices), d))
    return np.concatenate(out), np.concatenate(mesh_of)


def ray_traced_lit(
    scene: Scene, light: int, points: np.ndarray, normals: np.ndarray,
    ignore: np.ndarray | None = None,
) -> np.ndarray:  # fmt: skip
    """(F,) bool: no triangle between each world point and the light (module docstring);
    with ``ignore`` (F,) a mesh per point whose triangles do not count."""
    tris, mesh_of = _triangles(scene)
    size = float(np.ptp(tris.reshape(-1, 3), axis=0).max())
    source = scene.lights[light]
    origins = points + normals * (RAY_EPSILON * size)
    if source.kind == "directional":
        d = np.broadcast_to(unit(-np.asarray(source.vector, dtype=np.float64)), points.shape)
        reach = np.full(len(points), np.inf)
    else:  # a spot light: only what lies before it
        d = unit(np.asarray(source.vector, dtype=np.float64) - origins)
        reach = np.linalg.norm(np.asarray(source.vector) - origins, axis=1)
    hits = BVH.from_triangles(tris).ray_cast(origins, d, t_min=RAY_EPSILON * size)
    ray, prim = hits.pairs[:, 0], hits.pairs[:, 1]
    blocks = hits.pair_t < reach[ray]
    if ignore is not None:
        blocks &= mesh_of[prim] != ignore[ray]
    return np.bincount(ray[blocks], minlength=len(points)) == 0


#: The light-space offsets (in texels) at which ``Classified.near_edge`` looks for the
#: other side of a shadow edge: rings of 12 directions at these fractions of the distance.
EDGE_RINGS = (0.5, 1.0)
EDGE_DIRECTIONS = 12


@dataclass(frozen=True)
class Classified:
    """Per visible light-facing pixel of a traced frame: the map's and the truth's verdict,
    and what ``near_edge`` needs."""

    ours_lit: np.ndarray  # (K,) bool, s >= 1/2
    truth_lit: np.ndarray  # (K,) bool
    pixel: np.ndarray  # (K, 2) image x, row
    visibility: np.ndarray  # (K,) s
    scene: Scene
    light: int
    points: np.ndarray  # (K, 3) world surface points
    normals: np.ndarray  # (K, 3)
    mesh: np.ndarray  # (K,) the draw each pixel shows

    def fractions(self, keep: np.ndarray | None = None) -> tuple[float, float]:
        """(acne, peter-panning) of the module docstring over the pixels ``keep`` (all)."""
        keep = np.ones(len(self.truth_lit), bool) if keep is None else keep
        lit, dark = self.truth_lit & keep, ~self.truth_lit & keep
        acne = np.count_nonzero(lit & ~self.ours_lit) / max(int(np.count_nonzero(lit)), 1)
        peter = np.count_nonzero(dark & self.ours_lit) / max(int(np.count_nonzero(dark)), 1)
        return float(acne), float(peter)

    def near_edge(self, texels: float) -> np.ndarray:
        """(K,) bool: a truth shadow edge within ``texels`` shadow-map texels, measured in
        the map's plane: the truth differs at a point moved that far (EDGE_RINGS ×) across
        the light's direction, the pixel's own mesh not counted as an occluder there (it
        would block the moved point below its own surface)."""
        lc = light_camera(self.scene, self.scene.lights[self.light])
        axes = lc.view_from_world[:2, :3]  # the map's u and v directions in world space
        shadow = self.scene.lights[self.light].shadow
        assert shadow is not None
        size = texel_size(lc, shadow.size, self.points)
        near = np.zeros(len(self.points), bool)
        for ring in EDGE_RINGS:
            for a in np.linspace(0, 2 * np.pi, EDGE_DIRECTIONS, endpoint=False):
                step = (np.cos(a) * axes[0] + np.sin(a) * axes[1])[None, :]
                moved = self.points + step * (ring * texels * size)[:, None]
                lit = ray_traced_lit(self.scene, self.light, moved, self.normals, self.mesh)
                near |= lit != self.truth_lit
        return near


def classify(scene: Scene, frame: Any, light: int | None = None) -> Classified:
    """The pixels of ``frame`` (a ``fragments`` trace of ``scene``) the shadowed ``light``
    (default: the first) reaches, classified by its map and by ray-traced truth. Pixels
    whose surface faces away from the light (n·l <= 0) are dark either way and left out."""
    i = shadowed(scene.lights)[0] if light is None else light
    trace = frame.trace
    merge = trace.table("merge")
    frags = trace.table("fragments")
    written = np.flatnonzero(merge["written"])
    w, h = frame.width, frame.height
    pixel_of = merge["y"][written].astype(np.int64) * w + merge["x"][written]
    last = np.zeros(w * h, np.int64) - 1
    last[pixel_of] = written  # in fragment order: the last write stays
    rows = last[last >= 0]  # (an unfiltered trace: rows are fragment ids)
    lighting, shadow = trace.table("lighting"), trace.table("shadow")
    light_row = np.full(len(merge["x"]), -1, np.int64)
    mine = np.flatnonzero(lighting["light"] == i)
    light_row[lighting["frag_id"][mine]] = mine
    shadow_row = np.full(len(merge["x"]), -1, np.int64)
    mine = np.flatnonzero(shadow["light"] == i)
    shadow_row[shadow["frag_id"][mine]] = mine
    rows = rows[(light_row[rows] >= 0) & (shadow_row[rows] >= 0)]
    rows = rows[lighting["n_dot_l"][light_row[rows]] > 0]
    li, si = light_row[rows], shadow_row[rows]
    # the surface point: the fragment's window position through the inverse camera
    x, y = merge["x"][rows].astype(np.float64), merge["y"][rows].astype(np.float64)
    z = frags["z"][rows].astype(np.float64)
    ndc = np.stack([2 * (x + 0.5) / w - 1, 2 * (y + 0.5) / h - 1, 2 * z - 1, np.ones_like(x)], 1)
    cam = scene.camera
    world = ndc @ np.linalg.inv(cam.clip_from_view @ cam.view_from_world).T
    points = world[:, :3] / world[:, 3:]
    normals = np.stack([lighting[f"n_{c}"][li] for c in "xyz"], 1)
    truth = ray_traced_lit(scene, i, points, normals)
    visibility = shadow["visibility"][si]
    pixel = np.stack([merge["x"][rows], h - 1 - merge["y"][rows]], 1).astype(np.int64)
    mesh = frags["draw_id"][rows].astype(np.int64)
    return Classified(visibility >= 0.5, truth, pixel, visibility, scene, i, points, normals,
                      mesh)  # fmt: skip


def with_shadow(scene: Scene, **changes: Any) -> Scene:
    """``scene`` with its first shadowed light's Shadow changed."""
    i = shadowed(scene.lights)[0]
    lights = list(scene.lights)
    shadow = lights[i].shadow
    assert shadow is not None
    lights[i] = replace(lights[i], shadow=replace(shadow, **changes))
    return replace(scene, lights=tuple(lights))


@dataclass(frozen=True)
class ShadowBiasSettings:
    width: int = 320
    height: int = 240
    factors: tuple[float, ...] = (0.0, 0.25, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 32.0)
    biases: tuple[float, ...] = (0.0, 1e-4, 3e-4, 1e-3, 3e-3, 1e-2, 3e-2)
    offsets: tuple[float, ...] = (0.0, 0.5, 1.0, 2.0, 4.0, 8.0)
    sizes: tuple[int, ...] = (64, 128, 256, 512, 1024)
    repeats: int = 2


def _point(scene: Scene, settings: ShadowBiasSettings) -> dict[str, Any]:
    """One setting: acne and peter-panning fractions, and the frame's time."""
    frame = render(scene, settings.width, settings.height, trace="fragments")
    c = classify(scene, frame)
    acne, peter = c.fractions(~c.near_edge(ALIASING_TEXELS))
    _, seconds = timed(lambda: render(scene, settings.width, settings.height), settings.repeats,
                       best=True)  # fmt: skip
    return {"acne": acne, "peter": peter, "ms": 1e3 * seconds,
            "fails": acne > FAIL_FRACTION or peter > FAIL_FRACTION}  # fmt: skip


def measure(settings: ShadowBiasSettings = ShadowBiasSettings()) -> dict[str, Any]:
    base = builtin_scene("shadow_acne")
    slope: dict[str, list[dict[str, Any]]] = {}
    for label, name, kernel in FILTERS:
        slope[label] = [
            _point(with_shadow(base, filter=name, kernel=kernel, slope_bias=(f, f)), settings)
            for f in settings.factors
        ]
    constant = [_point(with_shadow(base, bias=b), settings) for b in settings.biases]
    normal = [_point(with_shadow(base, normal_offset=o), settings) for o in settings.offsets]
    default = Shadow(size=1)
    sizes = [_point(with_shadow(base, size=s, slope_bias=default.slope_bias), settings)
             for s in settings.sizes]  # fmt: skip
    return {
        "settings": {"width": settings.width, "height": settings.height},
        "factors": list(settings.factors),
        "biases": list(settings.biases),
        "offsets": list(settings.offsets),
        "normal": normal,
        "sizes": list(settings.sizes),
        "slope": slope,
        "constant": constant,
        "size": sizes,
    }


def _best(points: list[dict[str, Any]]) -> dict[str, Any]:
    return min(points, key=lambda p: p["acne"] + p["peter"])


def format_table(result: dict[str, Any]) -> str:
    lines = [
        f"shadow-bias: the shadow_acne scene at {result['settings']['width']}x"
        f"{result['settings']['height']} against ray-traced truth; acne = lit pixels the map "
        f"darkens, peter = dark pixels it lights (fractions); × fails (> {FAIL_FRACTION:g})",
        "slope bias glPolygonOffset(factor, units = factor), constant bias 0:",
        f"{'filter':<11}" + "".join(f"{f:>13g}" for f in result["factors"]),
    ]
    for label, points in result["slope"].items():
        cells = "".join(f"{p['acne']:6.3f}/{p['peter']:5.3f}{'×' if p['fails'] else ' '}"
                        for p in points)  # fmt: skip
        lines.append(f"{label:<11}{cells}")
    lines.append("constant bias, no slope bias (nearest): bias  acne  peter")
    for b, p in zip(result["biases"], result["constant"], strict=True):
        mark = "  ×" if p["fails"] else ""
        lines.append(f"  {b:8.0e}  {p['acne']:6.3f}  {p['peter']:6.3f}{mark}")
    lines.append("normal offset, no depth bias (nearest): texels  acne  peter")
    for o, p in zip(result["offsets"], result["normal"], strict=True):
        mark = "  ×" if p["fails"] else ""
        lines.append(f"  {o:6g}  {p['acne']:6.3f}  {p['peter']:6.3f}{mark}")
    lines.append("map size at the default biases (nearest): size  acne  peter  ms/frame")
    for s, p in zip(result["sizes"], result["size"], strict=True):
        lines.append(f"  {s:5d}  {p['acne']:6.3f}  {p['peter']:6.3f}  {p['ms']:8.1f}"
                     f"{'  ×' if p['fails'] else ''}")  # fmt: skip
    lines += ["", "ms per frame against the best setting's misclassified fraction per filter"]
    best = {label: _best(points) for label, points in result["slope"].items()}
    symbols = dict(zip(best, "NHPD", strict=False))
    lines.append(loglog(
        {k: ([p["ms"]], [max(p["acne"] + p["peter"], 1e-6)]) for k, p in best.items()},
        symbols, failed={k: [p["fails"]] for k, p in best.items()}, width=56, height=10,
        x_label="ms/frame", y_label="acne + peter at the best factor", failed_at_value=True,
    ))  # fmt: skip
    return "\n".join(lines)


def chart(result: dict[str, Any], out: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out.mkdir(parents=True, exist_ok=True)
    fig, (ax_s, ax_c, ax_t) = plt.subplots(1, 3, figsize=(17, 5))
    floor = 1e-4  # zero on the log axis
    factors = [max(f, 0.1) for f in result["factors"]]
    for label, points in result["slope"].items():
        line = ax_s.plot(factors, [max(p["acne"], floor) for p in points],
                         label=f"{label} acne")[0]  # fmt: skip
        ax_s.plot(factors, [max(p["peter"], floor) for p in points], linestyle="--",
                  color=line.get_color(), label=f"{label} peter-panning")  # fmt: skip
        for f, p in zip(factors, points, strict=True):
            if p["fails"]:
                ax_s.scatter(f, max(p["acne"], p["peter"], floor), marker="x", color="red")
    biases = [max(b, 1e-5) for b in result["biases"]]
    ax_c.plot(biases, [max(p["acne"], floor) for p in result["constant"]], label="acne")
    ax_c.plot(biases, [max(p["peter"], floor) for p in result["constant"]], linestyle="--",
              label="peter-panning")  # fmt: skip
    for ax in (ax_s, ax_c):
        ax.axhline(FAIL_FRACTION, color="grey", linewidth=0.8)
        ax.set_xscale("log")
        ax.set_yscale("log")
    for label, points in result["slope"].items():
        best = _best(points)
        ax_t.scatter(best["ms"], max(best["acne"] + best["peter"], floor), label=label,
                     marker="x" if best["fails"] else "o")  # fmt: skip
    ax_t.set_yscale("log")
    # the regions: factors where some filter's acne (orange) or peter-panning (purple) fails
    for k, f in enumerate(factors):
        lo, hi = f / 1.4, f * 1.4
        if any(p[k]["acne"] > FAIL_FRACTION for p in result["slope"].values()):
            ax_s.axvspan(lo, hi, color="orange", alpha=0.1, label="acne" if k == 0 else None)
        if any(p[k]["peter"] > FAIL_FRACTION for p in result["slope"].values()):
            first = all(p[j]["peter"] <= FAIL_FRACTION for p in result["slope"].values()
                        for j in range(k))  # fmt: skip
            ax_s.axvspan(lo, hi, color="purple", alpha=0.08,
                         label="peter-panning" if first else None)  # fmt: skip
    ax_s.set(xlabel="slope factor (units = factor)", ylabel="fraction misclassified",
             title="slope-scaled bias, per filter (× fails)")  # fmt: skip
    ax_c.set(xlabel="constant bias (window depth)", ylabel="fraction misclassified",
             title="constant bias alone (nearest)")  # fmt: skip
    ax_t.set(xlabel="ms per frame (both passes)", ylabel="acne + peter at the best factor",
             title="cost against accuracy")  # fmt: skip
    for ax in (ax_s, ax_c, ax_t):
        ax.legend(fontsize=7)
    fig.tight_layout()
    return save_figure(fig, out / "shadow_bias.png")


def run(out: Path | None, settings: ShadowBiasSettings = ShadowBiasSettings()) -> dict[str, Any]:
    """Measure, print the table, write the chart to ``out`` (unless None); the results."""
    return report(measure(settings), format_table, chart, out)
