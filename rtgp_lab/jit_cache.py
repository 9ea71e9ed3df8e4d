"""Cached kernels made stale by a change to the functions they inline are deleted first.

numba keeps a kernel's machine code beside its source (``__pycache__/<module>.<kernel>-
<line>.py311.nbi``, ``.nbc``) and compiles afresh only when that source file changes. A
kernel's code also holds the numba functions of other modules that it calls (inlined or
not) and their constants: the streaming kernel holds texture/kernel.py's filters and
merge.py's blend. After an update that changes texture/kernel.py but not stream.py, numba
would load the old streaming kernel, with no warning.

``refresh`` stamps each module that uses numba with a digest of its own source and of the
sources of the numba modules it imports, directly or through them (a package's
``__init__`` passed on the way); where a stamp differs from the one written beside the
caches, it deletes that module's cached kernels, which numba then compiles afresh. A
change to setup.py thus recompiles raster.py's kernels and the streaming kernel (both
import it), not the collision kernels. It runs once a process, before numba loads or
compiles the first kernel: numba calls ``init`` (an entry point of the ``numba_extensions``
group, in pyproject.toml), and pipeline/threads.py calls it too, for a checkout used
without installing. Processes starting together (test workers) take turns under a file
lock. Where the caches cannot be written (a read-only install) nothing is deleted; numba
does not write there either.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import json
import os
import re
import tempfile
from collections.abc import Iterator
from pathlib import Path

from rtgp_lab.files import write_file

PACKAGE = "rtgp_lab"
#: The stamps of a package's numba modules, in its top __pycache__.
STAMPS = "numba-kernel-stamps.json"


def _modules(root: Path) -> dict[str, Path]:
    """Every module of the package at ``root``: dotted name -> source file."""
    out = {}
    for path in sorted(root.rglob("*.py")):
        parts = path.relative_to(root.parent).with_suffix("").parts
        if "__pycache__" in parts:
            continue
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        out[name] = path
    return out


_FROM = re.compile(r"^[ \t]*from[ \t]+([\w.]+)[ \t]+import[ \t]+(\([^)]*\)|[^\n]*)", re.M)
_IMPORT = re.compile(r"^[ \t]*import[ \t]+([^\n]*)", re.M)
_COMMENT = re.compile(r"#[^\n]*")
#: A module that defines numba functions (a decorator or a call of numba's).
_KERNEL = re.compile(rb"^[ \t]*@(numba\.)?(njit|jit|vectorize|guvectorize|stencil)\b"
                     rb"|\b(njit|numba\.njit)\(", re.M)  # fmt: skip


def _imports(source: str, modules: dict[str, Path]) -> set[str]:
    """The package's modules that ``source`` imports (``import a.b``, ``from a import b``,
    ``from a.b import c``: a.b, and a.b.c where that is a module)."""
    found: set[str] = set()
    for m in _IMPORT.finditer(source):
        for part in _COMMENT.sub("", m.group(1)).split(","):
            name = part.split(" as ")[0].strip()
            if name in modules:
                found.add(name)
    for m in _FROM.finditer(source):
        module = m.group(1)
        if module in modules:
            found.add(module)
        for part in _COMMENT.sub("", m.group(2)).strip(" ()").replace("\n", " ").split(","):
            sub = f"{module}.{part.split(' as ')[0].strip()}"
            if sub in modules:
                found.add(sub)
    return found


def stamps(root: Path) -> dict[str, str]:
    """Each numba module of the package at ``root`` (its source mentions numba): a digest
    of its source and of the numba modules it imports, directly or through them or
    through a package's ``__init__``, keyed by its path relative to ``root``."""
    modules = _modules(root)
    text = {name: path.read_bytes() for name, path in modules.items()}
    kernels = {name for name, src in text.items() if _KERNEL.search(src)}
    imports = {
        name: _imports(text[name].decode("utf-8", "replace"), modules)
        for name in modules
        if name in kernels or modules[name].name == "__init__.py"
    }

    @functools.cache
    def closure(name: str) -> frozenset[str]:
        seen = {name}
        todo = [name]
        while todo:
            for dep in imports.get(todo.pop(), ()):
                passes = dep in kernels or modules[dep].name == "__init__.py"
                if passes and dep not in seen:
                    seen.add(dep)
                    todo.append(dep)
        return frozenset(m for m in seen if m in kernels)

    out = {}
    for name in sorted(kernels):
        h = hashlib.sha256()
        for dep in sorted(closure(name)):
            h.update(dep.encode() + b"\0" + hashlib.sha256(text[dep]).digest())
        out[str(modules[name].relative_to(root))] = h.hexdigest()
    return out


def _cache_dirs(source: Path) -> list[Path]:
    """Where numba keeps ``source``'s kernels: beside it, and under NUMBA_CACHE_DIR."""
    dirs = [source.parent / "__pycache__"]
    cache_dir = os.environ.get("NUMBA_CACHE_DIR")
    if cache_dir:
        try:
            from numba.core.caching import _CacheLocator

            dirs.append(Path(cache_dir) / _CacheLocator.get_suitable_cache_subpath(str(source)))
        except (ImportError, AttributeError):
            pass
    return dirs


@contextlib.contextmanager
def _locked(root: Path) -> Iterator[None]:
    """An exclusive lock of ``root``'s stamps between processes (none without fcntl)."""
    try:
        import fcntl
    except ImportError:  # (not POSIX)
        yield
        return
    digest = hashlib.sha1(str(root.resolve()).encode()).hexdigest()[:16]
    lock = Path(tempfile.gettempdir()) / f"{PACKAGE}-numba-stamps-{digest}.lock"
    with open(lock, "a") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(fh, fcntl.LOCK_UN)


def _files(root: Path) -> dict[str, list[int]]:
    """Every source file's (mtime in ns, size): where none changed, neither did a stamp."""
    out = {}
    for path in sorted(root.rglob("*.py")):
        st = path.stat()
        out[str(path.relative_to(root))] = [st.st_mtime_ns, st.st_size]
    return out


def refresh(root: Path | None = None) -> list[Path]:
    """Delete the cached kernels of every numba module of the package at ``root`` (default:
    this package) whose stamp changed or was never written, and write the new stamps.
    Returns the files deleted. (Where no source file's time or size changed, it reads
    nothing else: a few milliseconds.)"""
    root = Path(__file__).resolve().parent if root is None else root
    store = root / "__pycache__" / STAMPS
    deleted: list[Path] = []
    try:
        with _locked(root):
            try:
                old = json.loads(store.read_text(encoding="utf-8"))
            except (OSError, ValueError):
                old = {}
            files = _files(root)
            if old.get("files") == files:
                return deleted
            new = stamps(root)
            for rel, digest in new.items():
                if old.get("stamps", {}).get(rel) == digest:
                    continue
                source = root / rel
                for cache in _cache_dirs(source):
                    for f in sorted(cache.glob(f"{source.stem}.*.nb[ic]")):
                        with contextlib.suppress(OSError):
                            f.unlink()
                            deleted.append(f)
            store.parent.mkdir(exist_ok=True)
            text = json.dumps({"files": files, "stamps": new}, indent=0, sort_keys=True)

            def write(tmp: str) -> None:
                Path(tmp).write_text(text, encoding="utf-8")

            write_file(store, write)
    except OSError:  # a read-only install: numba writes no caches there either
        pass
    return deleted


@functools.cache
def init() -> None:
    """Once a process: ``refresh`` this package (numba's ``numba_extensions`` entry point)."""
    refresh()
