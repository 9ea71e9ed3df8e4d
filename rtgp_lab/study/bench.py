"""The benchmark: our frame time at each trace level against llvmpipe's, scene by scene.

For every scene, in this process:
    ours[level]   render(scene, W, H, trace=level) for level in LEVELS: median (and min) of
                  ``repeats`` warm runs after one warm-up run;
    llvmpipe      render_gl(scene, W, H) without fragment records: median of warm runs after
                  one warm-up (LLVMPIPE_INCLUDES says what that covers);
    replay        Trace.pixel_history(x, y) of the centre pixel on a ``counters`` trace,
                  which re-runs the frame scissored to that pixel: median of warm runs;
    rates         fragments / s and triangles / s from our counters over each median, and
                  ratio = ours / llvmpipe (> 1: we are slower).
The first render of the process is timed apart ("first call incl. JIT/cache load"), as is
the first OpenGL frame (context creation, shader compile). Results are one JSON-ready dict.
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

#: What one llvmpipe frame time covers.
LLVMPIPE_INCLUDES = (
    "render_gl(fragments=False) end to end: Python-side attribute arrays (un-indexing, "
    "normals, float32 conversion) and buffer upload per draw, framebuffer (RGBA8 + D24S8) "
    "creation and clear, uniforms, the draws, glFinish, readback of colour, depth (float) "
    "and stencil with the row flip, and framebuffer release; the GL context and shader "
    "program are created once per process (see first_call_gl)"
)


@dataclass(frozen=True)
class BenchSettings:
    """What to measure.

    Attributes:
        scenes: scene names (built-in, comparison scenes or .toml paths), in order.
        width, height: frame size in pixels.
        repeats: timed warm runs per measurement (at least 1), after one warm-up run.
    """

    scenes: tuple[str, ...] = STANDARD_SCENES
    width: int = 640
    height: int = 480
    repeats: int = 5


def _time(fn: Callable[[], Any]) -> float:
    start = time.perf_counter()
    fn()
    return time.perf_counter() - start


def _timings(fn: Callable[[], Any], repeats: int) -> dict[str, Any]:
    """One warm-up run, then ``repeats`` timed runs: warmup_s, median_s, min_s, samples_s."""
    warmup = _time(fn)
    samples = [_time(fn) for _ in range(repeats)]
    return {
        "warmup_s": warmup,
        "median_s": statistics.median(samples),
        "min_s": min(samples),
        "samples_s": samples,
    }


def _rates(t: dict[str, Any], counters: dict[str, float]) -> dict[str, Any]:
    median = t["median_s"]
    t["fragments_per_s"] = counters["fragments"] / median if median > 0 else None
    t["triangles_per_s"] = counters["triangles"] / median if median > 0 else None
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
        "gl_renderer": info["renderer"],
        "gl_version": info["version"],
        "python": platform.python_version(),
        "machine": platform.machine(),
        **versions,
    }


def bench_scene(name: str, scene: Scene, width: int, height: int, repeats: int) -> dict[str, Any]:
    """All measurements of one scene (module docstring)."""
    counters = render(scene, width, height, trace="counters").counters
    ours: dict[str, Any] = {}
    for level in LEVELS:

        def frame(level: str = level) -> Any:
            return render(scene, width, height, trace=level)

        ours[level] = _rates(_timings(frame, repeats), counters)
    gl = _rates(_timings(lambda: render_gl(scene, width, height), repeats), counters)
    for level in LEVELS:
        ours[level]["ratio_to_llvmpipe"] = ours[level]["median_s"] / gl["median_s"]

    # Replay of one pixel's history from a counters trace (re-runs the frame, scissored).
    trace = render(scene, width, height, trace="counters").trace
    x, y = width // 2, height // 2
    events = trace.pixel_history(x, y)
    replay = _timings(lambda: trace.pixel_history(x, y), repeats)
    replay.update(pixel=[x, y], events=len(events))
    return {
        "scene": name,
        "triangles": int(counters["triangles"]),
        "triangles_rasterized": int(counters["triangles_rasterized"]),
        "fragments": int(counters["fragments"]),
        "fragments_written": int(counters["fragments_written"]),
        "pixels_covered": int(counters["pixels_covered"]),
        "ours": ours,
        "llvmpipe": gl,
        "replay_pixel_history": replay,
    }


def run_bench(settings: BenchSettings = BenchSettings()) -> dict[str, Any]:
    """Measure every scene of ``settings``; JSON-ready.

    Raises:
        ValueError: repeats < 1 or no scenes.
        SceneError: an unknown scene.
        GLUnavailable: no llvmpipe context.
    """
    if settings.repeats < 1:
        raise ValueError(f"repeats must be at least 1, got {settings.repeats}")
    if not settings.scenes:
        raise ValueError("no scenes to measure")
    w, h = settings.width, settings.height
    scenes = [resolve_scene(name, w, h) for name in settings.scenes]  # fail before timing
    first = scenes[0]
    first_ours = _time(lambda: render(first, w, h))
    first_gl = _time(lambda: render_gl(first, w, h))
    return {
        "size": [w, h],
        "repeats": settings.repeats,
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
        "llvmpipe_includes": LLVMPIPE_INCLUDES,
        "scenes": [
            bench_scene(name, scene, w, h, settings.repeats)
            for name, scene in zip(settings.scenes, scenes, strict=True)
        ],
    }


def scene_names(names: Sequence[str] | None) -> tuple[str, ...]:
    """``names`` as a tuple, or STANDARD_SCENES when none are given."""
    return tuple(names) if names else STANDARD_SCENES
