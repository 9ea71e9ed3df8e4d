"""The GLSL twin of ``procedural/shader.py``: the procedural materials as llvmpipe runs them.

``PROCEDURAL_GLSL`` defines ``vec4 procedural_colour(vec3 q, vec3 dqdx, vec3 dqdy, int dims)``
with the uniforms below; ``reference/gl.py`` computes q = scale · coordinate from a smooth
varying (uv, the model position or the world position) and its derivatives with dFdx and
dFdy in uniform control flow, at the top of main(), as GLSL requires. Everything is float32
(uint for the Worley hash), the equations are the CPU's one for one:

    improved Perlin noise   Perlin's permutation (``procedural/lattice.py``) as a constant
                            array, his gradient rule, the quintic fade; 2-D = 3-D at z = 0
    Worley F1               hash32 (xor-shift-multiply, the same constants) per cell, the
                            3 × 3 (× 3) window
    octave weights, checker, stripes, noise, marble, wood   as in ``procedural/shader.py``

PATTERN_CODES and SPACE_CODES number the patterns and spaces for the uniforms.
"""

from __future__ import annotations

from rtgp_lab.procedural.lattice import PERMUTATION
from rtgp_lab.scene.model import MAX_OCTAVES, PROCEDURAL_PATTERNS, PROCEDURAL_SPACES

#: 0 = no pattern; the patterns from 1 in PROCEDURAL_PATTERNS order.
PATTERN_CODES: dict[str, int] = {name: i + 1 for i, name in enumerate(PROCEDURAL_PATTERNS)}
SPACE_CODES: dict[str, int] = {name: i for i, name in enumerate(PROCEDURAL_SPACES)}

_PERM = ", ".join(str(int(v)) for v in PERMUTATION)

PROCEDURAL_GLSL = (
    f"\nconst int MAX_OCTAVES = {MAX_OCTAVES};\n"
    f"const int PERM[256] = int[256]({_PERM});\n"
    + "".join(f"const int PATTERN_{k.upper()} = {v};\n" for k, v in PATTERN_CODES.items())
    + """uniform int procedural;       // PATTERN_CODES, 0: none
uniform float proc_scale;
uniform int proc_octaves;
uniform int proc_filtered;
uniform vec4 proc_color_a;
uniform vec4 proc_color_b;

int perm(int i) { return PERM[i & 255]; }

float fade(float t) { return t * t * t * (t * (t * 6.0 - 15.0) + 10.0); }

float grad(int h, vec3 p) {
    h &= 15;
    float u = h < 8 ? p.x : p.y;
    float v = h < 4 ? p.y : (h == 12 || h == 14 ? p.x : p.z);
    return ((h & 1) == 0 ? u : -u) + ((h & 2) == 0 ? v : -v);
}

float perlin(vec3 p) {
    vec3 cell = floor(p);
    vec3 f = p - cell;
    int X = int(cell.x) & 255, Y = int(cell.y) & 255, Z = int(cell.z) & 255;
    vec3 s = vec3(fade(f.x), fade(f.y), fade(f.z));
    float n = 0.0;
    for (int c = 0; c < 8; ++c) {
        ivec3 o = ivec3(c & 1, (c >> 1) & 1, (c >> 2) & 1);
        int h = perm(perm(perm(X + o.x) + Y + o.y) + Z + o.z);
        float w = (o.x == 1 ? s.x : 1.0 - s.x) * (o.y == 1 ? s.y : 1.0 - s.y)
                * (o.z == 1 ? s.z : 1.0 - s.z);
        n += w * grad(h, f - vec3(o));
    }
    return n;
}

uint hash32(ivec3 c, int dims, uint seed) {
    uint h = seed;
    for (int k = 0; k < dims; ++k) {
        h ^= uint(c[k]);
        h ^= h >> 16u; h *= 0x7feb352du; h ^= h >> 15u; h *= 0x846ca68bu; h ^= h >> 16u;
    }
    return h;
}

float worley_f1(vec3 p, int dims) {
    ivec3 base = ivec3(floor(p));
    if (dims == 2) base.z = 0;
    float f1 = 1e30;
    for (int dz = -1; dz <= 1; ++dz) {
        if (dims == 2 && dz != 0) continue;
        for (int dy = -1; dy <= 1; ++dy) {
            for (int dx = -1; dx <= 1; ++dx) {
                ivec3 cell = base + ivec3(dx, dy, dz);
                vec3 u = vec3(float(hash32(cell, dims, 1u)), float(hash32(cell, dims, 2u)),
                              float(hash32(cell, dims, 3u))) / 4294967296.0;
                vec3 feature = vec3(cell) + u;  // c + ½ + jitter·(u − ½), jitter 1
                vec3 d = feature - p;
                if (dims == 2) d.z = 0.0;
                f1 = min(f1, length(d));
            }
        }
    }
    return f1;
}

float stripe_integral(float x) { return floor(x) * 0.5 + min(x - floor(x), 0.5); }

float filtered_stripe(float x, float w) {
    if (w <= 0.0) return x - floor(x) < 0.5 ? 1.0 : 0.0;
    return (stripe_integral(x + 0.5 * w) - stripe_integral(x - 0.5 * w)) / w;
}

float tri(float t) { return 1.0 - abs(1.0 - (t - 2.0 * floor(t / 2.0))); }

float filtered_square(float x, float w) {
    if (w <= 0.0) return (x - 2.0 * floor(x / 2.0)) < 1.0 ? 1.0 : -1.0;
    return (tri(x + 0.5 * w) - tri(x - 0.5 * w)) / w;
}

vec4 procedural_colour(vec3 q, vec3 dqdx, vec3 dqdy, int dims) {
    vec3 fw = abs(dqdx) + abs(dqdy);
    float width = max(max(fw.x, fw.y), fw.z);
    bool filtered = proc_filtered == 1;
    float mask;
    if (procedural == PATTERN_CHECKER) {
        float prod = 1.0;
        for (int k = 0; k < dims; ++k) {
            prod *= filtered ? filtered_square(q[k], fw[k])
                             : ((q[k] * 0.5 - floor(q[k] * 0.5)) < 0.5 ? 1.0 : -1.0);
        }
        mask = 0.5 + 0.5 * prod;
    } else if (procedural == PATTERN_STRIPES) {
        mask = filtered ? filtered_stripe(q.x, fw.x) : (q.x - floor(q.x) < 0.5 ? 1.0 : 0.0);
    } else if (procedural == PATTERN_CELLS) {
        mask = clamp(worley_f1(q, dims), 0.0, 1.0);
    } else {
        float sum = 0.0;
        for (int i = 0; i < MAX_OCTAVES; ++i) {
            if (i >= proc_octaves) break;
            float f = exp2(float(i));
            float w = filtered ? clamp(2.0 - 4.0 * width * f, 0.0, 1.0) : 1.0;
            if (w > 0.0) {
                float n = w * exp2(-float(i)) * perlin(q * f);
                sum += procedural == PATTERN_MARBLE ? abs(n) : n;
            }
        }
        if (procedural == PATTERN_NOISE) {
            mask = clamp(0.5 + 0.5 * sum, 0.0, 1.0);
        } else if (procedural == PATTERN_MARBLE) {
            mask = 0.5 + 0.5 * sin(q.x + 3.0 * sum);
        } else {
            float r = (dims == 2 ? abs(q.y) : length(q.yz)) + 0.6 * sum;
            float fr = r - floor(r);
            mask = fr * fr;
        }
    }
    return mix(proc_color_a, proc_color_b, mask);
}
"""
)
