"""A log-log scatter chart drawn with characters, for a study's terminal output.

    print(loglog({"rk4": (evals, errors)}, {"rk4": "4"}, failed={"rk4": [False, ...]}))

Each series is drawn with its own symbol; a point marked failed is drawn as ``FAILED``, on
the chart's top row at its x (a diverged run, whose value means nothing), or with
``failed_at_value`` at its value (a crease, a seam: a wrong but meaningful answer), so the
chart shows where a method fails as well as how it converges.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

FAILED = "×"


def loglog(series: Mapping[str, tuple[Sequence[float], Sequence[float]]],
           symbols: Mapping[str, str], failed: Mapping[str, Sequence[bool]] | None = None,
           width: int = 64, height: int = 16, x_label: str = "x",
           y_label: str = "y", failed_at_value: bool = False) -> str:  # fmt: skip
    """The chart as lines of text (y grows upwards; axes labelled with powers of ten).

    Args:
        series: name -> (xs, ys), positive values (others are skipped unless failed:
            a diverged run's y may be inf or nan).
        symbols: name -> one character.
        failed: name -> per point, True where the method failed (drawn as ``FAILED``).
        width, height: the plotting area in characters.
        x_label, y_label: axis names.
        failed_at_value: draw a failed point at its (finite) y, inside the y range, instead
            of on the top row.
    """
    failed = failed or {}
    points = [
        (math.log10(x), math.log10(y))
        for name, (xs, ys) in series.items()
        for i, (x, y) in enumerate(zip(xs, ys, strict=True))
        if x > 0 and 0 < y < math.inf and (failed_at_value or not _failed(failed, name, i))
    ]
    all_x = [math.log10(x) for xs, _ in series.values() for x in xs if x > 0]
    if not all_x or not (points or any(flag for flags in failed.values() for flag in flags)):
        return "(nothing to chart)"
    x_lo, x_hi = min(all_x), max(all_x)
    # Every point failed: no y range, the failures on the top row show where.
    y_lo, y_hi = (min(p[1] for p in points), max(p[1] for p in points)) if points else (0.0, 1.0)
    x_hi, y_hi = max(x_hi, x_lo + 1e-9), max(y_hi, y_lo + 1e-9)
    grid = [[" "] * width for _ in range(height)]

    def column(lx: float) -> int:
        return min(width - 1, round((lx - x_lo) / (x_hi - x_lo) * (width - 1)))

    for name, (xs, ys) in series.items():
        for i, (x, y) in enumerate(zip(xs, ys, strict=True)):
            if x <= 0:
                continue
            bad = _failed(failed, name, i)
            if bad and not (failed_at_value and 0 < y < math.inf):
                grid[0][column(math.log10(x))] = FAILED
            elif 0 < y < math.inf:
                level = round((math.log10(y) - y_lo) / (y_hi - y_lo) * (height - 1))
                grid[height - 1 - level][column(math.log10(x))] = FAILED if bad else symbols[name]
    lines = [f"{y_label} (log10, {y_lo:.1f} .. {y_hi:.1f}; {FAILED} = failed)"]
    for r, row in enumerate(grid):
        value = y_hi - r * (y_hi - y_lo) / (height - 1)
        tick = f"{value:6.1f}" if r in (0, height // 2, height - 1) else " " * 6
        lines.append(f"{tick} |{''.join(row)}")
    lines.append(" " * 7 + "+" + "-" * width)
    lines.append(f"{' ' * 8}{x_lo:<8.1f}{x_label + ' (log10)':^{width - 16}}{x_hi:>8.1f}")
    lines.append("  " + "   ".join(f"{symbols[name]} {name}" for name in series))
    return "\n".join(lines)


def _failed(failed: Mapping[str, Sequence[bool]], name: str, i: int) -> bool:
    flags = failed.get(name)
    return bool(flags[i]) if flags is not None else False


# A matplotlib figure in characters ------------------------------------------------------------
SYMBOLS = "o+x*#@%&=~^v"


def figure_chart(fig: object, width: int = 64, height: int = 14) -> str:
    """Every axes of a matplotlib figure drawn with characters: the same lines and scatter
    points, the same log or linear axes, titles and labels, one symbol per series.

    This is how each study's terminal chart is the chart its PNG shows: ``report`` draws it
    from the figure the study's ``chart`` made.
    """
    axes = getattr(fig, "axes", [])
    return "\n\n".join(axes_chart(ax, width, height) for ax in axes)


def _series(ax: object) -> list[tuple[str, list[float], list[float]]]:
    """(label, xs, ys) of the axes' data lines and scatter collections."""
    out = []
    for line in ax.get_lines():  # type: ignore[attr-defined]
        if line.get_transform() != ax.transData:  # type: ignore[attr-defined]
            continue  # axhline / axvline: drawn in axes coordinates
        xs, ys = _numbers(line.get_xdata()), _numbers(line.get_ydata())
        if xs:
            out.append((str(line.get_label()), xs, ys))
    for coll in ax.collections:  # type: ignore[attr-defined]
        offsets = coll.get_offsets()
        if len(offsets):
            out.append(
                (str(coll.get_label()), [float(p[0]) for p in offsets],
                 [float(p[1]) for p in offsets])
            )  # fmt: skip
    return out


def _numbers(values: object) -> list[float]:
    """Floats of a line's data; categories (strings) become their positions 0, 1, 2, …"""
    items = list(values)  # type: ignore[call-overload]
    try:
        return [float(v) for v in items]
    except (TypeError, ValueError):
        return [float(k) for k in range(len(items))]


def axes_chart(ax: object, width: int = 64, height: int = 14) -> str:
    """One matplotlib axes drawn with characters (see ``figure_chart``)."""
    log_x = ax.get_xscale() == "log"  # type: ignore[attr-defined]
    log_y = ax.get_yscale() == "log"  # type: ignore[attr-defined]

    def fx(v: float) -> float | None:
        if not math.isfinite(v) or (log_x and v <= 0):
            return None
        return math.log10(v) if log_x else v

    def fy(v: float) -> float | None:
        if not math.isfinite(v) or (log_y and v <= 0):
            return None
        return math.log10(v) if log_y else v

    series = _series(ax)
    title = str(ax.get_title())  # type: ignore[attr-defined]
    points = [
        (k, px, py)
        for k, (_, xs, ys) in enumerate(series)
        for x, y in zip(xs, ys, strict=False)
        if (px := fx(x)) is not None and (py := fy(y)) is not None
    ]
    if not points:
        return f"{title}\n(nothing to chart)"
    x_lo, x_hi = min(p[1] for p in points), max(p[1] for p in points)
    y_lo, y_hi = min(p[2] for p in points), max(p[2] for p in points)
    x_hi, y_hi = max(x_hi, x_lo + 1e-9), max(y_hi, y_lo + 1e-9)
    grid = [[" "] * width for _ in range(height)]
    for k, px, py in points:
        c = min(width - 1, round((px - x_lo) / (x_hi - x_lo) * (width - 1)))
        r = height - 1 - round((py - y_lo) / (y_hi - y_lo) * (height - 1))
        grid[r][c] = SYMBOLS[k % len(SYMBOLS)]

    def tick(v: float, log: bool) -> str:
        return f"1e{v:.1f}" if log else f"{v:.3g}"

    y_label = str(ax.get_ylabel()) + (" (log)" if log_y else "")  # type: ignore[attr-defined]
    x_label = str(ax.get_xlabel()) + (" (log)" if log_x else "")  # type: ignore[attr-defined]
    lines = [text for text in (title, y_label) if text]
    for r, row in enumerate(grid):
        value = y_hi - r * (y_hi - y_lo) / (height - 1)
        label = tick(value, log_y) if r in (0, height // 2, height - 1) else ""
        lines.append(f"{label:>8} |{''.join(row)}")
    lines.append(" " * 9 + "+" + "-" * width)
    lo, hi = tick(x_lo, log_x), tick(x_hi, log_x)
    lines.append(f"{' ' * 10}{lo:<10}{x_label[: width - 20]:^{width - 20}}{hi:>10}")
    legend = [
        f"{SYMBOLS[k % len(SYMBOLS)]} {name}"
        for k, (name, _, _) in enumerate(series)
        if not name.startswith("_")
    ]
    if legend:
        lines.append("  " + "   ".join(legend))
    return "\n".join(lines)
