"""Rasterization rules of the pipeline: the defaults follow docs/conformance.md (Mesa llvmpipe).

Deviating teaching variants (``RULES``) switch one rule off so that a learner can see, pixel
by pixel, what each rule buys (``rtgp compare --rules NAME``).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Literal


@dataclass(frozen=True)
class Rules:
    """Choices a rasterizer makes; every default is OpenGL's as llvmpipe implements it.

    Attributes:
        subpixel_bits: fixed-point bits of snapped window coordinates (R6; GL_SUBPIXEL_BITS 8).
        tie_rule: ``gl`` = left and bottom edges own their samples (R7); ``d3d`` = top-left
            rule in y-down terms (the same edges in GL's y-up window); ``none`` = every sample
            on an edge is covered (shared edges are drawn twice).
        interpolation: ``perspective`` (R8) or ``affine`` (screen-space barycentrics for all
            attributes, the classic PS1 artefact).
        depth_rounding: ``nearest`` (R13) or ``truncate`` when converting to D24.
        depth_bits: bits of the fixed-point depth buffer (24 = D24).
        blend_math: ``llvmpipe`` (8-bit integer lerp with mul8 rounding, R15) or ``float``
            (float blend, then rounding).
        guard_band: x/y clip planes are at ±guard_band·w; near/far are exact. llvmpipe
            clips at ±w here (measured: docs/conformance.md's "guard band ±2w" does not hold for
            an FBO with a depth buffer), so the default is 1; 2 shows what a guard band
            changes (the new vertices move off screen).
        cull_test: where facing is decided for culling: ``window`` (snapped signed area, R5)
            or ``eye`` (dot of the eye-space face normal with the vector to the eye).
    """

    subpixel_bits: int = 8
    tie_rule: Literal["gl", "d3d", "none"] = "gl"
    interpolation: Literal["perspective", "affine"] = "perspective"
    depth_rounding: Literal["nearest", "truncate"] = "nearest"
    depth_bits: int = 24
    blend_math: Literal["llvmpipe", "float"] = "llvmpipe"
    guard_band: float = 1.0
    cull_test: Literal["window", "eye"] = "window"


GL = Rules()

#: Named variants for ``--rules``: each breaks one rule of docs/conformance.md.
RULES: dict[str, Rules] = {
    "gl": GL,
    "no-tie-rule": replace(GL, tie_rule="none"),
    "affine": replace(GL, interpolation="affine"),
    "truncate-depth": replace(GL, depth_rounding="truncate"),
    "float-blend": replace(GL, blend_math="float"),
    "low-subpixel": replace(GL, subpixel_bits=2),
    "guard-band": replace(GL, guard_band=2.0),
}
