"""Import lesson scripts by path (their file names start with digits)."""

from __future__ import annotations

import importlib.util
import pathlib
import sys
from types import ModuleType

LESSONS = pathlib.Path(__file__).resolve().parents[1] / "lessons"


def load_lesson(filename: str) -> ModuleType:
    """Import lessons/<filename> (``05_spatial.py``, or without ``.py``) as a module,
    registered in sys.modules so that its dataclasses resolve."""
    stem = filename.removesuffix(".py")
    name = "lesson_" + stem
    spec = importlib.util.spec_from_file_location(name, LESSONS / f"{stem}.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module
