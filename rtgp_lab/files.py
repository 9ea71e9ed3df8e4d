"""Writing files atomically: every file the package writes goes through here.

    write_file("out/color.png", lambda tmp: image.save(tmp, format="PNG"))
    write_files(Path("out"), {"color.png": save_png, "depth.npy": save_depth})

Each file is first written under a temporary name in the same folder (``.tmp-XXXXXXXX-NAME``,
so its suffix, which writers such as ``np.save`` or ``savefig`` look at, stays the final
one), then renamed over the final name; ``write_files`` renames only when every file was
written. Whatever happens before that, an error, a full disk or Ctrl+C, the temporary files
are removed and the final names keep their old content. The temporary file is created with
mode 0o666 minus the umask, as ``open`` would, so the result has the user's usual mode
(0644 with umask 022).
"""

from __future__ import annotations

import os
import secrets
from collections.abc import Callable, Mapping
from pathlib import Path

#: write(temporary_path) writes the whole file at that path (it exists, empty).
Writer = Callable[[str], None]

_PREFIX = ".tmp-"
_COULD_NOT = "could not write the file: "


def write_file(path: str | os.PathLike[str], write: Writer) -> Path:
    """Write one file atomically with ``write`` (see the module docstring).

    Returns:
        The path written.

    Raises:
        OSError: the file could not be written; its ``filename`` is ``path`` (not the
            temporary name) and its ``strerror`` says why, e.g. no space left on device.
    """
    path = Path(path)
    return write_files(path.parent, {path.name: write})[0]


def write_files(folder: str | os.PathLike[str], files: Mapping[str, Writer]) -> list[Path]:
    """Write every file of ``files`` (name in ``folder`` -> writer) or none of them.

    The folder must exist. Returns the paths written, in the order given.

    Raises:
        OSError: as :func:`write_file`, naming the first file that could not be written.
    """
    folder = Path(folder)
    temps: list[tuple[Path, Path]] = []
    try:
        for name, write in files.items():
            final = folder / name
            try:
                tmp = _create_temporary(folder, name)
                temps.append((tmp, final))
                write(str(tmp))
            except OSError as exc:
                raise _naming(exc, final) from exc
        for tmp, final in temps:
            try:
                os.replace(tmp, final)
            except OSError as exc:
                raise _naming(exc, final) from exc
    finally:
        for tmp, _ in temps:
            tmp.unlink(missing_ok=True)
    return [final for _, final in temps]


def _create_temporary(folder: Path, name: str) -> Path:
    """An empty new file ``folder/.tmp-XXXXXXXX-name``, mode 0o666 minus the umask."""
    while True:
        tmp = folder / f"{_PREFIX}{secrets.token_hex(4)}-{name}"
        try:
            fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
        except FileExistsError:
            continue
        os.close(fd)
        return tmp


def _naming(exc: OSError, final: Path) -> OSError:
    """``exc`` as an OSError of the same errno whose filename is the final path (said once
    when a writer itself writes atomically, as a trace's save does inside write_files)."""
    reason = exc.strerror or str(exc) or type(exc).__name__
    if not reason.startswith(_COULD_NOT):
        reason = _COULD_NOT + reason
    return OSError(exc.errno, reason, str(final))
