"""Shared pytest configuration: hypothesis profiles.

``dev`` (the default) runs 50 examples per property; ``ci`` runs 200, derandomized so that a CI
run is reproducible. The profile is chosen by the environment variable HYPOTHESIS_PROFILE, and
``ci`` is picked automatically when CI=true (as GitHub Actions and most CI services set it).
Neither profile has a deadline: timing never goes in a test's assertion (docs/design.md), and a
loaded machine must not turn a correct property into a failure.
"""

from __future__ import annotations

import os

from hypothesis import settings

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
    """Run the VTK-rendering test files after every OpenGL-reference test."""
    items.sort(key=lambda item: item.path.name in VTK_TEST_FILES)
