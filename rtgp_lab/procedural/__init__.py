"""Procedural textures: GLSL pattern functions, antialiasing by derivatives, noise.

Following the notes' chapter "Procedural textures and noise":

    patterns.py   mod, fract, step, pulse, clamp, mix, smoothstep (GLSL semantics), fwidth,
                  aastep, box-filtered stripe and checker, dFdx/dFdy per 2 × 2 quad
    lattice.py    Perlin's permutation and hash, the corner blend and its exact gradient
    value.py      value noise
    perlin.py     Perlin's gradient noise, classic (1985) and improved (2002), with gradient
    simplex.py    simplex noise
    fractal.py    fBm, turbulence, ridged multifractal, octave by octave
    worley.py     Worley's cellular noise F1, F2, F2 − F1 with a chosen search window
    materials.py  marble and wood
    shader.py     the procedural materials' fragment shader (the CPU twin of the GLSL one)

Every function takes points (N, 2) or (N, 3) and returns (N,) (vectorized numpy, float64).
"""

from rtgp_lab.procedural.fractal import fbm, octave_terms, ridged, turbulence
from rtgp_lab.procedural.materials import colourize, marble, wood
from rtgp_lab.procedural.patterns import (
    aastep,
    checker,
    clamp,
    derivatives,
    filtered_checker,
    filtered_square,
    filtered_stripe,
    fract,
    fwidth,
    mix,
    mod,
    pulse,
    smoothstep,
    step,
    stripe,
)
from rtgp_lab.procedural.perlin import perlin
from rtgp_lab.procedural.simplex import simplex
from rtgp_lab.procedural.value import value_noise
from rtgp_lab.procedural.worley import Cells, feature_points, worley

__all__ = [
    "Cells",
    "aastep",
    "checker",
    "clamp",
    "colourize",
    "derivatives",
    "fbm",
    "feature_points",
    "filtered_checker",
    "filtered_square",
    "filtered_stripe",
    "fract",
    "fwidth",
    "marble",
    "mix",
    "mod",
    "octave_terms",
    "perlin",
    "pulse",
    "ridged",
    "simplex",
    "smoothstep",
    "step",
    "stripe",
    "turbulence",
    "value_noise",
    "wood",
    "worley",
]
