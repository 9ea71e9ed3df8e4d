"""Atomic writes (rtgp_lab/files.py): all files or none, no temporary left behind, the
final file's name in the error, the user's umask."""

from __future__ import annotations

import errno
import os
import re
import stat
from pathlib import Path

import numpy as np
import pytest

from rtgp_lab.files import write_file, write_files
from rtgp_lab.trace.store import write_trace

PACKAGE = Path(__file__).resolve().parent.parent / "rtgp_lab"


def leftovers(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if p.name.startswith(".tmp-"))


def text(content: str):
    return lambda p: Path(p).write_text(content)


@pytest.fixture
def umask():
    """os.umask, the process umask restored after the test."""
    old = os.umask(0o022)
    yield os.umask
    os.umask(old)


def mode(path: Path) -> int:
    return stat.S_IMODE(path.stat().st_mode)


def test_writes_every_file_with_its_final_suffix(tmp_path: Path) -> None:
    seen: list[str] = []

    def npy(p: str) -> None:
        seen.append(p)
        np.save(p, np.arange(3))  # np.save appends .npy unless the name ends with it

    paths = write_files(tmp_path, {"a.txt": text("A"), "d.npy": npy})
    assert paths == [tmp_path / "a.txt", tmp_path / "d.npy"]
    assert (tmp_path / "a.txt").read_text() == "A"
    np.testing.assert_array_equal(np.load(tmp_path / "d.npy"), np.arange(3))
    assert seen[0].endswith("-d.npy") and Path(seen[0]).name.startswith(".tmp-")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.txt", "d.npy"]


@pytest.mark.parametrize(("mask", "expected"), [(0o022, 0o644), (0o027, 0o640), (0o002, 0o664)])
def test_files_get_the_users_umask(tmp_path: Path, umask, mask: int, expected: int) -> None:
    """0o666 minus the umask, as open() gives (tempfile.mkstemp would give 0600)."""
    umask(mask)
    write_file(tmp_path / "a.txt", text("A"))
    assert mode(tmp_path / "a.txt") == expected


def test_trace_files_get_the_users_umask(tmp_path: Path, umask) -> None:
    umask(0o022)
    write_trace(tmp_path / "t.npz", {"format": "x"}, {"t": {"c": np.arange(4)}})
    assert mode(tmp_path / "t.npz") == 0o644


def test_a_failed_writer_leaves_nothing_and_keeps_the_old_files(tmp_path: Path) -> None:
    (tmp_path / "a.txt").write_text("old")

    def fail(p: str) -> None:
        Path(p).write_text("half")
        raise ValueError("writer broke")

    with pytest.raises(ValueError, match="writer broke"):
        write_files(tmp_path, {"a.txt": text("new"), "b.txt": fail})
    assert (tmp_path / "a.txt").read_text() == "old"  # all or nothing
    assert not (tmp_path / "b.txt").exists()
    assert leftovers(tmp_path) == []


def test_an_interrupted_write_leaves_no_temporary_file(tmp_path: Path) -> None:
    def interrupted(p: str) -> None:
        Path(p).write_bytes(b"\0" * 1000)
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        write_files(tmp_path, {"a.txt": text("A"), "b.bin": interrupted})
    assert list(tmp_path.iterdir()) == []


def test_a_full_disk_names_the_final_file(tmp_path: Path) -> None:
    """ENOSPC (a write to /dev/full) is an OSError naming the file, not the temporary."""
    if not Path("/dev/full").exists():
        pytest.skip("no /dev/full")

    def full_disk(p: str) -> None:
        with open("/dev/full", "wb") as fh:
            fh.write(b"x" * 100_000)
            fh.flush()

    with pytest.raises(OSError) as caught:
        write_file(tmp_path / "color.png", full_disk)
    assert caught.value.errno == errno.ENOSPC
    assert caught.value.filename == str(tmp_path / "color.png")
    assert "No space left on device" in str(caught.value.strerror)
    assert leftovers(tmp_path) == []


def test_a_nested_atomic_writer_names_the_outer_file_once(tmp_path: Path) -> None:
    """A trace's save inside write_files (render's trace.npz) writes atomically itself: the
    error names trace.npz, says 'could not write' once, and leaves no temporary."""

    def no_space(p: str) -> None:
        raise OSError(errno.ENOSPC, "No space left on device")

    files = {"a.txt": text("A"), "trace.npz": lambda p: write_file(p, no_space)}
    with pytest.raises(OSError) as caught:
        write_files(tmp_path, files)
    assert caught.value.filename == str(tmp_path / "trace.npz")
    assert caught.value.strerror == "could not write the file: No space left on device"
    assert list(tmp_path.iterdir()) == []


def test_a_missing_folder_names_the_final_file(tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError) as caught:
        write_file(tmp_path / "nope" / "a.txt", text("A"))
    assert caught.value.filename == str(tmp_path / "nope" / "a.txt")


def test_trace_save_full_disk_leaves_no_temporary(tmp_path: Path, monkeypatch) -> None:
    import zipfile

    def no_space(self, *args, **kwargs):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(zipfile.ZipFile, "writestr", no_space)
    with pytest.raises(OSError) as caught:
        write_trace(tmp_path / "t.npz", {"format": "x"}, {"t": {"c": np.arange(4)}})
    assert caught.value.filename == str(tmp_path / "t.npz")
    assert list(tmp_path.iterdir()) == []


def test_no_module_writes_files_around_the_helper() -> None:
    """Temporary files and renames happen in rtgp_lab/files.py only, and charts are saved by
    study/figures.py only: every writer of the package goes through the helper."""
    patterns = {
        "files.py": re.compile(r"mkstemp|NamedTemporaryFile|os\.replace\(|os\.rename\("),
        "figures.py": re.compile(r"\.savefig\("),
    }
    offenders = [
        f"{p.relative_to(PACKAGE)}: {pattern.pattern}"
        for p in sorted(PACKAGE.rglob("*.py"))
        for owner, pattern in patterns.items()
        if p.name != owner and pattern.search(p.read_text())
    ]
    assert offenders == []


# The commands ---------------------------------------------------------------------------


def render(out: Path, *extra: str) -> int:
    from rtgp_lab.cli import main

    return main(["render", "triangles", "--size", "32x24", "--out", str(out), *extra])


def test_cli_render_files_get_the_users_umask(tmp_path: Path, umask) -> None:
    umask(0o022)
    assert render(tmp_path / "o", "--trace", "counters") == 0
    modes = {p.name: mode(p) for p in (tmp_path / "o").iterdir()}
    assert modes == {"color.png": 0o644, "depth.npy": 0o644, "trace.npz": 0o644}


def test_cli_full_disk_is_one_line_naming_the_file(tmp_path: Path, capsys, monkeypatch) -> None:
    def no_space(image, path) -> None:
        Path(path).write_bytes(b"\x89PNG")
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr("rtgp_lab.commands.render_cmd.encode_png", no_space)
    out = tmp_path / "o"
    assert render(out) == 2
    err = capsys.readouterr().err.strip()
    assert err == (
        f"rtgp render: error: {out / 'color.png'}: could not write the file: "
        "No space left on device"
    )
    assert list(out.iterdir()) == []


def test_cli_interrupted_write_leaves_nothing(tmp_path: Path, capsys, monkeypatch) -> None:
    """Ctrl+C while depth.npy is written: exit 130, one line, no file and no temporary."""

    def interrupted(path, array) -> None:
        Path(path).write_bytes(b"\x93NUMPY")
        raise KeyboardInterrupt

    monkeypatch.setattr("rtgp_lab.commands.render_cmd.np.save", interrupted)
    out = tmp_path / "o"
    assert render(out) == 130
    assert capsys.readouterr().err.strip() == "rtgp render: interrupted"
    assert list(out.iterdir()) == []
