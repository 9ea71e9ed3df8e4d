"""``rtgp trace TRACE (--summary | --pixel X,Y | --prim N | --vertex N) [--json]``: ask a
saved trace a question and print the answer as text or JSON."""

from __future__ import annotations

import argparse
import json
from collections.abc import Sequence
from typing import Any

import numpy as np

from rtgp_lab.commands.args import parse_ints


def add_arguments(t: argparse.ArgumentParser) -> None:
    """The ``trace`` command's arguments."""
    t.add_argument("trace", help="a trace.npz written by `rtgp render --trace ...`")
    g = t.add_mutually_exclusive_group(required=True)
    g.add_argument("--summary", action="store_true", help="sizes, level and counters")
    g.add_argument("--pixel", help="X,Y image pixel (y from the top): its history")
    g.add_argument("--prim", type=int, help="a triangle's journey")
    g.add_argument("--vertex", type=int, help="a vertex's journey through the spaces")
    t.add_argument("--json", action="store_true", help="print JSON")


def cmd_trace(args: argparse.Namespace) -> int:
    """Run ``rtgp trace``."""
    from rtgp_lab.pipeline.frame import load_trace

    trace = load_trace(args.trace)
    result: Any
    if args.summary:
        result = trace.summary()
    elif args.pixel:
        x, y = parse_ints(args.pixel, 2, "--pixel")
        result = [e.__dict__ for e in trace.pixel_history(x, y)]
    elif args.prim is not None:
        result = trace.triangle_journey(args.prim)
    else:
        result = trace.vertex_journey(args.vertex)
    if args.json:
        print(json.dumps(result, indent=1, default=_json_default))
    else:
        print(_format(result, args))
    return 0


def _json_default(o: Any) -> Any:
    if isinstance(o, np.generic):
        return o.item()
    raise TypeError(f"not JSON serializable: {type(o).__name__}")


def _format(result: Any, args: argparse.Namespace) -> str:
    """Readable text for the terminal."""
    if args.pixel:
        if not result:
            return f"pixel {args.pixel}: no fragments (the clear value stands)"
        head = (
            f"{'piece':>6} {'prim':>6} {'draw':>4} {'depth':>10} {'before':>10} "
            f"{'test':>6} {'stencil':>9} {'src rgba':>18} {'before rgba':>18} "
            f"{'after rgba':>18}"
        )
        lines = [
            f"history of pixel {args.pixel} (x from the left, y from the top), in draw order",
            head,
        ]
        for e in result:
            lines.append(
                f"{e['piece_id']:>6} {e['prim_id']:>6} {e['draw_id']:>4} {e['depth']:>10.7f} "
                f"{e['depth_before']:>10.7f} {_verdict(e):>6} "
                f"{e['stencil_before']:>3}->{e['stencil_after']:<3}  "
                f"{_rgba(e['src']):>18} {_rgba(e['color_before']):>18} "
                f"{_rgba(e['color_after']):>18}"
            )
            if e["samples"]:  # a multisampled frame: each covered sample's depth test
                lines.append("       samples: " + "  ".join(
                    f"{k} {d:.7f} {'pass' if ok else 'fail'}" for k, d, ok, _ in e["samples"]
                ))  # fmt: skip
        return "\n".join(lines)
    lines = []
    for key, value in result.items():
        if isinstance(value, dict):
            lines.append(f"{key}:")
            lines.extend(f"  {k:<24} {_num(v)}" for k, v in value.items())
        elif isinstance(value, list) and value and isinstance(value[0], dict):
            lines.append(f"{key}:")
            lines.extend(
                f"  {', '.join(f'{k}={_num(v)}' for k, v in row.items())}" for row in value
            )
        else:
            lines.append(f"{key:<26} {_num(value)}")
    return "\n".join(lines)


def _verdict(e: dict[str, Any]) -> str:
    """A fragment's merge verdict: ``s-fail`` (stencil test), ``fail`` (depth), ``pass``."""
    if not e["stencil_pass"]:
        return "s-fail"
    return "pass" if e["depth_pass"] else "fail"


def _num(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.6g}"
    if isinstance(v, list):
        return "[" + ", ".join(_num(x) for x in v) + "]"
    return str(v)


def _rgba(c: Sequence[int]) -> str:
    return ",".join(f"{v:3d}" for v in c)
