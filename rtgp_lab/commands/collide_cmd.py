"""``rtgp collide [WORLD|TRACE]``: a collision world stepped through broad → mid → narrow
phase → response, on screen or headless.

    rtgp collide                         the collision screen on the built-in world ``chain``
    rtgp collide pile --steps 90 --broad grid
    rtgp collide out/world.npz           a saved collision trace
    rtgp collide pile --out DIR          headless: DIR/world.npz and a per-phase summary
    rtgp collide chain --out DIR --snapshot 0 --pair ball-a,ball-b   and DIR/step_0.png
    rtgp collide --list                  the built-in worlds

``--steps`` and ``--dt`` default to the world's own (``collision.worlds.WORLDS``); a saved
trace keeps its steps, dt and broad phase. The trace is written without wall times unless
``--timings`` is given, so the same world gives the same bytes. Every error is one line
naming the value and what was expected (exit status 2), checked before anything is run or
written; files are written under temporary names and renamed when all are complete.
"""

from __future__ import annotations

import argparse
import math
import zipfile
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np

from rtgp_lab.collision.broad import METHODS
from rtgp_lab.collision.worlds import WORLDS
from rtgp_lab.commands.args import UsageError, need_terminal, out_folder, parse_size
from rtgp_lab.files import Writer, write_files
from rtgp_lab.jit_notice import compile_notice
from rtgp_lab.limits import check_picture_memory
from rtgp_lab.png import encode_png

#: The world the screen opens on: every outcome of the chain shows at its first step.
DEFAULT_WORLD = "chain"
MAX_STEPS = 100_000


def add_arguments(c: argparse.ArgumentParser) -> None:
    """The ``collide`` command's arguments."""
    c.add_argument(
        "source",
        nargs="?",
        default=DEFAULT_WORLD,
        help=f"a built-in world ({', '.join(WORLDS)}) or a saved collision trace "
        f"(.npz); default {DEFAULT_WORLD}",
    )
    c.add_argument("--steps", help="steps to simulate (default: the world's)")
    c.add_argument("--dt", help="time step in seconds (default: the world's)")
    c.add_argument("--broad", help=f"broad phase: {', '.join(METHODS)} (default sap)")
    c.add_argument("--out", help="headless: write DIR/world.npz and print a per-phase summary")
    c.add_argument(
        "--timings",
        action="store_true",
        help="keep the wall times in world.npz (its bytes then vary run to run)",
    )
    c.add_argument("--snapshot", help="with --out: also DIR/step_STEP.png, a 3D picture")
    c.add_argument("--pair", help="with --snapshot: the pair to highlight, A,B (names or indices)")
    c.add_argument("--view", default="world", help="with --snapshot: world or pair")
    c.add_argument("--size", default="960x720", help="with --snapshot: WIDTHxHEIGHT")
    c.add_argument("--list", action="store_true", help="list the built-in worlds")


def is_trace_path(text: str) -> bool:
    """A saved trace (``.npz`` or another existing zip file), not a world name."""
    path = Path(text)
    return path.suffix == ".npz" or (path.is_file() and zipfile.is_zipfile(path))


def parse_steps(text: str) -> int:
    try:
        steps = int(text)
    except ValueError:
        raise UsageError(f"--steps {text!r}: expected a whole number of steps ≥ 1") from None
    if not 1 <= steps <= MAX_STEPS:
        raise UsageError(f"--steps {text!r}: expected a whole number from 1 to {MAX_STEPS}")
    return steps


def parse_dt(text: str) -> float:
    try:
        dt = float(text)
    except ValueError:
        raise UsageError(f"--dt {text!r}: expected a time step in seconds, e.g. 0.01") from None
    if not (math.isfinite(dt) and 0.0 < dt <= 1.0):
        raise UsageError(f"--dt {text!r}: expected seconds in (0, 1], e.g. 0.01")
    return dt


def _check(args: argparse.Namespace) -> dict[str, Any]:
    """Every option, validated (UsageError names the first bad one)."""
    from rtgp_lab.snapshot.collision import COLLISION_VIEWS

    trace_given = is_trace_path(args.source)
    if not trace_given and args.source not in WORLDS:
        raise UsageError(
            f"world {args.source!r}: expected a built-in world ({', '.join(WORLDS)}) "
            "or a saved collision trace (.npz)"
        )
    if trace_given:
        for option in ("steps", "dt", "broad"):
            if getattr(args, option) is not None:
                raise UsageError(
                    f"--{option}: a saved trace keeps its own steps, dt and broad phase"
                )
    if args.broad is not None and args.broad not in METHODS:
        raise UsageError(f"--broad {args.broad!r}: expected one of {', '.join(METHODS)}")
    out = out_folder(args.out) if args.out else None
    if args.snapshot is not None and out is None:
        raise UsageError("--snapshot: needs --out DIR (the screen makes pictures with s)")
    if args.view not in COLLISION_VIEWS:
        raise UsageError(f"--view {args.view!r}: expected one of {', '.join(COLLISION_VIEWS)}")
    snapshot = None
    if args.snapshot is not None:
        try:
            snapshot = int(args.snapshot)
        except ValueError:
            raise UsageError(f"--snapshot {args.snapshot!r}: expected a step number") from None
    return {
        "trace": trace_given,
        "steps": None if args.steps is None else parse_steps(args.steps),
        "dt": None if args.dt is None else parse_dt(args.dt),
        "broad": args.broad or "sap",
        "out": out,
        "snapshot": snapshot,
    }


def _parse_pair(text: str, names: list[str]) -> tuple[int, int]:
    parts = [p.strip() for p in text.split(",")]
    if len(parts) != 2:
        raise UsageError(f"--pair {text!r}: expected two bodies A,B (names or indices)")
    ids = []
    for p in parts:
        if p.isdigit() and int(p) < len(names):
            ids.append(int(p))
        elif p in names:
            ids.append(names.index(p))
        else:
            raise UsageError(
                f"--pair {text!r}: {p!r} is not a body; the bodies are {', '.join(names)}"
            )
    if ids[0] == ids[1]:
        raise UsageError(f"--pair {text!r}: expected two different bodies")
    return ids[0], ids[1]


def load(source: str, options: dict[str, Any], progress=None, trace=None):
    """The trace to show: ``trace`` or the saved one, or the built-in world stepped
    (``options`` from ``_check``)."""
    from rtgp_lab.collision import WorldSettings, WorldTrace
    from rtgp_lab.collision.worlds import make_world, simulate

    if options["trace"]:
        return trace if trace is not None else WorldTrace.load(source)
    world = make_world(source, WorldSettings(broad_phase=options["broad"]))
    spec = WORLDS[source]
    steps = options["steps"] or spec.steps
    simulate(world, steps, options["dt"] or spec.dt, progress)
    return world.trace


def cmd_collide(args: argparse.Namespace) -> int:
    """Run ``rtgp collide``."""
    if args.list:
        for w in WORLDS.values():
            print(f"{w.name:<8} {w.summary} ({w.steps} steps of {w.dt * 1e3:.2f} ms)")
        return 0
    options = _check(args)
    if options["out"] is None:
        need_terminal("collision screen", "--out DIR writes the trace and a summary instead")
        from rtgp_lab.tui.collision import run

        name = Path(args.source).stem if options["trace"] else args.source
        return run(lambda progress: load(args.source, options, progress), name)
    # Check the snapshot's step and pair before stepping the world.
    saved = None
    if options["trace"]:
        from rtgp_lab.collision import WorldTrace

        saved = WorldTrace.load(args.source)
        n_steps, bodies = saved.n_steps, saved.bodies()
    else:
        n_steps = options["steps"] or WORLDS[args.source].steps
        bodies = tuple(WORLDS[args.source].bodies())
    names = [b.name or f"body {i}" for i, b in enumerate(bodies)]
    picture = _picture(n_steps, names, args, options) if options["snapshot"] is not None else None
    with compile_notice():
        trace = load(args.source, options, trace=saved)
    files: dict[str, Writer] = {"world.npz": lambda p: trace.save(p, timings=args.timings)}
    if picture is not None:
        # Drawn before any file is opened: VTK aborts the process on some failures.
        files[f"step_{options['snapshot']}.png"] = partial(encode_png, picture(trace))
    out: Path = options["out"]
    out.mkdir(parents=True, exist_ok=True)
    write_files(out, files)
    print(summary(trace))
    note = "" if args.timings else " (without wall times: the same world gives the same bytes)"
    print(f"wrote {', '.join(str(out / name) for name in files)}{note}")
    return 0


def _picture(n_steps: int, names: list[str], args: argparse.Namespace, options: dict[str, Any]):
    """Check the snapshot's step, pair, view and size; return picture(trace), its image."""
    from rtgp_lab.pipeline.frame import MAX_SIZE

    size = parse_size(args.size, maximum=MAX_SIZE)
    check_picture_memory(*size, what="collide --snapshot")
    step = options["snapshot"]
    if not 0 <= step < n_steps:
        raise UsageError(f"--snapshot {step}: the world has steps 0..{n_steps - 1}")
    pair = None if args.pair is None else _parse_pair(args.pair, names)
    if args.view == "pair" and pair is None:
        raise UsageError("--view pair: needs --pair A,B")

    def picture(trace) -> np.ndarray:
        from rtgp_lab.snapshot.collision import collision_picture

        return collision_picture(trace, step, pair, args.view, size).image

    return picture


def summary(trace) -> str:
    """Pairs tested, kept and dropped per phase over all steps; contacts, impulses, times."""
    bodies = trace.bodies()
    n, steps = len(bodies), trace.n_steps
    s = trace.table("steps")
    mid = trace.table("mid_phase")["outcome"]
    contacts, impulses = trace.table("contacts"), trace.table("impulses")
    tri = trace.table("triangle_pairs")
    touching = len(np.unique(contacts["step"] * (n * n + 1) + contacts["pair"]))
    candidates = steps * n * (n - 1) // 2
    broad, kept = int(s["broad_pairs"].sum()), int(s["mid_kept"].sum())
    name = trace.meta.get("name") or "world"
    dt = float(s["dt"][0])
    lines = [
        f"{name}: {n} bodies ({sum(b.static for b in bodies)} static), {steps} steps of "
        f"{dt * 1e3:.2f} ms (t = 0 → {float(s['time'][-1] + s['dt'][-1]):.3f} s), broad "
        f"phase {trace.settings().broad_phase}",
        f"{'phase':<9} {'pairs in':>9} {'kept':>8} {'dropped':>8}  work and reasons",
        f"{'broad':<9} {candidates:>9} {broad:>8} {candidates - broad:>8}  "
        f"{int(s['broad_tests'].sum())} box tests, {int(s['swaps'].sum())} SAP swaps; "
        "dropped: AABBs apart",
        f"{'mid':<9} {broad:>9} {kept:>8} {broad - kept:>8}  {int(s['mid_tests'].sum())} "
        f"BV tests; dropped: {int((mid == 1).sum())} spheres apart, {int((mid == 2).sum())} "
        f"OBBs apart, {int((mid == 3).sum())} both static",
        f"{'narrow':<9} {kept:>9} {touching:>8} {kept - touching:>8}  "
        f"{int(s['bvh_tests'].sum())} BVH tests, {len(tri['hit'])} triangle pairs "
        f"({int(tri['hit'].sum())} hit); dropped: the exact test found a gap",
        f"{'response':<9} {touching:>9}  {len(contacts['pair'])} contact points, "
        f"{int((impulses['impulse'] > 0).sum())} impulses > 0, Σ j = "
        f"{float(impulses['impulse'].sum()):.3f} N s, "
        f"{len(trace.table('corrections')['pair'])} position corrections",
        f"{'friction':<9} {'':>9}  Σ |j_t| = {float(impulses['jt'].sum()):.3f} N s, "
        f"{int(impulses['sliding'].sum())} of {len(impulses['jt'])} points sliding, the "
        "others sticking",
    ]
    if trace.has_timings:
        t = trace.table("timings")
        parts = {
            "update": "time_u",
            "broad + mid": "time_v",
            "narrow": "time_p",
            "response": "time_response",
        }
        # Step 0 also loads (or, on a first run, compiles) the numba kernels: apart.
        later = slice(1, None) if len(t["step"]) > 1 else slice(None)
        total = sum(float(t[c][later].sum()) for c in parts.values())
        first = sum(float(t[c][0]) for c in parts.values()) if len(t["step"]) > 1 else 0.0
        lines.append(
            "time      "
            + " · ".join(f"{k} {float(t[c][later].sum()) * 1e3:.1f} ms" for k, c in parts.items())
            + f" (total {total * 1e3:.1f} ms"
            + (f" over steps 1–{len(t['step']) - 1}; step 0, which also loads or compiles "
               f"the numba kernels: {first * 1e3:.1f} ms)" if first else ")")
        )  # fmt: skip
    return "\n".join(lines)
