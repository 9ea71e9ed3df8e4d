"""PNG files of uint8 images: (H, W, 3) RGB or (H, W, 4) RGBA, row 0 at the top."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from rtgp_lab.files import write_file

_MODES = {3: "RGB", 4: "RGBA"}


def encode_png(image: np.ndarray, path: str | os.PathLike[str]) -> None:
    """Write ``image`` as a PNG at ``path`` as it is (not atomically: a writer for
    ``rtgp_lab.files.write_files``, which gives it a temporary path).

    Raises:
        ValueError: not an (H, W, 3) or (H, W, 4) uint8 array.
    """
    from PIL import Image

    a = np.asarray(image)
    if a.dtype != np.uint8 or a.ndim != 3 or a.shape[2] not in _MODES:
        raise ValueError(f"PNG image: expected (H, W, 3|4) uint8, got {a.shape} {a.dtype}")
    Image.fromarray(np.ascontiguousarray(a), mode=_MODES[a.shape[2]]).save(path, format="PNG")


def write_png(image: np.ndarray, path: str | os.PathLike[str]) -> Path:
    """Write ``image`` as a PNG at ``path`` atomically (``rtgp_lab.files.write_file``)."""
    return write_file(path, lambda tmp: encode_png(image, tmp))
