"""Trace files: deterministic save and validated load.

A trace file is a zip archive (``.npz``-compatible layout) holding ``meta.json`` (format,
schema version, package version, sizes, level, scope, rules, the serialized scene and the
counters) and one ``.npy`` member per column, ``TABLE/COLUMN.npy``. Members are written in
sorted order with a fixed timestamp, so the same frame always gives the same bytes.
"""

from __future__ import annotations

import io
import json
import os
import tempfile
import zipfile
import zlib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from rtgp_lab.trace.schema import FORMAT, SCHEMA_VERSION, TABLES

_EPOCH = (1980, 1, 1, 0, 0, 0)


class TraceError(ValueError):
    """A trace file that cannot be read: says which file and what is wrong."""


def write_trace(
    path: str | os.PathLike[str], meta: dict[str, Any], tables: dict[str, dict[str, np.ndarray]]
) -> None:
    """Write atomically: a temporary file in the same folder, then rename."""
    path = Path(path)
    members: list[tuple[str, bytes]] = [
        ("meta.json", json.dumps(meta, sort_keys=True, indent=1).encode())
    ]
    for table in sorted(tables):
        for column in sorted(tables[table]):
            buf = io.BytesIO()
            np.lib.format.write_array(
                buf, np.ascontiguousarray(tables[table][column]), allow_pickle=False
            )
            members.append((f"{table}/{column}.npy", buf.getvalue()))
    fd, tmp = tempfile.mkstemp(prefix=".trace-", suffix=".tmp", dir=path.parent or ".")
    try:
        with os.fdopen(fd, "wb") as fh, zipfile.ZipFile(fh, "w") as zf:
            for name, data in members:
                info = zipfile.ZipInfo(name, date_time=_EPOCH)
                info.compress_type = zipfile.ZIP_DEFLATED
                info.external_attr = 0o644 << 16
                zf.writestr(info, data, compresslevel=6)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def read_trace(
    path: str | os.PathLike[str],
    *,
    file_format: str = FORMAT,
    schema_version: int = SCHEMA_VERSION,
    schema: Mapping[str, Mapping[str, Any]] = TABLES,
    required_meta: tuple[str, ...] = ("width", "height", "level", "scene"),
) -> tuple[dict[str, Any], dict[str, dict[str, np.ndarray]]]:
    """Read and validate a trace file; every problem is a TraceError naming the file.

    The keyword arguments default to the frame traces of ``rtgp render``; other trace kinds
    (the collision world's, ``rtgp_lab.collision.record``) pass their own format name, schema
    version, table schema and required meta keys.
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
            for name in names:
                if name == "meta.json":
                    continue
                table, _, column = name.partition("/")
                column = column.removesuffix(".npy")
                if table not in schema or column not in schema[table]:
                    raise TraceError(
                        f"{path}: unknown member {name!r} (table.column not in "
                        f"schema version {schema_version})"
                    )
                try:
                    arr = np.lib.format.read_array(io.BytesIO(zf.read(name)), allow_pickle=False)
                except ValueError as exc:
                    raise TraceError(
                        f"{path}: member {name!r} is not a valid array ({exc})"
                    ) from None
                tables.setdefault(table, {})[column] = arr
    except zipfile.BadZipFile as exc:
        raise TraceError(f"{path}: not a trace file or truncated ({exc})") from None
    except (EOFError, zlib.error) as exc:
        raise TraceError(f"{path}: truncated or corrupt ({exc})") from None
    for table, cols in tables.items():
        lengths = {len(v) for v in cols.values()}
        if len(lengths) > 1:
            raise TraceError(
                f"{path}: table {table!r} has columns of different lengths {sorted(lengths)}"
            )
        missing = set(schema[table]) - set(cols)
        if missing:
            raise TraceError(f"{path}: table {table!r} lacks columns {sorted(missing)}")
    for key in required_meta:
        if key not in meta:
            raise TraceError(f"{path}: meta.json lacks {key!r}")
    return meta, tables
