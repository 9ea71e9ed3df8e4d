"""The benchmark: our frame time at each trace level against llvmpipe's, scene by scene.

For every scene, in this process:
    ours[level]        render(scene, W, H, trace=level) for each level of the settings (all
                       of LEVELS by default): median and min of ``repeats`` warm runs after
                       one warm-up run (OURS_INCLUDES);
    llvmpipe fair      a ``TimedFrame`` (reference/gl_timed.py) made once, then its frame
                       (clear, draws, glFinish, readback of colour and depth) timed: median
                       and min of ``repeats`` runs after two warm-up frames
                       (LLVMPIPE_FAIR_INCLUDES). This is how an OpenGL program times a
                       frame, and the figure every ``ratio_to_llvmpipe`` divides by;
    llvmpipe end to end  render_gl(scene, W, H), the reference itself, rebuilding and
                       uploading everything per frame with one über-shader: median and min
                       of ``repeats`` runs after one warm-up (LLVMPIPE_END_TO_END_INCLUDES),
                       kept beside the fair figure as ``ratio_to_llvmpipe_end_to_end``;
    replay             Trace.pixel_history(x, y) of the centre pixel on a ``counters``
                       trace, which re-runs the frame scissored to that pixel: median of
                       warm runs;
    rates              million fragments / s and million triangles / s over each median,
                       with the same counts (our counters) for ours and llvmpipe.
The measurements run in rounds, each round timing every one once, after their warm-ups
(``_interleaved``): a slow spell of the machine falls on all of them alike. In a round each
timed run follows an untimed run of its own, as a frame follows the frame before it in a
render loop. Ratios are ours / llvmpipe (> 1: we are slower). The first render of the
process is timed apart ("first call incl. JIT/cache load"), as is the first render_gl
(context creation, shader compile) and each TimedFrame's construction (``setup_s``).
Results are one JSON-ready dict.
"""

from __future__ import annotations

import importlib.metadata
import os
import platform
import statistics
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from rtgp_lab.pipeline.frame import render
from rtgp_lab.reference.gl import gl_info, render_gl
from rtgp_lab.reference.gl_timed import TimedFrame
from rtgp_lab.reference.scenes import resolve_scene
from rtgp_lab.scene.model import Scene
from rtgp_lab.trace.schema import LEVELS

#: The scenes ``rtgp bench`` measures by default (see scene/builtin.py).
STANDARD_SCENES: tuple[str, ...] = (
    "icosphere",
    "layers",
    "near_plane",
    "default",
    "textured",
    "small_triangles",
)

#: Warm-up runs before the timed ones, per measurement.
WARMUPS: dict[str, int] = {"ours": 1, "llvmpipe_fair": 2, "llvmpipe_end_to_end": 1}

#: What one of our frame times covers.
OURS_INCLUDES = (
    "render(scene, W, H, trace=level) warm: the whole frame from the Scene's arrays to the "
    "colour (RGBA8) and depth (float32) arrays — vertex shading, clipping, culling, "
    "rasterization, fragment shading, texturing, stencil / depth tests and blending — plus "
    "the trace at that level; numba kernels already compiled or loaded (see first_call)"
)

#: What one fair llvmpipe frame time covers.
LLVMPIPE_FAIR_INCLUDES = (
    "TimedFrame.draw() warm (reference/gl_timed.py): bind the persistent framebuffer "
    "(RGBA8 + D24S8), set viewport and fixed state, clear colour, depth and stencil; per draw "
    "in scene order its cull / depth / stencil / blend state, its uniforms, its texture and "
    "one glDrawElements with a program made for its shading mode (no branches on the mode); "
    "glFinish; glReadPixels of colour (RGBA8) and depth (float). Made once before timing "
    "and not included (see setup_s): programs, vertex and index buffers, vertex arrays, "
    "textures, framebuffer"
)

#: What one end-to-end llvmpipe frame time covers.
LLVMPIPE_END_TO_END_INCLUDES = (
    "render_gl(fragments=False) end to end: Python-side attribute arrays (un-indexing, "
    "normals, float32 conversion) and buffer upload per draw, texture upload per textured "
    "draw, framebuffer (RGBA8 + D24S8) creation and clear, uniforms, the draws with one "
    "über-shader that branches on the shading mode and texture for every vertex and "
    "fragment, glFinish, readback of colour, depth (float) and stencil with the row flip, "
    "and release of every object; the GL context and shader program are created once per "
    "process (see first_call_gl)"
)


@dataclass(frozen=True)
class BenchSettings:
    """What to measure.

    Attributes:
        scenes: scene names (built-in, comparison scenes or .toml paths), in order.
        width, height: frame size in pixels.
        repeats: timed warm runs per measurement (at least 1), after the warm-up runs.
        levels: our trace levels to time, a non-empty subset of LEVELS (all by default).
    """

    scenes: tuple[str, ...] = STANDARD_SCENES
    width: int = 640
    height: int = 480
    repeats: int = 5
    levels: tuple[str, ...] = LEVELS


def _time(fn: Callable[[], Any]) -> float:
    start = time.perf_counter()
    fn()
    return time.perf_counter() - start


def _timings(fn: Callable[[], Any], repeats: int, warmups: int) -> dict[str, Any]:
    """``warmups`` untimed runs, then ``repeats`` timed runs.

    Returns:
        warmup_s (list of the warm-up times), median_s, min_s, samples_s (list).
    """
    return _interleaved({"fn": (fn, warmups)}, repeats)["fn"]


def _interleaved(
    fns: dict[str, tuple[Callable[[], Any], int]], repeats: int
) -> dict[str, dict[str, Any]]:
    """Each function's warm-up runs, then ``repeats`` rounds that time every function once,
    in turn: a slow spell of the machine (its other load, a shared host) falls on all of
    them alike instead of on whichever was timed during it, so their ratios stay fair.
    Within a round each function runs once untimed right before its timed run. Timed right
    after another function, a frame paid for the caches and memory that one left: the
    untraced frame, timed right after llvmpipe's end-to-end draw, mostly came out slower
    than the counters frame after it, which does more (counters / off 0.80-1.07 over four
    runs of the default scenes; 0.84-1.14 with the untimed run).

    Args:
        fns: name -> (function, warm-up runs).

    Returns:
        name -> ``_timings``' dict.
    """
    warmup = {name: [_time(fn) for _ in range(n)] for name, (fn, n) in fns.items()}
    samples: dict[str, list[float]] = {name: [] for name in fns}
    for _ in range(repeats):
        for name, (fn, _) in fns.items():
            fn()  # (the frame before, in a render loop)
            samples[name].append(_time(fn))
    return {
        name: {
            "warmup_s": warmup[name],
            "median_s": statistics.median(samples[name]),
            "min_s": min(samples[name]),
            "samples_s": samples[name],
        }
        for name in fns
    }


def _rates(t: dict[str, Any], counters: dict[str, float]) -> dict[str, Any]:
    """Add million fragments / s and million triangles / s over the median."""
    median = t["median_s"]
    t["mfragments_per_s"] = counters["fragments"] / median / 1e6 if median > 0 else None
    t["mtriangles_per_s"] = counters["triangles"] / median / 1e6 if median > 0 else None
    return t


def environment() -> dict[str, Any]:
    """CPUs, LP_NUM_THREADS, the GL renderer and package versions to record with times."""
    info = gl_info()
    available: int | None
    try:
        available = len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        available = os.cpu_count()
    versions: dict[str, str | None] = {}
    for package in ("numpy", "numba", "moderngl"):
        try:
            versions[package] = importlib.metadata.version(package)
        except importlib.metadata.PackageNotFoundError:
            versions[package] = None
    return {
        "cpus": os.cpu_count(),
        "cpus_available": available,
        "lp_num_threads": os.environ.get("LP_NUM_THREADS"),
        "numba_disable_jit": os.environ.get("NUMBA_DISABLE_JIT"),
        "numba_num_threads": os.environ.get("NUMBA_NUM_THREADS"),
        "gl_renderer": info["renderer"],
        "gl_version": info["version"],
        "python": platform.python_version(),
        "machine": platform.machine(),
        **versions,
    }


def bench_scene(
    name: str,
    scene: Scene,
    width: int,
    height: int,
    repeats: int,
    levels: Sequence[str] = LEVELS,
) -> dict[str, Any]:
    """All measurements of one scene (module docstring)."""
    counters = render(scene, width, height, trace="counters").counters

    def frame(level: str) -> Callable[[], Any]:
        return lambda: render(scene, width, height, trace=level)

    def end_to_end() -> Any:
        return render_gl(scene, width, height)

    start = time.perf_counter()
    timed = TimedFrame(scene, width, height)
    try:
        setup = time.perf_counter() - start
        fns = {level: (frame(level), WARMUPS["ours"]) for level in levels}
        fns["llvmpipe_fair"] = (timed.draw, WARMUPS["llvmpipe_fair"])
        fns["llvmpipe_end_to_end"] = (end_to_end, WARMUPS["llvmpipe_end_to_end"])
        times = _interleaved(fns, repeats)
        programs = [list(p) for p in timed.programs]
    finally:
        timed.release()
    ours = {level: _rates(times[level], counters) for level in levels}
    fair = {"setup_s": setup, **times["llvmpipe_fair"], "programs": programs}
    fair = _rates(fair, counters)
    e2e = _rates(times["llvmpipe_end_to_end"], counters)
    for t in ours.values():
        t["ratio_to_llvmpipe"] = t["median_s"] / fair["median_s"]
        t["ratio_to_llvmpipe_end_to_end"] = t["median_s"] / e2e["median_s"]

    # Replay of one pixel's history from a counters trace (re-runs the frame, scissored).
    trace = render(scene, width, height, trace="counters").trace
    x, y = width // 2, height // 2
    events = trace.pixel_history(x, y)
    replay = _timings(lambda: trace.pixel_history(x, y), repeats, WARMUPS["ours"])
    replay.update(pixel=[x, y], events=len(events))
    return {
        "scene": name,
        "triangles": int(counters["triangles"]),
        "triangles_rasterized": int(counters["triangles_rasterized"]),
        "fragments": int(counters["fragments"]),
        "fragments_written": int(counters["fragments_written"]),
        "pixels_covered": int(counters["pixels_covered"]),
        "ours": ours,
        "llvmpipe": {"fair": fair, "end_to_end": e2e},
        "replay_pixel_history": replay,
    }


def check_settings(settings: BenchSettings) -> None:
    """Raise ValueError with a one-line message if ``settings`` cannot be measured."""
    if settings.repeats < 1:
        raise ValueError(f"repeats must be at least 1, got {settings.repeats}")
    if not settings.scenes:
        raise ValueError("no scenes to measure")
    if not settings.levels:
        raise ValueError("no trace levels to measure")
    unknown = [lv for lv in settings.levels if lv not in LEVELS]
    if unknown:
        raise ValueError(
            f"unknown trace level {unknown[0]!r}: expected some of {', '.join(LEVELS)}"
        )


def run_bench(settings: BenchSettings = BenchSettings()) -> dict[str, Any]:
    """Measure every scene of ``settings``; JSON-ready.

    Raises:
        ValueError: repeats < 1, no scenes, no or unknown trace levels.
        SceneError: an unknown scene.
        GLUnavailable: no llvmpipe context.
    """
    check_settings(settings)
    w, h = settings.width, settings.height
    levels = tuple(dict.fromkeys(settings.levels))  # in the order given, once each
    scenes = [resolve_scene(name, w, h) for name in settings.scenes]  # fail before timing
    first = scenes[0]
    first_ours = _time(lambda: render(first, w, h))
    first_gl = _time(lambda: render_gl(first, w, h))
    return {
        "size": [w, h],
        "repeats": settings.repeats,
        "warmups": dict(WARMUPS),
        "levels": list(levels),
        "environment": environment(),
        "first_call": {
            "scene": settings.scenes[0],
            "trace": "off",
            "seconds": first_ours,
            "what": "first call incl. JIT/cache load: the first render() of this run, in which "
            "numba compiles its kernels or loads them from the on-disk cache (when the "
            "process has not rendered before)",
        },
        "first_call_gl": {
            "scene": settings.scenes[0],
            "seconds": first_gl,
            "what": "the first render_gl() of this run: EGL context creation and shader "
            "compile included when the process had no context yet",
        },
        "includes": {
            "ours": OURS_INCLUDES,
            "llvmpipe_fair": LLVMPIPE_FAIR_INCLUDES,
            "llvmpipe_end_to_end": LLVMPIPE_END_TO_END_INCLUDES,
        },
        "scenes": [
            bench_scene(name, scene, w, h, settings.repeats, levels)
            for name, scene in zip(settings.scenes, scenes, strict=True)
        ],
    }


def scene_names(names: Sequence[str] | None) -> tuple[str, ...]:
    """``names`` as a tuple, or STANDARD_SCENES when none are given."""
    return tuple(names) if names else STANDARD_SCENES
