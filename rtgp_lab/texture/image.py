"""Textures and their mip chains.

A :class:`Texture` is a list of levels, level 0 the base image. Every level is an (h, w, 4)
array, **row j is texel row j along v** (row 0 is v = 0, the bottom of the picture, as in
GL's glTexImage2D), column i texel i along u. Two storage formats:

    rgba8    uint8, values are unorm8 (the texel is value / 255)
    float32  float32, any values

Level k has size max(1, ⌊w/2^k⌋) × max(1, ⌊h/2^k⌋) (GL §8.14.3); a full chain ends at 1 × 1.
The box filter averages each 2 × 2 block of the level above (on an odd axis, the three parent
texels a child covers, weighted by the covered area). With ``srgb=True``
the RGB channels are decoded from sRGB to linear before averaging and encoded after (alpha
is linear), so a checker's mean linear intensity survives; otherwise values are averaged as
stored, and RGBA8 results are rounded to nearest.

Memory: a full chain of a w × h image holds Σ_k |level k| texels, below 4/3 of the base for
square powers of two (1 + ¼ + 1/16 + ... → 4/3, the notes' "33 % more").
"""

from __future__ import annotations

import functools
import hashlib
import pathlib
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np

from rtgp_lab.files import write_file

TextureFormat = Literal["rgba8", "float32"]


def level_size(width: int, height: int, k: int) -> tuple[int, int]:
    """(w_k, h_k) = (max(1, ⌊w/2^k⌋), max(1, ⌊h/2^k⌋))."""
    return max(1, width >> k), max(1, height >> k)


def full_chain_length(width: int, height: int) -> int:
    """Number of levels of a complete chain: ⌊log2 max(w, h)⌋ + 1."""
    return int(max(width, height)).bit_length()


def srgb_to_linear(c: np.ndarray) -> np.ndarray:
    """IEC 61966-2-1 decode of values in [0, 1]."""
    c = np.asarray(c, dtype=np.float64)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def linear_to_srgb(c: np.ndarray) -> np.ndarray:
    """IEC 61966-2-1 encode of values in [0, 1]."""
    c = np.clip(np.asarray(c, dtype=np.float64), 0.0, 1.0)
    return np.where(c <= 0.0031308, c * 12.92, 1.055 * c ** (1 / 2.4) - 0.055)


def _axis_weights(n: int) -> list[tuple[list[int], list[float]]]:
    """For each child texel along an axis of parent size n: parent indices and weights."""
    if n == 1:
        return [([0], [1.0])]
    m = n // 2
    if n % 2 == 0:
        return [([2 * c, 2 * c + 1], [0.5, 0.5]) for c in range(m)]
    # Odd size n = 2m + 1: child c covers parent texels [c·n/m, (c+1)·n/m), three of them
    # partly; the weights are the covered areas, normalized.
    out = []
    for c in range(m):
        w0 = (m - c) / n
        w1 = m / n
        w2 = (c + 1) / n
        out.append(([2 * c, 2 * c + 1, 2 * c + 2], [w0, w1, w2]))
    return out


def box_downsample(level: np.ndarray) -> np.ndarray:
    """One box-filter step: (h, w, c) float64 -> (max(1, h//2), max(1, w//2), c) float64.

    Each child texel is the area average of the parent texels it covers: a 2 × 2 block on
    even axes, a 3-wide window with weights ((m−c)/n, m/n, (c+1)/n) on an odd axis of size
    n = 2m + 1 (so the weights of each child sum to 1 and each parent contributes 2/n overall).
    """
    a = np.asarray(level, dtype=np.float64)
    for axis in (0, 1):
        taps = _axis_weights(a.shape[axis])
        rows = []
        for idx, wts in taps:
            part = np.take(a, idx, axis=axis)
            shape = [1] * a.ndim
            shape[axis] = len(idx)
            rows.append((part * np.reshape(wts, shape)).sum(axis=axis, keepdims=True))
        a = np.concatenate(rows, axis=axis)
    return a


#: The largest texture side, llvmpipe's GL_MAX_TEXTURE_SIZE (a trace's texel indices are
#: int32).
MAX_SIDE = 16384


@dataclass(frozen=True, eq=False)
class Texture:
    """A 2D texture: levels[0] is the base, levels[k] has size level_size(w, h, k).

    Attributes:
        levels: tuple of (h_k, w_k, 4) arrays, uint8 for ``rgba8``, float32 for ``float32``;
            row j is texel row j along v (row 0 at v = 0).
        format: ``rgba8`` or ``float32``.
        name: a label (file name or what made it).
    """

    levels: tuple[np.ndarray, ...]
    format: TextureFormat = "rgba8"
    name: str = "texture"

    def __post_init__(self) -> None:
        if not self.levels:
            raise ValueError("Texture needs at least one level")
        if self.format not in ("rgba8", "float32"):
            raise ValueError(f"Texture format must be rgba8 or float32, got {self.format!r}")
        dtype = np.uint8 if self.format == "rgba8" else np.float32
        h0, w0 = self.levels[0].shape[:2]
        if max(w0, h0) > MAX_SIDE:
            raise ValueError(
                f"Texture is {w0}x{h0}; a side may be at most {MAX_SIDE} texels "
                f"(GL_MAX_TEXTURE_SIZE of llvmpipe)"
            )
        for k, lv in enumerate(self.levels):
            if lv.ndim != 3 or lv.shape[2] != 4:
                raise ValueError(f"Texture level {k} must be (h, w, 4), got shape {lv.shape}")
            if lv.dtype != dtype:
                raise ValueError(f"Texture level {k} must be {np.dtype(dtype)}, got {lv.dtype}")
            w, h = level_size(w0, h0, k)
            if lv.shape[:2] != (h, w):
                raise ValueError(
                    f"Texture level {k} must be {w}x{h} (half of level {k - 1}, floor, min 1), "
                    f"got {lv.shape[1]}x{lv.shape[0]}"
                )
        if len(self.levels) > full_chain_length(w0, h0):
            raise ValueError(
                f"Texture has {len(self.levels)} levels, a {w0}x{h0} base allows at most "
                f"{full_chain_length(w0, h0)}"
            )

    # --- construction ---------------------------------------------------------------------

    @classmethod
    def from_array(
        cls,
        image: np.ndarray,
        *,
        mipmaps: bool = True,
        srgb: bool = False,
        name: str = "array",
    ) -> Texture:
        """A texture from one (h, w, 4) (or (h, w, 3), (h, w)) array, row 0 at v = 0.

        uint8 input makes an ``rgba8`` texture, floating input a ``float32`` one; with
        ``mipmaps`` the full chain is generated with the box filter (``srgb``: gamma-correct).
        """
        base = _rgba(np.asarray(image))
        fmt: TextureFormat = "rgba8" if base.dtype == np.uint8 else "float32"
        levels = [base]
        if mipmaps:
            levels = generate_mipmaps(base, srgb=srgb)
        return cls(tuple(levels), fmt, name)

    @classmethod
    def from_levels(cls, levels: Sequence[np.ndarray], name: str = "levels") -> Texture:
        """A texture given level by level (sizes are validated: each half the previous)."""
        lv = tuple(_rgba(np.asarray(a)) for a in levels)
        fmt: TextureFormat = "rgba8" if lv[0].dtype == np.uint8 else "float32"
        return cls(lv, fmt, name)

    @classmethod
    def from_file(
        cls, path: str | pathlib.Path, *, mipmaps: bool = True, srgb: bool = False
    ) -> Texture:
        """Read an image through pillow (8-bit → rgba8, 16/32-bit or float → float32).

        The picture's bottom row becomes texel row 0 (v = 0), as GL loaders flip images.
        """
        return cls.from_array(
            read_image(path), mipmaps=mipmaps, srgb=srgb, name=pathlib.Path(path).name
        )

    # --- queries --------------------------------------------------------------------------

    @property
    def width(self) -> int:
        return int(self.levels[0].shape[1])

    @property
    def height(self) -> int:
        return int(self.levels[0].shape[0])

    @property
    def n_levels(self) -> int:
        return len(self.levels)

    @functools.cached_property
    def packed(self) -> tuple[np.ndarray, np.ndarray]:
        """(texels, table): every level's texels in one flat array (uint8 or float32) and a
        (levels, 3) int64 table of each level's (offset, width, height) in it, as the
        sampling kernels read them (``texture/kernel.py``). Made once per texture."""
        table = np.zeros((self.n_levels, 3), dtype=np.int64)
        offset = 0
        for k, level in enumerate(self.levels):
            table[k] = offset, level.shape[1], level.shape[0]
            offset += level.size
        texels = np.concatenate([lv.reshape(-1) for lv in self.levels])
        texels.flags.writeable = False
        table.flags.writeable = False
        return texels, table

    def texels(self, k: int) -> np.ndarray:
        """Level k as float64 texel values ((h, w, 4); rgba8 divided by 255)."""
        lv = self.levels[k]
        return lv.astype(np.float64) / 255.0 if self.format == "rgba8" else lv.astype(np.float64)

    def memory(self) -> dict[str, float]:
        """Texel counts and bytes of the chain against the base level.

        Returns:
            base_texels, total_texels, base_bytes, total_bytes and ratio = total / base.
        """
        per = 4 if self.format == "rgba8" else 16
        base = self.levels[0].shape[0] * self.levels[0].shape[1]
        total = sum(lv.shape[0] * lv.shape[1] for lv in self.levels)
        return {
            "base_texels": float(base),
            "total_texels": float(total),
            "base_bytes": float(base * per),
            "total_bytes": float(total * per),
            "ratio": total / base,
        }

    def digest(self) -> str:
        """sha256 of the format, sizes and texel bytes of every level (for traces)."""
        h = hashlib.sha256(self.format.encode())
        for lv in self.levels:
            h.update(np.asarray(lv.shape, dtype=np.int64).tobytes())
            h.update(np.ascontiguousarray(lv).tobytes())
        return h.hexdigest()


def _rgba(a: np.ndarray) -> np.ndarray:
    """(h, w), (h, w, 1..4) -> (h, w, 4); uint8 stays uint8, anything else float32."""
    if a.ndim == 2:
        a = a[:, :, None]
    if a.ndim != 3 or not 1 <= a.shape[2] <= 4 or a.shape[0] < 1 or a.shape[1] < 1:
        raise ValueError(f"texture image must be (h, w) or (h, w, 1..4), got shape {a.shape}")
    dtype = np.uint8 if a.dtype == np.uint8 else np.float32
    if a.dtype != np.uint8 and not np.issubdtype(a.dtype, np.floating):
        raise ValueError(f"texture image must be uint8 or floating, got {a.dtype}")
    c = a.shape[2]
    one = 255 if dtype == np.uint8 else 1.0
    out = np.empty((*a.shape[:2], 4), dtype=dtype)
    if c in (1, 2):  # luminance (+ alpha)
        out[:, :, :3] = a[:, :, :1]
        out[:, :, 3] = a[:, :, 1] if c == 2 else one
    else:
        out[:, :, :3] = a[:, :, :3]
        out[:, :, 3] = a[:, :, 3] if c == 4 else one
    return out


def generate_mipmaps(base: np.ndarray, *, srgb: bool = False) -> list[np.ndarray]:
    """The full chain of ``base`` ((h, w, 4) uint8 or float32) by repeated box filtering.

    Each level is filtered from the previous one's stored values (as glGenerateMipmap does
    conceptually); RGBA8 levels are rounded to nearest at each step.
    """
    base = _rgba(base)
    rgba8 = base.dtype == np.uint8
    n = full_chain_length(base.shape[1], base.shape[0])
    levels = [base]
    for _ in range(1, n):
        prev = levels[-1].astype(np.float64)
        if rgba8:
            prev = prev / 255.0
        if srgb:
            prev[:, :, :3] = srgb_to_linear(prev[:, :, :3])
        nxt = box_downsample(prev)
        if srgb:
            nxt[:, :, :3] = linear_to_srgb(nxt[:, :, :3])
        if rgba8:
            levels.append(np.clip(np.rint(nxt * 255.0), 0, 255).astype(np.uint8))
        else:
            levels.append(nxt.astype(np.float32))
    return levels


def read_image(path: str | pathlib.Path) -> np.ndarray:
    """An image file as (h, w, 4) with row 0 = the picture's BOTTOM row (v = 0).

    8-bit images give uint8; 16-bit and float images give float32 in their natural scale
    (16-bit divided by 65535).
    """
    from PIL import Image

    with Image.open(path) as im:
        if im.mode in ("I;16", "I;16B", "I;16L", "I"):
            a = np.asarray(im, dtype=np.float64)
            scale = 65535.0 if im.mode.startswith("I;16") else float(max(a.max(), 1.0))
            out = _rgba((a / scale).astype(np.float32))
        elif im.mode == "F":
            out = _rgba(np.asarray(im, dtype=np.float32))
        else:
            out = np.asarray(im.convert("RGBA"), dtype=np.uint8)
    return np.ascontiguousarray(out[::-1])


def write_image(path: str | pathlib.Path, level: np.ndarray) -> None:
    """Write an (h, w, 4) level (row 0 = v = 0) as a picture (flipped back, row 0 at top),
    in the format of the file name's suffix, atomically (``rtgp_lab.files``)."""
    from PIL import Image

    a = np.asarray(level)
    if a.dtype != np.uint8:
        a = np.clip(np.rint(np.asarray(a, dtype=np.float64) * 255.0), 0, 255).astype(np.uint8)
    picture = Image.fromarray(np.ascontiguousarray(a[::-1]), "RGBA")
    write_file(path, picture.save)
