"""Writing a study's chart: one call for every study."""

from __future__ import annotations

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
