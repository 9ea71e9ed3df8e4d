"""``rtgp physics [WORLD|TRACE|FILE.json]``: rigid bodies, springs and joints stepped by a
chosen integrator and solver, on screen or headless.

    rtgp physics ragdoll                         the physics screen (``tui.physics``)
    rtgp physics chain --out DIR                 headless: DIR/physics.npz and a summary
    rtgp physics ragdoll --method rk4 --iterations 20 --substeps 2 --out DIR
    rtgp physics chain --solver relax --out DIR  Jakobsen's relaxation instead of impulses
    rtgp physics my_world.json --out DIR         a world file (the trace's meta: bodies,
                                                 terms, joints, settings)
    rtgp physics DIR/physics.npz --out DIR2      a saved trace, replayed (it must match)
    rtgp physics ragdoll --out DIR --snapshot 90 --body torso   and DIR/frame_90.png
    rtgp physics --list                          the built-in worlds

``--steps`` and ``--dt`` default to the world's own (``physics.worlds.WORLDS``); the other
options override the world's settings. A saved trace keeps its own. Every error (an unknown
world or method, a negative mass, a zero-length spring, a joint to a missing body, a NaN)
is one line naming the value and what was expected, exit status 2, checked before anything
is written; the trace has no wall times, so the same world gives the same bytes.
"""

from __future__ import annotations

import argparse
import json
import math
from dataclasses import replace
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np

from rtgp_lab.commands.args import UsageError, need_terminal, out_folder
from rtgp_lab.commands.collide_cmd import is_trace_path, parse_dt, parse_steps
from rtgp_lab.files import Writer, write_files
from rtgp_lab.physics.integrators import METHODS
from rtgp_lab.physics.worlds import WORLDS
from rtgp_lab.png import encode_png

DEFAULT_WORLD = "ragdoll"
DEFAULT_STEPS = 240
DEFAULT_DT = 1 / 60
MAX_ITERATIONS = 1000
MAX_SUBSTEPS = 100


def add_arguments(c: argparse.ArgumentParser) -> None:
    """The ``physics`` command's arguments."""
    c.add_argument(
        "source",
        nargs="?",
        default=DEFAULT_WORLD,
        help=f"a built-in world ({', '.join(WORLDS)}), a world file (.json) or a saved "
        f"physics trace (.npz); default {DEFAULT_WORLD}",
    )
    c.add_argument("--steps", help="frames to simulate (default: the world's)")
    c.add_argument("--dt", help="frame length in seconds (default: the world's)")
    c.add_argument("--method", help=f"integrator: {', '.join(METHODS)}")
    c.add_argument("--solver", help="joint solver: impulses or relax")
    c.add_argument("--iterations", help="solver sweeps per step")
    c.add_argument("--substeps", help="steps per frame")
    c.add_argument("--baumgarte", help="fraction β of a joint's error removed per step, [0, 1]")
    c.add_argument("--correction", help="joint position correction: baumgarte or split")
    c.add_argument("--no-warm-start", action="store_true", help="start every solve from zero")
    c.add_argument("--out", help="headless: write DIR/physics.npz and print a summary")
    c.add_argument("--snapshot", help="with --out: also DIR/frame_STEP.png, a 3D picture")
    c.add_argument("--body", help="with --snapshot: the body to highlight (name or index)")
    c.add_argument("--list", action="store_true", help="list the built-in worlds")


def _whole(option: str, text: str | None, maximum: int) -> int | None:
    if text is None:
        return None
    try:
        value = int(text)
    except ValueError:
        raise UsageError(
            f"--{option} {text!r}: expected a whole number from 1 to {maximum}"
        ) from None
    if not 1 <= value <= maximum:
        raise UsageError(f"--{option} {text!r}: expected a whole number from 1 to {maximum}")
    return value


def _check(args: argparse.Namespace) -> dict[str, Any]:
    """Every option, validated (UsageError names the first bad one)."""
    source = args.source
    kind = "trace" if is_trace_path(source) else "file" if source.endswith(".json") else "world"
    if kind == "world" and source not in WORLDS:
        raise UsageError(
            f"world {source!r}: expected a built-in world ({', '.join(WORLDS)}), a world "
            "file (.json) or a saved physics trace (.npz)"
        )
    overrides = ("steps", "dt", "method", "solver", "iterations", "substeps", "baumgarte",
                 "correction")  # fmt: skip
    if kind == "trace":
        for option in overrides:
            if getattr(args, option) is not None:
                raise UsageError(f"--{option}: a saved trace keeps its own frames and settings")
        if args.no_warm_start:
            raise UsageError("--no-warm-start: a saved trace keeps its own settings")
    if args.method is not None and args.method not in METHODS:
        raise UsageError(f"--method {args.method!r}: expected one of {', '.join(METHODS)}")
    if args.solver is not None and args.solver not in ("impulses", "relax"):
        raise UsageError(f"--solver {args.solver!r}: expected impulses or relax")
    if args.correction is not None and args.correction not in ("baumgarte", "split"):
        raise UsageError(f"--correction {args.correction!r}: expected baumgarte or split")
    baumgarte = None
    if args.baumgarte is not None:
        try:
            baumgarte = float(args.baumgarte)
        except ValueError:
            baumgarte = math.nan
        if not (math.isfinite(baumgarte) and 0.0 <= baumgarte <= 1.0):
            raise UsageError(f"--baumgarte {args.baumgarte!r}: expected a number in [0, 1]")
    snapshot = None
    if args.snapshot is not None:
        if args.out is None:
            raise UsageError("--snapshot: needs --out DIR (the screen makes pictures with s)")
        try:
            snapshot = int(args.snapshot)
        except ValueError:
            raise UsageError(f"--snapshot {args.snapshot!r}: expected a frame number") from None
    if args.body is not None and args.snapshot is None:
        raise UsageError("--body: needs --snapshot STEP")
    return {
        "snapshot": snapshot,
        "kind": kind,
        "steps": None if args.steps is None else parse_steps(args.steps),
        "dt": None if args.dt is None else parse_dt(args.dt),
        "iterations": _whole("iterations", args.iterations, MAX_ITERATIONS),
        "substeps": _whole("substeps", args.substeps, MAX_SUBSTEPS),
        "baumgarte": baumgarte,
        "out": out_folder(args.out) if args.out else None,
    }


def _settings(base, args: argparse.Namespace, options: dict[str, Any]):
    """``base`` with the command line's overrides."""
    changes: dict[str, Any] = {}
    for name in ("method", "solver", "correction"):
        if getattr(args, name) is not None:
            changes[name] = getattr(args, name)
    for name in ("iterations", "substeps", "baumgarte"):
        if options[name] is not None:
            changes[name] = options[name]
    if args.no_warm_start:
        changes["warm_start"] = False
    return replace(base, **changes)


def load(source: str, args: argparse.Namespace, options: dict[str, Any]):
    """The world to run and its (frames, dt); or, for a saved trace, the trace itself and its
    replay. ValueError of the world's own checks become UsageError (one line)."""
    from rtgp_lab.physics.record import PhysicsTrace
    from rtgp_lab.physics.world import PhysicsWorld, replay
    from rtgp_lab.physics.worlds import make_world

    if options["kind"] == "trace":
        saved = PhysicsTrace.load(source)
        try:
            again = replay(saved)
        except (ValueError, TypeError, KeyError) as exc:
            raise UsageError(f"{source}: {exc}") from None
        return saved, again
    try:
        if options["kind"] == "file":
            path = Path(source)
            if not path.is_file():
                raise UsageError(f"{source}: no such world file")
            try:
                meta = json.loads(path.read_text())
            except (json.JSONDecodeError, UnicodeDecodeError) as exc:
                raise UsageError(f"{source}: not valid JSON ({exc})") from None
            world = PhysicsWorld.from_description(meta)
            settings = _settings(world.settings, args, options)
            name = world.name or path.stem
            world = PhysicsWorld(world.bodies, world.terms, world.joints, settings, name)
            steps, dt = DEFAULT_STEPS, DEFAULT_DT
        else:
            spec = WORLDS[source]
            world = make_world(source, _settings(spec.settings, args, options))
            steps, dt = spec.steps, spec.dt
    except UsageError:
        raise
    except ValueError as exc:
        raise UsageError(f"{source}: {exc}") from None
    steps = options["steps"] or steps
    dt = options["dt"] or dt
    try:
        for _ in range(steps):
            world.step(dt)
    except ValueError as exc:  # divergence: one line, nothing written
        raise UsageError(f"{source}: {exc}") from None
    return world.trace, None


def cmd_physics(args: argparse.Namespace) -> int:
    """Run ``rtgp physics``."""
    if args.list:
        for w in WORLDS.values():
            print(f"{w.name:<9} {w.summary} ({w.steps} frames of {w.dt * 1e3:.2f} ms)")
        return 0
    options = _check(args)
    if options["out"] is None:
        need_terminal("physics screen", "--out DIR writes the trace and a summary instead")
        trace, _ = load(args.source, args, options)  # errors are one line, before the screen
        from rtgp_lab.tui.physics import run

        return run(lambda progress: trace, Path(args.source).stem)
    trace, again = load(args.source, args, options)
    if again is not None:
        same = all(
            np.array_equal(trace.table(t)[c], again.table(t)[c])
            for t in trace.tables
            for c in trace.table(t)
        )
        print(f"replay of {args.source}: {'equal to the recording' if same else 'DIFFERS'}")
        if not same:
            raise UsageError(f"{args.source}: the replay differs from the recording")
    files: dict[str, Writer] = {"physics.npz": trace.save}
    if options["snapshot"] is not None:
        step = options["snapshot"]
        if not 0 <= step < trace.n_steps:
            raise UsageError(f"--snapshot {step}: the world has frames 0..{trace.n_steps - 1}")
        body = _body(args.body, [b["name"] for b in trace.meta["bodies"]])
        from rtgp_lab.snapshot.physics import physics_picture

        # Drawn before any file is opened: VTK aborts the process on some failures.
        image = physics_picture(trace, step, body, size=(960, 720))
        files[f"frame_{step}.png"] = partial(encode_png, image)
    out: Path = options["out"]
    out.mkdir(parents=True, exist_ok=True)
    write_files(out, files)
    print(summary(trace))
    print(f"wrote {', '.join(str(out / name) for name in files)} (no wall times: the same "
          "world gives the same bytes)")  # fmt: skip
    return 0


def _body(text: str | None, names: list[str]) -> int | None:
    if text is None:
        return None
    if text.isdigit() and int(text) < len(names):
        return int(text)
    if text in names:
        return names.index(text)
    raise UsageError(f"--body {text!r}: not a body; the bodies are {', '.join(names)}")


def summary(trace) -> str:
    """Energy, momentum, joint errors, solver work and quaternion drift over the frames."""
    meta = trace.meta
    s = trace.table("steps")
    b = trace.table("bodies")
    it = trace.table("iterations")
    settings = meta["settings"]
    n_steps = trace.n_steps
    e = s["energy"]
    p = np.stack([s[f"momentum_{c}"] for c in "xyz"], axis=1)
    names = [j.get("name") or j["kind"] for j in meta["joints"]]
    lines = [
        f"{meta.get('name') or 'world'}: {len(meta['bodies'])} bodies, {len(meta['joints'])} "
        f"joints, {len(meta['terms'])} force terms; {n_steps} frames of "
        f"{float(s['dt'][0]) * 1e3:.2f} ms; {settings['method']}, {settings['solver']} × "
        f"{settings['iterations']}, {settings['substeps']} substep(s), warm start "
        f"{'on' if settings['warm_start'] else 'off'}, β = {settings['baumgarte']}",
        f"energy    {e[0]:.6g} J after frame 0 → {e[-1]:.6g} J (min {e.min():.6g}, max "
        f"{e.max():.6g})",
        f"momentum  |Σ m v| {np.linalg.norm(p[0]):.6g} → {np.linalg.norm(p[-1]):.6g} kg m/s",
        f"forces    {int(s['evaluations'].sum())} evaluations of the force sum",
        f"rotation  largest | |q| − 1 | before renormalizing: {np.abs(b['norm_q'] - 1).max():.3g}",
    ]
    if names:
        worst = s["worst_position_error"]
        k = int(np.argmax(worst))
        lines.append(
            f"joints    worst |C| {worst.max():.3g} (frame {k}, {names[int(s['worst_joint'][k])]}),"
            f" last frame {worst[-1]:.3g}; worst |J u + b| after a solve "
            f"{s['worst_velocity_error'].max():.3g}; {len(it['joint'])} joint updates"
        )
    return "\n".join(lines)
