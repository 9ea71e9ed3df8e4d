"""Start-up: `rtgp --help` and `rtgp scenes` import none of the heavy packages."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
HEAVY = ("numba", "trimesh", "scipy", "vtk", "pyvista", "textual", "matplotlib", "moderngl")

PROBE = """
import sys
from rtgp_lab.cli import main
try:
    status = main({argv!r})
except SystemExit as exc:
    status = exc.code
loaded = sorted({{m.partition(".")[0] for m in sys.modules}} & set({heavy!r}))
print("HEAVY", ",".join(loaded), "STATUS", status)
"""


@pytest.mark.parametrize("argv", [["--help"], ["scenes"], ["render", "--help"], ["nosuch"]])
def test_help_and_scenes_import_no_heavy_package(argv: list[str]) -> None:
    done = subprocess.run(
        [sys.executable, "-c", PROBE.format(argv=argv, heavy=HEAVY)],
        capture_output=True,
        text=True,
        cwd=ROOT,
        check=False,
    )
    line = done.stdout.strip().splitlines()[-1]
    assert line.startswith("HEAVY  STATUS"), f"{argv}: {line}"
    assert line.endswith("STATUS 2" if argv == ["nosuch"] else "STATUS 0")
    if argv == ["scenes"]:
        assert {"default", "triangles", "icosphere"} <= set(done.stdout.split())
