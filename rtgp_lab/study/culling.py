"""``rtgp study culling``: objects and triangles submitted against time, for no culling,
flat view-frustum culling and hierarchical culling down a BVH with plane masking
(``pipeline/cull.py``; notes: "Culling", hierarchical view-frustum culling), on the built-in
``city`` (a grid of box buildings, a few thousand draws).

The last mode, occlusion, is hierarchical frustum culling followed by occlusion culling
against the hierarchical depth buffer of a depth prepass of the nearest-looking tenth of
the draws (``pipeline/occlusion.py``); its "tests" time includes that prepass.

Views of the city: ``street`` (the built-in camera, in a street at the centre), ``overlook``
(high above one corner, looking across the whole city) and ``aerial`` (straight down on the
centre). For each view and mode: objects and triangles submitted to the vertex stage, the
box/plane tests and BVH nodes the stage spent, the stage's time split into the world boxes
(per frame, every draw's, and the cached BVH's look-up) and the tests (best of ``repeats``:
the machine is shared, the minimum is the least disturbed), and the whole untraced frame's
time (the median of ``repeats`` warm frames on one thread). A culled draw costs its tests
and nothing more (the frame's stages loop over the submitted draws alone), so the frame
time falls with the objects submitted; the line fitted through the modes' points gives
the fixed cost and the cost of an object submitted. Then the tests alone on cities of
growing size, seen from the street: time and tests against objects.

Where a mode fails: its image differs from the unculled frame's (a culled object had a
pixel; never seen), or it culls nothing, so its tests are pure overhead (the overlook,
where every building is in view), or, for occlusion, its prepass draws more triangles than
it saves beyond the frustum's culling (the overlook again: few buildings hide others).

Portal culling (``pipeline/portals.py``) needs cells and portals, which the city has not
(its portals row is the frustum's culling alone, marked failed): it is measured on the
built-in ``rooms`` (3x4 rooms joined by doors, seen from the first) against no culling and
the hierarchical frustum test alone.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np

from rtgp_lab.geometry.camera import look_at, perspective
from rtgp_lab.pipeline.cull import cull_objects, scene_boxes, test_boxes
from rtgp_lab.pipeline.frame import render
from rtgp_lab.pipeline.threads import one_thread
from rtgp_lab.scene.builtin import city_scene, rooms_scene
from rtgp_lab.scene.model import Camera, Scene
from rtgp_lab.study.figures import report, save_figure
from rtgp_lab.study.timing import timed

VIEWS: tuple[str, ...] = ("street", "overlook", "aerial")
#: The modes measured on the city, and on the rooms.
CITY_MODES: tuple[str, ...] = ("none", "flat", "hierarchical", "portals", "occlusion")
ROOM_MODES: tuple[str, ...] = ("none", "hierarchical", "portals")


@dataclass(frozen=True)
class CullingStudySettings:
    """blocks: the city's side in buildings; width, height: the frame; repeats: timed runs;
    sizes: city sides for the stage-alone sweep."""

    blocks: int = 50
    width: int = 320
    height: int = 240
    repeats: int = 3
    sizes: tuple[int, ...] = (10, 20, 35, 50, 70)


def view(scene: Scene, name: str, blocks: int, spacing: float = 6.0) -> Scene:
    """The city seen from one of VIEWS."""
    side = blocks * spacing
    aspect = 4.0 / 3.0
    if name == "street":
        return scene
    if name == "overlook":
        eye, target, up = (
            [-0.2 * side, 0.35 * side, -0.2 * side],
            [side / 2, 0, side / 2],
            [0, 1, 0],
        )
    elif name == "aerial":
        eye, up = [side / 2, 0.3 * side, side / 2], [0, 0, -1]
    else:
        raise ValueError(f"culling study: view must be one of {VIEWS}, got {name!r}")
    target = [side / 2, 0.0, side / 2]
    camera = Camera(look_at(eye, target, up), perspective(np.radians(60.0), aspect, 0.5, 3 * side))
    return replace(scene, camera=camera)


def measure(settings: CullingStudySettings = CullingStudySettings()) -> dict[str, Any]:
    """Every view and mode, and the stage alone over city sizes, JSON-ready."""
    if settings.blocks < 2 or settings.repeats < 1 or min(settings.sizes, default=0) < 2:
        raise ValueError("culling study: blocks >= 2, repeats >= 1, sizes >= 2")
    city = city_scene(settings.blocks)
    views: dict[str, Any] = {}
    for name in VIEWS:
        scene = view(city, name, settings.blocks)
        plain = None
        rows: dict[str, dict[str, Any]] = {}
        for mode in CITY_MODES:
            frame, frame_s = _frame_time(scene, mode, settings)
            frustum = "hierarchical" if mode in ("occlusion", "portals") else mode
            boxes, boxes_s = timed(partial(scene_boxes, scene, frustum), settings.repeats,
                                   best=True)  # fmt: skip
            blocker = ""
            if mode in ("occlusion", "portals"):  # the frustum tests, then the mode's own

                def depth_of(s: Scene) -> np.ndarray:
                    return render(s, settings.width, settings.height).depth

                record, all_s = timed(partial(cull_objects, scene, mode, depth_of),
                                      settings.repeats, best=True)  # fmt: skip
                tests_s, blocker = all_s - boxes_s, record.blocker
            else:
                _, tests_s = timed(partial(test_boxes, boxes, mode), settings.repeats, best=True)
            c = frame.counters
            if plain is None:
                plain = frame
            rows[mode] = {
                "objects": len(scene.meshes) - int(c.get("objects_culled", 0)),
                "triangles": int(c["triangles"]),
                "plane_tests": int(c.get("cull_plane_tests", 0)),
                "nodes": int(c.get("cull_nodes_visited", 0)),
                "prepass": int(c.get("occlusion_prepass_triangles", 0)),
                "boxes_ms": 0.0 if mode == "none" else boxes_s * 1e3,
                "tests_ms": 0.0 if mode == "none" else tests_s * 1e3,
                "frame_ms": frame_s * 1e3,
                "same_image": bool(np.array_equal(frame.color, plain.color)),
                "blocker": blocker,
            }
        for mode, row in rows.items():
            culled_none = row["objects"] == len(scene.meshes)
            row["failed"] = (not row["same_image"]) or (mode != "none" and culled_none)
        # Portals need cells: on the city they are the frustum's culling and nothing more.
        rows["portals"]["failed"] = bool(rows["portals"]["failed"] or rows["portals"]["blocker"])
        # Occlusion fails when its prepass draws more triangles than it saves.
        occ = rows["occlusion"]
        saved = rows["hierarchical"]["triangles"] - occ["triangles"]
        occ["failed"] = bool(occ["failed"] or saved < occ["prepass"])
        views[name] = rows
    sweep: dict[str, list[dict[str, float]]] = {"flat": [], "hierarchical": []}
    for blocks in settings.sizes:
        city_b = city_scene(blocks)
        for mode in sweep:
            boxes = scene_boxes(city_b, mode)
            record, seconds = timed(partial(test_boxes, boxes, mode), settings.repeats, best=True)
            counters = record.counters()
            sweep[mode].append({"objects": len(boxes.lo), "ms": seconds * 1e3,
                                "plane_tests": counters["cull_plane_tests"],
                                "culled": counters["objects_culled"]})  # fmt: skip
    return {"blocks": settings.blocks, "objects": len(city.meshes),
            "size": [settings.width, settings.height], "views": views, "sweep": sweep,
            "rooms": _rooms(settings), "per_object": _per_object(views)}  # fmt: skip


def _frame_time(scene: Scene, mode: str, settings: CullingStudySettings) -> tuple[Any, float]:
    """The untraced frame of ``mode`` and its time: the median of ``repeats`` warm runs
    (one run first: kernels, the BVH and the pages ready) on one thread."""
    call = partial(render, scene, settings.width, settings.height, cull=mode)
    with one_thread():
        call()
        return timed(call, settings.repeats)


#: The modes whose frame is the submitted draws' (occlusion's holds its prepass too).
FIT_MODES: tuple[str, ...] = ("none", "flat", "hierarchical", "portals")


def _per_object(views: dict[str, Any]) -> dict[str, dict[str, float] | None]:
    """Per view, the least-squares line frame ms = fixed + per object · objects submitted
    over FIT_MODES: a culled draw costs its tests, a submitted one its stages; None where
    the modes submit nearly the same objects (the line is not determined)."""
    out: dict[str, dict[str, float] | None] = {}
    for name, rows in views.items():
        x = np.array([rows[m]["objects"] for m in FIT_MODES], dtype=np.float64)
        y = np.array([rows[m]["frame_ms"] for m in FIT_MODES])
        if np.ptp(x) < 0.1 * x.max():
            out[name] = None
            continue
        slope, fixed = np.polyfit(x, y, 1)
        out[name] = {"fixed_ms": float(fixed), "per_object_us": float(slope * 1e3)}
    return out


def _rooms(settings: CullingStudySettings) -> dict[str, dict[str, Any]]:
    """ROOM_MODES on the rooms: draws and triangles submitted, the stage's time (best of
    ``repeats``) and the frame's (``_frame_time``), the image against the unculled one."""
    scene = rooms_scene()
    rows: dict[str, dict[str, Any]] = {}
    plain = render(scene, settings.width, settings.height)
    for mode in ROOM_MODES:
        frame, frame_s = _frame_time(scene, mode, settings)
        _, stage_s = timed(partial(cull_objects, scene, mode), settings.repeats, best=True)
        c = frame.counters
        same = bool(np.array_equal(frame.color, plain.color))
        culled = int(c.get("objects_culled", 0))
        rows[mode] = {
            "objects": len(scene.meshes) - culled,
            "triangles": int(c["triangles"]),
            "cells": int(c.get("cells_reached", 0)),
            "stage_ms": 0.0 if mode == "none" else stage_s * 1e3,
            "frame_ms": frame_s * 1e3,
            "same_image": same,
            "failed": (not same) or (mode != "none" and culled == 0),
        }
    return rows


def format_table(result: dict[str, Any]) -> str:
    w, h = result["size"]
    lines = [
        f"View-frustum culling on the city: {result['objects']} draws, frames {w}x{h} untraced",
        "(× = fails: an image unlike the unculled one, nothing culled: tests for nothing, or a",
        " prepass drawing more than occlusion saves;",
        " boxes: every draw's world box, per frame; tests: the mode's own; best times; frame:",
        " the median of warm frames on one thread)",
    ]
    for name, rows in result["views"].items():
        lines.append("")
        lines.append(f"{name}: {'mode':<13}{'objects':>8}{'triangles':>10}{'tests':>7}"
                     f"{'nodes':>7}{'boxes ms':>10}{'tests ms':>10}{'frame ms':>10}"
                     "  same image")  # fmt: skip
        for mode, r in rows.items():
            lines.append(f"{'':<{len(name) + 2}}{mode:<13}{r['objects']:>8}{r['triangles']:>10}"
                         f"{r['plane_tests']:>7}{r['nodes']:>7}{r['boxes_ms']:>10.2f}"
                         f"{r['tests_ms']:>10.3f}"
                         f"{r['frame_ms']:>10.1f}  {r['same_image']}"
                         f"{' ×' if r['failed'] else ''}")  # fmt: skip
        none, pad = rows["none"], " " * (len(name) + 2)
        for mode, r in rows.items():
            if mode != "none":
                lines.append(f"{pad}{mode}: {none['triangles'] - r['triangles']} triangles saved "
                             f"({1 - r['triangles'] / none['triangles']:.0%}), frame "
                             f"{none['frame_ms']:.1f} -> {r['frame_ms']:.1f} ms "
                             f"({none['frame_ms'] / r['frame_ms']:.2f}x faster)")  # fmt: skip
        fit = result["per_object"][name]
        if fit is not None:
            lines.append(f"{pad}frame ms ~ {fit['fixed_ms']:.1f} + "
                         f"{fit['per_object_us'] / 1e3:.4f} x objects submitted (least "
                         f"squares over {', '.join(FIT_MODES)})")  # fmt: skip
    lines.append("")
    rooms = result["rooms"]
    lines.append(f"Portal culling on the rooms (cells and portals), {rooms['none']['objects']} "
                 "draws:")  # fmt: skip
    lines.append(f"rooms: {'mode':<13}{'objects':>8}{'triangles':>10}{'cells':>6}{'stage ms':>10}"
                 f"{'frame ms':>10}  same image")  # fmt: skip
    for mode, r in rooms.items():
        lines.append(f"{'':<7}{mode:<13}{r['objects']:>8}{r['triangles']:>10}{r['cells']:>6}"
                     f"{r['stage_ms']:>10.3f}{r['frame_ms']:>10.1f}  {r['same_image']}"
                     f"{' ×' if r['failed'] else ''}")  # fmt: skip
    lines.append("")
    lines.append("The tests alone from the street, by city size: objects: ms (box/plane tests)")
    for mode, rows in result["sweep"].items():
        cells = ", ".join(f"{r['objects']:.0f}: {r['ms']:.3f} ({r['plane_tests']:.0f})"
                          for r in rows)  # fmt: skip
        lines.append(f"  {mode:<13}{cells}")
    return "\n".join(lines)


def chart(result: dict[str, Any], out: Path) -> Path:
    """Frame time against the objects submitted per view and mode (first: culling's saving,
    the time falling with the objects), triangles submitted against frame time (second);
    the box/plane tests (third) and their time (fourth) against the number of objects;
    failures as red crosses."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out.mkdir(parents=True, exist_ok=True)
    fig, (saving, left, middle, right) = plt.subplots(1, 4, figsize=(21, 5))
    markers = {"street": "o", "overlook": "s", "aerial": "^"}
    colours = {"none": "tab:gray", "flat": "tab:blue", "hierarchical": "tab:green",
               "occlusion": "tab:purple", "portals": "tab:orange"}  # fmt: skip
    markers["rooms"] = "D"
    for name, rows in {**result["views"], "rooms": result["rooms"]}.items():
        ordered = sorted(rows.items(), key=lambda item: item[1]["objects"])
        saving.plot([r["objects"] for _, r in ordered], [r["frame_ms"] for _, r in ordered],
                    color="0.6", linewidth=0.8)  # fmt: skip
        for mode, r in ordered:
            saving.scatter(r["objects"], r["frame_ms"], marker=markers[name], s=50,
                           color=colours[mode], label=f"{name}, {mode}")  # fmt: skip
            if r["failed"]:
                saving.scatter(r["objects"], r["frame_ms"], marker="x", s=140, color="red")
    saving.set(xscale="log", yscale="log", xlabel="objects submitted to the vertex stage",
               ylabel="frame time (ms, median, one thread)",
               title="culling's saving: frame time against objects submitted")  # fmt: skip
    saving.legend(fontsize=6, ncol=2)
    fails_x, fails_y = [], []
    for name, rows in {**result["views"], "rooms": result["rooms"]}.items():
        for mode, r in rows.items():
            left.scatter(r["frame_ms"], r["triangles"], marker=markers[name], s=50,
                         color=colours[mode], label=f"{name}, {mode}")  # fmt: skip
            if r["failed"]:
                fails_x.append(r["frame_ms"])
                fails_y.append(r["triangles"])
    if fails_x:
        left.scatter(fails_x, fails_y, marker="x", s=140, color="red", label="fails")
    left.set(xscale="log", yscale="log", xlabel="frame time (ms)",
             ylabel="triangles submitted to the vertex stage",
             title=f"city, {result['objects']} draws: work against time")  # fmt: skip
    left.legend(fontsize=7, ncol=1)
    for mode, rows in result["sweep"].items():
        objects = [r["objects"] for r in rows]
        middle.plot(objects, [r["plane_tests"] for r in rows], marker="o",
                    color=colours[mode], label=f"{mode}")  # fmt: skip
        right.plot(objects, [r["ms"] for r in rows], marker="o", color=colours[mode],
                   label=f"{mode}")  # fmt: skip
    middle.set(xscale="log", yscale="log", xlabel="objects", ylabel="box/plane tests",
               title="tests spent, street view")  # fmt: skip
    middle.legend(fontsize=8)
    right.set(xscale="log", yscale="log", xlabel="objects",
              ylabel="plane tests (ms)", title="the tests alone, street view")  # fmt: skip
    right.legend(fontsize=8)
    for ax in (saving, left, middle, right):
        ax.grid(True, which="both", linewidth=0.3)
    fig.tight_layout()
    return save_figure(fig, out / "culling.png")


def run(
    out: Path | None, settings: CullingStudySettings = CullingStudySettings()
) -> dict[str, Any]:
    """Measure, print the table, write the chart to ``out`` (unless None); the results."""
    return report(measure(settings), format_table, chart, out)
