"""Shared pytest configuration: hypothesis profiles, the order of the VTK test files, the
test workers (pytest-xdist) and their numba compiles.

``dev`` (the default) runs 50 examples per property; ``ci`` runs 100 (with 200 a clean CI run
took 29 minutes on two cores), derandomized so that a CI run is reproducible. The profile is
chosen by the environment variable HYPOTHESIS_PROFILE, and ``ci`` is picked automatically when
CI=true (as GitHub Actions and most CI services set it).
Neither profile has a deadline: timing never goes in a test's assertion (docs/design.md), and a
loaded machine must not turn a correct property into a failure.
"""

from __future__ import annotations

import os
from pathlib import Path

from hypothesis import settings
from numba_lock import serialize_compiles

# Both profiles derive from hypothesis' own "default" profile, not from whatever profile
# hypothesis auto-loaded for the current environment (it loads its own "ci" when it detects CI).
_BASE = settings.get_profile("default")
settings.register_profile("dev", parent=_BASE, max_examples=50, deadline=None)
settings.register_profile(
    "ci", parent=_BASE, max_examples=200, deadline=None, derandomize=True, print_blob=True
)


def _profile_name() -> str:
    explicit = os.environ.get("HYPOTHESIS_PROFILE")
    if explicit:
        return explicit
    return "ci" if os.environ.get("CI", "").lower() == "true" else "dev"


settings.load_profile(_profile_name())


#: Test files that render with pyvista/VTK. VTK's off-screen OpenGL (GLX/OSMesa through
#: libglvnd) leaves the thread's GL dispatch such that the reference's raw EGL calls fail
#: afterwards in the same process (GL_INVALID_OPERATION). The CLI never mixes the two in one
#: process; the test session runs these files last.
VTK_TEST_FILES = (
    "test_snapshot.py",
    "test_tui.py",
    "test_snapshot_collision.py",
    "test_snapshot_physics.py",
)


def pytest_collection_modifyitems(config, items):
    """Run the VTK-rendering test files after every OpenGL-reference test.

    Workers (pyproject.toml: ``--dist loadfile --no-loadscope-reorder``) are handed whole
    files in this order, so in each worker process too the VTK files come after every other
    file it runs. (xdist's default reorder, files by their number of tests, would not keep it.)
    """
    items.sort(key=lambda item: item.path.name in VTK_TEST_FILES)


#: The most test workers ``-n auto`` starts: each holds its own numba kernels, VTK and
#: llvmpipe context (about 1 GB), and the suite's longest file bounds the gain past this.
MAX_WORKERS = 4


def pytest_xdist_auto_num_workers(config) -> int:
    """``-n auto``: one worker per usable core, at most MAX_WORKERS."""
    return max(1, min(len(os.sched_getaffinity(0)), MAX_WORKERS))


def pytest_configure(config) -> None:
    """In a test worker, one numba compile at a time across the workers (numba_lock.py)."""
    if hasattr(config, "workerinput"):
        serialize_compiles(Path(__file__).resolve().parent.parent)
