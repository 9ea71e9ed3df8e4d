"""Start-up: `rtgp --help` and `rtgp scenes` import none of the heavy packages, and the
first run's numba compilation says so on the terminal."""

from __future__ import annotations

import io
import subprocess
import sys
from pathlib import Path

import pytest

from rtgp_lab.jit_notice import NOTICE, compile_notice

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


def test_compile_notice_says_when_numba_compiles_and_how_long() -> None:
    from numba import njit

    @njit(cache=False)
    def add_one(x):
        return x + 1

    stream = io.StringIO()
    with compile_notice(stream):
        assert add_one(1) == 2
    lines = stream.getvalue().splitlines()
    assert lines[0] == NOTICE and len(lines) == 2
    assert lines[1].startswith("done in ") and lines[1].endswith(" s (cached for later runs)")
    stream = io.StringIO()
    with compile_notice(stream):
        assert add_one(2) == 3  # compiled already: nothing to say
    assert stream.getvalue() == ""


def test_compile_notice_is_silent_when_stderr_is_not_a_terminal(capsys) -> None:
    from numba import njit

    @njit(cache=False)
    def add_two(x):
        return x + 2

    with compile_notice():
        assert add_two(1) == 3
    assert capsys.readouterr().err == ""
