"""Textures, mip chains, samplers (wrap, filter, LOD), quad derivatives and mapping techniques.

docs/conformance.md R9–R12: ``lod.py`` (ρ, λ, level selection), ``sampler.py`` (wrap modes),
``sample.py`` (filters, 8-bit llvmpipe path, anisotropic probes), ``ewa.py`` (llvmpipe's
anisotropic filter, an elliptical weighted average), ``quad.py`` (2 × 2 quad derivatives
with helper pixels). ``projector.py`` and ``mapping.py`` follow the notes'
"Texture mapping" chapter.
"""

from rtgp_lab.texture.image import (
    Texture,
    generate_mipmaps,
    level_size,
    linear_to_srgb,
    read_image,
    srgb_to_linear,
    write_image,
)
from rtgp_lab.texture.lod import Lod, compute_lod, fastlog2, select_levels
from rtgp_lab.texture.quad import perspective_uv, quad_derivatives
from rtgp_lab.texture.sample import SAMPLE_COLUMNS, Samples, sample, uses_eight_bit
from rtgp_lab.texture.sampler import (
    MAG_FILTERS,
    MIN_FILTERS,
    WRAP_MODES,
    Sampler,
    mirror,
    wrap,
)

__all__ = [
    "MAG_FILTERS",
    "MIN_FILTERS",
    "SAMPLE_COLUMNS",
    "WRAP_MODES",
    "Lod",
    "Sampler",
    "Samples",
    "Texture",
    "compute_lod",
    "fastlog2",
    "generate_mipmaps",
    "level_size",
    "linear_to_srgb",
    "mirror",
    "perspective_uv",
    "quad_derivatives",
    "read_image",
    "sample",
    "select_levels",
    "srgb_to_linear",
    "uses_eight_bit",
    "wrap",
    "write_image",
]
