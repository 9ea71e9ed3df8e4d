"""``rtgp study shadow-volumes``: z-pass against z-fail (Carmack's reverse) stencil shadow
volumes, the time per frame against the floor pixels whose shadow is wrong (ray-traced
truth, ``geometry/shadow_rays.py``), over eye positions walking towards the box of
``scene/shadows.py`` and into its shadow volume.

The eye walks along z at height EYE_Y, looking back at the box and down; from some step on
it is inside the volume (its ray to the light hits the box). Methods:

    zpass        the volume's sides only (z-pass needs no caps with the eye outside)
    zpass+caps   the closed volume counted z-pass (the caps change nothing: the far cap
                 lies at infinity, the near cap on the box)
    zfail        the closed volume counted z-fail (it needs both caps)

For each eye position and method: the floor pixels whose stencil verdict differs from the
rays', the fragments the volume pass rasterized (the fill it costs) and the untraced frame's
time (best of ``repeats``, the least disturbed run on a shared machine). Where a method
fails: any mismatched pixel. Z-pass fails as soon as the near plane's rectangle reaches
into the volume, which happens a little before the eye point itself is inside (at 160x120,
eye z = 0.62 with the near plane at 0.1: 7751 of 10847 floor pixels wrong, none with the
near plane at 0.01); z-fail is right at every step, for the fragments of its two caps.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np

from rtgp_lab.pipeline.frame import render
from rtgp_lab.scene import shadows
from rtgp_lab.scene.model import Scene
from rtgp_lab.study.figures import report, save_figure
from rtgp_lab.study.timing import timed

#: The methods: (counting, caps).
METHODS: dict[str, tuple[str, bool]] = {
    "zpass": ("zpass", False),
    "zpass+caps": ("zpass", True),
    "zfail": ("zfail", True),
}
#: The eye's height and where it looks, relative to itself.
EYE_Y = 0.6
LOOK = (0.1, -0.25, -1.3)


@dataclass(frozen=True)
class ShadowVolumeStudySettings:
    """width, height: the frame; steps: eye positions from z = z_far to z = z_near;
    repeats: timed runs per frame."""

    width: int = 160
    height: int = 120
    steps: int = 9
    z_far: float = 5.0
    z_near: float = 0.0
    repeats: int = 3


def _volume_fragments(scene: Scene, width: int, height: int) -> int:
    """Fragments of the volume draw (a counters frame of the scene with only the ambient
    floor and box before it: the same depth buffer the volume is tested against)."""
    upto = [m.name for m in scene.meshes].index("box shadow volume")
    before = render(replace(scene, meshes=scene.meshes[:upto]), width, height, trace="counters")
    with_volume = render(replace(scene, meshes=scene.meshes[: upto + 1]), width, height,
                         trace="counters")  # fmt: skip
    return int(with_volume.counters["fragments"] - before.counters["fragments"])


def measure(settings: ShadowVolumeStudySettings = ShadowVolumeStudySettings()) -> dict[str, Any]:
    """Every eye position's row (module docstring)."""
    w, h = settings.width, settings.height
    rows = []
    for z in np.linspace(settings.z_far, settings.z_near, settings.steps).tolist():
        eye = (0.0, EYE_Y, float(z))
        view = (eye, (eye[0] + LOOK[0], eye[1] + LOOK[1], eye[2] + LOOK[2]))
        truth = shadows.shadow_truth(view, w, h)
        row: dict[str, Any] = {"eye_z": float(z), "inside": shadows.eye_in_shadow(eye),
                               "floor": int(truth.floor.sum()),
                               "shadowed": int(truth.shadowed.sum()), "methods": {}}  # fmt: skip
        for name, (method, caps) in METHODS.items():
            scene = shadows.volume_scene(method, view, caps)
            frame, seconds = timed(partial(render, scene, w, h), settings.repeats, best=True)
            wrong = truth.mismatches(scene, frame.stencil, frame.prim_id)
            row["methods"][name] = {"mismatched": wrong, "ms": 1e3 * seconds,
                                    "volume_fragments": _volume_fragments(scene, w, h),
                                    "failed": wrong > 0}  # fmt: skip
        rows.append(row)
    return {"width": w, "height": h, "rows": rows}


def format_table(result: dict[str, Any]) -> str:
    """The terminal table: per eye position and method, mismatches, fill and time."""
    names = list(METHODS)
    lines = [
        f"shadow volumes, {result['width']}x{result['height']}: floor pixels whose shadow "
        "differs from a ray to the light (× fails), volume fragments, frame ms",
        f"{'eye z':>6} {'inside':>6} {'floor':>6} " + " ".join(f"{n:>24}" for n in names),
    ]
    for r in result["rows"]:
        cells = []
        for n in names:
            m = r["methods"][n]
            fails = " ×" if m["failed"] else ""
            cell = f"{m['mismatched']}{fails} {m['volume_fragments']} {m['ms']:.1f}"
            cells.append(f"{cell:>24}")
        lines.append(f"{r['eye_z']:>6.2f} {'yes' if r['inside'] else 'no':>6} {r['floor']:>6} "
                     + " ".join(cells))  # fmt: skip
    failing = [r for r in result["rows"] if r["methods"]["zpass"]["failed"]]
    if failing:
        first = failing[0]
        lines.append(
            f"z-pass first fails at eye z = {first['eye_z']:.2f} (eye inside the volume: "
            f"{'yes' if first['inside'] else 'no, but the near plane cuts it'}): "
            f"{first['methods']['zpass']['mismatched']} of {first['floor']} floor pixels, "
            f"z-fail {first['methods']['zfail']['mismatched']}"
        )
    extra = [r["methods"]["zfail"]["volume_fragments"] - r["methods"]["zpass"]["volume_fragments"]
             for r in result["rows"]]  # fmt: skip
    lines.append(f"z-fail's caps cost up to {max(extra)} volume fragments more than z-pass's "
                 "sides alone")  # fmt: skip
    return "\n".join(lines)


def chart(result: dict[str, Any], out: Path) -> Path:
    """Mismatched pixels against eye position (left, the eye-inside steps shaded) and frame
    time against mismatched pixels (right); failures as red crosses."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out.mkdir(parents=True, exist_ok=True)
    fig, (left, right) = plt.subplots(1, 2, figsize=(13, 5))
    colours = {"zpass": "tab:orange", "zpass+caps": "tab:red", "zfail": "tab:blue"}
    rows = result["rows"]
    z = [r["eye_z"] for r in rows]
    for r in rows:
        if r["inside"]:
            left.axvspan(r["eye_z"] - 0.25, r["eye_z"] + 0.25, color="0.9", zorder=0)
    fails_x, fails_y, fails_t = [], [], []
    for name in METHODS:
        wrong = [r["methods"][name]["mismatched"] for r in rows]
        ms = [r["methods"][name]["ms"] for r in rows]
        left.plot(z, wrong, marker="o", color=colours[name], label=name)
        right.scatter(wrong, ms, color=colours[name], label=name, s=30)
        for r, wv, t in zip(rows, wrong, ms, strict=True):
            if r["methods"][name]["failed"]:
                fails_x.append(r["eye_z"])
                fails_y.append(wv)
                fails_t.append(t)
    if fails_x:
        left.scatter(fails_x, fails_y, marker="x", s=120, color="red", label="fails", zorder=3)
        right.scatter(fails_y, fails_t, marker="x", s=120, color="red", label="fails", zorder=3)
    left.set(xlabel="eye z (grey: inside the shadow volume)",
             ylabel="floor pixels misclassified vs ray-traced truth",
             title="z-pass breaks once the eye is inside the volume")  # fmt: skip
    left.invert_xaxis()
    right.set(xlabel="floor pixels misclassified", ylabel="frame time (ms)",
              title="time per frame against accuracy")  # fmt: skip
    for ax in (left, right):
        ax.grid(True, linewidth=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    return save_figure(fig, out / "shadow_volumes.png")


def run(
    out: Path | None, settings: ShadowVolumeStudySettings = ShadowVolumeStudySettings()
) -> dict[str, Any]:
    """Measure, print the table, write the chart to ``out`` (unless None); the results."""
    return report(measure(settings), format_table, chart, out)
