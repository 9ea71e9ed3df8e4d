"""Typed readers for the fields of a scene description (the TOML/dict structure).

Each reader takes the raw value (as tomllib or json produce it: dict, list, str, int, float,
bool; numpy arrays are accepted too) and a :class:`Where` naming its place, and returns a
checked Python or numpy value, or raises :class:`~rtgp_lab.scene.errors.SceneError` naming the
source, the field path, what was expected and what was found.

Shapes:
    float_array: (n, c) float64 with c in the allowed column counts
    int_array: (n, c) int64
    matrix4 and the transforms: (4, 4) float64 acting on column vectors
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, NoReturn

import numpy as np

from rtgp_lab.geometry import transforms
from rtgp_lab.scene.errors import SceneError


@dataclass(frozen=True)
class Where:
    """The place of a value: its source and field path (``mesh[1].indices[0][2]``)."""

    source: str
    path: str = ""

    def at(self, key: str | int) -> Where:
        """The place of a child: ``.key`` for a table key, ``[i]`` for a list index."""
        if isinstance(key, int):
            return Where(self.source, f"{self.path}[{key}]")
        return Where(self.source, f"{self.path}.{key}" if self.path else key)

    def fail(self, expected: str, got: str) -> NoReturn:
        """Raise the SceneError of this place."""
        raise SceneError(self.source, self.path, expected, got)


def describe(value: Any) -> str:
    """A short description of a found value for error messages (TOML words for bools)."""
    if isinstance(value, bool | np.bool_):
        return f"boolean {str(bool(value)).lower()}"
    if isinstance(value, dict):
        return f"a table with keys {sorted(map(str, value))}"
    if isinstance(value, list | tuple):
        return f"a list of length {len(value)}"
    if isinstance(value, np.ndarray):
        return f"an array of shape {value.shape} and dtype {value.dtype}"
    if isinstance(value, str):
        return f"string {value!r}"
    if value is None:
        return "nothing"
    text = repr(value)
    return f"{type(value).__name__} {text if len(text) <= 40 else text[:37] + '...'}"


def _is_real(x: Any) -> bool:
    return isinstance(x, int | float | np.integer | np.floating) and not isinstance(
        x, bool | np.bool_
    )


def _is_int(x: Any) -> bool:
    return isinstance(x, int | np.integer) and not isinstance(x, bool | np.bool_)


def table(
    value: Any, where: Where, allowed: Sequence[str], required: Sequence[str] = ()
) -> dict[str, Any]:
    """A table (dict) whose keys are all in ``allowed`` and include ``required``."""
    if not isinstance(value, dict):
        where.fail("a table", describe(value))
    for key in value:
        if not isinstance(key, str) or key not in allowed:
            where.at(str(key)).fail(f"one of the keys {', '.join(allowed)}", f"unknown key {key!r}")
    for key in required:
        if key not in value:
            where.at(key).fail("a value (this key is required)", "nothing")
    return value


def table_list(value: Any, where: Where, toml_name: str) -> list[Any]:
    """A list of tables (``[[toml_name]]`` in TOML); the tables are checked by the caller."""
    if not isinstance(value, list | tuple):
        where.fail(f"a list of tables ([[{toml_name}]] in TOML)", describe(value))
    return list(value)


def string(value: Any, where: Where) -> str:
    """A string."""
    if not isinstance(value, str):
        where.fail("a string", describe(value))
    return value


def boolean(value: Any, where: Where) -> bool:
    """A boolean (true or false)."""
    if not isinstance(value, bool | np.bool_):
        where.fail("a boolean (true or false)", describe(value))
    return bool(value)


def choice(value: Any, where: Where, allowed: Sequence[str]) -> str:
    """One of the strings in ``allowed``."""
    if not isinstance(value, str) or value not in allowed:
        where.fail(f"one of {', '.join(map(repr, allowed))}", describe(value))
    return value


def number(
    value: Any,
    where: Where,
    lo: float = -math.inf,
    hi: float = math.inf,
    *,
    lo_open: bool = False,
    hi_open: bool = False,
    unit: str = "",
) -> float:
    """A finite real number in the interval between ``lo`` and ``hi``.

    Args:
        value: the raw value; ints are accepted, booleans are not.
        where: its place.
        lo: lower bound (inclusive unless ``lo_open``).
        hi: upper bound (inclusive unless ``hi_open``).
        lo_open: exclude ``lo``.
        hi_open: exclude ``hi``.
        unit: appended to the expectation, e.g. ``" degrees"``.
    """
    bounds = ""
    if lo > -math.inf or hi < math.inf:
        left = "(" if lo_open or lo == -math.inf else "["
        right = ")" if hi_open or hi == math.inf else "]"
        bounds = f" in {left}{_fmt(lo)}, {_fmt(hi)}{right}"
    expected = f"a finite number{bounds}{unit}"
    if not _is_real(value):
        where.fail(expected, describe(value))
    try:
        x = float(value)
    except OverflowError:
        where.fail(expected, f"an integer of {len(str(abs(int(value))))} digits")
    if not math.isfinite(x):
        where.fail(expected, repr(x))
    below = x <= lo if lo_open else x < lo
    above = x >= hi if hi_open else x > hi
    if below or above:
        where.fail(expected, repr(x))
    return x


def integer(value: Any, where: Where, lo: int, hi: int) -> int:
    """An integer in [lo, hi]."""
    expected = f"an integer in [{lo}, {hi}]"
    if not _is_int(value) or not lo <= int(value) <= hi:
        where.fail(expected, describe(value))
    return int(value)


def vector(
    value: Any, where: Where, length: int, lo: float = -math.inf, hi: float = math.inf
) -> tuple[float, ...]:
    """A list of exactly ``length`` finite numbers in [lo, hi], as a tuple of floats."""
    if not isinstance(value, list | tuple | np.ndarray) or len(value) != length:
        where.fail(f"a list of {length} numbers", describe(value))
    return tuple(number(x, where.at(i), lo, hi) for i, x in enumerate(value))


def _color(value: Any, where: Where, channels: Sequence[int]) -> tuple[float, ...]:
    if not isinstance(value, list | tuple | np.ndarray) or len(value) not in channels:
        names = " or ".join({3: "RGB", 4: "RGBA"}[c] for c in channels)
        counts = " or ".join(map(str, channels))
        where.fail(f"an {names} colour (a list of {counts} numbers in [0, 1])", describe(value))
    return tuple(number(x, where.at(i), 0.0, 1.0) for i, x in enumerate(value))


def rgba(value: Any, where: Where) -> tuple[float, float, float, float]:
    """An RGBA colour with channels in [0, 1]; RGB is accepted and gets alpha 1."""
    c = _color(value, where, (3, 4))
    return (c[0], c[1], c[2], c[3] if len(c) == 4 else 1.0)


def rgb(value: Any, where: Where) -> tuple[float, float, float]:
    """An RGB colour with channels in [0, 1]."""
    c = _color(value, where, (3,))
    return (c[0], c[1], c[2])


def vector3(value: Any, where: Where) -> tuple[float, float, float]:
    """A list of 3 finite numbers, as a tuple."""
    v = vector(value, where, 3)
    return (v[0], v[1], v[2])


def _fmt(x: float) -> str:
    return "inf" if x == math.inf else "-inf" if x == -math.inf else f"{x:g}"


def _shape_text(cols: Sequence[int], rows: int | None) -> str:
    n = "n" if rows is None else str(rows)
    return " or ".join(f"({n}, {c})" for c in cols)


def _scalar_type_ok(t: type, kind: str) -> bool:
    allowed = (int, np.integer) if kind == "integer" else (int, float, np.integer, np.floating)
    return issubclass(t, allowed) and not issubclass(t, bool | np.bool_)


def _rows(value: Any, where: Where, cols: Sequence[int], rows: int | None, kind: str) -> None:
    """Check that a nested list is a rectangular (rows, c) table of ``kind`` scalars.

    The common valid case is checked on sets of types and lengths (a mesh in a trace file
    has ~1e5 numbers); only when that fails are the rows walked to name the first bad one.
    """
    shape = _shape_text(cols, rows)
    if rows is not None and len(value) != rows:
        where.fail(f"shape {shape}", f"{len(value)} rows")
    row_types = set(map(type, value))
    widths = set(map(len, value)) if all(issubclass(t, list | tuple) for t in row_types) else set()
    if not (len(widths) == 1 and widths <= set(cols)):
        width = None
        for i, row in enumerate(value):
            if not isinstance(row, list | tuple):
                counts = " or ".join(map(str, cols))
                where.at(i).fail(f"a row of {counts} numbers (shape {shape})", describe(row))
            if width is None:
                width = len(row)
                if width not in cols:
                    where.fail(f"shape {shape}", f"shape ({len(value)}, {width})")
            elif len(row) != width:
                where.at(i).fail(
                    f"{width} numbers like row 0 (shape {shape})", f"{len(row)} numbers"
                )
    element_types = set(map(type, itertools.chain.from_iterable(value)))
    if all(_scalar_type_ok(t, kind) for t in element_types):
        return
    for i, row in enumerate(value):
        for j, x in enumerate(row):
            if not _scalar_type_ok(type(x), kind):
                where.at(i).at(j).fail(
                    "an integer" if kind == "integer" else "a number", describe(x)
                )


def _too_large(rows: Any, where: Where, limit: float, expected: str) -> NoReturn:
    """Report the first integer of a nested list whose magnitude exceeds ``limit``."""
    for i, row in enumerate(rows):
        for j, x in enumerate(row):
            if _is_int(x) and abs(int(x)) > limit:
                where.at(i).at(j).fail(expected, f"an integer of {len(str(abs(int(x))))} digits")
    where.fail(expected, "a value out of range")


def float_array(
    value: Any, where: Where, cols: Sequence[int], rows: int | None = None
) -> np.ndarray:
    """An (n, c) float64 array of finite numbers, c in ``cols`` (n fixed when ``rows`` given).

    An empty list is a (0, cols[0]) array. Floats are taken exactly (no rounding, so a
    description written by ``scene_to_dict`` rebuilds the same bits).
    """
    shape = _shape_text(cols, rows)
    if isinstance(value, np.ndarray):
        if (
            value.ndim != 2
            or value.shape[1] not in cols
            or (rows is not None and value.shape[0] != rows)
        ):
            where.fail(f"shape {shape}", f"shape {value.shape}")
        if value.dtype.kind not in "fiu":
            where.fail("numbers", f"an array of dtype {value.dtype}")
        array = value.astype(np.float64)
    elif isinstance(value, list | tuple):
        if len(value) == 0 and rows in (None, 0):
            return np.zeros((0, cols[0]))
        _rows(value, where, cols, rows, "number")
        try:
            array = np.array(value, dtype=np.float64)
        except OverflowError:
            _too_large(
                value, where, float(np.finfo(np.float64).max), "a number that fits a float64"
            )
    else:
        where.fail(f"a list of rows (shape {shape})", describe(value))
    bad = np.argwhere(~np.isfinite(array))
    if len(bad):
        i, j = (int(k) for k in bad[0])
        where.at(i).at(j).fail("a finite number", repr(float(array[i, j])))
    return array


def int_array(value: Any, where: Where, cols: int) -> np.ndarray:
    """An (n, cols) int64 array of integers (floats are rejected, even integral ones)."""
    shape = _shape_text((cols,), None)
    if isinstance(value, np.ndarray):
        if value.ndim != 2 or value.shape[1] != cols:
            where.fail(f"shape {shape}", f"shape {value.shape}")
        if value.dtype.kind not in "iu":
            where.fail("integers", f"an array of dtype {value.dtype}")
        if value.dtype.kind == "u" and len(value) and int(value.max()) > np.iinfo(np.int64).max:
            where.fail("integers that fit an int64", "an integer too large")
        return value.astype(np.int64)
    if not isinstance(value, list | tuple):
        where.fail(f"a list of rows (shape {shape})", describe(value))
    if len(value) == 0:
        return np.zeros((0, cols), dtype=np.int64)
    _rows(value, where, (cols,), None, "integer")
    try:
        return np.array(value, dtype=np.int64)
    except OverflowError:
        _too_large(value, where, int(np.iinfo(np.int64).max), "an integer that fits an int64")


def matrix4(value: Any, where: Where) -> np.ndarray:
    """A (4, 4) float64 matrix given as 4 rows of 4 numbers (row-major)."""
    return float_array(value, where, (4,), rows=4)


TRANSFORM_KEYS: tuple[str, ...] = ("transform", "translate", "rotate", "scale")


def transform(entry: dict[str, Any], where: Where) -> np.ndarray:
    """The (4, 4) transform of a mesh or node table.

    Either ``transform`` (a row-major 4x4 matrix) or any of the conveniences ``translate``
    ([x, y, z]), ``rotate`` ([axis_x, axis_y, axis_z, degrees]) and ``scale`` (s or
    [sx, sy, sz]), composed as T · R · S (scale first, then rotate, then translate).
    Neither gives the identity.
    """
    trs = [k for k in ("translate", "rotate", "scale") if k in entry]
    if "transform" in entry:
        if trs:
            where.at(trs[0]).fail(
                "either transform or translate/rotate/scale, not both",
                f"both transform and {trs[0]}",
            )
        return matrix4(entry["transform"], where.at("transform"))
    m = np.eye(4)
    if "translate" in entry:
        m = transforms.translate(vector(entry["translate"], where.at("translate"), 3))
    if "rotate" in entry:
        *axis, degrees = vector(entry["rotate"], where.at("rotate"), 4)
        try:
            m = m @ transforms.rotate_axis(axis, math.radians(degrees))
        except ValueError:
            where.at("rotate").fail(
                "[axis_x, axis_y, axis_z, degrees] with a non-zero axis", f"axis {axis}"
            )
    if "scale" in entry:
        s = entry["scale"]
        if _is_real(s):
            factors: tuple[float, ...] = (number(s, where.at("scale")),) * 3
        elif isinstance(s, list | tuple) and len(s) == 3:
            factors = vector(s, where.at("scale"), 3)
        else:
            where.at("scale").fail("a number or a list of 3 numbers", describe(s))
        m = m @ transforms.scale(factors)
    return m
