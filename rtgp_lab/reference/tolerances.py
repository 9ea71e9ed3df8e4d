"""Tolerances of the conformance gates (docs/conformance.md), in one named record."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Tolerances:
    """How far the CPU pipeline may be from OpenGL (Mesa llvmpipe).

    Coverage and primitive ids are always compared exactly; these bound the rest.

    Attributes:
        depth: absolute window-depth difference (R4, R8: float32 z and D24 quantization).
        color: RGBA8 difference in LSB (R13; blending is exact in llvmpipe mode, R15), at
            every pixel whose last written fragment is untextured.
        texture_color: RGBA8 difference in LSB at textured pixels, which at most a fraction
            1 − ``texture_quantile`` of them may exceed. Texel selection and the 8-bit
            weights are exact (R9–R12), but GL's uv and derivatives are float32 and ours
            float64, so where a texture aliases, a tiny uv difference reads another texel.
        texture_quantile: see ``texture_color``.
        bary_persp: perspective-correct barycentric difference (R8).
        bary_screen: screen-space (noperspective) barycentric difference (R8).
        clipped: barycentric difference for fragments of clipped triangles (R3).
        quantile: the fraction of covered pixels that must be within the float tolerances.
        conditioning: multiplier of GL's own float32 error estimate on thin triangles,
            allowed on top of the barycentric tolerances (reference/compare.float32_slack).
    """

    depth: float
    color: int
    texture_color: int
    texture_quantile: float
    bary_persp: float
    bary_screen: float
    clipped: float
    quantile: float
    conditioning: float


#: The gates of docs/conformance.md, plus GL's float32 error on thin triangles. Measured: the
#: largest ratio of |ours − GL| to the float32_slack estimate is 1.16 (default scene at
#: 640x480 and 1280x960, icosphere at 640x480), so conditioning 2 bounds it; without it,
#: 42163 of icosphere's 67864 pixels exceed the flat screen-space tolerance.
CONFORMANCE = Tolerances(
    depth=2e-6,
    color=1,
    texture_color=2,
    texture_quantile=0.99,
    bary_persp=2e-5,
    bary_screen=5e-6,
    clipped=5e-5,
    quantile=0.999,
    conditioning=2.0,
)
