"""Reporting a study: its table and chart, and writing the chart; one call for every study."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

from rtgp_lab.files import write_file


def save_figure(fig: Any, path: Path, dpi: int = 100) -> Path:
    """Write the matplotlib figure ``fig`` to ``path`` atomically (``rtgp_lab.files``), the
    format from the suffix, and close it.

    Returns:
        ``path``.
    """
    import matplotlib.pyplot as plt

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
    """Print a study's table and, unless ``out`` is None, write its chart there and say where;
    returns ``result``."""
    print(format_table(result))
    if out is not None:
        print(f"chart: {chart(result, out)}")
    return result
