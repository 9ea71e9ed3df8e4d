"""Stale cached kernels (rtgp_lab/jit_cache.py): a change to a module that a kernel inlines
deletes that kernel's cache, and only the caches of the modules it reaches."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

from rtgp_lab import jit_cache


def _package(root: Path, files: dict[str, str]) -> Path:
    pkg = root / "pkg"
    pkg.mkdir(exist_ok=True)
    for name, text in files.items():
        (pkg / name).write_text(textwrap.dedent(text), encoding="utf-8")
    return pkg


KERNELS = {
    "__init__.py": "",
    "a.py": """
        from numba import njit
        from pkg.b import g

        @njit(cache=True)
        def f():
            return g()
        """,
    "b.py": """
        from numba import njit

        @njit(cache=True, inline="always")
        def g():
            return 1
        """,
    "c.py": """
        from numba import njit

        @njit(cache=True)
        def h():
            return 3
        """,
    "d.py": "VALUE = 4  # no kernel here\n",
}


def _fake_caches(pkg: Path) -> set[str]:
    cache = pkg / "__pycache__"
    cache.mkdir(exist_ok=True)
    names = set()
    for stem, fn in (("a", "f"), ("b", "g"), ("c", "h")):
        for suffix in ("py311.nbi", "py311.1.nbc"):
            name = f"{stem}.{fn}-5.{suffix}"
            (cache / name).write_bytes(b"x")
            names.add(name)
    return names


def _deleted(pkg: Path) -> set[str]:
    return {p.name for p in jit_cache.refresh(pkg)}


def test_a_change_deletes_the_caches_of_the_kernels_that_reach_it(tmp_path: Path) -> None:
    pkg = _package(tmp_path, KERNELS)
    every = _fake_caches(pkg)
    assert _deleted(pkg) == every  # no stamps yet: caches of unknown sources go
    _fake_caches(pkg)
    assert _deleted(pkg) == set()  # nothing changed
    _package(pkg.parent, {"b.py": KERNELS["b.py"].replace("return 1", "return 22")})
    assert _deleted(pkg) == {n for n in every if n[0] in "ab"}  # a inlines b; c is apart
    _fake_caches(pkg)
    (pkg / "d.py").write_text("VALUE = 5  # still no kernel\n", encoding="utf-8")
    os.utime(pkg / "c.py")  # a new time, the same source
    assert _deleted(pkg) == set()
    _package(pkg.parent, {"c.py": KERNELS["c.py"].replace("3", "33")})
    assert _deleted(pkg) == {n for n in every if n[0] == "c"}


def test_a_package_init_passes_its_imports_on(tmp_path: Path) -> None:
    """``from pkg import b`` through an __init__ that imports b still ties a to b."""
    files = dict(KERNELS)
    files["__init__.py"] = "from pkg import b  # noqa: F401\n"
    files["a.py"] = """
        from numba import njit
        import pkg

        g = pkg.b.g

        @njit(cache=True)
        def f():
            return g()
        """
    pkg = _package(tmp_path, files)
    jit_cache.refresh(pkg)
    every = _fake_caches(pkg)
    _package(pkg.parent, {"b.py": KERNELS["b.py"].replace("return 1", "return 22")})
    assert _deleted(pkg) == {n for n in every if n[0] in "ab"}


def _run(root: Path, refresh: bool) -> str:
    code = "from pathlib import Path\nfrom rtgp_lab import jit_cache\n"
    if refresh:
        code += f"jit_cache.refresh(Path({str(root / 'pkg')!r}))\n"
    code += "from pkg.a import f\nprint(f())\n"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(root), *sys.path])}
    env.pop("NUMBA_CACHE_DIR", None)
    out = subprocess.run([sys.executable, "-c", code], cwd=root, env=env, capture_output=True,
                         text=True, timeout=300)  # fmt: skip
    assert out.returncode == 0, out.stderr
    return out.stdout.strip()


def test_numba_runs_the_new_inlined_code_only_after_a_refresh(tmp_path: Path) -> None:
    """numba alone loads a's cached kernel with b's old code inlined; after ``refresh`` it
    compiles a afresh with b's new code."""
    pkg = _package(tmp_path, KERNELS)
    assert _run(tmp_path, refresh=True) == "1"
    _package(pkg.parent, {"b.py": KERNELS["b.py"].replace("return 1", "return 22")})
    assert _run(tmp_path, refresh=False) == "1"  # the hazard: stale, without a word
    assert _run(tmp_path, refresh=True) == "22"
    assert _run(tmp_path, refresh=False) == "22"  # compiled afresh and cached
