"""Sampler state and the wrap modes (docs/conformance.md R11, GL 4.6 §8.14.2, Table 8.20).

A :class:`Sampler` is the state of a GL sampler object: wrap mode per axis, the magnification
and minification filters, LOD bias and clamps, the anisotropy cap, and the choice of how λ
is computed (``lod = "exact"`` or ``"llvmpipe"``, R9), how RGBA8 texels are blended
(``precision = "llvmpipe"`` 8-bit weights and lerps, or ``"float"``, R12) and which
anisotropic filter runs when max_anisotropy > 1 (``aniso_filter = "ewa"``: llvmpipe's
elliptical weighted average, ``texture/ewa.py``; ``"probes"``: N probes along the major
axis as EXT_texture_filter_anisotropic describes it, ``texture/sample.py``).

Wrap functions map integer texel coordinates i (any int64 array) of a level of size n to
[0, n − 1], or to −1 for "the border colour" (CLAMP_TO_BORDER only):

    REPEAT                i mod n
    MIRRORED_REPEAT       (n − 1) − mirror((i mod 2n) − n),  mirror(a) = a if a ≥ 0 else −(1 + a)
    CLAMP_TO_EDGE         clamp(i, 0, n − 1)
    CLAMP_TO_BORDER       clamp(i, −1, n); −1 and n give the border colour
    MIRROR_CLAMP_TO_EDGE  clamp(mirror(i), 0, n − 1)
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

WrapMode = Literal[
    "repeat", "mirrored_repeat", "clamp_to_edge", "clamp_to_border", "mirror_clamp_to_edge"
]
MagFilter = Literal["nearest", "linear"]
MinFilter = Literal[
    "nearest",
    "linear",
    "nearest_mipmap_nearest",
    "linear_mipmap_nearest",
    "nearest_mipmap_linear",
    "linear_mipmap_linear",
]

AnisoFilter = Literal["ewa", "probes"]

WRAP_MODES: tuple[str, ...] = (
    "repeat",
    "mirrored_repeat",
    "clamp_to_edge",
    "clamp_to_border",
    "mirror_clamp_to_edge",
)
MAG_FILTERS: tuple[str, ...] = ("nearest", "linear")
ANISO_FILTERS: tuple[str, ...] = ("ewa", "probes")
MIN_FILTERS: tuple[str, ...] = (
    "nearest",
    "linear",
    "nearest_mipmap_nearest",
    "linear_mipmap_nearest",
    "nearest_mipmap_linear",
    "linear_mipmap_linear",
)
#: Integer codes used by the numba kernels (index into WRAP_MODES).
WRAP_CODES: dict[str, int] = {name: k for k, name in enumerate(WRAP_MODES)}
#: The value a wrap function returns for "use the border colour".
BORDER = -1


@dataclass(frozen=True)
class Sampler:
    """GL sampler state; defaults are OpenGL's, the implementation choices follow llvmpipe.

    Attributes:
        wrap_s, wrap_t: wrap mode along u and v (WRAP_MODES; GL default ``repeat``).
        mag_filter: filter when λ ≤ 0 (GL default ``linear``).
        min_filter: filter when λ > 0 (MIN_FILTERS; GL default ``nearest_mipmap_linear``).
        border_color: RGBA returned by CLAMP_TO_BORDER outside the image (GL default 0).
        lod_bias: added to log2 ρ before clamping (GL_TEXTURE_LOD_BIAS).
        min_lod, max_lod: clamp of λ (GL defaults −1000, 1000).
        max_anisotropy: 1 disables anisotropic filtering; otherwise the cap of the probe
            count N (EXT_texture_filter_anisotropic; llvmpipe allows up to 16). llvmpipe's
            EWA filter uses it only as a switch (``texture/ewa.py``).
        lod: ``exact`` λ = log2 ρ; ``llvmpipe`` λ = ½·fastlog2(ρ²) (R9).
        precision: ``llvmpipe``: RGBA8 texels are blended with 8-bit weights and 8-bit
            rounding lerps (R12), the EWA filter runs in float32; ``float``: every texture
            in float64.
        aniso_filter: the anisotropic filter when max_anisotropy > 1: ``ewa`` llvmpipe's
            elliptical weighted average on one level (λ from P_min), ``probes`` the EXT
            model (N probes along the major axis, λ = log2(P_max/N)).
    """

    wrap_s: WrapMode = "repeat"
    wrap_t: WrapMode = "repeat"
    mag_filter: MagFilter = "linear"
    min_filter: MinFilter = "nearest_mipmap_linear"
    border_color: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)
    lod_bias: float = 0.0
    min_lod: float = -1000.0
    max_lod: float = 1000.0
    max_anisotropy: float = 1.0
    lod: Literal["exact", "llvmpipe"] = "llvmpipe"
    precision: Literal["llvmpipe", "float"] = "llvmpipe"
    aniso_filter: AnisoFilter = "ewa"

    def __post_init__(self) -> None:
        for name in ("wrap_s", "wrap_t"):
            if getattr(self, name) not in WRAP_MODES:
                raise ValueError(
                    f"Sampler.{name} must be one of {', '.join(WRAP_MODES)}, "
                    f"got {getattr(self, name)!r}"
                )
        if self.mag_filter not in MAG_FILTERS:
            raise ValueError(
                f"Sampler.mag_filter must be nearest or linear, got {self.mag_filter!r}"
            )
        if self.min_filter not in MIN_FILTERS:
            raise ValueError(
                f"Sampler.min_filter must be one of {', '.join(MIN_FILTERS)}, "
                f"got {self.min_filter!r}"
            )
        if self.lod not in ("exact", "llvmpipe"):
            raise ValueError(f"Sampler.lod must be exact or llvmpipe, got {self.lod!r}")
        if self.precision not in ("llvmpipe", "float"):
            raise ValueError(f"Sampler.precision must be llvmpipe or float, got {self.precision!r}")
        if self.aniso_filter not in ANISO_FILTERS:
            raise ValueError(
                f"Sampler.aniso_filter must be ewa or probes, got {self.aniso_filter!r}"
            )
        if not self.max_anisotropy >= 1.0:
            raise ValueError(f"Sampler.max_anisotropy must be >= 1, got {self.max_anisotropy!r}")
        if not self.min_lod <= self.max_lod:
            raise ValueError(
                f"Sampler.min_lod ({self.min_lod}) must not exceed max_lod ({self.max_lod})"
            )
        if len(self.border_color) != 4:
            raise ValueError(f"Sampler.border_color must be RGBA, got {self.border_color!r}")

    @property
    def mipmapped(self) -> bool:
        """The minification filter reads more than the base level."""
        return "mipmap" in self.min_filter

    @property
    def ewa(self) -> bool:
        """llvmpipe's EWA anisotropic filter replaces the min and mag filters."""
        return self.max_anisotropy > 1.0 and self.aniso_filter == "ewa"

    @property
    def probes(self) -> bool:
        """The EXT-style anisotropic probes run (where the texture is minified)."""
        return self.max_anisotropy > 1.0 and self.aniso_filter == "probes"


def mirror(a: np.ndarray) -> np.ndarray:
    """mirror(a) = a if a ≥ 0 else −(1 + a) (GL Table 8.20)."""
    a = np.asarray(a, dtype=np.int64)
    return np.where(a >= 0, a, -(1 + a))


def wrap(i: np.ndarray, n: int, mode: str) -> np.ndarray:
    """Wrap integer texel coordinates ``i`` into a level of size ``n`` (module docstring).

    Args:
        i: integer texel coordinates, any shape (int64).
        n: level size along this axis, ≥ 1.
        mode: one of WRAP_MODES.

    Returns:
        int64 array of the same shape in [0, n − 1], or BORDER (−1) for the border colour.
    """
    i = np.asarray(i, dtype=np.int64)
    if mode == "repeat":
        return np.mod(i, n)
    if mode == "mirrored_repeat":
        return (n - 1) - mirror(np.mod(i, 2 * n) - n)
    if mode == "clamp_to_edge":
        return np.clip(i, 0, n - 1)
    if mode == "clamp_to_border":
        c = np.clip(i, -1, n)
        return np.where((c < 0) | (c >= n), BORDER, c)
    if mode == "mirror_clamp_to_edge":
        return np.clip(mirror(i), 0, n - 1)
    raise ValueError(f"wrap mode must be one of {', '.join(WRAP_MODES)}, got {mode!r}")
