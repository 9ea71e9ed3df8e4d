"""Trace files: deterministic save and validated load.

A trace file is a zip archive (``.npz``-compatible layout) holding ``meta.json`` (format,
schema version, package version, sizes, level, scope, rules, the serialized scene and the
counters) and one ``.npy`` member per column, ``TABLE/COLUMN.npy`` (a pass's tables,
``passes/K/TABLE/COLUMN.npy``, its meta ``meta.json``'s ``passes[K]``). Numpy arrays inside the
metadata (a scene's mesh data) are members too, ``meta/KEY/.../KEY.npy``, referenced from
meta.json as ``{"$npy": member}``: binary, and about 10x faster to write and read than the
same numbers as JSON text. Members are written in sorted order with a fixed timestamp and
deflate level 1 (level 6 took 2.5x longer for 4 % smaller files), so the same frame always
gives the same bytes.
"""

from __future__ import annotations

import io
import json
import os
import zipfile
import zlib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from rtgp_lab.files import write_file
from rtgp_lab.trace.schema import DERIVED, FORMAT, ROW_NUMBERS, SCHEMA_VERSION, TABLES

_EPOCH = (1980, 1, 1, 0, 0, 0)
_COMPRESS_LEVEL = 1
_ZIP64_BYTES = 1 << 30  # members larger than this get zip64 headers
_REF = "$npy"  # meta.json's reference to an array member


class TraceError(ValueError):
    """A trace file that cannot be read: says which file and what is wrong."""


def write_trace(
    path: str | os.PathLike[str], meta: dict[str, Any], tables: dict[str, dict[str, np.ndarray]]
) -> None:
    """Write atomically (``rtgp_lab.files.write_file``)."""
    arrays: dict[str, np.ndarray] = {}
    text = json.dumps(_split_arrays(meta, "meta", arrays), sort_keys=True, indent=1)
    members: list[tuple[str, np.ndarray]] = sorted(arrays.items())
    for table in sorted(tables):
        for column in sorted(tables[table]):
            members.append((f"{table}/{column}.npy", tables[table][column]))

    def write(tmp: str) -> None:
        # Each column is compressed straight into the archive: serializing them all first
        # held a second copy of the trace in memory (2.6 GB peak for a 1.2 GB trace).
        with zipfile.ZipFile(tmp, "w") as zf:
            zf.writestr(_info("meta.json"), text.encode(), compresslevel=_COMPRESS_LEVEL)
            for name, array in members:
                array = np.asarray(array)
                big = array.nbytes > _ZIP64_BYTES  # decided by the content: same bytes
                with zf.open(_info(name), "w", force_zip64=big) as out:
                    np.lib.format.write_array(out, np.ascontiguousarray(array),
                                              allow_pickle=False)  # fmt: skip

    write_file(path, write)


def _info(name: str) -> zipfile.ZipInfo:
    """A member's header: fixed timestamp, deflate level 1, mode 0644."""
    info = zipfile.ZipInfo(name, date_time=_EPOCH)
    info.compress_type = zipfile.ZIP_DEFLATED
    info._compresslevel = _COMPRESS_LEVEL  # type: ignore[attr-defined]  # what zf.open reads
    info.external_attr = 0o644 << 16
    return info


def _split_arrays(value: Any, name: str, arrays: dict[str, np.ndarray]) -> Any:
    """``value`` with every numpy array replaced by a reference to the member ``name.npy``
    (``name``: the array's key path), the arrays collected in ``arrays``."""
    if isinstance(value, np.ndarray):
        member = f"{name}.npy"
        arrays[member] = value
        return {_REF: member}
    if isinstance(value, dict):
        return {k: _split_arrays(v, f"{name}/{k}", arrays) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_split_arrays(v, f"{name}/{i}", arrays) for i, v in enumerate(value)]
    return value


def _join_arrays(value: Any, arrays: dict[str, np.ndarray], path: Path) -> Any:
    """The inverse of ``_split_arrays``; a reference to a missing member is a TraceError."""
    if isinstance(value, dict):
        if set(value) == {_REF}:
            member = value[_REF]
            if not isinstance(member, str) or member not in arrays:
                raise TraceError(f"{path}: meta.json refers to a missing member {member!r}")
            return arrays[member]
        return {k: _join_arrays(v, arrays, path) for k, v in value.items()}
    if isinstance(value, list):
        return [_join_arrays(v, arrays, path) for v in value]
    return value


def _read_npy(zf: zipfile.ZipFile, name: str, path: Path) -> np.ndarray:
    try:
        return np.lib.format.read_array(io.BytesIO(zf.read(name)), allow_pickle=False)
    except ValueError as exc:
        raise TraceError(f"{path}: member {name!r} is not a valid array ({exc})") from None


def read_trace(
    path: str | os.PathLike[str],
    *,
    file_format: str = FORMAT,
    schema_version: int = SCHEMA_VERSION,
    schema: Mapping[str, Mapping[str, Any]] = TABLES,
    required_meta: tuple[str, ...] = ("width", "height", "level", "scene"),
    derived: Mapping[str, tuple[str, ...]] = DERIVED,
    row_numbers: Mapping[str, str] = ROW_NUMBERS,
) -> tuple[dict[str, Any], dict[str, dict[str, np.ndarray]]]:
    """Read and validate a trace file; every problem is a TraceError naming the file.

    The keyword arguments default to the frame traces of ``rtgp render``; other trace kinds
    (the collision world's, ``rtgp_lab.collision.record``) pass their own format name, schema
    version, table schema and required meta keys. ``derived`` names the columns a file
    may leave out because the reader computes them (``schema.DERIVED``), ``row_numbers``
    the column a table may leave out because it is the row number (``schema.ROW_NUMBERS``).
    """
    path = Path(path)
    if not path.is_file():
        raise TraceError(f"{path}: no such trace file")
    try:
        with zipfile.ZipFile(path) as zf:
            names = zf.namelist()
            if "meta.json" not in names:
                raise TraceError(f"{path}: not an rtgp trace (no meta.json member)")
            try:
                meta = json.loads(zf.read("meta.json"))
            except (json.JSONDecodeError, UnicodeDecodeError) as exc:
                raise TraceError(f"{path}: meta.json is not valid JSON ({exc})") from None
            if not isinstance(meta, dict) or meta.get("format") != file_format:
                raise TraceError(
                    f"{path}: not an rtgp trace (meta.json format is "
                    f"{meta.get('format') if isinstance(meta, dict) else meta!r}, "
                    f"expected {file_format!r})"
                )
            version = meta.get("schema_version")
            if version != schema_version:
                raise TraceError(
                    f"{path}: trace schema version {version!r} is not supported "
                    f"(this rtgp_lab reads version {schema_version})"
                )
            tables: dict[str, dict[str, np.ndarray]] = {}
            arrays: dict[str, np.ndarray] = {}
            for name in names:
                if name == "meta.json":
                    continue
                if name.startswith("meta/") and name.endswith(".npy"):
                    arrays[name] = _read_npy(zf, name, path)
                    continue
                table, _, column = name.rpartition("/")
                column = column.removesuffix(".npy")
                parts = table.split("/")  # a pass's: passes/K/TABLE
                is_pass = len(parts) == 3 and parts[0] == "passes" and parts[1].isdigit()
                if (
                    (len(parts) != 1 and not is_pass)
                    or parts[-1] not in schema
                    or (column not in schema[parts[-1]])
                ):
                    raise TraceError(
                        f"{path}: unknown member {name!r} (table.column not in "
                        f"schema version {schema_version})"
                    )
                tables.setdefault(table, {})[column] = _read_npy(zf, name, path)
    except zipfile.BadZipFile as exc:
        raise TraceError(f"{path}: not a trace file or truncated ({exc})") from None
    except (EOFError, zlib.error) as exc:
        raise TraceError(f"{path}: truncated or corrupt ({exc})") from None
    meta = _join_arrays(meta, arrays, path)
    passes = meta.get("passes", [])
    if not isinstance(passes, list) or not all(isinstance(p, dict) for p in passes):
        raise TraceError(f"{path}: meta.json's passes is not a list of tables")
    for table in tables:
        if table.startswith("passes/") and int(table.split("/")[1]) >= len(passes):
            raise TraceError(f"{path}: member {table!r} belongs to no pass of meta.json")
    for table, cols in tables.items():
        lengths = {len(v) for v in cols.values()}
        if len(lengths) > 1:
            raise TraceError(
                f"{path}: table {table!r} has columns of different lengths {sorted(lengths)}"
            )
        name = table.rpartition("/")[2]
        missing = set(schema[name]) - set(cols) - set(derived.get(name, ()))
        missing.discard(row_numbers.get(name, ""))
        if missing:
            raise TraceError(f"{path}: table {table!r} lacks columns {sorted(missing)}")
    for key in required_meta:
        if key not in meta:
            raise TraceError(f"{path}: meta.json lacks {key!r}")
    for k, p in enumerate(passes):
        for key in required_meta:
            if key not in p:
                raise TraceError(f"{path}: meta.json's passes[{k}] lacks {key!r}")
    return meta, tables
