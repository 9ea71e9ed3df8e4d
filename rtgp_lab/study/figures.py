"""Reporting a study: its table and chart, and writing the chart; one call for every study."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

from rtgp_lab.files import write_file

#: While ``report`` runs a study's chart: the terminal drawings of the figures it saves.
_drawn: list[str] | None = None


def save_figure(fig: Any, path: Path, dpi: int = 100) -> Path:
    """Write the matplotlib figure ``fig`` to ``path`` atomically (``rtgp_lab.files``), the
    format from the suffix, and close it (under ``report``, drawing it in characters first).

    Returns:
        ``path``.
    """
    import matplotlib.pyplot as plt

    if _drawn is not None:
        from rtgp_lab.study.textplot import figure_chart

        _drawn.append(figure_chart(fig))
    try:
        write_file(path, lambda tmp: fig.savefig(tmp, dpi=dpi))
    finally:
        plt.close(fig)
    return path


def report(
    result: dict[str, Any],
    format_table: Callable[[dict[str, Any]], str],
    chart: Callable[[dict[str, Any], Path], Path],
    out: Path | None,
) -> dict[str, Any]:
    """Print a study's table and its chart drawn in characters (the figure its PNG shows)
    and, unless ``out`` is None, write the PNG there; the closing note names both. Returns
    ``result``."""
    import tempfile

    global _drawn
    print(format_table(result))
    _drawn = []
    try:
        if out is not None:
            path: Path | None = chart(result, out)
        else:
            with tempfile.TemporaryDirectory() as tmp:  # the PNG is made and dropped
                chart(result, Path(tmp))
            path = None
        drawn = _drawn
    finally:
        _drawn = None
    for text in drawn:
        print()
        print(text)
    print()
    if path is not None:
        print(f"chart: {path} (PNG); the same chart is drawn above")
    else:
        print("chart: drawn above (--no-figures: no PNG written)")
    return result
